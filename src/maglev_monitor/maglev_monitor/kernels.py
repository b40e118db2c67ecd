"""Compiled inner loops of the DN: extrema, zero crossings, the envelopes' cubics, normalisation, GZC.

A DN of a monitor window (about 1600 samples) runs these some hundred times:
the normalisation alone fits up to ten envelopes per IMF, and every sifting
iteration finds, mirrors and interpolates the extrema twice.  As NumPy
expressions each step is a dozen array operations on a few hundred elements,
so the time went into per-call overhead, not arithmetic (a profile of the
slowest real-time update put 35 % of it in the normalisation).  Compiled,
one normalisation is a few loops over the samples.

The arithmetic is that of the NumPy (and LAPACK) code it replaces,
operation for operation, so results agree to rounding.  Functions return
error codes instead of raising: the callers in :mod:`critical`,
:mod:`quadrature`, :mod:`gzc` and :mod:`envelope` turn them into the
exceptions users see, or hand the case back to emd's own code.
"""

from __future__ import annotations

import math

import numba
import numpy as np

_jit = numba.njit(cache=True, nogil=True)

#: error codes of :func:`normalise`
NORMALISED, TOO_FEW_EXTREMA, KNOTS_NOT_INCREASING = 0, 1, 2
MIN_ENVELOPE_EXTREMA = 4  #: proper extrema needed to fit an envelope


@_jit
def refined_extrema(x):
    """Interior local extrema (first sample of a plateau), time and height refined by a parabola.

    Returns ``(times, values, is_max)``; times in samples.
    """
    n = x.size
    times = np.empty(max(n - 2, 0))
    values = np.empty(max(n - 2, 0))
    is_max = np.empty(max(n - 2, 0), dtype=np.bool_)
    count = 0
    for i in range(1, n - 1):
        left, right = x[i] - x[i - 1], x[i + 1] - x[i]
        maximum = left > 0.0 and right <= 0.0
        if not (maximum or (left < 0.0 and right >= 0.0)):
            continue
        y0, y1, y2 = x[i - 1], x[i], x[i + 1]
        curvature = y0 - 2.0 * y1 + y2
        delta = 0.5 * (y0 - y2) / curvature if curvature != 0.0 else 0.0
        if delta < -0.5:
            delta = -0.5
        elif delta > 0.5:
            delta = 0.5
        times[count] = i + delta
        values[count] = y1 - 0.25 * (y0 - y2) * delta
        is_max[count] = maximum
        count += 1
    return times[:count], values[:count], is_max[:count]


@_jit
def proper(times, values, is_max):
    """The maxima above zero and minima below zero: only these bound an oscillation about zero."""
    keep = np.empty(times.size, dtype=np.bool_)
    for k in range(times.size):
        keep[k] = values[k] > 0.0 if is_max[k] else values[k] < 0.0
    return times[keep], values[keep], is_max[keep]


@_jit
def hermite_on_grid(t, v, slopes, first, count):
    """The piecewise cubic with values ``v`` and ``slopes`` at knots ``t``, at ``first + j`` for j < count.

    Points before the first knot or past the last follow the end segments.
    """
    out = np.empty(count)
    segments = t.size - 1
    start = 0
    for k in range(segments):
        if k == segments - 1:
            stop = count
        else:
            stop = min(max(math.ceil(t[k + 1] - first), 0), count)
        h = t[k + 1] - t[k]
        chord = (v[k + 1] - v[k]) / h
        s0, s1 = slopes[k], slopes[k + 1]
        c2 = (3.0 * chord - 2.0 * s0 - s1) / h
        c3 = (s0 + s1 - 2.0 * chord) / (h * h)
        for j in range(start, stop):
            u = (j + first) - t[k]
            out[j] = ((c3 * u + c2) * u + s0) * u + v[k]
        start = max(start, stop)
    return out


@_jit
def _end_slope(h0, h1, m0, m1):
    """SciPy's one-sided three-point end slope of PCHIP, kept shape-preserving."""
    slope = ((2 * h0 + h1) * m0 - h0 * m1) / (h0 + h1)
    if slope * m0 <= 0:
        return 0.0
    if m0 * m1 < 0 and abs(slope) > 3 * abs(m0):
        return 3 * m0
    return slope


