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

from .critical import Extrema, FloatArray, hermite_on_grid, refined_extrema

#: Minimum number of proper extrema needed to fit an envelope spline.
MIN_ENVELOPE_EXTREMA = 4


class QuadratureError(ValueError):
    """The IMF cannot be normalised (too few extrema to bound it)."""


@dataclass(frozen=True)
class Quadrature:
    """Direct-quadrature result on the IMF's sample grid."""

    phase: FloatArray  #: unwrapped phase, rad
    frequency: FloatArray  #: instantaneous frequency, Hz
    amplitude: FloatArray  #: instantaneous amplitude (product of envelopes)
    iterations: int  #: normalisation passes used


def _end_slope(h0: float, h1: float, m0: float, m1: float) -> float:
    """SciPy's one-sided three-point end slope, kept shape-preserving."""
    slope = ((2 * h0 + h1) * m0 - h0 * m1) / (h0 + h1)
    if slope * m0 <= 0:
        return 0.0
    if m0 * m1 < 0 and abs(slope) > 3 * abs(m0):
        return 3 * m0
    return slope


def pchip(t: FloatArray, v: FloatArray, samples: int) -> FloatArray:
    """SciPy's ``PchipInterpolator(t, v)(np.arange(samples))`` (to rounding), without its per-call overhead.

    The envelope is fitted up to ten times per IMF and window; SciPy's input
    checks and piecewise-polynomial set-up cost more than the arithmetic at
    these sizes (a few hundred knots). Slopes are Fritsch-Butland's weighted
    harmonic means, zero where the data turn.
    """
    h = np.diff(t)
    if t.size < 3 or np.any(h <= 0):
        raise QuadratureError("envelope knots must be at least 3 and strictly increasing")
    delta = np.diff(v) / h
    d = np.empty(t.size)
    w1, w2 = 2 * h[1:] + h[:-1], h[1:] + 2 * h[:-1]
    turning = (np.sign(delta[1:]) != np.sign(delta[:-1])) | (delta[1:] == 0)
    with np.errstate(divide="ignore", invalid="ignore"):
        d[1:-1] = np.where(turning, 0.0, (w1 + w2) / (w1 / delta[:-1] + w2 / delta[1:]))
    d[0] = _end_slope(float(h[0]), float(h[1]), float(delta[0]), float(delta[1]))
    d[-1] = _end_slope(float(h[-1]), float(h[-2]), float(delta[-1]), float(delta[-2]))
    return hermite_on_grid(t, v, d, 0.0, samples)


def _envelope(ext: Extrema, x: FloatArray) -> FloatArray:
    """Monotone cubic (PCHIP) interpolant through |extrema|, mirrored about the end extrema.

    Between two extrema the envelope stays between their heights.  A natural
    cubic spline does not: next to a transient, where large extrema give way
    to tiny ones, it overshoots by orders of magnitude, the amplitude (product
    of the envelopes) follows, and one such stretch made a component DN read
    50-700 instead of below 1.  On steady and modulated waves both read the
    oracles alike.  Mirroring two extrema past each end keeps the ends tame.
    Where the envelope still undershoots |x| it is raised to it, so that it
    really envelops and no pass divides by a near-zero value.
    """
    t, v = ext.times, np.abs(ext.values)
    t_all = np.concatenate([2 * t[0] - t[2:0:-1], t, 2 * t[-1] - t[-2:-4:-1]])
    v_all = np.concatenate([v[2:0:-1], v, v[-2:-4:-1]])
    env = pchip(t_all, v_all, x.size)
    floor = 1e-3 * float(v.max())
    return np.maximum(env, np.maximum(np.abs(x), floor))


def normalise(
    imf: FloatArray, max_iter: int = 10, tol: float = 1e-6
) -> tuple[FloatArray, FloatArray, int, Extrema]:
    """Iteratively divide by the extremum envelope until extrema are at +-1.

    Returns the normalised IMF (clipped to [-1, 1]), the amplitude (product of
    all envelopes), the number of passes and the final refined extrema.
    """
    x = np.asarray(imf, dtype=float)
    amplitude = np.ones_like(x)
    ext = refined_extrema(x).proper()
    passes = 0
    while passes < max_iter:
        if ext.count < MIN_ENVELOPE_EXTREMA:
            raise QuadratureError(f"{ext.count} extrema, need {MIN_ENVELOPE_EXTREMA}")
        if np.max(np.abs(np.abs(ext.values) - 1.0)) <= tol:
            break
        env = _envelope(ext, x)
        x = x / env
        amplitude = amplitude * env
        passes += 1
        ext = refined_extrema(x).proper()
    return np.clip(x, -1.0, 1.0), amplitude, passes, ext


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
