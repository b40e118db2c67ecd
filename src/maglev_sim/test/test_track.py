"""Tests for the track irregularity model (maglev_sim.track)."""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest
from scipy import integrate, signal

from maglev_sim.track import (
    OMEGA_C,
    OMEGA_R,
    ROUGHNESS,
    Track,
    TrackError,
    german_psd,
    load_track,
)

LEFT, RIGHT = 0, 1


def one(component: dict) -> Track:
    """Track made of a single component."""
    return load_track({"components": [component]})


def spectrum(**kw: object) -> dict:
    """German-spectrum component with test defaults."""
    base = {"type": "german_spectrum", "level": "high", "direction": "vertical", "seed": 1}
    return {**base, **kw}


def fd_slope(f, x: np.ndarray, rail: np.ndarray, h: float = 1e-6) -> np.ndarray:
    """Central finite-difference d/dx."""
    return (f(x + h, rail) - f(x - h, rail)) / (2.0 * h)


# -- smooth track ------------------------------------------------------------


@pytest.mark.parametrize("spec", [None, {}, {"components": []}])
def test_smooth_track_is_zero(spec: dict | None) -> None:
    table = load_track(spec).tabulate(0.0, 10.0, 0.05)
    z, dz, y, dy = table.evaluate(np.linspace(0, 10, 7), np.arange(7) % 2)
    for arr in (z, dz, y, dy, table.vertical, table.lateral_slope):
        assert not np.any(arr)
    assert table.vertical.shape == (2, 201)


# -- harmonic ----------------------------------------------------------------


def test_harmonic_exact_values_and_slope() -> None:
    lam, amp, phase = 40.0, 2e-3, 0.3
    track = one({"type": "harmonic", "direction": "vertical", "wavelength": lam,
                 "amplitude": amp, "phase": phase})
    x = np.array([0.0, 7.0, 10.0, 33.3])
    k = 2 * math.pi / lam
    for rail in (LEFT, RIGHT):
        np.testing.assert_allclose(track.vertical(x, rail), amp * np.sin(k * x + phase), atol=1e-15)
        np.testing.assert_allclose(track.vertical_slope(x, rail), amp * k * np.cos(k * x + phase),
                                   atol=1e-15)
    assert not np.any(track.lateral(x, LEFT))


def test_harmonic_rail_selection_and_direction() -> None:
    track = one({"type": "harmonic", "direction": "lateral", "wavelength": 10.0,
                 "amplitude": 1e-3, "rails": ["right"]})
    x = np.full(2, 2.5)
    assert track.lateral(x, np.array([LEFT, RIGHT])) == pytest.approx([0.0, 1e-3])
    assert not np.any(track.vertical(x, RIGHT))


# -- local defect and beam-end offset -----------------------------------------


def test_local_defect_depth_extent_and_sign() -> None:
    track = one({"type": "local_defect", "position": 200.0, "depth": 0.015, "length": 2.0,
                 "rails": "left"})
    x = np.array([198.9, 199.0, 199.5, 200.0, 201.0, 201.1])
    z = track.vertical(x, LEFT)
    assert z == pytest.approx([0.0, 0.0, 0.0075, 0.015, 0.0, 0.0], abs=1e-12)
    assert np.all(track.vertical(np.linspace(198, 202, 41), LEFT) >= 0.0)  # a dip: h > 0
    assert not np.any(track.vertical(x, RIGHT))
    assert not np.any(track.lateral(x, LEFT))


def test_beam_end_offset_ramp() -> None:
    track = one({"type": "beam_end_offset", "position": 150.0, "offset": 0.003,
                 "ramp_length": 0.5})
    x = np.array([100.0, 149.75, 150.0, 150.25, 300.0])
    for rail in (LEFT, RIGHT):
        assert track.lateral(x, rail) == pytest.approx([0, 0, 0.0015, 0.003, 0.003], abs=1e-12)
    ramp = track.lateral(np.linspace(149.7, 150.3, 61), LEFT)
    assert np.all(np.diff(ramp) >= 0.0)
    assert track.lateral_slope(np.array([150.0]), LEFT)[0] == pytest.approx(
        0.003 * math.pi / (2 * 0.5))
    assert not np.any(track.vertical(x, LEFT))