@_jit
def knots_increasing(t):
    """Whether ``t`` has at least 3 knots, strictly increasing (what PCHIP needs)."""
    if t.size < 3:
        return False
    for k in range(t.size - 1):
        if not t[k + 1] - t[k] > 0.0:
            return False
    return True


@_jit
def pchip_slopes(t, v):
    """Fritsch-Butland slopes of SciPy's PCHIP: weighted harmonic means, zero where the data turn."""
    m = t.size
    h = t[1:] - t[:-1]
    delta = (v[1:] - v[:-1]) / h
    d = np.empty(m)
    for k in range(m - 2):
        if np.sign(delta[k + 1]) != np.sign(delta[k]) or delta[k + 1] == 0:
            d[k + 1] = 0.0
        else:
            w1, w2 = 2 * h[k + 1] + h[k], h[k + 1] + 2 * h[k]
            d[k + 1] = (w1 + w2) / (w1 / delta[k] + w2 / delta[k + 1])
    d[0] = _end_slope(h[0], h[1], delta[0], delta[1])
    d[m - 1] = _end_slope(h[m - 2], h[m - 3], delta[m - 2], delta[m - 3])
    return d


@_jit
def _mirrored(times, heights):
    """Knots with two extrema mirrored past each end (keeps the envelope's ends tame)."""
    n = times.size
    t = np.empty(n + 4)
    v = np.empty(n + 4)
    t[2:n + 2], v[2:n + 2] = times, heights
    for k in (1, 2):
        t[2 - k], v[2 - k] = 2 * times[0] - times[k], heights[k]
        t[n + 1 + k], v[n + 1 + k] = 2 * times[n - 1] - times[n - 1 - k], heights[n - 1 - k]
    return t, v


@_jit
def normalise(imf, max_iter, tol):
    """Divide by the PCHIP envelope of |proper extrema| until they sit at +-1 (see :mod:`quadrature`).

    Returns ``(x clipped to [-1, 1], amplitude, passes, times, values, is_max, error, extrema)``:
    the final proper extrema, and an error code with the extrema count it was found at.
    """
    x = imf.copy()
    amplitude = np.ones(x.size)
    times, values, is_max = proper(*refined_extrema(x))
    passes = 0
    while passes < max_iter:
        if times.size < MIN_ENVELOPE_EXTREMA:
            return x, amplitude, passes, times, values, is_max, TOO_FEW_EXTREMA, times.size
        heights = np.abs(values)
        if np.max(np.abs(heights - 1.0)) <= tol:
            break
        t, v = _mirrored(times, heights)
        if not knots_increasing(t):
            return x, amplitude, passes, times, values, is_max, KNOTS_NOT_INCREASING, times.size
        envelope = hermite_on_grid(t, v, pchip_slopes(t, v), 0.0, x.size)
        floor = 1e-3 * np.max(heights)
        for j in range(x.size):
            e = max(envelope[j], max(abs(x[j]), floor))
            x[j] = x[j] / e
            amplitude[j] = amplitude[j] * e
        passes += 1
        times, values, is_max = proper(*refined_extrema(x))
    return np.minimum(np.maximum(x, -1.0), 1.0), amplitude, passes, times, values, is_max, NORMALISED, times.size


@_jit
def zero_crossings(x):
    """Zero-crossing times (in samples) by linear interpolation between the straddling samples."""
    out = np.empty(max(x.size - 1, 0))
    count = 0
    for i in range(x.size - 1):
        if (x[i] < 0.0) != (x[i + 1] < 0.0):
            a, b = x[i], x[i + 1]
            out[count] = i + a / (a - b)
            count += 1
    return out[:count]


@_jit
def critical_points(x):
    """Refined extrema and zero crossings in time order, with |height| (NaN for a crossing).

    The two sequences are each in time order; merged extremum first on a tie.  Of points closer
    than 1e-9 samples to the point before them (a sample exactly at zero next to a plateau) only the
    first is kept, so that no span has zero length.
    """
    extremum_times, extremum_values, _ = refined_extrema(x)
    crossings = zero_crossings(x)
    total = extremum_times.size + crossings.size
    times, heights = np.empty(total), np.empty(total)
    i = j = kept = 0
    previous = 0.0
    for k in range(total):
        if j >= crossings.size or (i < extremum_times.size and extremum_times[i] <= crossings[j]):
            t, height = extremum_times[i], abs(extremum_values[i])
            i += 1
        else:
            t, height = crossings[j], np.nan
            j += 1
        if k == 0 or t - previous > 1e-9:
            times[kept], heights[kept] = t, height
            kept += 1
        previous = t
    return times[:kept], heights[:kept]


