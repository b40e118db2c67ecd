"""Benchmark of the node network over DDS on this machine.

Prints and writes ``bench/results/network.json``:

- the floor: bare rclpy ping-pong round trip between two processes
  (Float64MultiArray of 60 doubles, typed, EventsExecutor on both sides),
  measured before the first run and after every run; a run's unit is the
  mean of the two round trips around it;
- lockstep real-time factor (simulated s per wall s, start-up excluded) and
  step time of ``ls20`` and ``hs77`` at 1 kHz control with every PID node over
  DDS, hosted in one ``pid_container`` process (and, for hs77, in two), and of
  the demo configuration (hs77 with the monitor and a recorder of all topics,
  both at the lowest priority and the bag's chunks in lz4, as the demo
  launch starts them);
  each step time also as a multiple of the round trip, which moves with the
  machine less than absolute figures do;
- real-time mode on ``hs77``: share of voltages that arrived late, and the
  simulator's own start-up estimate of what the machine can keep; per round,
  whether it lost under 1 % of the voltages where the same round's lockstep
  hs77 ran faster than 1.3x real time.

Every configuration runs ``--rounds`` times (default 3), the rounds one after
the other, so a drift of the machine shows as a spread instead of as a
difference between configurations; the medians are the figures to quote.

Run from a shell with the workspace environment (``./dev shell`` or
``source scripts/env.sh``): ``python bench/bench_network.py``.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import re
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

RESULTS = Path(__file__).resolve().parent / "results" / "network.json"
RATE_LINE = re.compile(r"real-time factor ([\d.]+) after start-up, late voltages ([\d.]+)%")
CAPACITY_LINE = re.compile(r"real-time capacity: .*")
OBSERVER_PREFIX = [sys.executable, "-m", "maglev_common.observer"]  # the demo launch's observer_prefix
DEMO_BAG_COMPRESSION = "lz4"  # the demo launch's bag_compression
HELPER_EXIT_S = 150.0  # longer than a node's shutdown watchdog
WARM_UP_PINGS = 100  # not timed: caches, and the echo's reply path still being matched

ECHO_SCRIPT = """
import rclpy
from rclpy.executors import ExternalShutdownException
from rclpy.experimental import EventsExecutor
from rclpy.node import Node
from std_msgs.msg import Float64MultiArray
rclpy.init()
node = Node("bench_echo")
pong = node.create_publisher(Float64MultiArray, "/bench/pong", 10)
node.create_subscription(Float64MultiArray, "/bench/ping", pong.publish, 10)
executor = EventsExecutor()
executor.add_node(node)
try:
    while rclpy.ok():
        executor.spin_once(timeout_sec=0.1)
except (KeyboardInterrupt, ExternalShutdownException):
    pass