# -- exact slopes of every component -------------------------------------------

ALL_TYPES = [
    {"type": "harmonic", "direction": "vertical", "wavelength": 12.0, "amplitude": 1e-3},
    {"type": "local_defect", "position": 5.0, "depth": 0.01, "length": 3.0},
    {"type": "beam_end_offset", "position": 6.0, "offset": -0.002, "ramp_length": 1.0},
    spectrum(n_harmonics=200),
    spectrum(direction="lateral", level="low", n_harmonics=200),
]


@pytest.mark.parametrize("component", ALL_TYPES, ids=lambda c: c["type"])
def test_exact_slope_matches_finite_difference(component: dict) -> None:
    track = one(component)
    x = np.linspace(2.0, 9.0, 57)
    rail = np.arange(x.size) % 2
    for value, slope in ((track.vertical, track.vertical_slope),
                         (track.lateral, track.lateral_slope)):
        np.testing.assert_allclose(slope(x, rail), fd_slope(value, x, rail), atol=1e-8)


# -- tabulation ----------------------------------------------------------------

COMBINED = {"components": [
    {"type": "harmonic", "direction": "vertical", "wavelength": 15.0, "amplitude": 2e-3,
     "rails": ["left"]},
    {"type": "harmonic", "direction": "lateral", "wavelength": 30.0, "amplitude": 1e-3,
     "phase": 1.0},
    spectrum(n_harmonics=500),
    spectrum(direction="lateral", rails="identical", n_harmonics=500),
    {"type": "local_defect", "position": 120.0, "depth": 0.015, "length": 2.0},
    {"type": "beam_end_offset", "position": 160.0, "offset": 0.003, "ramp_length": 0.5,
     "rails": ["right"]},
]}


def test_tabulated_matches_exact() -> None:
    track = load_track(COMBINED)
    table = track.tabulate(-5.0, 300.0, 0.02)
    rng = np.random.default_rng(7)
    x = rng.uniform(-5.0, 300.0, 4000)
    rail = rng.integers(0, 2, x.size)
    z, dz, y, dy = table.evaluate(x, rail)
    np.testing.assert_allclose(z, track.vertical(x, rail), atol=2e-9)
    np.testing.assert_allclose(y, track.lateral(x, rail), atol=2e-9)
    np.testing.assert_allclose(dz, track.vertical_slope(x, rail), atol=2e-6)
    np.testing.assert_allclose(dy, track.lateral_slope(x, rail), atol=2e-6)
    nodes = np.array([0.0, 120.0, 160.0])  # grid nodes reproduce the exact values
    np.testing.assert_allclose(table.evaluate(nodes, RIGHT)[0], track.vertical(nodes, RIGHT),
                               atol=1e-15)


def test_table_layout_and_interpolated_slope_is_derivative() -> None:
    table = load_track(COMBINED).tabulate(0.0, 250.01, 0.05)
    assert (table.x0, table.dx) == (0.0, 0.05)
    assert table.x_end >= 250.01
    for arr in (table.vertical, table.vertical_slope, table.lateral, table.lateral_slope):
        assert arr.shape == (2, table.n)
    x = np.linspace(1.0, 249.0, 3001)
    rail = np.arange(x.size) % 2
    h = 1e-6
    z_p, _, y_p, _ = table.evaluate(x + h, rail)
    z_m, _, y_m, _ = table.evaluate(x - h, rail)
    _, dz, _, dy = table.evaluate(x, rail)
    np.testing.assert_allclose(dz, (z_p - z_m) / (2 * h), atol=1e-7)
    np.testing.assert_allclose(dy, (y_p - y_m) / (2 * h), atol=1e-7)


