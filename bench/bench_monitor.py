"""Benchmark of the DN monitor: update cost, alarm latency over DDS, sweep throughput.

1. CPU time of one rolling-monitor update for the packaged hs77 channel set
   (six CDN components + suspension and guidance force; 8 s windows, 1 s
   hop) on simulator output (hs77, 600 km/h, 80 m / 1 mm vertical and
   lateral harmonic, so that every channel is analysed), one thread.  Target: < 250 ms per update.
2. Latency (wall) from the window end to the monitor's output over DDS: the
   lockstep network (simulator, two PID containers, monitor) runs the 140 m /
   5 mm harmonic, whose first window raises the CDN alarm; a listener notes
   when the body-acceleration message of each window-end step arrives and
   when the matching CDN status and the alarm arrive.  Target: alarm within
   one hop + 0.3 s of the window end.
3. Sweep throughput: runs (and cases of all entry phases) per minute of the
   hs77 paper grid's first cases on the local worker processes (no cache).

Run in the workspace environment: ``source scripts/env.sh && python bench/bench_monitor.py``.
Prints a summary and writes bench/results/monitor.json.
"""

from __future__ import annotations

import os

for _var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS", "NUMBA_NUM_THREADS"):
    os.environ.setdefault(_var, "1")

import json  # noqa: E402
import platform  # noqa: E402
import re  # noqa: E402
import sys  # noqa: E402
import tempfile  # noqa: E402
import time  # noqa: E402
from dataclasses import replace  # noqa: E402
from pathlib import Path  # noqa: E402

import numpy as np  # noqa: E402
import yaml  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tests"))  # the system-test process and node helpers

from rosproc import RosProcess  # noqa: E402

from maglev_monitor.config import load_config  # noqa: E402
from maglev_monitor.rolling import Monitor  # noqa: E402
from maglev_monitor.sweep import channel_series, load_grid, run_grid  # noqa: E402
from maglev_sim.runner import run  # noqa: E402
from maglev_sim.scenario import parse_scenario  # noqa: E402

UPDATE_TARGET_MS = 250.0
LATENCY_MARGIN_S = 0.3
SWEEP_CASES = 12


def harmonic(wavelength: float, amplitude: float, duration: float, directions=("vertical",)) -> dict:
    return {"vehicle": "hs77", "magnet_type": "ems", "speed_kmh": 600.0, "duration": duration,
            "track": {"components": [{"type": "harmonic", "direction": d, "wavelength": wavelength,
                                      "amplitude": amplitude} for d in directions]}}


def bench_update(hops: int = 20) -> dict:
    """CPU ms per update, fed hop by hop from a real run."""
    config = load_config("hs77")
    duration = config.window_s + hops * config.hop_s
    # vertical and lateral irregularity: every channel carries vibration, none is skipped as quiet
    result = run(parse_scenario(harmonic(80.0, 0.001, duration, ("vertical", "lateral")), "bench"))
    channels = channel_series(config, result)
    monitor = Monitor(config)
    n0, hop = config.window_samples, config.hop_samples
    monitor.push({k: v[:n0] for k, v in channels.items()})  # fills the window (and warms the JIT)
    cpu, wall = [], []
    for k in range(hops):
        block = {name: v[n0 + k * hop:n0 + (k + 1) * hop] for name, v in channels.items()}
        c0, w0 = time.process_time(), time.perf_counter()
        (update,) = monitor.push(block)
        assert all(r.valid for r in update.channels.values()), {k: r.reason for k, r in update.channels.items()}
        cpu.append((time.process_time() - c0) * 1e3)
        wall.append((time.perf_counter() - w0) * 1e3)
    return {"channels": len(config.channels), "window_s": config.window_s, "hop_s": config.hop_s, "updates": hops,
            "cpu_ms_median": float(np.median(cpu)), "cpu_ms_max": float(np.max(cpu)),
            "wall_ms_median": float(np.median(wall)), "target_ms": UPDATE_TARGET_MS,
            "pass": bool(np.median(cpu) < UPDATE_TARGET_MS)}


class Listener:
    """Arrival wall times of body accelerations (per step, batches unpacked), CDN status and alarms (per window end)."""

    def __init__(self) -> None:
        from rclpy.qos import HistoryPolicy, QoSProfile, ReliabilityPolicy
        from rosnode import RosTestNode

        from maglev_common import topics
        from maglev_common.qos import EVENT_LOG, MONITORING
        from maglev_msgs.msg import BodyAccelerations, CdnAlarm, CdnStatus

        self.ros = RosTestNode("monitor_bench")
        node = self.ros.node
        keep_all = QoSProfile(history=HistoryPolicy.KEEP_ALL, reliability=ReliabilityPolicy.RELIABLE)
        self.steps: dict[int, float] = {}
        self.status: dict[int, float] = {}
        self.alarms: list[tuple[int, float, str]] = []
        node.create_subscription(BodyAccelerations, topics.BODY_ACCELERATIONS, self._on_body, keep_all)
        node.create_subscription(CdnStatus, topics.CDN_STATUS, self._on_status, MONITORING)
        node.create_subscription(CdnAlarm, topics.CDN_ALARM, self._on_alarm, EVENT_LOG)

    @staticmethod
    def _ns(header) -> int:
        return header.stamp.sec * 1_000_000_000 + header.stamp.nanosec

    def _on_body(self, message) -> None:
        from maglev_monitor.messages import sample_stamps_ns, samples_in

        arrived = time.monotonic()
        for stamp in sample_stamps_ns(message, samples_in(message)):  # a batch brings several steps
            self.steps.setdefault(stamp, arrived)

    def _on_status(self, message) -> None:
        self.status[self._ns(message.header)] = time.monotonic()

    def _on_alarm(self, message) -> None:
        if message.level != message.previous_level:
            self.alarms.append((self._ns(message.header), time.monotonic(), message.source))

    def close(self) -> None:
        self.ros.close()