@_jit
def quarter_wave_means(c, heights, spans):
    """Weighted mean frequency (cycles per sample) and amplitude of each quarter wave (see :mod:`gzc`).

    ``spans`` are (start offset, end offset, weight) of the spans containing a quarter, whose
    estimates are summed in that order; prefix sums give the mean |extremum| of any span.
    Amplitude is NaN where no span holds an extremum.
    """
    m = c.size
    height_sum = np.zeros(m + 1)
    extrema = np.zeros(m + 1, dtype=np.int64)
    for k in range(m):
        is_extremum = not np.isnan(heights[k])
        height_sum[k + 1] = height_sum[k] + (heights[k] if is_extremum else 0.0)
        extrema[k + 1] = extrema[k] + (1 if is_extremum else 0)
    frequency, amplitude = np.empty(m - 1), np.empty(m - 1)
    for q in range(m - 1):
        f_sum = f_weight = a_sum = a_weight = 0.0
        for start, end, weight in spans:
            lo, hi = q + start, q + end
            if lo < 0 or hi >= m:
                continue
            period = (c[hi] - c[lo]) * (4.0 / (end - start))
            f_sum += weight / period
            f_weight += weight
            count = extrema[hi + 1] - extrema[lo]
            if count > 0:
                a_sum += weight * ((height_sum[hi + 1] - height_sum[lo]) / count)
                a_weight += weight
        frequency[q] = f_sum / f_weight
        amplitude[q] = a_sum / a_weight if a_weight > 0 else np.nan
    return frequency, amplitude


@_jit
def strict_maxima(x):
    """Indices of the samples greater than both neighbours (SciPy's ``argrelextrema(x, np.greater)``)."""
    out = np.empty(max(x.size - 2, 0), dtype=np.int64)
    count = 0
    for i in range(1, x.size - 1):
        if x[i] > x[i - 1] and x[i] > x[i + 1]:
            out[count] = i
            count += 1
    return out[:count]


@_jit
def _reversed_with(first, extrema, last):
    """``extrema`` reversed, with ``first`` before and/or ``last`` after it (-1: none)."""
    head = np.full(1 if first >= 0 else 0, first, dtype=np.int64)
    tail = np.full(1 if last >= 0 else 0, last, dtype=np.int64)
    return np.concatenate((head, extrema[::-1].copy(), tail))


@_jit
def rilling_padding(indmin, indmax, x, pad_width):
    """emd's ``_pad_extrema_rilling``: extrema mirrored past each end, branch for branch.

    emd's slices are kept as they are, ``[-(pad_width - 2):]`` included (all
    extrema when ``pad_width`` is 2).  Returns ``(done, tmin, xmin, tmax, xmax)``;
    not done where emd would mirror a second time or fail, which its own code
    then does, with its own messages.
    """
    n = x.size
    nothing = np.empty(0, dtype=np.int64)
    empty = np.empty(0)
    if indmax[0] < indmin[0]:
        if x[0] > x[indmin[0]]:
            lmax, lmin, lsym = indmax[1:pad_width + 1][::-1].copy(), indmin[:pad_width][::-1].copy(), indmax[0]
        else:
            lmax, lmin, lsym = indmax[:pad_width][::-1].copy(), _reversed_with(-1, indmin[:pad_width - 1], 0), 0
    else:
        if x[0] > x[indmax[0]]:
            lmax, lmin, lsym = indmax[:pad_width][::-1].copy(), indmin[1:pad_width + 1][::-1].copy(), indmin[0]
        else:
            lmin, lmax, lsym = indmin[:pad_width][::-1].copy(), _reversed_with(-1, indmax[:pad_width - 1], 0), 0
    if indmax[-1] < indmin[-1]:
        if x[n - 1] < x[indmax[-1]]:
            rmax, rmin, rsym = indmax[-pad_width:][::-1].copy(), indmin[-pad_width - 1:-1][::-1].copy(), indmin[-1]
        else:
            rmax = _reversed_with(n - 1, indmax[-(pad_width - 2):], -1)
            rmin, rsym = indmin[-(pad_width - 1):][::-1].copy(), n - 1
    else:
        if x[n - 1] > x[indmin[-1]]:
            rmax, rmin, rsym = indmax[-pad_width - 1:-1][::-1].copy(), indmin[-pad_width:][::-1].copy(), indmax[-1]
        else:
            rmax = indmax[-(pad_width - 1):][::-1].copy()
            rmin, rsym = _reversed_with(n - 1, indmin[-(pad_width - 2):], -1), n - 1
    if lmin.size == 0 or lmax.size == 0 or rmin.size == 0 or rmax.size == 0:
        return False, nothing, empty, nothing, empty
    tlmin, tlmax, trmin, trmax = 2 * lsym - lmin, 2 * lsym - lmax, 2 * rsym - rmin, 2 * rsym - rmax
    if tlmin[0] >= 0 or tlmax[0] >= 0 or trmin[-1] <= n - 1 or trmax[-1] <= n - 1:
        return False, nothing, empty, nothing, empty
    tmin = np.concatenate((tlmin, indmin, trmin))
    tmax = np.concatenate((tlmax, indmax, trmax))
    xmin = np.concatenate((x[lmin], x[indmin], x[rmin]))
    xmax = np.concatenate((x[lmax], x[indmax], x[rmax]))
    return True, tmin, xmin, tmax, xmax


