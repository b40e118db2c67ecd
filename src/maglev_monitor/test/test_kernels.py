"""The compiled inner loops keep the definitions they replace: extrema, critical points, splines, errors."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.interpolate import CubicSpline

from maglev_monitor import kernels
from maglev_monitor.critical import refined_extrema, zero_crossings
from maglev_monitor.dn import upsample
from maglev_monitor.gzc import _SPANS, GzcError, generalized_zero_crossing
from maglev_monitor.quadrature import QuadratureError, normalise


def test_refined_extrema_find_a_sampled_cosines_peaks_between_samples() -> None:
    period = 17.3  # samples: no peak falls on a sample
    n = np.arange(200, dtype=float)
    ext = refined_extrema(np.cos(2 * np.pi * n / period))
    expected = np.arange(1, ext.count + 1) * period / 2  # interior extrema, maximum and minimum in turn
    assert np.max(np.abs(ext.times - expected)) < 0.01
    assert np.array_equal(ext.is_max, np.arange(1, ext.count + 1) % 2 == 0)
    assert np.max(np.abs(np.abs(ext.values) - 1.0)) < 1e-3
    assert refined_extrema(np.array([1.0, 2.0, 2.0, 1.0])).times.tolist() == [1.5]  # a plateau's first sample, refined


def test_critical_points_merge_extrema_and_crossings_in_time_order() -> None:
    x = np.array([0.0, 1.0, 0.0, -1.0, 0.0, 1.0, -0.5])
    times, heights = kernels.critical_points(x)
    assert np.all(np.diff(times) > 0)
    crossings, extrema = zero_crossings(x), refined_extrema(x)
    assert sorted(times) == sorted({*crossings.tolist(), *extrema.times.tolist()})
    assert np.array_equal(np.isnan(heights), np.isin(times, crossings) & ~np.isin(times, extrema.times))


def test_quarter_wave_means_of_even_quarters_are_their_frequency_and_height() -> None:
    c = np.arange(9, dtype=float) * 2.5  # critical points every 2.5 samples: period 10 samples
    heights = np.array([np.nan, 2.0] * 4 + [np.nan])
    frequency, amplitude = kernels.quarter_wave_means(c, heights, _SPANS)
    assert np.allclose(frequency, 0.1) and np.allclose(amplitude, 2.0)
    with pytest.raises(GzcError, match="critical points, need 5"):
        generalized_zero_crossing(np.array([1.0, -1.0, 1.0]))


@pytest.mark.parametrize(("samples", "factor"), [(3, 2), (4, 5), (40, 2), (1600, 3)])
def test_upsampling_is_scipys_not_a_knot_spline(samples: int, factor: int) -> None:
    x = np.random.default_rng(samples).normal(size=samples)
    fine = np.arange((samples - 1) * factor + 1) / factor
    expected = CubicSpline(np.arange(samples, dtype=float), x)(fine)
    assert np.max(np.abs(upsample(x, factor) - expected)) <= 1e-12 * np.max(np.abs(expected))


def test_normalisation_puts_every_extremum_at_one_or_says_why_it_cannot() -> None:
    n = np.arange(2000, dtype=float)
    imf = (1.0 + 0.5 * np.sin(2 * np.pi * n / 700)) * np.cos(2 * np.pi * n / 23.7)
    x, amplitude, passes, ext = normalise(imf)
    assert 1 <= passes <= 10 and np.max(np.abs(np.abs(ext.values) - 1.0)) < 1e-3
    assert np.max(np.abs(x)) <= 1.0 and np.allclose(x * amplitude, imf, atol=2e-3)
    with pytest.raises(QuadratureError, match="3 extrema, need 4"):
        normalise(np.cos(2 * np.pi * np.arange(40) / 20.0))


def test_the_tridiagonal_solve_is_lapacks_with_its_pivoting_and_its_singular_rows() -> None:
    from scipy.linalg.lapack import dgtsv

    rng = np.random.default_rng(8)
    for n in [*rng.integers(2, 60, size=300), 500]:
        below, above = rng.normal(size=n - 1), rng.normal(size=n - 1)
        diagonal, rhs = rng.normal(size=n), rng.normal(size=n)
        diagonal[rng.random(n) < 0.2] *= 1e-3  # small pivots: rows interchanged
        *_, expected, info = dgtsv(below, diagonal, above, rhs)
        got, got_info = kernels.tridiagonal_solve(below.copy(), diagonal.copy(), above.copy(), rhs.copy())
        assert got_info == info
        if info == 0:
            assert np.allclose(got, expected, rtol=1e-9, atol=1e-9 * np.max(np.abs(expected)))
    singular = kernels.tridiagonal_solve(np.zeros(2), np.array([0.0, 1.0, 1.0]), np.ones(2), np.ones(3))[1]
    assert singular == dgtsv(np.zeros(2), np.array([0.0, 1.0, 1.0]), np.ones(2), np.ones(3))[-1] == 1
