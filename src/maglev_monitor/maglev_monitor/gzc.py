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

from . import kernels
from .critical import FloatArray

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
    edges: FloatArray  #: the critical points bounding the quarters (one more than quarters)

    def on_grid(self, n: int, fs: float) -> tuple[FloatArray, FloatArray]:
        """Frequency (Hz) and amplitude on samples 0..n-1: each quarter's value over its quarter.

        The method attributes a mean to the interval between two critical
        points, so a sample takes the value of the quarter it lies in (the
        first and last quarter's beyond them; those edge samples are trimmed
        before averaging).  Interpolating linearly between quarter mid-times
        instead smooths the means and reads an asymmetric (Stokes-type) wave
        low: cos(w t + e sin w t) at e = 0.5 gave 0.239 where the definition
        gives 0.252 (the Duffing-type oracle, whose quarters are all equal,
        is the same either way).
        """
        quarter = np.searchsorted(self.edges, np.arange(n, dtype=float), side="right") - 1
        quarter = np.clip(quarter, 0, self.frequency.size - 1)
        return self.frequency[quarter] * fs, self.amplitude[quarter]


def generalized_zero_crossing(x: FloatArray) -> GzcResult:
    """Local mean frequency and amplitude of an IMF, one value per quarter wave."""
    c, heights = kernels.critical_points(np.ascontiguousarray(x, dtype=float))
    if c.size < MIN_CRITICAL_POINTS:
        raise GzcError(f"{c.size} critical points, need {MIN_CRITICAL_POINTS}")
    frequency, amplitude = kernels.quarter_wave_means(c, heights, _SPANS)
    return GzcResult(0.5 * (c[:-1] + c[1:]), frequency, _fill_nan(amplitude), np.asarray(c, dtype=float))


def _fill_nan(a: FloatArray) -> FloatArray:
    """Replace NaNs (no extremum in any span) by the nearest defined value."""
    bad = np.isnan(a)
    if not bad.any() or bad.all():
        return a
    idx = np.arange(a.size)
    return np.interp(idx, idx[~bad], a[~bad])