@_jit
def tridiagonal_solve(below, diagonal, above, rhs):
    """LAPACK's ``gtsv`` for one right-hand side (Gaussian elimination with partial pivoting), in place.

    Returns ``(solution, info)``; info > 0 is the 1-based row of a zero pivot, as LAPACK's.
    """
    n = diagonal.size
    for i in range(n - 1):
        if abs(diagonal[i]) >= abs(below[i]):
            if diagonal[i] == 0.0:
                return rhs, i + 1
            fact = below[i] / diagonal[i]
            diagonal[i + 1] -= fact * above[i]
            rhs[i + 1] -= fact * rhs[i]
            below[i] = 0.0
        else:  # interchange rows i and i + 1
            fact = diagonal[i] / below[i]
            diagonal[i] = below[i]
            temp = diagonal[i + 1]
            diagonal[i + 1] = above[i] - fact * temp
            if i < n - 2:
                below[i] = above[i + 1]
                above[i + 1] = -fact * below[i]
            above[i] = temp
            temp = rhs[i]
            rhs[i] = rhs[i + 1]
            rhs[i + 1] = temp - fact * rhs[i + 1]
    if diagonal[n - 1] == 0.0:
        return rhs, n
    rhs[n - 1] /= diagonal[n - 1]
    if n > 1:
        rhs[n - 2] = (rhs[n - 2] - above[n - 2] * rhs[n - 1]) / diagonal[n - 2]
    for i in range(n - 3, -1, -1):
        rhs[i] = (rhs[i] - above[i] * rhs[i + 1] - below[i] * rhs[i + 2]) / diagonal[i]
    return rhs, 0


@_jit
def not_a_knot_slopes(x, y):
    """The not-a-knot cubic spline's first derivative at each of (at least four) knots; and LAPACK's info.

    The third derivative is continuous at the second and the second-last knot.
    """
    n = x.size
    h = x[1:] - x[:-1]
    slope = (y[1:] - y[:-1]) / h
    below, diagonal, above, rhs = np.empty(n - 1), np.empty(n), np.empty(n - 1), np.empty(n)
    diagonal[1:-1] = 2.0 * (h[:-1] + h[1:])
    above[1:] = h[:-1]
    below[:-1] = h[1:]
    rhs[1:-1] = 3.0 * (h[1:] * slope[:-1] + h[:-1] * slope[1:])
    span = x[2] - x[0]
    diagonal[0], above[0] = h[1], span
    rhs[0] = ((h[0] + 2.0 * span) * h[1] * slope[0] + h[0] ** 2 * slope[1]) / span
    span = x[n - 1] - x[n - 3]
    diagonal[n - 1], below[n - 2] = h[n - 3], span
    rhs[n - 1] = (h[n - 2] ** 2 * slope[n - 3] + (2.0 * span + h[n - 2]) * h[n - 3] * slope[n - 2]) / span
    return tridiagonal_solve(below, diagonal, above, rhs)
