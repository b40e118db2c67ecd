"""The sifting's envelopes and extrema, without emd's per-call overhead.

On long windows emd's sift spends most of its time drawing the upper and
lower envelopes: an interpolating cubic spline through the extrema
(FITPACK's ``splrep`` with no smoothing, i.e. the not-a-knot spline),
evaluated by ``splev`` on every sample. Every DN needs several IMFs, each
of several sifting iterations, each of two envelopes, and a surrogate test
up to 19 more DNs. On the monitor's short decimated windows the extremum
search (SciPy's ``argrelextrema``, twice per envelope pair) costs as much.

:func:`not_a_knot_envelope` computes the same spline (it is unique: it
differs from FITPACK's by rounding, about 1e-14 of the envelope) from one
tridiagonal solve for the knot slopes and evaluates it in Hermite form on the
integer grid, several times faster; the extrema come from a compiled loop,
the very same samples. :func:`fast_sifting` puts both in place of emd's
while a sift runs; emd's other interpolation methods, its short cases (fewer
than four extrema) and its refined or thresholded extrema keep emd's own.
"""

from __future__ import annotations

import contextlib
from collections.abc import Iterator

import emd.sift
import numpy as np
from emd import _sift_core

from . import kernels
from .critical import FloatArray, hermite_on_grid

# emd's own, for what is not replaced
_EMD_INTERPOLATION = _sift_core._run_scipy_interp
_EMD_FIND_EXTREMA = _sift_core._find_extrema
_EMD_PADDING = _sift_core._pad_extrema_rilling


def knot_slopes(x: FloatArray, y: FloatArray) -> FloatArray:
    """The not-a-knot cubic spline's first derivative at each of (at least four) knots.

    One tridiagonal solve (LAPACK's ``gtsv``, compiled: the call overhead of
    SciPy's solvers cost more than the solve at these sizes).
    """
    slopes, info = kernels.not_a_knot_slopes(np.ascontiguousarray(x, dtype=float), np.ascontiguousarray(y, dtype=float))
    if info != 0:
        raise ValueError(f"the envelope's spline system is singular (zero pivot in row {info})")
    return slopes


def not_a_knot_envelope(locs: FloatArray, peaks: FloatArray, lenx: int, trim: bool = True) -> FloatArray:
    """emd's ``splrep`` envelope: the spline through (locs, peaks) on ``arange(locs[0], locs[-1])``.

    With ``trim`` only the window's own samples (0 <= t < lenx) are kept, as
    emd does, and a spline that does not cover them is the same error.
    """
    x, y = np.asarray(locs, dtype=float), np.asarray(peaks, dtype=float)
    env = hermite_on_grid(x, y, knot_slopes(x, y), x[0], int(np.ceil(x[-1] - x[0])))
    if not trim:
        return env
    grid = x[0] + np.arange(env.size)
    env = env[(grid >= 0) & (grid < lenx)]
    if env.shape[0] != lenx:
        raise ValueError(f"Envelope length does not match input data {env.shape[0]} {lenx}")
    return env


def _interpolate(locs, pks, lenx, interp_method="splrep", trim=True):  # emd's signature
    if interp_method != "splrep" or len(locs) < 4 or np.ndim(pks) != 1:
        return _EMD_INTERPOLATION(locs, pks, lenx, interp_method=interp_method, trim=trim)
    return not_a_knot_envelope(locs, pks, lenx, trim)


def _find_extrema(X, peak_prom_thresh=None, parabolic_extrema=False):  # emd's signature
    column = np.shape(X)[1:] == (1,)  # emd's residual: the maxima along it, their rows
    if peak_prom_thresh is not None or parabolic_extrema or not (np.ndim(X) == 1 or column):
        return _EMD_FIND_EXTREMA(X, peak_prom_thresh, parabolic_extrema)
    locs = kernels.strict_maxima(np.ascontiguousarray(X[:, 0] if column else X, dtype=float))
    if locs.size == 0:
        return np.array([]), np.array([])  # as emd: float arrays
    return locs, X[locs]


def _pad_extrema_rilling(indmin, indmax, X, pad_width):  # emd's signature
    arrays = (np.asarray(indmin), np.asarray(indmax), np.asarray(X))
    if [a.dtype for a in arrays] != [np.int64, np.int64, np.float64] or min(a.size for a in arrays[:2]) < 1:
        return _EMD_PADDING(indmin, indmax, X, pad_width)
    done, *padded = kernels.rilling_padding(*(np.ascontiguousarray(a) for a in arrays), int(pad_width))
    return tuple(padded) if done else _EMD_PADDING(indmin, indmax, X, pad_width)


#: emd's functions replaced while sifting: (module, name, replacement); emd's sift module imports
#: _find_extrema by name, so it is replaced there too.
_REPLACED = ((_sift_core, "_run_scipy_interp", _interpolate), (_sift_core, "_find_extrema", _find_extrema),
             (emd.sift, "_find_extrema", _find_extrema), (_sift_core, "_pad_extrema_rilling", _pad_extrema_rilling))


@contextlib.contextmanager
def fast_sifting() -> Iterator[None]:
    """While inside, emd's sifts find and mirror extrema with compiled loops and draw :func:`not_a_knot_envelope`."""
    originals = [getattr(module, name) for module, name, _ in _REPLACED]
    for module, name, replacement in _REPLACED:
        setattr(module, name, replacement)
    try:
        yield
    finally:
        for (module, name, _), original in zip(_REPLACED, originals, strict=True):
            setattr(module, name, original)
