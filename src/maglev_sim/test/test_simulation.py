"""Closed-loop behaviour: equilibrium, symmetry, events, step-sequence equivalence, convergence."""

from __future__ import annotations

import numpy as np
import pytest
from simtools import scenario_from

from maglev_sim.runner import run
from maglev_sim.simulation import Simulation


@pytest.mark.parametrize(("vehicle", "drop"), [("hs77", 1.0e-3), ("ls20", 3.0e-4)])
def test_settles_to_nominal_gap_and_current(vehicle: str, drop: float) -> None:
    """From a rigid drop the controllers bring every gap back within 0.05 mm; forces carry the weight."""
    sc = scenario_from({"vehicle": vehicle, "speed_kmh": 0.0, "duration": 4.0, "initial_drop": drop})
    res = run(sc)
    assert res.ok, res.events
    gap = res.series["gap"]
    nominal = np.array([c["nominal_gap"] for c in res.layout])
    assert np.abs(gap[0] - nominal).max() > 0.9 * drop
    assert np.abs(gap[-1] - nominal).max() < 5e-5
    np.testing.assert_allclose(res.series["current"][-1], res.nominal_current, rtol=2e-3)
    lev = np.array([c["kind"] == "levitation" for c in res.layout])
    weight = sc.model.total_weight()
    assert abs(res.series["force"][-1][lev].sum() / weight - 1.0) < 1e-3


def test_symmetric_vertical_excitation_stays_symmetric() -> None:
    """Identical vertical irregularity on both rails: no lateral, roll or yaw response."""
    sc = scenario_from({
        "vehicle": "hs77", "speed_kmh": 600.0, "duration": 1.5, "track_fade_in": 0.2,
        "track": {"components": [{"type": "harmonic", "direction": "vertical",
                                  "wavelength": 60.0, "amplitude": 0.002}]}})
    sim = Simulation(sc.model, sc)
    res = run(sc)
    assert res.ok
    vertical = np.abs(res.series["body_accel_z"]).max()
    assert vertical > 0.05
    assert np.abs(res.series["body_accel_y"]).max() < 1e-9 * vertical
    guid = np.array([c["kind"] == "guidance" for c in res.layout])
    lev_dev = np.abs(res.series["gap"][:, ~guid] - 0.01).max()
    assert np.abs(res.series["gap"][:, guid] - 0.01).max() < 1e-9 * lev_dev
    # and the DOFs themselves: run stepwise with per-point controllers and inspect the state
    from maglev_control.gains import make_controllers

    ctls = make_controllers(sim.layout, sc.gains)
    for _ in range(400):
        f = sim.sample()
        assert sim.advance([c.update(f.gap[k], f.gap_rate[k], f.accel[k], f.current[k])
                            for k, c in enumerate(ctls)]) == []
    labels = sc.model.dof_labels
    disp = sim.body_displacement()
    vert = np.abs([disp[i] for i, lab in enumerate(labels) if lab.endswith((".z", ".theta"))]).max()
    lat = np.abs([disp[i] for i, lab in enumerate(labels) if lab.endswith((".y", ".phi", ".psi"))]).max()
    assert lat <= 1e-9 * vert


def test_low_kp_makes_contact_and_is_reported(tmp_path) -> None:
    """kp below i0/delta0: the run ends on a reported event, not on NaNs; results up to it are written."""
    sc = scenario_from({"vehicle": "hs77", "speed_kmh": 0.0, "duration": 5.0, "initial_drop": 1e-4,
                        "gain_overrides": {"levitation": {"kp": 2500.0}}})
    res = run(sc)
    assert not res.ok
    event = res.events[0]
    assert event.kind in ("contact", "levitation_lost")
    assert event.time < 5.0
    assert np.all(np.isfinite(res.series["gap"]))
    from maglev_sim.runner import write_results

    write_results(res, tmp_path, plots=False)
    import json

    meta = json.loads((tmp_path / "results.json").read_text())
    assert meta["completed"] is False and meta["events"][0]["kind"] == event.kind


def test_fused_equals_stepwise() -> None:
    """The compiled loop and the per-point controller loop give identical histories."""
    sc = scenario_from({
        "vehicle": "ls20", "speed_kmh": 80.0, "duration": 0.6, "track_fade_in": 0.1,
        "track": {"components": [{"type": "german_spectrum", "level": "high", "direction": "vertical", "seed": 1},
                                 {"type": "german_spectrum", "level": "high", "direction": "lateral", "seed": 2}]}})
    a = run(sc, mode="fused")
    b = run(sc, mode="stepwise")
    for key in a.series:
        np.testing.assert_array_equal(a.series[key], b.series[key], err_msg=key)


def test_stepwise_api_sample_advance() -> None:
    """sample -> controllers -> advance; the frame and layout carry what a node publishes."""
    from maglev_control.gains import make_controllers

    sc = scenario_from({"vehicle": "hs77", "speed_kmh": 0.0, "duration": 0.05})
    sim = Simulation(sc.model, sc)
    ctls = make_controllers(sim.layout, sc.gains)
    assert len(ctls) == 52 and sim.layout[7].name.startswith("cp07_")
    assert {c.kind for c in sim.layout} == {"levitation", "guidance"}
    for _ in range(10):
        f = sim.sample()
        u = [c.update(f.gap[k], f.gap_rate[k], f.accel[k], f.current[k]) for k, c in enumerate(ctls)]
        assert sim.advance(u) == []
    assert sim.sample().step == 10 and abs(sim.time - 0.01) < 1e-15
    with pytest.raises(ValueError):
        sim.advance([0.0] * 3)


@pytest.mark.parametrize(("vehicle", "speed", "components"), [
    ("hs77", 600.0, [{"type": "harmonic", "direction": "vertical", "wavelength": 50.0, "amplitude": 0.002},
                     {"type": "harmonic", "direction": "lateral", "wavelength": 37.0, "amplitude": 0.001,
                      "rails": ["left"]}]),
    ("ls20", 80.0, [{"type": "german_spectrum", "level": "high", "direction": "vertical", "seed": 1},
                    {"type": "german_spectrum", "level": "high", "direction": "lateral", "seed": 2}]),
])
def test_convergence_study(vehicle: str, speed: float, components: list) -> None:
    """Halving the default physics step (2 -> 4 RK4 steps per 1 ms period) changes the
    gap and acceleration histories by well under 1 % (measured: below 1e-5 relative)."""
    base = {"vehicle": vehicle, "speed_kmh": speed, "duration": 1.5, "track_fade_in": 0.3,
            "track": {"components": components}}
    runs = {sub: run(scenario_from({**base, "physics_substeps": sub})) for sub in (2, 4)}
    for key in ("gap", "accel", "body_accel_z", "body_accel_y"):
        a, b = runs[2].series[key], runs[4].series[key]
        if key == "gap":
            a, b = a - a[0], b - b[0]
        rel = np.abs(a - b).max() / np.abs(b).max()
        assert rel < 1e-3, (key, rel)
