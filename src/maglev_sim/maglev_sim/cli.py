"""``run_scenario``: simulate a scenario in-process and write results and plots.

Exit status: 0 the run completed, 1 it ended on an event (contact, lost
levitation, divergence; results up to the event are written), 2 bad input
(nothing written).
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence
from pathlib import Path

from maglev_common.validation import ConfigError

from .scenario import load_scenario
from .track import TrackError


def build_parser() -> argparse.ArgumentParser:
    """Argument parser of the command."""
    p = argparse.ArgumentParser(prog="run_scenario", description=__doc__.split("\n\n")[0])
    p.add_argument("scenario", help="scenario YAML path or packaged name (e.g. hs77_smooth)")
    p.add_argument("-o", "--outdir", default=None,
                   help="output folder (default: results/<scenario name>)")
    p.add_argument("--duration", type=float, default=None, help="override the duration, s")
    p.add_argument("--stepwise", action="store_true",
                   help="run the reference stepwise loop (one controller object per point)")
    p.add_argument("--no-plots", action="store_true", help="skip the PNG plots")
    p.add_argument("-q", "--quiet", action="store_true", help="no progress bar")
    return p


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point; returns the exit status."""
    args = build_parser().parse_args(argv)
    try:
        scenario = load_scenario(args.scenario)
        if args.duration is not None:
            scenario = scenario.with_duration(args.duration)
    except (ConfigError, TrackError) as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    from .runner import run, write_results

    outdir = Path(args.outdir) if args.outdir else Path("results") / scenario.name
    result = run(scenario, mode="stepwise" if args.stepwise else "fused",
                 progress=None if args.quiet else sys.stderr)
    paths = write_results(result, outdir, plots=scenario.plots and not args.no_plots)
    print(f"{scenario.name}: simulated {result.simulated_time:.3f} s in {result.wall_time:.2f} s "
          f"({result.real_time_factor:.1f}x real time)")
    for e in result.events:
        print(f"EVENT: {e}")
    print(f"wrote {len(paths)} files to {outdir}")
    return 0 if result.ok else 1


if __name__ == "__main__":
    sys.exit(main())
