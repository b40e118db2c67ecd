"""The main job: the full maglev network on the default hs77 scenario.

Launches the simulator, every PID node, the DN/CDN monitor and a recorder
(``maglev_bringup/demo.launch.yaml``), prints the simulator's progress and
every alarm change as it happens, then analyses the recorded bag offline,
runs the scenario in-process against its linearised twin (the truth the
alarms should follow: ``truth.png``) and says where the bag and the plots are. Output goes to
``results/demo-<time>/`` (or ``--output``). Exit status 0 when the run
finished and the analysis was written.
"""

from __future__ import annotations

import argparse
import datetime
import json
import os
import re
import signal
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
DEMO_DOMAINS = range(150, 200)  # above the test runs' ids; Fast DDS allows up to 232
# What an operator wants to see from the launch output; the rest goes to launch.log.
SHOWN = re.compile(
    r"maglev\.simulator\]: (?!control point \d+ \S+ ready)|\[maglev\.monitor\]: .*(rose|fell|CDN|CRITICAL|WARNING)"
    r"|\[ERROR\]|\[rosbag2_recorder\]: Recorded|process has died|\[foxglove_bridge\]: Foxglove WebSocket server"
)


def parse_arguments(argv: list[str]) -> argparse.Namespace:
    parser = argparse.ArgumentParser(prog="./dev demo", description=__doc__.split("\n\n")[0])
    parser.add_argument("--scenario", default="hs77_demo_sections", help="packaged scenario name or YAML path")
    parser.add_argument("--output", type=Path, help="output folder (default results/demo-<time>)")
    parser.add_argument("--foxglove", action="store_true",
                        help="also serve the live topics to Foxglove on ws://127.0.0.1:8765 (foxglove_bridge)")
    return parser.parse_args(argv)


# The monitor's window and hop in the demo (also given to the offline analysis, so both agree).
WINDOW_S, HOP_S = 4.0, 1.0


def run_launch(scenario: str, bag: Path, log_path: Path, foxglove: bool = False) -> int:
    """The network until the simulator finishes; filtered output shown, all of it logged."""
    command = ["ros2", "launch", "maglev_bringup", "demo.launch.yaml", f"scenario:={scenario}", f"bag:={bag}",
               f"window:={WINDOW_S}", f"hop:={HOP_S}", f"foxglove:={str(foxglove).lower()}"]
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
    return subprocess.run(["ros2", "run", "maglev_monitor", "analyze", str(bag), "-o", str(outdir),
                           "--window", str(WINDOW_S), "--hop", str(HOP_S)]).returncode


def against_twin(scenario: str, outdir: Path) -> int:
    """The vehicle against its linearised twin in-process: nu and the twin's CDN beside the vehicle's."""
    return subprocess.run(["ros2", "run", "maglev_monitor", "truth", scenario, "-o", str(outdir),
                           "--window", str(WINDOW_S), "--hop", str(HOP_S)]).returncode


def main(argv: list[str] | None = None) -> int:
    options = parse_arguments(sys.argv[1:] if argv is None else argv)
    stamp = datetime.datetime.now().strftime("%Y%m%d-%H%M%S")
    outdir = (options.output or ROOT / "results" / f"demo-{stamp}").resolve()
    outdir.mkdir(parents=True, exist_ok=True)
    bag, analysis = outdir / "bag", outdir / "analysis"
    # A graph of its own unless the user chose one: other ROS nodes on this host must not join the run.
    os.environ.setdefault("ROS_DOMAIN_ID", str(DEMO_DOMAINS.start + os.getpid() % len(DEMO_DOMAINS)))
    os.environ.setdefault("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
    print(f"[demo] scenario {options.scenario}, ROS_DOMAIN_ID={os.environ['ROS_DOMAIN_ID']} (export it to watch "
          f"with ros2 topic echo); network log in {outdir / 'launch.log'}", flush=True)
    status = run_launch(options.scenario, bag, outdir / "launch.log", options.foxglove)
    if status != 0 or not (bag / "metadata.yaml").is_file():
        print(f"[demo] the network run failed (launch exit {status}); see {outdir / 'launch.log'}", file=sys.stderr)
        return 1
    subprocess.run(["ros2", "bag", "info", str(bag)])
    if analyse(bag, analysis) != 0:
        print(f"[demo] the offline analysis of {bag} failed", file=sys.stderr)
        return 1
    summary = json.loads((analysis / "summary.json").read_text())
    peak, changes = summary["max_cdn"], [c for c in summary["alarm_changes"] if c["source"].lower() == "cdn"]
    if peak is None:
        print("[demo] no window gave a valid CDN")
    else:
        print(f"[demo] max CDN {peak['value']:.3f} ({peak['level']}) in the window ending at {peak['time_s']:.1f} s; "
              f"{len(changes)} CDN level changes")
    for body, comfort in summary.get("comfort", {}).items():
        print(f"[demo] ride comfort of the {body}: ISO 2631-1 weighted RMS {comfort['vertical_rms']:.3f} vertical, "
              f"{comfort['lateral_rms']:.3f} lateral m/s^2 ({comfort['band']}); Sperling Wz "
              f"{comfort['sperling_vertical']:.2f} / {comfort['sperling_lateral']:.2f}")
    if against_twin(options.scenario, analysis) != 0:
        print(f"[demo] the comparison of {options.scenario} with its linearised twin failed", file=sys.stderr)
        return 1
    print(f"[demo] bag:   {bag}")
    print(f"[demo] plots: {analysis} ({', '.join(sorted(p.name for p in analysis.glob('*.png')))})")
    return 0


if __name__ == "__main__":
    sys.exit(main())
