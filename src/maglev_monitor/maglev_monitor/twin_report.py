"""A scenario's vehicle against its linearised twin: the nonlinearity an alarm should follow, in-process.

``ros2 run maglev_monitor truth <scenario> -o <outdir> [--config NAME] [--window S] [--hop S]``

Runs the scenario as the nonlinear vehicle and as its twin (same track,
controllers and sensor noise; :func:`maglev_monitor.truth.run_pair`), and
per monitor window gives the nonlinearity share nu of the true responses
(:func:`maglev_monitor.truth.ground_truth`) beside the CDN the monitor reads
on each run.  A linear window reads the same CDN on both; where they differ,
the vehicle's magnets left their linear law.  Writes ``truth.csv`` (one row per
window), ``truth.json`` (peaks) and ``truth.png`` (both CDNs with the alarm
thresholds over nu).  Exit status 0; 2 for a bad scenario or configuration.
"""

from __future__ import annotations

import argparse
import math
import sys
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from maglev_common.validation import ConfigError

from .config import MonitorConfig
from .rolling import CDN_SOURCE
from .sweep import monitor_config, run_monitor, write_csv
from .truth import ground_truth, run_pair


def scenario_mapping(name_or_path: str) -> dict[str, Any]:
    """The scenario file's mapping (a packaged name such as ``hs77_demo_sections``, or a path)."""
    from maglev_sim.scenario import read_scenario

    return read_scenario(name_or_path)[0]


def _cdn(update: Any) -> float:
    return update.cdn.value if update.cdn.valid else math.nan


def timeline(config: MonitorConfig, mapping: dict[str, Any], stream=None) -> list[dict[str, Any]]:
    """Per window: nu, its label, and each run's CDN and level."""
    stream = stream or sys.stderr
    stream.write(f"[truth] running the vehicle and its linearised twin ({mapping.get('duration')} s each)\n")
    pair = run_pair(mapping, "truth")
    stream.write("[truth] monitoring both runs\n")
    truth = ground_truth(config, pair)
    vehicle, twin = run_monitor(config, pair.vehicle), run_monitor(config, pair.twin)
    rows = []
    for t, v, w in zip(truth, vehicle, twin, strict=False):
        rows.append({"end_s": t.end, "nu": t.nu, "label": t.label(), "cdn": _cdn(v),
                     "level": v.levels[CDN_SOURCE].name, "twin_cdn": _cdn(w), "twin_level": w.levels[CDN_SOURCE].name,
                     "gap_excursion": t.gap_excursion})
    return rows


def peaks(rows: Sequence[dict[str, Any]]) -> dict[str, Any]:
    """What the figure says in numbers: the largest nu and CDNs, and where the twin's CDN differs."""
    def top(key: str) -> dict[str, float]:
        best = max(rows, key=lambda r: r[key] if math.isfinite(r[key]) else -1.0)
        return {"value": best[key], "end_s": best["end_s"]}

    linear = [r for r in rows if r["label"] == "linear"]
    return {"windows": len(rows), "nu": top("nu"), "cdn": top("cdn"), "twin_cdn": top("twin_cdn"),
            "linear_windows": len(linear),
            "linear_windows_above_warning": sum(r["cdn"] > 0.1 for r in linear),
            "max_gap_excursion": max((r["gap_excursion"] for r in rows), default=math.nan)}


def plot(rows: Sequence[dict[str, Any]], config: MonitorConfig, path: Path, title: str) -> None:
    """Both CDNs with the thresholds over the share nu (per cent, log scale)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    t = [r["end_s"] for r in rows]
    fig, (top, bottom) = plt.subplots(2, 1, figsize=(9, 6), sharex=True)
    top.step(t, [r["cdn"] for r in rows], where="pre", label="vehicle CDN", color="tab:red")
    top.step(t, [r["twin_cdn"] for r in rows], where="pre", label="linearised twin CDN", color="tab:blue",
             linestyle="--")
    for value, name in ((config.alarm.warning, "WARNING"), (config.alarm.critical, "CRITICAL")):
        top.axhline(value, color="grey", linewidth=0.8, linestyle=":")
        top.text(t[0] if t else 0.0, value, f" {name}", va="bottom", fontsize=8, color="grey")
    top.set_ylabel("CDN")
    top.set_title(title)
    top.legend(loc="upper left")
    bottom.step(t, [max(100.0 * r["nu"], 1e-3) for r in rows], where="pre", color="black")
    for share, name in ((1.0, "linear below 1 %"), (10.0, "nonlinear from 10 %")):
        bottom.axhline(share, color="grey", linewidth=0.8, linestyle=":")
        bottom.text(t[0] if t else 0.0, share, f" {name}", va="bottom", fontsize=8, color="grey")
    bottom.set_yscale("log")
    bottom.set_ylabel("nu: vehicle against twin (%)")
    bottom.set_xlabel(f"window end (s of simulated time; {config.window_s:g} s windows)")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="ros2 run maglev_monitor truth", description=__doc__.split("\n\n")[0])
    parser.add_argument("scenario", help="packaged scenario name or YAML path")
    parser.add_argument("-o", "--output", required=True, type=Path, help="output folder")
    parser.add_argument("--config", default=None, help="monitor configuration (default: the scenario's vehicle)")
    parser.add_argument("--window", type=float, default=None, help="window length (s)")
    parser.add_argument("--hop", type=float, default=None, help="hop (s)")
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    import json

    args = build_parser().parse_args(argv)
    try:
        mapping = scenario_mapping(args.scenario)
        config = monitor_config({"config": args.config or str(mapping.get("vehicle", "hs77")),
                                 "window": args.window, "hop": args.hop})
        rows = timeline(config, mapping)
    except ConfigError as exc:
        print(f"truth: {exc}", file=sys.stderr)
        return 2
    args.output.mkdir(parents=True, exist_ok=True)
    write_csv(rows, args.output / "truth.csv")
    summary = peaks(rows)
    (args.output / "truth.json").write_text(json.dumps(summary, indent=2, default=float), encoding="utf-8")
    plot(rows, config, args.output / "truth.png", f"{args.scenario}: the vehicle against its linearised twin")
    print(f"[truth] nu up to {summary['nu']['value']:.1%} (window ending {summary['nu']['end_s']:.1f} s); "
          f"vehicle CDN up to {summary['cdn']['value']:.3f}, twin CDN up to {summary['twin_cdn']['value']:.3f}; "
          f"{summary['linear_windows']} linear windows, {summary['linear_windows_above_warning']} above WARNING; "
          f"largest gap excursion {summary['max_gap_excursion']:.0%} of the nominal gap")
    return 0


if __name__ == "__main__":
    sys.exit(main())
