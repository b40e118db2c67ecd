"""Benchmark of the in-process vehicle dynamics (all control loops closed).

For hs77 (77 DOF, 52 controllers) and ls20 (35 DOF, 20 controllers) it runs
10 s of simulated time at the default step (2 RK4 steps per 1 ms control
period) on one core, in the compiled (fused) runner and in the stepwise
reference loop (one Python controller object per control point, the loop
the ROS network mirrors), and reports the real-time factors plus where the
time goes: physics kernel per control period versus controller/sampling
overhead. Writes bench/results/dynamics.json.

    python bench/bench_dynamics.py [--duration 10] [--repeat 3]
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import time
from pathlib import Path

import numpy as np

from maglev_sim import kernel
from maglev_sim.runner import run
from maglev_sim.scenario import load_scenario
from maglev_sim.simulation import Simulation

CASES = {"hs77": "hs77_harmonic_600kmh", "ls20": "ls20_german_high_80kmh"}


def _best(fn, repeat: int) -> float:
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return min(times)


def bench_case(vehicle: str, duration: float, repeat: int) -> dict:
    sc = load_scenario(CASES[vehicle]).with_duration(duration)
    run(sc.with_duration(0.05))  # load compiled code from the cache / compile once
    fused = _best(lambda: run(sc, mode="fused"), repeat)
    short = min(duration, 2.0)
    stepwise = _best(lambda: run(sc.with_duration(short), mode="stepwise"), 1)
    # physics alone: the kernel over one control period with voltages held
    sim = Simulation(sc.model, sc)
    u = sim.nominal_voltage.copy()
    n = 2000
    args = sim.system.args()
    t0 = time.perf_counter()
    for _ in range(n):
        kernel.advance(sim.y, 0.0, u, sim.substeps, sim.h, sim._deriv, sim._work, *args)
    per_period = (time.perf_counter() - t0) / n
    return {
        "vehicle": vehicle,
        "scenario": sc.name,
        "dof": sc.model.n_dof,
        "control_points": sc.model.n_cp,
        "simulated_s": duration,
        "physics_substeps": sim.substeps,
        "fused_wall_s": fused,
        "fused_real_time_factor": duration / fused,
        "stepwise_real_time_factor": short / stepwise,
        "kernel_us_per_control_period": per_period * 1e6,
        "kernel_share_of_fused": per_period * duration / sim.control_period / fused,
    }


def main() -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--duration", type=float, default=10.0)
    p.add_argument("--repeat", type=int, default=3)
    args = p.parse_args()
    results = [bench_case(v, args.duration, args.repeat) for v in CASES]
    for r in results:
        print(f"{r['vehicle']}: {r['dof']} DOF, {r['control_points']} control points, "
              f"{r['simulated_s']:g} s simulated")
        print(f"  fused runner     {r['fused_real_time_factor']:7.1f}x real time "
              f"({r['fused_wall_s']:.3f} s wall)")
        print(f"  stepwise runner  {r['stepwise_real_time_factor']:7.1f}x real time")
        print(f"  physics kernel   {r['kernel_us_per_control_period']:7.1f} us per 1 ms control period "
              f"({r['kernel_share_of_fused'] * 100:.0f} % of the fused run)")
    out = {"machine": {"python": platform.python_version(), "processor": platform.processor(),
                       "cpus": os.cpu_count(), "numpy": np.__version__},
           "results": results}
    path = Path(__file__).resolve().parent / "results" / "dynamics.json"
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps(out, indent=2) + "\n", encoding="utf-8")
    print(f"wrote {path.name}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
