"""Benchmark of the node network over DDS on this machine.

Prints and writes ``bench/results/network.json``:

- the floor: bare rclpy ping-pong round trip between two processes
  (Float64MultiArray of 60 doubles, EventsExecutor on both sides);
- lockstep real-time factor (simulated s per wall s, start-up excluded) of
  ``ls20`` and ``hs77`` at 1 kHz control with every PID node over DDS, hosted
  in one ``pid_container`` process (and, for hs77, in two);
- real-time mode on ``hs77``: share of voltages that arrived late.

Run from a shell with the workspace environment (``./dev shell`` or
``source scripts/env.sh``): ``python bench/bench_network.py``.
"""

from __future__ import annotations

import json
import os
import platform
import re
import statistics
import subprocess
import sys
import time
from pathlib import Path

RESULTS = Path(__file__).resolve().parent / "results" / "network.json"
RATE_LINE = re.compile(r"real-time factor ([\d.]+) after start-up, late voltages ([\d.]+)%")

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
        for _ in range(round_trips + 100):
            count, sent = len(arrived), time.perf_counter()
            ping.publish(message)
            while len(arrived) == count:
                executor.spin_once(timeout_sec=1.0)
                if time.perf_counter() - sent > 5.0:
                    raise RuntimeError("a ping got no answer within 5 s")
            times.append((arrived[-1] - sent) * 1e6)
        times = sorted(times[100:])  # the first ones warm the caches
    finally:
        node.destroy_node()
        rclpy.try_shutdown()
        echo.terminate()
        echo.wait(timeout=10)
    return {"median_us": statistics.median(times), "p99_us": times[int(0.99 * len(times))]}


def network_run(scenario: str, duration: float, mode: str = "lockstep", processes: int = 1) -> dict[str, float]:
    """Run simulator + PID containers; the simulator's own steady real-time factor."""
    containers = [
        subprocess.Popen(["ros2", "run", "maglev_control", "pid_container", "--ros-args",
                          "-r", f"__node:=pid_container_{k}", "-p", f"partition:={k}/{processes}"],
                         stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        for k in range(processes)
    ]
    try:
        finished = subprocess.run(
            ["ros2", "run", "maglev_sim", "simulator", "--ros-args", "-p", f"scenario:={scenario}",
             "-p", f"duration:={duration}", "-p", f"mode:={mode}"],
            capture_output=True, text=True, timeout=600)
    finally:
        for process in containers:
            process.send_signal(2)
        for process in containers:
            process.wait(timeout=30)
    match = RATE_LINE.search(finished.stdout + finished.stderr)
    if not match:
        raise RuntimeError(f"{scenario}: no summary line\n{finished.stdout}\n{finished.stderr}")
    return {"real_time_factor": float(match.group(1)), "late_percent": float(match.group(2)),
            "steps_per_second": float(match.group(1)) * 1000.0}


def main() -> int:
    os.environ.setdefault("ROS_DOMAIN_ID", str(80 + os.getpid() % 20))
    os.environ.setdefault("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
    results = {
        "machine": f"{platform.machine()}, {os.cpu_count()} cores, {platform.python_implementation()} "
                   f"{platform.python_version()}",
        "ping_pong_60_doubles": ping_pong(),
        "lockstep_ls20": network_run("ls20_german_high_80kmh", 5.0),
        "lockstep_hs77": network_run("hs77_harmonic_600kmh", 5.0),
        "lockstep_hs77_two_containers": network_run("hs77_harmonic_600kmh", 5.0, processes=2),
        "realtime_hs77": network_run("hs77_harmonic_600kmh", 5.0, mode="realtime"),
    }
    print(json.dumps(results, indent=2))
    RESULTS.parent.mkdir(parents=True, exist_ok=True)
    RESULTS.write_text(json.dumps(results, indent=2) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
