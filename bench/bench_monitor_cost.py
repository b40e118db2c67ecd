"""Benchmark of the calibrated monitor's update cost: the slowest update of a run against half a hop.

Per case (hs77, the packaged monitor with its default method and magnet part),
the simulator output is pushed into the rolling monitor one hop at a time, as
the node receives it, and every push that completes a window is timed (wall).
With two DN workers (their fork server prepared first, as the monitor node
does) the slowest update must stay within half a hop, so an alarm is never
late by more than that.  Cases: the demo (linear transient,
then the magnets' nonlinear section, 4 s windows), a random German-low
response at 200 km/h (German high at 350 km/h loses levitation within a
second) and a 20 m / 6 mm harmonic at 600 km/h (8 s windows;
the magnets gate the DNs open, so every channel is analysed).

Quoted as a ratio to a plain Python loop measured in the same run (10^6
iterations of an add), as the machine's speed moves from day to day.

Run in the workspace environment: ``source scripts/env.sh && python bench/bench_monitor_cost.py``.
Prints a summary and writes bench/results/monitor_cost.json.
"""

from __future__ import annotations

import json
import os
import platform
import sys
import time
from pathlib import Path
from typing import Any

import numpy as np

from maglev_monitor.rolling import Monitor, prepare_workers
from maglev_monitor.sweep import channel_series, magnet_layout_of_run, magnet_series, monitor_config
from maglev_sim.runner import run
from maglev_sim.scenario import load_scenario, parse_scenario

ROOT = Path(__file__).resolve().parents[1]
WORKERS = 2
CASES: dict[str, tuple[Any, float]] = {
    "demo (4 s windows)": ("hs77_demo_sections", 4.0),
    "German low, 200 km/h": ({"vehicle": "hs77", "speed_kmh": 200.0, "duration": 16.0, "track": {"components": [
        {"type": "german_spectrum", "level": "low", "direction": "vertical", "seed": 1, "rails": "identical"}]}},
        8.0),
    "20 m / 6 mm, 600 km/h": ({"vehicle": "hs77", "speed_kmh": 600.0, "duration": 16.0, "track": {"components": [
        {"type": "harmonic", "direction": "vertical", "wavelength": 20.0, "amplitude": 0.006}]}}, 8.0),
}


def plain_loop_s() -> float:
    """Best of five: 10^6 iterations of a Python add (the floor the figures are quoted against)."""
    best = float("inf")
    for _ in range(5):
        started = time.perf_counter()
        total = 0
        for k in range(1_000_000):
            total += k
        best = min(best, time.perf_counter() - started)
    return best


def update_times(scenario: Any, window_s: float, workers: int) -> dict[str, Any]:
    """Wall time of each update of the monitor fed one hop at a time."""
    sc = load_scenario(scenario) if isinstance(scenario, str) else parse_scenario(
        {**scenario, "output": {"plots": False}}, "bench")
    result = run(sc)
    config = monitor_config({"config": "hs77", "window": window_s, "hop": 1.0})
    samples = {**channel_series(config, result), **magnet_series(config, result)}
    n, hop = next(iter(samples.values())).shape[0], config.hop_samples
    monitor = Monitor(config, workers=workers, magnets=magnet_layout_of_run(config, result))
    times = []
    try:
        for lo in range(0, n - hop + 1, hop):
            chunk = {k: v[lo:lo + hop] for k, v in samples.items()}
            started = time.perf_counter()
            updates = monitor.push(chunk)
            if updates:
                times.append(time.perf_counter() - started)
    finally:
        monitor.close()
    if not times:
        raise SystemExit(f"no monitor update: the run ended after {n} samples ({result.events[:1]})")
    return {"updates": len(times), "hop_s": config.hop_s, "window_s": config.window_s,
            "median_ms": 1e3 * float(np.median(times)), "slowest_ms": 1e3 * max(times),
            "slowest_of_hop": max(times) / config.hop_s}


def main() -> int:
    prepare_workers()  # as the monitor node does before it subscribes: no update waits for the workers' imports
    floor = plain_loop_s()
    print(f"plain loop (10^6 adds): {1e3 * floor:.1f} ms")
    cases = {}
    for name, (scenario, window) in CASES.items():
        figures = update_times(scenario, window, WORKERS)
        figures["slowest_in_plain_loops"] = figures["slowest_ms"] / (1e3 * floor)
        cases[name] = figures
        verdict = "within half a hop" if figures["slowest_of_hop"] <= 0.5 else "LATE: more than half a hop"
        print(f"{name}: {figures['updates']} updates, median {figures['median_ms']:.0f} ms, slowest "
              f"{figures['slowest_ms']:.0f} ms = {figures['slowest_of_hop']:.2f} hop "
              f"({figures['slowest_in_plain_loops']:.1f} plain loops): {verdict}")
    out = {"benchmark": "monitor_cost", "python": platform.python_version(), "machine": platform.machine(),
           "cpus": os.cpu_count(), "workers": WORKERS, "method": monitor_config({"config": "hs77"}).method,
           "plain_loop_ms": 1e3 * floor, "cases": cases,
           "pass": all(c["slowest_of_hop"] <= 0.5 for c in cases.values())}
    path = ROOT / "bench" / "results" / "monitor_cost.json"
    path.write_text(json.dumps(out, indent=2) + "\n", encoding="utf-8")
    print(f"written {path.relative_to(ROOT)}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
