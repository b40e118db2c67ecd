"""Physics trends the model must reproduce."""

from __future__ import annotations

import numpy as np
from simtools import run_packaged, scenario_from

from maglev_sim.runner import run


def _gap_fluctuation(res, t_from: float = 1.0) -> float:
    sel = res.series["time"] >= t_from
    gap = res.series["gap"][sel]
    return float((gap - gap.mean(axis=0)).std())


def test_gap_fluctuation_falls_with_kp() -> None:
    """ls20, 80 km/h, German high-disturbance track: larger kp, smaller gap fluctuation."""
    values = []
    for kp in (10000.0, 20000.0, 30000.0):
        res = run_packaged("ls20_german_high_80kmh", 3.0, kp=kp, kd=70.0)
        assert res.ok, res.events
        values.append(_gap_fluctuation(res))
    assert values[0] > values[1] > values[2]
    assert values[0] > 1.3 * values[2]
    assert 5e-5 < values[1] < 1e-3  # a few tenths of a millimetre, as measured on real lines


def test_gap_fluctuation_falls_with_kd() -> None:
    values = []
    for kd in (30.0, 50.0, 70.0):
        res = run_packaged("ls20_german_high_80kmh", 3.0, kp=15000.0, kd=kd)
        assert res.ok, res.events
        values.append(_gap_fluctuation(res))
    assert values[0] > values[1] > values[2]


def test_carbody_acceleration_grows_with_track_amplitude() -> None:
    """hs77 at 600 km/h over a 100 m harmonic: carbody vertical acceleration rises with amplitude."""
    rms = []
    for amp in (1e-3, 2e-3, 4e-3):
        sc = scenario_from({"vehicle": "hs77", "speed_kmh": 600.0, "duration": 3.0,
                            "track": {"components": [{"type": "harmonic", "direction": "vertical",
                                                      "wavelength": 100.0, "amplitude": amp}]}})
        res = run(sc)
        assert res.ok
        sel = res.series["time"] >= 1.0
        rms.append(float(res.series["body_accel_z"][sel, 0].std()))
    assert rms[0] < rms[1] < rms[2]
    assert 1.6 < rms[1] / rms[0] < 2.4  # near-linear response


def test_ls20_passes_15mm_defect_without_contact() -> None:
    res = run_packaged("ls20_defect_15mm", 4.0)
    assert res.ok, res.events
    gap = res.series["gap"]
    assert gap.min() > 0.004
    # the defect is really felt: the gaps move
    assert np.abs(gap - 0.008).max() > 3e-4