def test_table_rejects_positions_outside_range() -> None:
    table = load_track(COMBINED).tabulate(0.0, 100.0, 0.05)
    with pytest.raises(ValueError, match="outside the tabulated range"):
        table.evaluate(np.array([50.0, 100.5]), LEFT)
    with pytest.raises(ValueError, match="outside the tabulated range"):
        table.evaluate(np.array([50.0, np.nan]), LEFT)
    with pytest.raises(ValueError, match="rail"):
        table.evaluate(np.array([50.0]), np.array([2]))


@pytest.mark.parametrize(("args", "field"), [
    ((0.0, 10.0, 0.0), "dx"),
    ((0.0, 10.0, float("nan")), "dx"),
    ((10.0, 0.0, 0.01), "x_end"),
    ((0.0, 10.0, 0.2), "dx"),  # does not resolve the 0.5 m ramp
])
def test_tabulate_validates_grid(args: tuple, field: str) -> None:
    with pytest.raises(TrackError) as err:
        load_track(COMBINED).tabulate(*args)
    assert err.value.field == field


# -- German spectrum -----------------------------------------------------------


def band_variance(level: str, direction: str, lam_min: float = 0.5, lam_max: float = 80.0) -> float:
    """Analytic one-sided variance of the spectrum over a wavelength band."""
    value, _ = integrate.quad(german_psd, 2 * math.pi / lam_max, 2 * math.pi / lam_min,
                              args=(ROUGHNESS[direction, level],), limit=200)
    return value


def long_sample(dx: float = 0.1, length: float = 20_000.0, **kw: object) -> np.ndarray:
    """Tabulated (2, n) vertical or lateral sample of one spectrum component."""
    table = one(spectrum(**kw)).tabulate(0.0, length, dx)
    return table.lateral if kw.get("direction") == "lateral" else table.vertical


def test_roughness_coefficients_low_is_smaller() -> None:
    for direction in ("vertical", "lateral"):
        assert ROUGHNESS[direction, "low"] < ROUGHNESS[direction, "high"]
    assert ROUGHNESS["vertical", "high"] == 1.08e-6
    assert ROUGHNESS["lateral", "low"] == 2.119e-7
    assert (OMEGA_C, OMEGA_R) == (0.8246, 0.0206)


def test_spectrum_welch_psd_matches_target() -> None:
    dx = 0.1
    sample = long_sample(dx=dx)[LEFT]
    f, p = signal.welch(sample, fs=1.0 / dx, nperseg=4096)
    omega, s_est = 2 * math.pi * f, p / (2 * math.pi)  # per (rad/m), one-sided
    edges = np.geomspace(0.3, 10.0, 9)
    for lo, hi in itertools.pairwise(edges):
        band = (omega >= lo) & (omega < hi)
        ratio = s_est[band].mean() / german_psd(omega[band], ROUGHNESS["vertical", "high"]).mean()
        assert 0.75 < ratio < 1.33, (lo, hi, ratio)


@pytest.mark.parametrize(("direction", "level", "rms_mm"), [
    ("vertical", "low", 2.074), ("vertical", "high", 3.394),
    ("lateral", "low", 1.504), ("lateral", "high", 2.556),
])
def test_spectrum_rms_matches_one_sided_variance(direction: str, level: str, rms_mm: float) -> None:
    """Hard-coded figures guard both the one-sided convention and low < high."""
    assert math.sqrt(band_variance(level, direction)) == pytest.approx(rms_mm * 1e-3, rel=1e-3)
    rms = long_sample(direction=direction, level=level, n_harmonics=1000).std(axis=1)
    np.testing.assert_allclose(rms, rms_mm * 1e-3, rtol=0.05)


def test_high_over_low_rms_ratio() -> None:
    high = long_sample(length=2000.0, level="high", n_harmonics=300)
    low = long_sample(length=2000.0, level="low", n_harmonics=300)
    ratio = math.sqrt(ROUGHNESS["vertical", "high"] / ROUGHNESS["vertical", "low"])
    np.testing.assert_allclose(high.std(axis=1) / low.std(axis=1), ratio, rtol=1e-9)


