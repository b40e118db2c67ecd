"""Critical points of a sampled oscillation: refined extrema and zero crossings.

Both the direct-quadrature and the generalized zero-crossing stages depend on
where an oscillation peaks and crosses zero.  Raw sample positions are too
coarse: near an extremum the arccos in direct quadrature is ill-conditioned,
so a peak height that is low by a fraction of a per cent already shows up as
a spurious frequency modulation.  Extrema are therefore refined by fitting a
parabola through the three samples around each peak, and zero crossings by
linear interpolation (the curvature of an oscillation vanishes at its zero
crossings, so a straight line is accurate there).

All times are in samples (fractional sample index); callers scale by the
sample rate.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

FloatArray = NDArray[np.float64]


@dataclass(frozen=True)
class Extrema:
    """Refined local extrema of a signal (times in samples)."""

    times: FloatArray
    values: FloatArray
    is_max: NDArray[np.bool_]

    @property
    def count(self) -> int:
        return int(self.times.size)

    def proper(self) -> Extrema:
        """Keep maxima above zero and minima below zero.

        Only these bound an oscillation about zero; a 'riding' maximum below
        zero is a local minimum of |x| and must not pull the envelope down.
        """
        keep = np.where(self.is_max, self.values > 0.0, self.values < 0.0)
        return Extrema(self.times[keep], self.values[keep], self.is_max[keep])


def _extremum_indices(x: FloatArray) -> tuple[NDArray[np.intp], NDArray[np.bool_]]:
    """Interior sample indices of local maxima/minima (first sample of a plateau)."""
    d = np.diff(x)
    left, right = d[:-1], d[1:]
    is_max = (left > 0.0) & (right <= 0.0)
    is_min = (left < 0.0) & (right >= 0.0)
    idx = np.flatnonzero(is_max | is_min) + 1
    return idx, is_max[idx - 1]


def refined_extrema(x: FloatArray) -> Extrema:
    """Local extrema with time and height refined by parabolic interpolation."""
    idx, is_max = _extremum_indices(x)
    y0, y1, y2 = x[idx - 1], x[idx], x[idx + 1]
    curvature = y0 - 2.0 * y1 + y2
    with np.errstate(divide="ignore", invalid="ignore"):
        delta = np.where(curvature != 0.0, 0.5 * (y0 - y2) / curvature, 0.0)
    delta = np.clip(delta, -0.5, 0.5)
    values = y1 - 0.25 * (y0 - y2) * delta
    return Extrema(idx + delta, values, is_max)


def zero_crossings(x: FloatArray) -> FloatArray:
    """Zero-crossing times by linear interpolation between straddling samples."""
    neg = x < 0.0
    i = np.flatnonzero(neg[:-1] != neg[1:])
    a, b = x[i], x[i + 1]
    return i + a / (a - b)


def hermite_on_grid(t: FloatArray, v: FloatArray, slopes: FloatArray, first: float, count: int) -> FloatArray:
    """The piecewise cubic with knot values ``v`` and slopes at knots ``t``, at ``first + k``, k < count.

    Grid points before the first knot or past the last follow the end
    segments. The grid is regular, so each segment's points form a run:
    coefficients are computed per segment and repeated instead of looking a
    segment up for every point, which is what makes the envelopes cheap.
    """
    h = np.diff(t)
    chord = np.diff(v) / h
    s0, s1 = slopes[:-1], slopes[1:]
    c2 = (3.0 * chord - 2.0 * s0 - s1) / h
    c3 = (s0 + s1 - 2.0 * chord) / (h * h)
    starts = np.clip(np.ceil(t - first), 0, count).astype(np.int64)  # first grid index at or after each knot
    starts[0], starts[-1] = 0, count
    runs = np.diff(starts)
    u = np.arange(count, dtype=float) + first - np.repeat(t[:-1], runs)
    return ((np.repeat(c3, runs) * u + np.repeat(c2, runs)) * u + np.repeat(s0, runs)) * u + np.repeat(v[:-1], runs)

