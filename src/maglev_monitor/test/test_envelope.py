"""The fast sifting envelopes draw emd's own spline, and emd is left as it was."""

from __future__ import annotations

import emd
import numpy as np
import pytest
from emd import _sift_core

from maglev_monitor.envelope import _EMD_INTERPOLATION, fast_envelopes, not_a_knot_envelope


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


def test_a_sift_with_fast_envelopes_equals_emds_and_emd_is_restored() -> None:
    rng = np.random.default_rng(5)
    t = np.arange(6000) / 1000.0
    x = np.sin(2 * np.pi * 3 * t) + 0.4 * np.sin(2 * np.pi * 17 * t + 2 * np.sin(2 * np.pi * t)) \
        + 0.05 * np.cumsum(rng.normal(size=t.size)) / 30
    reference = emd.sift.sift(x, max_imfs=5, verbose="CRITICAL")
    with fast_envelopes():
        assert _sift_core._run_scipy_interp is not _EMD_INTERPOLATION
        fast = emd.sift.sift(x, max_imfs=5, verbose="CRITICAL")
    assert _sift_core._run_scipy_interp is _EMD_INTERPOLATION
    assert fast.shape == reference.shape
    assert np.max(np.abs(fast - reference)) <= 1e-9 * np.max(np.abs(reference))


def test_other_interpolations_and_short_envelopes_are_emds_own() -> None:
    """pchip is emd's; three knots are too few for FITPACK, and the error is emd's own."""
    locs, peaks = np.array([-3, 5, 10, 25]), np.array([1.0, 0.2, -0.5, 0.7])
    with fast_envelopes():
        pchip = _sift_core._run_scipy_interp(locs, peaks, 20, interp_method="pchip")
        with pytest.raises(TypeError, match="m > k"):
            _sift_core._run_scipy_interp(locs[[0, 2, 3]], peaks[[0, 2, 3]], 20)
    assert np.array_equal(pchip, _EMD_INTERPOLATION(locs, peaks, 20, interp_method="pchip"))
