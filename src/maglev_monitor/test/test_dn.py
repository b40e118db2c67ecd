"""Oracle tests of the DN estimator (EMD + direct quadrature + GZC)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from scipy.interpolate import PchipInterpolator

from maglev_monitor.dn import DnParams, dn_stage, plain_dn, signal_dn
from maglev_monitor.gzc import generalized_zero_crossing
from maglev_monitor.quadrature import QuadratureError, direct_quadrature, pchip

FS = 200.0
F0 = 5.13  # deliberately not commensurate with the sample rate
T = np.arange(0.0, 8.0, 1.0 / FS)  # 41 periods
W = 2.0 * np.pi * F0


def modulated(e: float, t: np.ndarray = T, w: float = W) -> np.ndarray:
    """cos(w t + e sin 2 w t): exact DN sqrt(2) e, f_z = w / 2 pi."""
    return np.cos(w * t + e * np.sin(2.0 * w * t))


def test_pure_cosine_dn_is_near_zero() -> None:
    result = signal_dn(3.0 * np.cos(W * T + 0.4) + 1.5, FS)
    assert result.valid, result.reason
    assert result.value < 0.005


@pytest.mark.parametrize("periods", [10, 41])
@pytest.mark.parametrize("e", [0.05, 0.1, 0.2])
def test_full_pipeline_reads_sqrt2_e(e: float, periods: int) -> None:
    t = np.arange(0.0, periods / F0, 1.0 / FS)
    result = signal_dn(modulated(e, t), FS)
    assert result.valid, result.reason
    assert result.value == pytest.approx(np.sqrt(2.0) * e, rel=0.03)


@pytest.mark.parametrize("e", [0.05, 0.1, 0.2])
def test_dn_stage_with_analytic_frequency(e: float) -> None:
    t = np.arange(0.0, 40.0 / F0, 1.0 / FS)  # whole periods
    freq = W * (1.0 + 2.0 * e * np.cos(2.0 * W * t)) / (2.0 * np.pi)
    ones = np.ones_like(t)
    value = dn_stage(freq, ones, ones * F0, ones)
    assert value == pytest.approx(np.sqrt(2.0) * e, rel=0.005)


@pytest.mark.parametrize("shape", ["random", "positive", "plateaus", "rounded"])
def test_envelope_pchip_equals_scipys_monotone_interpolant(shape: str) -> None:
    """Turning points, flat stretches, both ends, extrapolation: SciPy's values to rounding."""
    rng = np.random.default_rng(len(shape))
    for n in (3, 4, 17, 250):
        t = 2.5 + np.cumsum(rng.uniform(0.1, 5.0, n))  # knots off the grid, with grid points past both ends
        v = {"random": rng.normal(size=n), "positive": np.abs(rng.normal(size=n)),
             "plateaus": np.repeat(rng.normal(size=(n + 2) // 3), 3)[:n],
             "rounded": np.round(rng.normal(size=n))}[shape]
        samples = int(t[-1]) + 3
        expected = PchipInterpolator(t, v)(np.arange(samples, dtype=float))
        assert np.max(np.abs(pchip(t, v, samples) - expected)) <= 1e-12 * max(np.max(np.abs(expected)), 1.0)
    with pytest.raises(QuadratureError, match="strictly increasing"):
        pchip(np.array([0.0, 1.0, 1.0]), np.ones(3), 4)


@pytest.mark.parametrize("e", [0.05, 0.2])
def test_direct_quadrature_tracks_analytic_frequency(e: float) -> None:
    q = direct_quadrature(modulated(e), FS)
    analytic = W * (1.0 + 2.0 * e * np.cos(2.0 * W * T)) / (2.0 * np.pi)
    inner = slice(int(FS / F0), -int(FS / F0))
    assert np.max(np.abs(q.frequency - analytic)[inner]) < 0.02 * F0
    assert np.max(np.abs(q.amplitude - 1.0)[inner]) < 1e-3


@pytest.mark.parametrize("f0", [0.9, 5.13, 17.3])
def test_gzc_mean_frequency_of_pure_tone(f0: float) -> None:
    f_z, a_z = generalized_zero_crossing(2.5 * np.cos(2 * np.pi * f0 * T)).on_grid(
        T.size, FS
    )
    assert np.median(f_z) == pytest.approx(f0, rel=0.005)
    assert np.max(np.abs(f_z / f0 - 1.0)) < 0.005
    assert np.median(a_z) == pytest.approx(2.5, rel=0.005)


def test_gzc_of_oracle_has_constant_mean_frequency() -> None:
    f_z, _ = generalized_zero_crossing(modulated(0.2)).on_grid(T.size, FS)
    assert np.max(np.abs(f_z / F0 - 1.0)) < 0.005


def test_amplitude_modulation_contributes() -> None:
    """An AM-only tone has IF = f_z, so DN stays small although IA varies."""
    x = (1.0 + 0.3 * np.cos(0.2 * W * T)) * np.cos(W * T)
    result = signal_dn(x, FS)
    assert result.valid, result.reason
    assert result.value < 0.05


def test_envelope_does_not_overshoot_next_to_a_transient() -> None:
    """A recorded window (hs77 suspension force, 8 s at 200 Hz) that starts with the run onto an irregular section.

    Large extrema give way to tiny ones; a natural cubic spline envelope
    overshot there by a factor of about 700 and the DN read 55-87.  A wave
    whose frequency stays within a factor of a few of its mean has a DN of
    order one at most.
    """
    x = np.load(Path(__file__).parent / "data" / "suspension_force_section_entry.npy")
    result = signal_dn(x, 200.0)
    assert result.valid, result.reason
    assert 0.1 < result.value < 1.5


def test_deviation_cap_bounds_a_window_whose_imf_holds_two_components_in_turn() -> None:
    """hs77 bogie acceleration, 4 s after leaving an irregular section: a 1 Hz wave dying out, then 11 Hz ripple.

    Where one gives way to the other the direct-quadrature amplitude is 500
    times the local mean amplitude; uncapped, those samples alone read DN 9 to 80 (which, hangs
    on rounding: a relative change of 1e-15 in the envelope moves it), capped it is steady.
    """
    x = np.load(Path(__file__).parent / "data" / "bogie_vertical_section_exit.npy")
    capped, uncapped = signal_dn(x, 200.0), signal_dn(x, 200.0, DnParams(deviation_cap=0.0))
    assert capped.valid and 0.2 < capped.value < 1.0
    assert uncapped.value > 5.0


def test_dn_stage_cap_limits_single_samples_only() -> None:
    ones = np.ones(1000)
    frequency = ones * F0 * (1.0 + 0.1 * np.sin(np.arange(1000)))
    spiked = frequency.copy()
    spiked[500] = 400.0 * F0
    plain = dn_stage(frequency, ones, ones * F0, ones, cap=1.0)
    assert plain == pytest.approx(dn_stage(frequency, ones, ones * F0, ones))  # below the cap: no change
    assert dn_stage(spiked, ones, ones * F0, ones) > 10.0
    replaced = (frequency[500] / F0 - 1.0) ** 2  # the spiked sample's own square, now the cap's 1
    expected = np.sqrt(plain**2 + (1.0 - replaced) / 1000)
    assert dn_stage(spiked, ones, ones * F0, ones, cap=1.0) == pytest.approx(expected)


@pytest.mark.parametrize(
    ("signal", "reason"),
    [
        (np.full(T.size, 9.81), "flat"),
        (np.zeros(T.size), "flat"),
        (np.where(T > 4.0, np.nan, np.cos(W * T)), "non-finite"),
        (np.cos(W * T[:20]), "too short"),
        (np.cos(2 * np.pi * 0.2 * T), "too few extrema"),
        (np.r_[np.zeros(800), np.ones(800)], "too few extrema"),
    ],
)
def test_degenerate_input_is_invalid_with_reason(signal: np.ndarray, reason: str) -> None:
    result = signal_dn(signal, FS)
    assert not result.valid
    assert np.isnan(result.value)
    assert reason in result.reason


@pytest.mark.parametrize("start", [0.0, 0.37, 12.0, 12.81])
def test_window_start_phase_does_not_bias_dn(start: float) -> None:
    """Mirror extension keeps sifting end effects out of the DN at any phase."""
    result = signal_dn(modulated(0.1, T + start), FS)
    assert result.value == pytest.approx(np.sqrt(2.0) * 0.1, rel=0.02)


def test_arbitrary_input_never_raises() -> None:
    rng = np.random.default_rng(7)
    cases = [
        rng.standard_normal(T.size),
        np.cumsum(rng.standard_normal(T.size)),
        np.sign(np.sin(W * T)),
        np.cos(2 * np.pi * (0.5 + 3.0 * T) * T),
        np.r_[np.cos(W * T[:800]), np.zeros(800)],
        1e-300 * np.cos(W * T),
        1e12 * np.cos(W * T) + 1e15,
    ]
    for x in cases:
        result = signal_dn(x, FS, DnParams())
        assert result.valid or result.reason
        assert not result.valid or np.isfinite(result.value)


def test_energy_weights_sum_to_one_and_exclude_residual() -> None:
    x = np.cos(W * T) + 0.5 * np.cos(0.23 * W * T) + 0.1 * T
    result = signal_dn(x, FS)
    assert result.valid, result.reason
    assert sum(imf.weight for imf in result.imfs) == pytest.approx(1.0)
    assert all(imf.energy_share >= 0.01 for imf in result.imfs)
    assert result.value < 0.05


def stokes_dn(e: float, quarters: int = 400) -> float:
    """The definition's DN of cos(w t + e sin w t), from its exact critical points (phase = k pi / 2).

    IF = w (1 + e cos w t); the GZC mean of each quarter (seven period
    estimates) holds over that quarter; the deviation is averaged densely.
    """
    from scipy.optimize import brentq

    w = 2.0 * np.pi

    def phase(t: float) -> float:
        return w * t + e * np.sin(w * t)

    c = np.array([brentq(lambda t, k=k: phase(t) - k * np.pi / 2.0, (k - 1.5) / 4.0, (k + 1.5) / 4.0)
                  for k in range(quarters)])
    i = np.arange(4, c.size - 5)
    f_z = (4.0 / (4.0 * (c[i + 1] - c[i])) + 2.0 / (2.0 * (c[i + 2] - c[i])) + 2.0 / (2.0 * (c[i + 1] - c[i - 1]))
           + 1.0 / (c[i + 4] - c[i]) + 1.0 / (c[i + 3] - c[i - 1]) + 1.0 / (c[i + 2] - c[i - 2])
           + 1.0 / (c[i + 1] - c[i - 3])) / 12.0
    t = np.linspace(c[i[0]], c[i[-1] + 1], 400_000, endpoint=False)
    mean = f_z[np.searchsorted(c[i], t, side="right") - 1]
    return float(np.sqrt(np.mean(((1.0 + e * np.cos(w * t) - mean) / mean) ** 2)))


def test_stokes_oracle_of_the_definition() -> None:
    # the GZC mean of an asymmetric wave varies from quarter to quarter: below e / sqrt 2 against a constant mean
    assert stokes_dn(0.5) == pytest.approx(0.2519, abs=5e-4)
    assert stokes_dn(0.1) < 0.1 / np.sqrt(2.0)


@pytest.mark.parametrize("e", [0.1, 0.2, 0.3, 0.4, 0.5])
def test_full_pipeline_reads_the_stokes_oracle(e: float) -> None:
    x = np.cos(W * T + e * np.sin(W * T))
    expected = stokes_dn(e)
    assert signal_dn(x, FS).value == pytest.approx(expected, rel=0.03)  # the calibrated default
    assert plain_dn(x, FS).value == pytest.approx(expected, rel=0.03)  # the published definition
