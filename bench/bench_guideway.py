"""Benchmark of the flexible guideway: staggered against monolithic, and its cost.

1. Convergence: ls20 at 100 km/h rolling onto the seed 001 girder (and hs77 at
   600 km/h over its guideway), run with the monolithic scheme (vehicle and
   beam modes in one RK4 state, the reference) and the staggered scheme (the
   guideway stepped on its own from the previous step's forces, as a
   co-simulation does) at several exchange steps (= control periods); the
   table gives the largest gap difference between the two, next to the
   flexible-minus-rigid effect it should be small against.
2. Speed: in-process fused runs of hs77 (and ls20), rigid and flexible
   (staggered), real-time factors and their ratio (target: flexible at least
   half as fast as rigid).

Writes bench/results/guideway.json.

    python bench/bench_guideway.py [--duration 0.5] [--speed-duration 3]
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import time
from pathlib import Path

import numpy as np

from maglev_sim.runner import run
from maglev_sim.scenario import parse_scenario

CONVERGENCE = {
    "ls20": {"vehicle": "ls20", "speed_kmh": 100.0, "guideway": "ls20_girder", "guideway_start": 8.0},
    "hs77": {"vehicle": "hs77", "speed_kmh": 600.0, "guideway": "hs77_guideway", "guideway_start": 15.0},
}
SPEED = {
    "hs77": {"vehicle": "hs77", "speed_kmh": 600.0, "guideway": "hs77_guideway",
             "track": {"components": [{"type": "harmonic", "direction": "vertical",
                                       "wavelength": 50.0, "amplitude": 0.002}]}},
    "ls20": {"vehicle": "ls20", "speed_kmh": 80.0, "guideway": "ls20_girder",
             "track": {"components": [{"type": "german_spectrum", "level": "high",
                                       "direction": "vertical", "seed": 1}]}},
}


def _scenario(data: dict, **extra):
    return parse_scenario({**data, **extra}, "<bench>")


def convergence(case: str, duration: float, periods: list[float]) -> list[dict]:
    data = CONVERGENCE[case]
    rows = []
    for period in periods:
        common = {"duration": duration, "control_period": period}
        rigid_data = {k: v for k, v in data.items() if not k.startswith("guideway")}
        rigid = run(_scenario(rigid_data, **common)).series["gap"]
        t0 = time.perf_counter()
        mono = run(_scenario(data, guideway_scheme="monolithic", **common))
        t_mono = time.perf_counter() - t0
        t0 = time.perf_counter()
        stag = run(_scenario(data, guideway_scheme="staggered", **common))
        t_stag = time.perf_counter() - t0
        n = min(len(mono.series["gap"]), len(stag.series["gap"]), len(rigid))
        g_m, g_s, rigid = mono.series["gap"][:n], stag.series["gap"][:n], rigid[:n]
        rows.append({
            "case": case, "exchange_step_s": period, "duration_s": duration,
            "max_gap_difference_m": float(np.abs(g_s - g_m).max()),
            "flexible_minus_rigid_m": float(np.abs(g_m - rigid).max()),
            "monolithic_wall_s": t_mono, "staggered_wall_s": t_stag,
            "ok": mono.ok and stag.ok})
    return rows


def speed(case: str, duration: float, repeat: int) -> dict:
    data = SPEED[case]
    rigid_data = {k: v for k, v in data.items() if not k.startswith("guideway")}
    run(_scenario(rigid_data, duration=0.05))
    run(_scenario(data, duration=0.05))

    def best(sc) -> float:
        walls = []
        for _ in range(repeat):
            t0 = time.perf_counter()
            res = run(sc)
            walls.append(time.perf_counter() - t0)
            assert res.ok, res.events
        return min(walls)

    rigid = best(_scenario(rigid_data, duration=duration))
    flexible = best(_scenario(data, duration=duration))
    return {"case": case, "simulated_s": duration,
            "rigid_real_time_factor": duration / rigid,
            "flexible_real_time_factor": duration / flexible,
            "flexible_over_rigid_speed": rigid / flexible}


def main() -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--duration", type=float, default=0.5, help="s simulated per convergence run")
    p.add_argument("--speed-duration", type=float, default=3.0)
    p.add_argument("--repeat", type=int, default=2)
    args = p.parse_args()
    table = convergence("ls20", args.duration, [1e-3, 5e-4, 2.5e-4])
    table += convergence("hs77", min(args.duration, 0.3), [1e-3, 5e-4, 2.5e-4])
    print("staggered vs monolithic (max gap difference over the run)")
    print(f"{'case':6} {'exchange step':>14} {'max |stag - mono|':>18} {'|flex - rigid|':>15}")
    for r in table:
        print(f"{r['case']:6} {r['exchange_step_s'] * 1e3:11.2f} ms {r['max_gap_difference_m'] * 1e6:15.4f} um "
              f"{r['flexible_minus_rigid_m'] * 1e6:12.3f} um" + ("" if r["ok"] else "  (a run ended early)"))
    speeds = [speed(c, args.speed_duration, args.repeat) for c in SPEED]
    for s in speeds:
        print(f"{s['case']}: rigid {s['rigid_real_time_factor']:.1f}x real time, flexible (staggered) "
              f"{s['flexible_real_time_factor']:.1f}x: flexible runs at "
              f"{s['flexible_over_rigid_speed']:.2f} of the rigid speed")
    out = Path(__file__).parent / "results" / "guideway.json"
    out.parent.mkdir(exist_ok=True)
    out.write_text(json.dumps({
        "machine": {"python": platform.python_version(), "cpus": os.cpu_count(),
                    "platform": platform.platform()},
        "convergence": table, "speed": speeds}, indent=2) + "\n", encoding="utf-8")
    print(f"wrote {out}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
