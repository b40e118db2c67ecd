"""Ride comfort of hs77 over a lateral beam-end offset of the guide rail, against the 0.315 m/s^2 limit.

The guide-rail offset study bounds a beam-end offset by the ISO 2631-1 comfort
limit on the carbody's lateral acceleration.  Here: in-process hs77 runs at
600 km/h (and 430 km/h) over an otherwise smooth guideway with one lateral
step of the guide rail, both rails, a (1 - cos)/2 ramp of 0.5 m, met 1 s into
the run (``single``), or with such a step at every beam end, 24.768 m apart,
alternately to the left and back (``every beam``: a square wave of two beam
lengths, 3.4 Hz at 600 km/h, 2.4 Hz at 430 km/h); the carbody's Wd-weighted lateral acceleration as its largest running
1 s RMS (the maximum transient vibration value of ISO 2631-1) and as the RMS
over the 6 s run, plus Sperling's lateral Wz of the run.

Run in the workspace environment: ``source scripts/env.sh && python bench/bench_comfort.py``.
Prints a table and writes bench/results/comfort.json.
"""

from __future__ import annotations

import json
import platform
import sys
import time
from pathlib import Path

import numpy as np

from maglev_monitor.comfort import COMFORT_LIMIT, WD, WK, record_comfort, running_rms, weighted
from maglev_sim.runner import run
from maglev_sim.scenario import parse_scenario
from maglev_sim.vehicle import body_kind

ROOT = Path(__file__).resolve().parents[1]
OFFSETS_MM = (1.0, 2.0, 3.0, 4.0, 5.0)
SPEEDS_KMH = (430.0, 600.0)
DURATION_S, MEET_AFTER_S, RAMP_M = 6.0, 1.0, 0.5
BEAM_M = 24.768  #: a common guideway beam length
LAYOUTS = ("single", "every beam")


def offsets(layout: str, speed_kmh: float, offset_mm: float) -> list[dict[str, float]]:
    """The track components of one case: one step, or a step at every beam end, alternating in sign."""
    first = speed_kmh / 3.6 * MEET_AFTER_S + 30.0  # the front of the vehicle meets it about 1 s in
    if layout == "single":
        positions = [first]
    else:
        positions = list(np.arange(first, first + speed_kmh / 3.6 * DURATION_S + 60.0, BEAM_M))
    return [{"type": "beam_end_offset", "position": float(x), "offset": (-1) ** k * offset_mm * 1e-3,
             "ramp_length": RAMP_M} for k, x in enumerate(positions)]


def case(layout: str, speed_kmh: float, offset_mm: float) -> dict[str, float]:
    """One run: the carbody's weighted accelerations over beam-end offsets."""
    scenario = parse_scenario({
        "vehicle": "hs77", "magnet_type": "ems", "speed_kmh": speed_kmh, "duration": DURATION_S,
        "track": {"components": offsets(layout, speed_kmh, offset_mm)},
        "output": {"plots": False}}, "bench_comfort")
    started = time.perf_counter()
    result = run(scenario)
    if result.events:
        return {"layout": layout, "speed_kmh": speed_kmh, "offset_mm": offset_mm,
                "event": "; ".join(map(str, result.events))}
    rate = 1.0 / float(result.series["time"][1] - result.series["time"][0])  # one row per control step
    steps = int(round(DURATION_S * rate))
    column = [body_kind(n) for n in result.bodies].index("carbody")
    vertical = result.series["body_accel_z"][:steps, column]
    lateral = result.series["body_accel_y"][:steps, column]
    whole = record_comfort("carbody", vertical, lateral, rate)
    return {"layout": layout, "speed_kmh": speed_kmh, "offset_mm": offset_mm,
            "lateral_max_1s": float(np.max(running_rms(weighted(WD, lateral, rate), rate))),
            "lateral_run": whole.lateral_overall,
            "vertical_max_1s": float(np.max(running_rms(weighted(WK, vertical, rate), rate))),
            "sperling_lateral": whole.sperling_lateral, "wall_s": time.perf_counter() - started}


def main() -> int:
    rows = [case(layout, speed, offset) for layout in LAYOUTS for speed in SPEEDS_KMH for offset in OFFSETS_MM]
    print(f"hs77, lateral beam-end offset (ramp {RAMP_M} m), carbody Wd-weighted lateral acceleration, "
          f"limit {COMFORT_LIMIT} m/s^2")
    print("offsets | speed km/h | offset mm | max running 1 s RMS | RMS of the 6 s run | Sperling Wz lateral")
    for r in rows:
        if "event" in r:
            print(f"{r['layout']} | {r['speed_kmh']:10.0f} | {r['offset_mm']:9.1f} | {r['event']}")
            continue
        over = " (over the limit)" if r["lateral_max_1s"] > COMFORT_LIMIT else ""
        print(f"{r['layout']} | {r['speed_kmh']:10.0f} | {r['offset_mm']:9.1f} | {r['lateral_max_1s']:.3f}{over} | "
              f"{r['lateral_run']:.3f} | {r['sperling_lateral']:.2f}")
    out = ROOT / "bench" / "results" / "comfort.json"
    out.write_text(json.dumps({"machine": platform.machine(), "python": platform.python_version(),
                               "ramp_m": RAMP_M, "duration_s": DURATION_S, "limit": COMFORT_LIMIT,
                               "cases": rows}, indent=2) + "\n")
    print(f"-> {out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
