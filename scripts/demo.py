"""The main job: the full maglev network on the default hs77 scenario.

Launches the simulator, every PID node, the DN/CDN monitor and a recorder
(``maglev_bringup/demo.launch.yaml``), prints the simulator's progress and
every alarm change as it happens, then analyses the recorded bag offline
and says where the bag and the plots are. Output goes to
``results/demo-<time>/`` (or ``--output``). Exit status 0 when the run
finished and the analysis was written.
"""

from __future__ import annotations

import argparse
import datetime
import json
import re
import signal
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
# What an operator wants to see from the launch output; the rest goes to launch.log.
SHOWN = re.compile(
    r"maglev\.simulator\]: (?!control point \d+ \S+ ready)|\[maglev\.monitor\]: .*(rose|fell|CDN|CRITICAL|WARNING)"
    r"|\[ERROR\]|\[rosbag2_recorder\]: Recorded|process has died"
)


def parse_arguments(argv: list[str]) -> argparse.Namespace:
    parser = argparse.ArgumentParser(prog="./dev demo", description=__doc__.split("\n\n")[0])
    parser.add_argument("--scenario", default="hs77_demo_sections", help="packaged scenario name or YAML path")
    parser.add_argument("--output", type=Path, help="output folder (default results/demo-<time>)")
    return parser.parse_args(argv)


def run_launch(scenario: str, bag: Path, log_path: Path) -> int:
    """The network until the simulator finishes; filtered output shown, all of it logged."""
    command = ["ros2", "launch", "maglev_bringup", "demo.launch.yaml", f"scenario:={scenario}", f"bag:={bag}"]
    with log_path.open("w", encoding="utf-8") as log:
        launch = subprocess.Popen(command, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, bufsize=1)
        try:
            for line in launch.stdout:
                log.write(line)
                if SHOWN.search(line):
                    print(line.rstrip(), flush=True)
        except KeyboardInterrupt:
            launch.send_signal(signal.SIGINT)
        return launch.wait()


def analyse(bag: Path, outdir: Path) -> int:
    return subprocess.run(["ros2", "run", "maglev_monitor", "analyze", str(bag), "-o", str(outdir)]).returncode


def main(argv: list[str] | None = None) -> int:
    options = parse_arguments(sys.argv[1:] if argv is None else argv)
    stamp = datetime.datetime.now().strftime("%Y%m%d-%H%M%S")
    outdir = (options.output or ROOT / "results" / f"demo-{stamp}").resolve()
    outdir.mkdir(parents=True, exist_ok=True)
    bag, analysis = outdir / "bag", outdir / "analysis"
    print(f"[demo] scenario {options.scenario}; network log in {outdir / 'launch.log'}", flush=True)
    status = run_launch(options.scenario, bag, outdir / "launch.log")
    if status != 0 or not (bag / "metadata.yaml").is_file():
        print(f"[demo] the network run failed (launch exit {status}); see {outdir / 'launch.log'}", file=sys.stderr)
        return 1
    subprocess.run(["ros2", "bag", "info", str(bag)])
    if analyse(bag, analysis) != 0:
        print(f"[demo] the offline analysis of {bag} failed", file=sys.stderr)
        return 1
    summary = json.loads((analysis / "summary.json").read_text())
    print(f"[demo] max CDN {summary.get('max_cdn')} at t = {summary.get('max_cdn_time')} s")
    print(f"[demo] bag:   {bag}")
    print(f"[demo] plots: {analysis} ({', '.join(sorted(p.name for p in analysis.glob('*.png')))})")
    return 0


if __name__ == "__main__":
    sys.exit(main())