"""


def ping_pong(round_trips: int = 2000) -> dict[str, float]:
    """Median and 99th percentile round trip of a 60-double message, in microseconds."""
    import rclpy
    from rclpy.experimental import EventsExecutor
    from rclpy.node import Node
    from std_msgs.msg import Float64MultiArray

    echo = subprocess.Popen([sys.executable, "-c", ECHO_SCRIPT])
    rclpy.init()
    node = Node("bench_ping")
    executor = EventsExecutor()
    executor.add_node(node)
    arrived: list[float] = []
    node.create_subscription(Float64MultiArray, "/bench/pong", lambda _m: arrived.append(time.perf_counter()), 10)
    ping = node.create_publisher(Float64MultiArray, "/bench/ping", 10)
    message = Float64MultiArray(data=[float(k) for k in range(60)])
    try:
        deadline = time.monotonic() + 30
        while ping.get_subscription_count() == 0 or node.count_publishers("/bench/pong") == 0:
            executor.spin_once(timeout_sec=0.05)
            if time.monotonic() > deadline:
                raise RuntimeError("echo process not discovered")
        times = []
        for k in range(round_trips + WARM_UP_PINGS):
            count, sent = len(arrived), time.perf_counter()
            ping.publish(message)
            while len(arrived) == count:
                executor.spin_once(timeout_sec=0.1)
                waited = time.perf_counter() - sent
                if k < WARM_UP_PINGS and waited > 1.0:  # the echo's reply path may still be matching
                    count, sent = len(arrived), time.perf_counter()
                    ping.publish(message)
                elif waited > 5.0:
                    raise RuntimeError("a ping got no answer within 5 s")
            times.append((arrived[-1] - sent) * 1e6)
        times = sorted(times[WARM_UP_PINGS:])  # the first ones warm the caches
    finally:
        node.destroy_node()
        rclpy.try_shutdown()
        echo.terminate()
        echo.wait(timeout=10)
    return {"median_us": statistics.median(times), "p99_us": times[int(0.99 * len(times))]}


HS77, LS20 = "hs77_harmonic_600kmh", "ls20_german_high_80kmh"
DEMO_READERS = "['/maglev/body_accelerations:2', '/maglev/magnet_forces:2', '/maglev/sensors:2', '/clock:1']"


def start_quiet(command: list[str]) -> subprocess.Popen:
    return subprocess.Popen(command, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)


def stop_all(processes: list[subprocess.Popen]) -> None:
    """SIGINT each (a recorder closes its bag), then wait; by PID, in reverse start order.

    A helper whose middleware teardown hangs ends itself after its shutdown watchdog (120 s);
    one still there after that is killed and reported, and the run's figures (the simulator's) stand.
    """
    for process in reversed(processes):
        process.send_signal(2)
    for process in reversed(processes):
        try:
            process.wait(timeout=HELPER_EXIT_S)
        except subprocess.TimeoutExpired:
            process.kill()
            process.wait()
            print(f"[bench_network] killed after {HELPER_EXIT_S:g} s without exiting: {' '.join(process.args)}",
                  file=sys.stderr)


def network_run(scenario: str, duration: float, mode: str = "lockstep", processes: int = 1,
                monitor_and_recorder: bool = False, guideway_node: bool = False) -> dict[str, float | str]:
    """Run simulator + PID containers (+ monitor and recorder, as the demo; + the guideway node);
    the simulator's steady figures."""
    helpers = []
    sim_params = ["-p", f"scenario:={scenario}", "-p", f"duration:={duration}", "-p", f"mode:={mode}"]
    if guideway_node:
        helpers.append(start_quiet(["ros2", "run", "maglev_sim", "guideway", "--ros-args",
                                    "-p", f"scenario:={scenario}", "-p", f"duration:={duration}"]))
        sim_params += ["-p", "guideway_node:=true"]
    with tempfile.TemporaryDirectory(prefix="bench-network-") as scratch:
        if monitor_and_recorder:  # as the demo launch starts them
            helpers.append(start_quiet([*OBSERVER_PREFIX, "ros2", "run", "maglev_monitor", "monitor", "--ros-args",
                                        "-p", "window:=4.0", "-p", "hop:=1.0"]))
            helpers.append(start_quiet([*OBSERVER_PREFIX, "ros2", "bag", "record", "--compression",
                                        DEMO_BAG_COMPRESSION, "-a", "-o",
                                        str(Path(scratch) / "bag")]))
            sim_params += ["-p", f"wait_for_subscribers:={DEMO_READERS}"]
        helpers += [start_quiet(["ros2", "run", "maglev_control", "pid_container", "--ros-args",
                                 "-r", f"__node:=pid_container_{k}", "-p", f"partition:={k}/{processes}"])
                    for k in range(processes)]
        try:
            finished = subprocess.run(["ros2", "run", "maglev_sim", "simulator", "--ros-args", *sim_params],
                                      capture_output=True, text=True, timeout=1800)
        finally:
            stop_all(helpers)
    output = finished.stdout + finished.stderr
    match = RATE_LINE.search(output)
    if not match:
        raise RuntimeError(f"{scenario}: no summary line\n{output}")
    factor = float(match.group(1))
    result: dict[str, float | str] = {"real_time_factor": factor, "late_percent": float(match.group(2)),
                                      "step_us": 1e3 / factor}
    capacity = CAPACITY_LINE.search(output)
    if capacity:
        result["start_up_estimate"] = capacity.group(0)
    return result


