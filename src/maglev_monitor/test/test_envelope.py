"""The fast sifting envelopes draw emd's own spline, and emd is left as it was."""

from __future__ import annotations

import emd
import numpy as np
import pytest
from emd import _sift_core

from maglev_monitor.envelope import (
    _EMD_FIND_EXTREMA,
    _EMD_INTERPOLATION,
    _EMD_PADDING,
    fast_sifting,
    not_a_knot_envelope,
)


def knots(rng: np.random.Generator, samples: int, count: int) -> np.ndarray:
    """Sorted distinct knot positions reaching past both ends of the window, as emd's padding does."""
    inside = rng.choice(np.arange(samples), count - 2, replace=False)
    return np.unique(np.r_[-int(rng.integers(1, 40)), inside, samples + int(rng.integers(1, 40))])


@pytest.mark.parametrize("trim", [True, False])
def test_the_envelope_is_fitpacks_not_a_knot_spline(trim: bool) -> None:
    rng = np.random.default_rng(4)
    for _ in range(200):
        samples = int(rng.integers(400, 9000))
        locs = knots(rng, samples, int(rng.integers(4, 300)))
        peaks = rng.normal(size=locs.size)
        expected = _EMD_INTERPOLATION(locs, peaks, samples, trim=trim)
        got = not_a_knot_envelope(locs, peaks, samples, trim)
        assert got.shape == expected.shape
        assert np.max(np.abs(got - expected)) <= 1e-10 * max(1.0, np.max(np.abs(expected)))


def test_a_sift_with_fast_sifting_equals_emds_and_emd_is_restored() -> None:
    rng = np.random.default_rng(5)
    t = np.arange(6000) / 1000.0
    x = np.sin(2 * np.pi * 3 * t) + 0.4 * np.sin(2 * np.pi * 17 * t + 2 * np.sin(2 * np.pi * t)) \
        + 0.05 * np.cumsum(rng.normal(size=t.size)) / 30
    reference = emd.sift.sift(x, max_imfs=5, verbose="CRITICAL")
    with fast_sifting():
        assert _sift_core._run_scipy_interp is not _EMD_INTERPOLATION
        assert emd.sift._find_extrema is not _EMD_FIND_EXTREMA
        fast = emd.sift.sift(x, max_imfs=5, verbose="CRITICAL")
    assert _sift_core._run_scipy_interp is _EMD_INTERPOLATION and _sift_core._find_extrema is _EMD_FIND_EXTREMA
    assert emd.sift._find_extrema is _EMD_FIND_EXTREMA
    assert fast.shape == reference.shape
    assert np.max(np.abs(fast - reference)) <= 1e-9 * np.max(np.abs(reference))


def test_other_interpolations_and_short_envelopes_are_emds_own() -> None:
    """pchip is emd's; three knots are too few for FITPACK, and the error is emd's own."""
    locs, peaks = np.array([-3, 5, 10, 25]), np.array([1.0, 0.2, -0.5, 0.7])
    with fast_sifting():
        pchip = _sift_core._run_scipy_interp(locs, peaks, 20, interp_method="pchip")
        with pytest.raises(TypeError, match="m > k"):
            _sift_core._run_scipy_interp(locs[[0, 2, 3]], peaks[[0, 2, 3]], 20)
    assert np.array_equal(pchip, _EMD_INTERPOLATION(locs, peaks, 20, interp_method="pchip"))


def test_the_extrema_are_emds_samples_exactly() -> None:
    """Strict maxima as SciPy's argrelextrema: plateaus, ends, NaN and short inputs included."""
    rng = np.random.default_rng(6)
    cases = [rng.integers(-3, 4, size=int(rng.integers(0, 60))).astype(float) for _ in range(300)]
    cases += [np.array([1.0, np.nan, 0.0, 2.0, 1.0]), np.array([2.0, 2.0, 2.0]), rng.normal(size=5000)]
    with fast_sifting():
        for x in cases:
            for signal in (x, -x, x[:, np.newaxis]):  # emd also looks for the extrema of a residual column
                locs, values = _sift_core._find_extrema(signal)
                expected_locs, expected_values = _EMD_FIND_EXTREMA(signal)
                assert np.array_equal(locs, expected_locs) and np.array_equal(values, expected_values, equal_nan=True)
                assert locs.dtype == expected_locs.dtype and values.dtype == expected_values.dtype
        refined = _sift_core._find_extrema(cases[-1], parabolic_extrema=True)  # emd's own
    expected = _EMD_FIND_EXTREMA(cases[-1], parabolic_extrema=True)
    assert all(np.array_equal(a, b) for a, b in zip(refined, expected, strict=True))


def test_the_mirrored_extrema_are_emds_exactly() -> None:
    """emd's Rilling padding, every branch at both ends, and emd's own where it mirrors twice or fails."""
    rng = np.random.default_rng(7)
    compiled = passed_on = 0
    for size in [*rng.integers(4, 40, size=400), 2000]:
        x = np.round(rng.normal(size=int(size)), 1)  # ties and plateaus
        indmax, indmin = _EMD_FIND_EXTREMA(x)[0], _EMD_FIND_EXTREMA(-x)[0]
        if min(indmax.size, indmin.size) < 2:
            continue
        for pad_width in (1, 2, 3):
            try:
                expected = _EMD_PADDING(indmin, indmax, x, pad_width)
            except (ValueError, IndexError) as error:
                expected = error
            with fast_sifting():
                try:
                    got = _sift_core._pad_extrema_rilling(indmin, indmax, x, pad_width)
                except (ValueError, IndexError) as error:
                    got = error
            if isinstance(expected, Exception):
                assert type(got) is type(expected) and str(got) == str(expected)
                passed_on += 1
                continue
            assert all(np.array_equal(a, b) and a.dtype == b.dtype for a, b in zip(got, expected, strict=True))
            compiled += done_by_kernel(indmin, indmax, x, pad_width)
    assert compiled > 300 and passed_on > 0  # both paths were taken


def done_by_kernel(indmin: np.ndarray, indmax: np.ndarray, x: np.ndarray, pad_width: int) -> bool:
    from maglev_monitor import kernels

    return bool(kernels.rilling_padding(indmin, indmax, x, pad_width)[0])
