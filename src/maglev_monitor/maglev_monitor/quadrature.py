"""Instantaneous frequency and amplitude of an IMF by direct quadrature.

Following Huang et al. (2009, "On instantaneous frequency"), the IMF is first
amplitude-normalised: divided by a monotone cubic (PCHIP) envelope through
its absolute extrema, repeatedly, until every extremum sits at +-1.  The normalised IMF is
then a pure frequency-modulated carrier cos(phase), so its quadrature is
sqrt(1 - x_n^2) with the sign of the phase quadrant, and the phase follows
from atan2 without any Hilbert transform.  This matters for the degree of
nonlinearity: intra-wave frequency modulation violates Bedrosian's condition,
and the Hilbert transform then reads roughly half the true modulation.

The envelope must pass through parabolic-interpolated peaks (see
``critical``); with raw sample peaks a pure cosine already shows a few per
cent of spurious modulation.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from . import kernels
from .critical import Extrema, FloatArray, hermite_on_grid

#: Minimum number of proper extrema needed to fit an envelope spline.
MIN_ENVELOPE_EXTREMA = kernels.MIN_ENVELOPE_EXTREMA


class QuadratureError(ValueError):
    """The IMF cannot be normalised (too few extrema to bound it)."""


@dataclass(frozen=True)
class Quadrature:
    """Direct-quadrature result on the IMF's sample grid."""

    phase: FloatArray  #: unwrapped phase, rad
    frequency: FloatArray  #: instantaneous frequency, Hz
    amplitude: FloatArray  #: instantaneous amplitude (product of envelopes)
    iterations: int  #: normalisation passes used


KNOTS_PROBLEM = "envelope knots must be at least 3 and strictly increasing"


def pchip(t: FloatArray, v: FloatArray, samples: int) -> FloatArray:
    """SciPy's ``PchipInterpolator(t, v)(np.arange(samples))`` (to rounding), without its per-call overhead.

    The monotone envelope :func:`normalise` draws (inside its compiled loop,
    from the same kernels), on its own: what tests hold to SciPy's. Slopes
    are Fritsch-Butland's weighted harmonic means, zero where the data turn.
    """
    t, v = np.ascontiguousarray(t, dtype=float), np.ascontiguousarray(v, dtype=float)
    if not kernels.knots_increasing(t):
        raise QuadratureError(KNOTS_PROBLEM)
    return hermite_on_grid(t, v, kernels.pchip_slopes(t, v), 0.0, samples)


def normalise(
    imf: FloatArray, max_iter: int = 10, tol: float = 1e-6
) -> tuple[FloatArray, FloatArray, int, Extrema]:
    """Iteratively divide by the extremum envelope until extrema are at +-1.

    Each pass divides by a monotone cubic (PCHIP) interpolant through the
    |proper extrema|, two of them mirrored past each end.  Between two
    extrema the envelope stays between their heights.  A natural cubic
    spline does not: next to a transient, where large extrema give way to
    tiny ones, it overshoots by orders of magnitude, the amplitude (product
    of the envelopes) follows, and one such stretch made a component DN read
    50-700 instead of below 1.  On steady and modulated waves both read the
    oracles alike.  Where the envelope still undershoots |x| it is raised to
    it (and to 1e-3 of the highest extremum), so that it really envelops and
    no pass divides by a near-zero value.

    Returns the normalised IMF (clipped to [-1, 1]), the amplitude (product of
    all envelopes), the number of passes and the final refined extrema.
    """
    x_n, amplitude, passes, times, values, is_max, error, count = kernels.normalise(
        np.ascontiguousarray(imf, dtype=float), int(max_iter), float(tol))
    if error == kernels.TOO_FEW_EXTREMA:
        raise QuadratureError(f"{count} extrema, need {MIN_ENVELOPE_EXTREMA}")
    if error == kernels.KNOTS_NOT_INCREASING:
        raise QuadratureError(KNOTS_PROBLEM)
    return x_n, amplitude, passes, Extrema(times, values, is_max)


def _quadrant_sign(ext: Extrema, n: int) -> FloatArray:
    """+1 after a maximum (phase in (0, pi)), -1 after a minimum.

    Taking the sign from the refined extremum times rather than from a
    numerical slope avoids sign flips at samples right next to a peak, where
    the slope is almost zero.
    """
    k = np.searchsorted(ext.times, np.arange(n, dtype=float), side="right") - 1
    after_max = np.where(k >= 0, ext.is_max[np.maximum(k, 0)], ~ext.is_max[0])
    return np.where(after_max, 1.0, -1.0)


def direct_quadrature(
    imf: FloatArray, fs: float, max_iter: int = 10, tol: float = 1e-6
) -> Quadrature:
    """Instantaneous phase, frequency (Hz) and amplitude of an IMF.

    The IMF's mean is deliberately kept: removing it would shift the zero
    level the normalisation relies on.
    """
    x_n, amplitude, passes, ext = normalise(imf, max_iter, tol)
    s = _quadrant_sign(ext, x_n.size)
    phase = np.unwrap(np.arctan2(s * np.sqrt(1.0 - x_n * x_n), x_n))
    frequency = derivative(phase) * fs / (2.0 * np.pi)
    return Quadrature(phase, frequency, amplitude, passes)


def derivative(y: FloatArray) -> FloatArray:
    """Per-sample derivative with a sixth-order central stencil.

    Intra-wave modulation puts the frequency deviation at twice the carrier
    frequency, where the plain central difference already attenuates by
    sinc(2 w h) (2 % at 20 samples per period, 10 % at 10).  The seven-point
    stencil keeps the loss near 0.1 % at 16 samples per period, so channels
    can be decimated close to their band.  The three samples at each end
    fall back to numpy's gradient (they are trimmed before averaging).
    """
    d = np.gradient(y)
    if y.size >= 7:
        d[3:-3] = (45.0 * (y[4:-2] - y[2:-4]) - 9.0 * (y[5:-1] - y[1:-5])
                   + (y[6:] - y[:-6])) / 60.0
    return d
