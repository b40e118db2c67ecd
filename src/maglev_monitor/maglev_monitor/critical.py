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

from . import kernels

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
        return Extrema(*kernels.proper(self.times, self.values, self.is_max))


def refined_extrema(x: FloatArray) -> Extrema:
    """Local extrema (first sample of a plateau) with time and height refined by parabolic interpolation."""
    return Extrema(*kernels.refined_extrema(np.ascontiguousarray(x, dtype=float)))


def zero_crossings(x: FloatArray) -> FloatArray:
    """Zero-crossing times by linear interpolation between straddling samples."""
    return kernels.zero_crossings(np.ascontiguousarray(x, dtype=float))


def hermite_on_grid(t: FloatArray, v: FloatArray, slopes: FloatArray, first: float, count: int) -> FloatArray:
    """The piecewise cubic with knot values ``v`` and slopes at knots ``t``, at ``first + k``, k < count.

    Grid points before the first knot or past the last follow the end
    segments. The grid is regular, so each segment's points form a run
    evaluated with that segment's coefficients (compiled: the envelopes are
    drawn hundreds of times per update).
    """
    return kernels.hermite_on_grid(np.ascontiguousarray(t, dtype=float), np.ascontiguousarray(v, dtype=float),
                                   np.ascontiguousarray(slopes, dtype=float), float(first), int(count))
