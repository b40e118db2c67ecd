"""Degree of Nonlinearity (DN) of one signal window.

Huang's degree of nonlinearity measures how far the instantaneous frequency
of each intrinsic mode departs from its local mean frequency within one wave
(intra-wave modulation, the signature of a nonlinear oscillator), weighted by
the relative instantaneous amplitude:

    DN_j = sqrt(mean(((IF_j - f_z,j) / f_z,j * IA_j / A_z,j)^2))

IF and IA come from direct quadrature, f_z and A_z from the generalized
zero-crossing method.  The signal's DN combines the modes by energy share,
DN = sqrt(sum_j w_j DN_j^2), over the IMFs holding at least a configured
share of the energy (the EMD residual is a trend, not a mode, and is left
out).  A linear system driven harmonically gives DN near 0; for
cos(w t + e sin 2 w t) the exact value is sqrt(2) e.

Degenerate windows never raise: the result is marked invalid with a reason so
that a monitor reports the condition instead of a spurious alarm.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass, field

import emd
import numpy as np
from numpy.typing import ArrayLike

from .critical import FloatArray, refined_extrema
from .gzc import GzcError, generalized_zero_crossing
from .quadrature import QuadratureError, direct_quadrature


@dataclass(frozen=True)
class DnParams:
    """Numerical settings of the DN estimator (loaded from configuration)."""

    energy_share_min: float = 0.01  #: IMFs below this energy share are ignored
    trim_periods: float = 1.0  #: dominant periods dropped at each window end
    trim_min_s: float = 0.0  #: at least this many seconds dropped at each end
    min_samples: int = 64  #: shorter windows are invalid
    min_extrema: int = 8  #: a window with fewer extrema is invalid
    min_kept_samples: int = 16  #: an IMF with fewer samples after trimming is skipped
    max_imfs: int = 8  #: upper bound on sifted IMFs (keeps cost bounded)
    normalise_max_iter: int = 10  #: direct-quadrature normalisation passes
    normalise_tol: float = 1e-6  #: extrema within this of +-1 end normalisation
    flat_rtol: float = 1e-9  #: std below this times max|x| counts as flat


@dataclass(frozen=True)
class ImfDn:
    """DN of one IMF and its share of the signal."""

    index: int
    dn: float
    energy_share: float
    weight: float  #: weight in the signal DN (renormalised energy share)
    mean_frequency: float  #: Hz, median of the local mean frequency
    trim_samples: int  #: samples dropped at each end


@dataclass(frozen=True)
class DnResult:
    """DN of one window: a value, or invalid with the reason."""

    value: float
    valid: bool
    reason: str = ""
    imfs: tuple[ImfDn, ...] = field(default_factory=tuple)

    @classmethod
    def invalid(cls, reason: str) -> DnResult:
        return cls(float("nan"), False, reason)


def dn_stage(
    frequency: FloatArray,
    amplitude: FloatArray,
    mean_frequency: FloatArray,
    mean_amplitude: FloatArray,
) -> float:
    """DN of one mode from its instantaneous and local mean quantities.

    Inputs are already trimmed.  For constant amplitude this is the RMS
    relative frequency deviation.
    """
    dev = (frequency - mean_frequency) / mean_frequency
    dev = dev * (amplitude / mean_amplitude)
    return float(np.sqrt(np.mean(dev * dev)))


def _check_window(x: FloatArray, params: DnParams) -> str:
    """Reason the window cannot be analysed, or '' if it can."""
    if x.size < params.min_samples:
        return f"too short: {x.size} samples < {params.min_samples}"
    if not np.all(np.isfinite(x)):
        return f"non-finite samples: {int(np.sum(~np.isfinite(x)))} NaN/inf"
    scale = float(np.max(np.abs(x)))
    if scale == 0.0:
        return "flat: all samples zero"
    if float(np.std(x)) <= params.flat_rtol * scale:
        return "flat: constant signal"
    n_ext = refined_extrema(x - x.mean()).count
    if n_ext < params.min_extrema:
        return f"too few extrema: {n_ext} < {params.min_extrema}"
    return ""


def sift(x: FloatArray, max_imfs: int) -> FloatArray:
    """IMFs of x as columns, residual excluded (emd.sift.sift, quietly)."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        imfs = emd.sift.sift(x, max_imfs=max_imfs, verbose="CRITICAL")
    return imfs[:, :-1] if imfs.shape[1] > 1 else imfs


def imf_dn(imf: FloatArray, fs: float, params: DnParams) -> tuple[float, float, int]:
    """(DN, median local mean frequency in Hz, trim samples) of one IMF.

    Raises QuadratureError/GzcError/ValueError when the IMF cannot be analysed.
    """
    q = direct_quadrature(imf, fs, params.normalise_max_iter, params.normalise_tol)
    f_z, a_z = generalized_zero_crossing(imf).on_grid(imf.size, fs)
    f_dom = float(np.median(f_z))
    if not f_dom > 0.0:
        raise ValueError("no positive mean frequency")
    trim = int(np.ceil(max(params.trim_periods / f_dom, params.trim_min_s) * fs))
    keep = slice(trim, imf.size - trim)
    if imf.size - 2 * trim < params.min_kept_samples:
        raise ValueError(f"period {1 / f_dom:.3g} s too long for the window")
    value = dn_stage(q.frequency[keep], q.amplitude[keep], f_z[keep], a_z[keep])
    return value, f_dom, trim


def signal_dn(x: ArrayLike, fs: float, params: DnParams | None = None) -> DnResult:
    """DN of a signal window sampled at fs: EMD, direct quadrature, GZC."""
    params = params or DnParams()
    x = np.asarray(x, dtype=float).ravel()
    reason = _check_window(x, params)
    if reason:
        return DnResult.invalid(reason)
    try:
        imfs = sift(x - x.mean(), params.max_imfs)
    except Exception as exc:  # noqa: BLE001 -- emd raises assorted types; DN must not
        return DnResult.invalid(f"EMD failed: {type(exc).__name__}: {exc}")
    energy = np.sum(imfs * imfs, axis=0)
    share = energy / energy.sum()
    parts: list[tuple[int, float, float, float, int]] = []
    skipped: list[str] = []
    for j in np.flatnonzero(share >= params.energy_share_min):
        try:
            value, f_dom, trim = imf_dn(imfs[:, j], fs, params)
        except (QuadratureError, GzcError, ValueError) as exc:
            skipped.append(f"IMF {j}: {exc}")
            continue
        parts.append((int(j), value, float(share[j]), f_dom, trim))
    if not parts:
        return DnResult.invalid("no analysable IMF: " + "; ".join(skipped))
    kept_energy = sum(p[2] for p in parts)
    imf_results = tuple(
        ImfDn(j, v, s, s / kept_energy, f, t) for j, v, s, f, t in parts
    )
    total = float(np.sqrt(sum(r.weight * r.dn**2 for r in imf_results)))
    return DnResult(total, True, "; ".join(skipped), imf_results)
