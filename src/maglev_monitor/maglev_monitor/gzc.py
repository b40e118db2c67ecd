"""Local mean frequency and amplitude by the generalized zero-crossing method.

Huang et al. (2009) define a local mean frequency that needs no Hilbert
transform: the zero crossings and extrema of an IMF split it into quarter
waves, and every quarter wave is covered by seven period estimates of three
lengths -- the quarter itself (x4), the two half waves containing it (x2) and
the four full waves containing it (x1).  Their reciprocals, weighted 4, 2, 2,
1, 1, 1, 1 and divided by 12, give the mean frequency attributed to that
quarter; the local amplitude is averaged the same way from the extrema each
span covers.  Near the window ends some spans do not exist; those estimates
are dropped and the average divides by the weights actually used.

The ``emd`` package provides no such estimator, hence this module.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .critical import FloatArray, refined_extrema, zero_crossings

#: (start offset, end offset, weight) of the spans containing quarter i,
#: i.e. the interval between critical points c[i] and c[i+1].
_SPANS: tuple[tuple[int, int, float], ...] = (
    (0, 1, 4.0),
    (0, 2, 2.0),
    (-1, 1, 2.0),
    (0, 4, 1.0),
    (-1, 3, 1.0),
    (-2, 2, 1.0),
    (-3, 1, 1.0),
)
#: Fewest critical points for which a full-wave estimate exists.
MIN_CRITICAL_POINTS = 5


class GzcError(ValueError):
    """Too few critical points for a local mean frequency."""


@dataclass(frozen=True)
class GzcResult:
    """Per-quarter-wave local means (times in samples)."""

    times: FloatArray  #: quarter-wave mid-times
    frequency: FloatArray  #: cycles per sample
    amplitude: FloatArray

    def on_grid(self, n: int, fs: float) -> tuple[FloatArray, FloatArray]:
        """Frequency (Hz) and amplitude interpolated onto samples 0..n-1.

        Linear between quarter-wave mid-times, held constant beyond the first
        and last quarter (those edge samples are trimmed before averaging).
        """
        grid = np.arange(n, dtype=float)
        f = np.interp(grid, self.times, self.frequency) * fs
        a = np.interp(grid, self.times, self.amplitude)
        return f, a


def _critical_points(x: FloatArray) -> tuple[FloatArray, FloatArray]:
    """Sorted critical times and |value| (0 for zero crossings)."""
    ext = refined_extrema(x)
    zc = zero_crossings(x)
    times = np.concatenate([ext.times, zc])
    mags = np.concatenate([np.abs(ext.values), np.zeros(zc.size)])
    is_ext = np.concatenate([np.ones(ext.count, bool), np.zeros(zc.size, bool)])
    order = np.argsort(times, kind="stable")
    times, mags = times[order], np.where(is_ext[order], mags[order], np.nan)
    # A sample exactly at zero next to a plateau can yield coincident points;
    # keep one so that no span has zero length.
    distinct = np.concatenate([[True], np.diff(times) > 1e-9])
    return times[distinct], mags[distinct]


def generalized_zero_crossing(x: FloatArray) -> GzcResult:
    """Local mean frequency and amplitude of an IMF, one value per quarter wave."""
    c, mag = _critical_points(np.asarray(x, dtype=float))
    m = c.size
    if m < MIN_CRITICAL_POINTS:
        raise GzcError(f"{m} critical points, need {MIN_CRITICAL_POINTS}")
    # Prefix sums give the mean |extremum| of any span of critical points.
    is_ext = ~np.isnan(mag)
    cum_mag = np.concatenate([[0.0], np.cumsum(np.where(is_ext, mag, 0.0))])
    cum_cnt = np.concatenate([[0], np.cumsum(is_ext)])
    quarters = np.arange(m - 1)
    f_sum = np.zeros(m - 1)
    a_sum = np.zeros(m - 1)
    f_w = np.zeros(m - 1)
    a_w = np.zeros(m - 1)
    for start, end, weight in _SPANS:
        lo, hi = quarters + start, quarters + end
        ok = (lo >= 0) & (hi < m)
        lo, hi = lo[ok], hi[ok]
        quarters_per_span = end - start
        period = (c[hi] - c[lo]) * (4.0 / quarters_per_span)
        f_sum[ok] += weight / period
        f_w[ok] += weight
        count = cum_cnt[hi + 1] - cum_cnt[lo]
        has = count > 0
        mean_mag = np.zeros_like(period)
        mean_mag[has] = (cum_mag[hi + 1] - cum_mag[lo])[has] / count[has]
        idx = np.flatnonzero(ok)[has]
        a_sum[idx] += weight * mean_mag[has]
        a_w[idx] += weight
    with np.errstate(invalid="ignore", divide="ignore"):
        amplitude = np.where(a_w > 0, a_sum / a_w, np.nan)
    times = 0.5 * (c[:-1] + c[1:])
    return GzcResult(times, f_sum / f_w, _fill_nan(amplitude))


def _fill_nan(a: FloatArray) -> FloatArray:
    """Replace NaNs (no extremum in any span) by the nearest defined value."""
    bad = np.isnan(a)
    if not bad.any() or bad.all():
        return a
    idx = np.arange(a.size)
    return np.interp(idx, idx[~bad], a[~bad])