def test_spectrum_seeded_reproducible_and_seeds_differ() -> None:
    x = np.linspace(0.0, 500.0, 777)
    first = one(spectrum(seed=3)).vertical(x, LEFT)
    np.testing.assert_array_equal(first, one(spectrum(seed=3)).vertical(x, LEFT))
    other = one(spectrum(seed=4)).vertical(x, LEFT)
    assert abs(np.corrcoef(first, other)[0, 1]) < 0.5
    assert np.abs(first - other).max() > 1e-3


def test_vertical_and_lateral_samples_of_one_seed_differ() -> None:
    x = np.linspace(0.0, 3000.0, 6001)
    v = one(spectrum(n_harmonics=400)).vertical(x, LEFT)
    lat = one(spectrum(direction="lateral", n_harmonics=400)).lateral(x, LEFT)
    assert abs(np.corrcoef(v, lat)[0, 1]) < 0.3


def test_spectrum_rails_independent_identical_and_subset() -> None:
    x = np.linspace(0.0, 3000.0, 6001)
    indep = one(spectrum(rails="independent", n_harmonics=400))
    ident = one(spectrum(rails="identical", n_harmonics=400))
    left, right = indep.vertical(x, LEFT), indep.vertical(x, RIGHT)
    assert abs(np.corrcoef(left, right)[0, 1]) < 0.3
    np.testing.assert_array_equal(ident.vertical(x, LEFT), ident.vertical(x, RIGHT))
    np.testing.assert_array_equal(ident.vertical(x, LEFT), left)
    only_right = one(spectrum(rails=["right"], n_harmonics=400))
    assert not np.any(only_right.vertical(x, LEFT))
    np.testing.assert_array_equal(only_right.vertical(x, RIGHT), left)


def test_spectrum_respects_wavelength_band() -> None:
    sample = long_sample(dx=0.25, length=8000.0, wavelength_min=5.0, wavelength_max=20.0,
                         n_harmonics=300)[LEFT]
    f, p = signal.welch(sample, fs=4.0, nperseg=2048)
    omega = 2 * math.pi * f
    inside = p[(omega > 0.4) & (omega < 1.2)].mean()
    assert p[omega > 2.0].mean() < 1e-3 * inside
    assert p[(omega > 0.02) & (omega < 0.2)].mean() < 1e-2 * inside
    np.testing.assert_allclose(sample.std(), math.sqrt(band_variance("high", "vertical", 5, 20)),
                               rtol=0.05)


# -- superposition -------------------------------------------------------------


def test_superposition_is_sum_of_components() -> None:
    x = np.linspace(0.0, 300.0, 1201)
    rail = np.arange(x.size) % 2
    total = load_track(COMBINED)
    parts = [one(c) for c in COMBINED["components"]]
    for name in ("vertical", "vertical_slope", "lateral", "lateral_slope"):
        expected = sum(getattr(p, name)(x, rail) for p in parts)
        np.testing.assert_allclose(getattr(total, name)(x, rail), expected, atol=1e-15)


# -- validation ----------------------------------------------------------------

H = {"type": "harmonic", "direction": "vertical", "wavelength": 10.0, "amplitude": 1e-3}
D = {"type": "local_defect", "position": 1.0, "depth": 0.01, "length": 1.0}
B = {"type": "beam_end_offset", "position": 1.0, "offset": 0.003, "ramp_length": 0.5}
S = spectrum()


def replaced(base: dict, **kw: object) -> dict:
    return {**base, **kw}


def without(base: dict, key: str) -> dict:
    return {k: v for k, v in base.items() if k != key}