def bench_latency(duration: float = 11.0) -> dict:
    """Wall latency from the window-end sample's arrival to the status and alarm over DDS."""
    folder = Path(tempfile.mkdtemp(prefix="maglev-bench-monitor-"))
    scenario = folder / "hs77_80m_5mm.yaml"
    scenario.write_text(yaml.safe_dump(harmonic(140.0, 0.005, duration)))
    processes: list[RosProcess] = []
    listener = Listener()
    try:
        monitor = RosProcess(["ros2", "run", "maglev_monitor", "monitor"])
        processes.append(monitor)
        monitor.wait_for_line("monitor ready")
        simulator = RosProcess(["ros2", "run", "maglev_sim", "simulator", "--ros-args", "-p",
                                f"scenario:={scenario}", "-p", f"duration:={duration}"])
        processes.append(simulator)
        monitor.wait_for_line(r"analysing vibration data from step 0 ", timeout=60)  # then let the run start
        for k in range(2):
            processes.append(RosProcess(["ros2", "run", "maglev_control", "pid_container", "--ros-args",
                                         "-p", f"partition:={k}/2"]))
        assert simulator.wait(timeout=180) == 0, simulator.output
        deadline = time.monotonic() + 20
        expected = int(duration - 8.0)  # updates at 8 s, 9 s, ... (the last may lack the final sample)
        while len(listener.status) < expected and time.monotonic() < deadline:
            time.sleep(0.1)
        factor = re.search(r"real-time factor ([\d.]+)", simulator.output)
        rtf = float(factor.group(1)) if factor else float("nan")
    finally:
        listener.close()
        for process in reversed(processes):
            process.stop()
    status = [(t - listener.steps[s]) for s, t in sorted(listener.status.items()) if s in listener.steps]
    alarms = [(t - listener.steps[s], source) for s, t, source in listener.alarms if s in listener.steps]
    hop = 1.0
    worst_alarm = max((a for a, _ in alarms), default=float("nan"))
    return {"scenario": "hs77 600 km/h, 140 m / 5 mm vertical harmonic, lockstep over DDS",
            "simulator_real_time_factor": rtf, "updates": len(status),
            "status_latency_s": [round(x, 4) for x in status], "alarm_latency_s": [round(a, 4) for a, _ in alarms],
            "alarm_sources": [s for _, s in alarms], "alarm_latency_max_s": worst_alarm,
            "target_s": hop + LATENCY_MARGIN_S, "pass": bool(alarms) and worst_alarm <= hop + LATENCY_MARGIN_S}


def bench_sweep(workers: int = 2) -> dict:
    """Runs (simulation + analysis) and cases (all entry phases) per minute of the packaged paper grid's first cases.

    Starts from an empty cache, so every run is simulated.
    """
    grid = load_grid("hs77_harmonic")
    grid = replace(grid, cases=grid.cases[:SWEEP_CASES])
    with tempfile.TemporaryDirectory(prefix="maglev-bench-sweep-") as out:
        t0 = time.perf_counter()
        results = run_grid(grid, Path(out), workers=workers, stream=open(os.devnull, "w"))  # noqa: SIM115
        wall = time.perf_counter() - t0
    runs = sum(len(r) for r in results)
    return {"grid": "hs77_harmonic", "cases": len(grid.cases), "entry_phases": grid.entry_phases, "runs": runs,
            "workers": workers, "case_duration_s": grid.base["duration"], "wall_s": wall,
            "runs_per_minute": runs / wall * 60, "cases_per_minute": len(grid.cases) / wall * 60}


def main() -> None:
    result = {"benchmark": "monitor", "python": platform.python_version(), "machine": platform.machine(),
              "cpus": os.cpu_count()}
    result["update"] = bench_update()
    print(f"monitor update: {result['update']['cpu_ms_median']:.1f} ms CPU median "
          f"(max {result['update']['cpu_ms_max']:.1f}) for {result['update']['channels']} channels, 8 s / 1 s; "
          f"target < {UPDATE_TARGET_MS:g} ms: {'PASS' if result['update']['pass'] else 'FAIL'}")
    result["sweep"] = bench_sweep()
    sweep = result["sweep"]
    print(f"sweep: {sweep['runs_per_minute']:.1f} runs/min ({sweep['case_duration_s']:g} s of hs77 each), "
          f"{sweep['cases_per_minute']:.1f} cases/min of {sweep['entry_phases']} entry phases, "
          f"on {sweep['workers']} workers")
    result["latency"] = bench_latency()
    lat = result["latency"]
    median = f"{np.median(lat['status_latency_s']):.3f}" if lat["status_latency_s"] else "n/a"
    print(f"latency over DDS: status {median} s median, alarm max {lat['alarm_latency_max_s']:.3f} s "
          f"(target {lat['target_s']:.1f} s): "
          f"{'PASS' if lat['pass'] else 'FAIL'}; simulator at {lat['simulator_real_time_factor']:.2f}x real time")
    out = ROOT / "bench" / "results"
    out.mkdir(parents=True, exist_ok=True)
    (out / "monitor.json").write_text(json.dumps(result, indent=2) + "\n")


if __name__ == "__main__":
    main()