CONFIGURATIONS: dict[str, dict] = {
    "lockstep_ls20": {"scenario": LS20},
    "lockstep_hs77": {"scenario": HS77},
    "lockstep_hs77_two_containers": {"scenario": HS77, "processes": 2},
    "lockstep_hs77_demo_monitor_and_recorder": {"scenario": HS77, "monitor_and_recorder": True},
    "realtime_hs77": {"scenario": HS77, "mode": "realtime"},
}
REAL_TIME_MARGIN = 1.3  # lockstep speed above which real-time mode should lose under 1 % of the voltages
RUN_SECONDS = 5.0


def measure_rounds(rounds: int) -> tuple[list[float], dict[str, list[dict]]]:
    """``rounds`` rounds of every configuration, a ping-pong before the first run and after each one.

    Each run's step is divided by the mean of the round trips measured just before and just
    after it: on a machine whose speed drifts during the benchmark that unit moves with the run.
    """
    floors = [ping_pong()["median_us"]]
    runs: dict[str, list[dict]] = {name: [] for name in CONFIGURATIONS}
    for round_index in range(rounds):
        for name, settings in CONFIGURATIONS.items():
            print(f"[bench_network] round {round_index + 1}/{rounds}: {name}", file=sys.stderr, flush=True)
            figures = network_run(duration=RUN_SECONDS, **settings)
            floors.append(ping_pong()["median_us"])
            round_trip = (floors[-2] + floors[-1]) / 2
            figures["round_trip_us"] = round(round_trip, 1)
            figures["round_trips_per_step"] = round(float(figures["step_us"]) / round_trip, 2)
            figures["step_us"] = round(float(figures["step_us"]), 1)
            runs[name].append(figures)
    return floors, runs


def summary(runs: list[dict]) -> dict:
    """Medians over the rounds, and every round's figures."""
    return {"round_trips_per_step_median": statistics.median(r["round_trips_per_step"] for r in runs),
            "real_time_factor_median": statistics.median(r["real_time_factor"] for r in runs),
            "late_percent_median": statistics.median(r["late_percent"] for r in runs),
            "rounds": runs}


def real_time_verdicts(runs: dict[str, list[dict]]) -> list[str]:
    """Per round: did real-time mode lose under 1 % where the same round's lockstep hs77 had the margin?"""
    verdicts = []
    for lockstep, realtime in zip(runs["lockstep_hs77"], runs["realtime_hs77"], strict=True):
        factor, late = lockstep["real_time_factor"], realtime["late_percent"]
        if factor <= REAL_TIME_MARGIN:
            verdicts.append(f"lockstep {factor:.2f}x (no margin), {late:.2f} % late: not a test of the target")
        else:
            verdicts.append(f"lockstep {factor:.2f}x, {late:.2f} % late: " + ("met" if late < 1.0 else "NOT met"))
    return verdicts


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--rounds", type=int, default=3, help="rounds of every configuration (default 3)")
    rounds = parser.parse_args().rounds
    os.environ.setdefault("ROS_DOMAIN_ID", str(80 + os.getpid() % 20))
    os.environ.setdefault("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
    floors, runs = measure_rounds(rounds)
    publish_results(RESULTS, {
        "ping_pong_60_doubles": {"median_us": round(statistics.median(floors), 1),
                                 "each_us": [round(f, 1) for f in floors]},
        **{name: summary(figures) for name, figures in runs.items()},
        "real_time_target": real_time_verdicts(runs),
    })
    return 0


def publish_results(path: Path, figures: dict) -> None:
    """Print the figures with the machine and date they came from, and write them to ``path``."""
    results = {
        "machine": f"{platform.machine()}, {os.cpu_count()} cores, {platform.python_implementation()} "
                   f"{platform.python_version()}",
        "date": time.strftime("%Y-%m-%d"),
        **figures,
    }
    print(json.dumps(results, indent=2))
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps(results, indent=2) + "\n")


if __name__ == "__main__":
    sys.exit(main())
