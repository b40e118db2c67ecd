"""Benchmark: how much ``ros2 bag record -a`` slows a lockstep hs77 run down.

The lockstep simulator's pace is set by the round trip to its PID containers,
so anything competing for the CPU (a recorder decoding nothing but writing
every message) shows in its real-time factor. Each configuration runs the
same scenario ``REPEATS`` times, alternating, with the start order of the
system tests (simulator, then the recorder has subscribed, then the
containers); the figure is the median real-time factor the simulator logs
(``real-time factor X after start-up``). Target: the recorder costs < 10 %.
If it is missed, the CPU seconds each process used show what limits it.

Run in the workspace environment: ``source scripts/env.sh && python bench/bench_bag_network.py``.
Prints the figures and writes bench/results/bag_network.json.
"""

from __future__ import annotations

import json
import os
import platform
import re
import statistics
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tests"))  # the system-test process and network helpers

from network import HS77, container_command, simulator_command  # noqa: E402
from rosproc import RosProcess  # noqa: E402

from maglev_common import topics  # noqa: E402

RESULTS = Path(__file__).resolve().parent / "results" / "bag_network.json"
DURATION = 5.0  # s simulated per run
REPEATS = 3
CONTAINERS = 2
TARGET_SLOWDOWN = 0.10
RATE = re.compile(r"real-time factor ([\d.]+) after start-up")
os.environ.setdefault("ROS_DOMAIN_ID", os.environ.get("MAGLEV_BENCH_DOMAIN_ID", "96"))
os.environ.setdefault("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")


def cpu_seconds(pid: int) -> float:
    """User + system CPU time so far of a process and its live descendants (``ros2 run`` forks the node)."""
    proc = Path(f"/proc/{pid}")
    try:
        fields = (proc / "stat").read_text().rsplit(") ", 1)[1].split()
        children = [int(c) for task in (proc / "task").iterdir() for c in (task / "children").read_text().split()]
    except (FileNotFoundError, ProcessLookupError):
        return 0.0
    return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK") + sum(cpu_seconds(c) for c in children)


def one_run(work: Path, record: bool, index: int) -> dict:
    """One lockstep run, with or without a recorder: its real-time factor and CPU per process."""
    processes: dict[str, RosProcess] = {}
    try:
        processes["simulator"] = RosProcess(simulator_command(HS77, DURATION))
        if record:
            processes["recorder"] = RosProcess(["ros2", "bag", "record", "-a", "-o", str(work / f"bag{index}")])
            processes["recorder"].wait_for_line(f"Subscribed to topic '{topics.SENSORS}'")
        for k in range(CONTAINERS):
            processes[f"container{k}"] = RosProcess(container_command(k, CONTAINERS))
        simulator = processes["simulator"]
        simulator.wait_for_line(RATE.pattern, timeout=180)
        cpu = {name: round(cpu_seconds(p.pid), 2) for name, p in processes.items() if p.popen.poll() is None}
        assert simulator.wait(timeout=60) == 0, simulator.output
    finally:
        for process in reversed(processes.values()):
            process.stop()
    return {"real_time_factor": float(RATE.search(simulator.output).group(1)), "cpu_s": cpu}


def main() -> int:
    runs: dict[str, list[dict]] = {"without": [], "with_recorder": []}
    with tempfile.TemporaryDirectory(prefix="maglev-bench-bag-network-") as tmp:
        for k in range(REPEATS):
            runs["without"].append(one_run(Path(tmp), False, k))
            runs["with_recorder"].append(one_run(Path(tmp), True, k))
    median = {name: statistics.median(r["real_time_factor"] for r in rows) for name, rows in runs.items()}
    slowdown = 1.0 - median["with_recorder"] / median["without"]
    result = {
        "benchmark": "bag_network", "machine": {"cpus": os.cpu_count(), "python": platform.python_version()},
        "scenario": HS77, "duration_s": DURATION, "containers": CONTAINERS, "repeats": REPEATS,
        "real_time_factor_median": median, "slowdown": round(slowdown, 4), "target": TARGET_SLOWDOWN,
        "pass": slowdown < TARGET_SLOWDOWN, "runs": runs,
    }
    print(f"lockstep {HS77}, {DURATION:g} s, {CONTAINERS} containers, median of {REPEATS}:")
    print(f"  real-time factor without recorder {median['without']:.3f}, "
          f"with 'ros2 bag record -a' {median['with_recorder']:.3f}: slowdown {slowdown:.1%} "
          f"(target < {TARGET_SLOWDOWN:.0%}: {'PASS' if result['pass'] else 'FAIL'})")
    for name, rows in runs.items():
        print(f"  CPU s per process ({name}, last run): {rows[-1]['cpu_s']}")
    RESULTS.parent.mkdir(exist_ok=True)
    RESULTS.write_text(json.dumps(result, indent=2) + "\n")
    return 0 if result["pass"] else 1


if __name__ == "__main__":
    sys.exit(main())
