"""The linearised twin: linear in the excitation by construction, the full model to first order."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.optimize import linear_sum_assignment
from simtools import scenario_from

from maglev_common.validation import ConfigError
from maglev_sim.runner import run
from maglev_sim.simulation import Simulation
from maglev_sim.stability import closed_loop_matrices

KEYS = ("gap", "accel", "current", "voltage", "force", "force_lateral", "body_accel_z", "body_accel_y")


def scenario(amplitude: float, model: str = "linearised", vehicle: str = "ls20"):
    """Vertical and lateral harmonics of ``amplitude`` (the lateral one drives ls20's arctan split)."""
    return scenario_from({
        "vehicle": vehicle, "speed_kmh": 80.0, "duration": 1.0, "track_fade_in": 0.2, "model": model,
        "track": {"components": [
            {"type": "harmonic", "direction": "vertical", "wavelength": 15.0, "amplitude": amplitude},
            {"type": "harmonic", "direction": "lateral", "wavelength": 11.0, "amplitude": 0.5 * amplitude,
             "rails": ["left"]}]}})


def deviations(amplitude: float, model: str = "linearised") -> dict[str, np.ndarray]:
    """Each series minus the same model's run on the smooth track (the equilibrium)."""
    excited, rest = run(scenario(amplitude, model)), run(scenario(0.0, model))
    assert excited.ok and rest.ok
    return {k: excited.series[k] - rest.series[k] for k in KEYS}


def test_twin_response_scales_exactly_with_the_amplitude() -> None:
    one, two = deviations(1.0e-3), deviations(2.0e-3)
    for key in KEYS:
        scale = np.abs(one[key]).max()
        assert scale > 0.0, key
        assert np.abs(two[key] - 2.0 * one[key]).max() <= 1e-9 * scale, key


def test_full_model_differs_from_its_twin_at_second_order() -> None:
    """The relative difference falls in proportion to the amplitude (full model = twin + O(A^2))."""
    def relative_difference(amplitude: float) -> float:
        twin, full = deviations(amplitude), deviations(amplitude, "nonlinear")
        return max(np.abs(full[k] - twin[k]).max() / np.abs(twin[k]).max() for k in ("gap", "force", "current"))

    large, small = relative_difference(1.0e-3), relative_difference(0.25e-3)
    assert 1e-4 < small < large < 0.2
    assert 3.0 < large / small < 5.0  # 4 for an amplitude four times larger


def test_twin_and_full_model_have_the_same_closed_loop_eigenvalues() -> None:
    for vehicle in ("ls20", "hs77"):
        eigen = {}
        for model in ("nonlinear", "linearised"):
            sc = scenario(0.0, model, vehicle)
            sim = Simulation(sc.model, sc)
            a_cl, phi_cl = closed_loop_matrices(sim, sc.gains)
            eigen[model] = [np.linalg.eigvals(x) for x in (a_cl, phi_cl)]
        for full, twin in zip(eigen["nonlinear"], eigen["linearised"], strict=True):
            distance = np.abs(full[:, None] - twin[None, :])
            rows, cols = linear_sum_assignment(distance)  # pair them up one to one
            assert distance[rows, cols].max() <= 1e-6 * np.abs(full).max(), vehicle


def test_model_key_is_validated() -> None:
    with pytest.raises(ConfigError) as error:
        scenario_from({"vehicle": "ls20", "speed_kmh": 0.0, "duration": 0.1, "model": "linear"})
    assert error.value.field == "model" and "linearised" in error.value.reason
    assert scenario(0.0).settings.linearised and not scenario(0.0, "nonlinear").settings.linearised