BAD = [
    ({"component": [H]}, "track.component"),
    ({"components": H}, "track.components"),
    ({"components": [H, 3]}, "track.components[1]"),
    ({"components": [H, replaced(H, colour="red")]}, "track.components[1].colour"),
    ({"components": [without(H, "wavelength")]}, "track.components[0].wavelength"),
    ({"components": [without(D, "depth")]}, "track.components[0].depth"),
    ({"components": [without(S, "seed")]}, "track.components[0].seed"),
    ({"components": [without(H, "type")]}, "track.components[0].type"),
    ({"components": [replaced(H, type="sawtooth")]}, "track.components[0].type"),
    ({"components": [H, H, replaced(H, wavelength=0.0)]}, "track.components[2].wavelength"),
    ({"components": [replaced(H, wavelength=-5)]}, "track.components[0].wavelength"),
    ({"components": [replaced(H, amplitude=float("nan"))]}, "track.components[0].amplitude"),
    ({"components": [replaced(H, phase=float("inf"))]}, "track.components[0].phase"),
    ({"components": [replaced(H, amplitude="1mm")]}, "track.components[0].amplitude"),
    ({"components": [replaced(H, direction="up")]}, "track.components[0].direction"),
    ({"components": [replaced(H, rails=["left", "middle"])]}, "track.components[0].rails"),
    ({"components": [replaced(H, rails=[])]}, "track.components[0].rails"),
    ({"components": [replaced(D, length=0)]}, "track.components[0].length"),
    ({"components": [replaced(D, position=float("nan"))]}, "track.components[0].position"),
    ({"components": [replaced(D, direction="vertical")]}, "track.components[0].direction"),
    ({"components": [replaced(B, ramp_length=-0.1)]}, "track.components[0].ramp_length"),
    ({"components": [replaced(B, offset=float("-inf"))]}, "track.components[0].offset"),
    ({"components": [replaced(S, level="medium")]}, "track.components[0].level"),
    ({"components": [replaced(S, seed=-1)]}, "track.components[0].seed"),
    ({"components": [replaced(S, seed=True)]}, "track.components[0].seed"),
    ({"components": [replaced(S, wavelength_min=80.0)]}, "track.components[0].wavelength_min"),
    ({"components": [replaced(S, wavelength_max=0.0)]}, "track.components[0].wavelength_max"),
    ({"components": [replaced(S, n_harmonics=0)]}, "track.components[0].n_harmonics"),
    ({"components": [replaced(S, rails="shared")]}, "track.components[0].rails"),
    ({"components": [replaced(S, rails=["centre"])]}, "track.components[0].rails"),
    ([H], "track"),
]


@pytest.mark.parametrize(("spec", "field"), BAD, ids=[f for _, f in BAD])
def test_validation_names_the_field(spec: object, field: str) -> None:
    with pytest.raises(TrackError) as err:
        load_track(spec, source="case.yaml")  # type: ignore[arg-type]
    assert err.value.field == field
    assert err.value.source == "case.yaml"
    assert str(err.value).startswith(f"case.yaml: {field}: ")
    assert any(word in str(err.value) for word in ("must", "required", "allowed", "unknown"))
    assert isinstance(err.value, ValueError)


def test_harmonic_section_is_zero_outside_full_inside_and_smooth_between() -> None:
    track = load_track({"components": [{"type": "harmonic", "direction": "vertical", "wavelength": 10.0,
                                        "amplitude": 0.002, "start": 100.0, "end": 200.0, "taper": 20.0}]})
    x = np.linspace(0.0, 300.0, 30001)
    rail = np.zeros_like(x, dtype=int)
    value, slope = track.vertical(x, rail), track.vertical_slope(x, rail)
    outside = (x < 90.0) | (x > 210.0)
    inside = (x > 110.0) & (x < 190.0)
    assert np.all(value[outside] == 0.0)
    np.testing.assert_allclose(value[inside], 0.002 * np.sin(2 * np.pi * x[inside] / 10.0), atol=1e-15)
    np.testing.assert_allclose(slope[1:-1], np.gradient(value, x)[1:-1], atol=2e-6)


def test_harmonic_section_end_must_follow_start() -> None:
    with pytest.raises(TrackError) as error:
        load_track({"components": [{"type": "harmonic", "direction": "vertical", "wavelength": 10.0,
                                    "amplitude": 0.002, "start": 200.0, "end": 100.0}]}, "case.yaml")
    assert error.value.field == "track.components[0].end"
