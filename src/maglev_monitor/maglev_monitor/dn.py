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

A DN reads the same in every process because the package holds BLAS to one
thread (:mod:`maglev_common.blas`).
"""

from __future__ import annotations

import logging
import time
import warnings
from dataclasses import dataclass, field

import emd
import numpy as np
from numpy.typing import ArrayLike
from scipy.interpolate import CubicSpline
from scipy.signal import butter, sosfiltfilt

from .critical import FloatArray, hermite_on_grid, refined_extrema, zero_crossings
from .envelope import fast_sifting, knot_slopes
from .gzc import GzcError, generalized_zero_crossing
from .quadrature import QuadratureError, direct_quadrature

# emd logs every sift at DEBUG to a WARNING handler: the records were built
# for nothing (about 6 % of a DN's cost).
logging.getLogger("emd").setLevel(logging.WARNING)


@dataclass(frozen=True)
class DnParams:
    """Numerical settings of the DN estimator (loaded from configuration)."""

    energy_share_min: float = 0.01  #: IMFs below this energy share are ignored
    trim_periods: float = 1.0  #: dominant periods dropped at each window end
    trim_min_s: float = 0.0  #: at least this many seconds dropped at each end
    min_samples: int = 64  #: shorter windows are invalid
    min_extrema: int = 8  #: a window with fewer extrema is invalid
    min_kept_samples: int = 16  #: an IMF with fewer samples after trimming is skipped
    min_periods: float = 3.0  #: IMFs with fewer periods in the window are ignored
    max_imfs: int = 8  #: upper bound on sifted IMFs (keeps cost bounded)
    normalise_max_iter: int = 10  #: direct-quadrature normalisation passes
    normalise_tol: float = 1e-6  #: extrema within this of +-1 end normalisation
    flat_rtol: float = 1e-9  #: std below this times max|x| counts as flat
    min_samples_per_period: int = 32  #: coarser IMFs are spline-upsampled first
    max_upsample: int = 8  #: upper bound on that upsampling factor
    extend_fraction: float = 0.25  #: mirror this fraction of the window past each end
    deviation_cap: float = 1.0  #: bound on each sample's weighted relative frequency deviation (0: none)
    band_factor: float = 0.0  #: method bandlimit: low-pass each IMF at this many times its mean frequency
    band_order: int = 8  #: Butterworth order of the band-limiting low-passes (applied forward and backward)
    amplitude_floor: float = 0.0  #: method floor: samples with IA below this times the IMF's median IA are left out
    surrogates: int = 19  #: method surrogate: phase-randomised surrogates per window
    surrogate_quantile: float = 0.95  #: a DN above this quantile of the surrogates' is significant
    surrogate_gate: float = 0.05  #: DNs at or below this are not tested (no alarm possible; saves the cost)
    periodic_min: float = 0.95  #: method periodic: windows this periodic keep their DN without a surrogate test
    #: method surrogate, in the rolling monitor: a channel's pass counts once it has passed this many windows in a row
    surrogate_persist: int = 1


@dataclass(frozen=True)
class ImfDn:
    """DN of one IMF and its share of the signal."""

    index: int
    dn: float
    energy_share: float
    weight: float  #: weight in the signal DN (renormalised energy share)
    mean_frequency: float  #: Hz, median of the local mean frequency
    trim_samples: int  #: samples dropped at each end


#: Why a DN is what it is (``DnResult.status``; the values of ``ChannelDn.status``).
VALID, NOT_SIGNIFICANT, BELOW_FLOOR = "valid", "not_significant", "below_floor"
TOO_SHORT, INVALID = "too_short", "invalid"
STATUSES = (VALID, NOT_SIGNIFICANT, BELOW_FLOOR, TOO_SHORT, INVALID)


@dataclass(frozen=True)
class DnResult:
    """DN of one window: a value, or invalid with the reason.

    ``status`` says why the value is what it is: ``valid``; ``not_significant``
    (the surrogate test found no more DN than a linear process with the
    window's spectrum gives: ``value`` is 0, ``raw`` the measured DN);
    ``below_floor`` (too quiet), ``too_short`` (too few samples or waves) and
    ``invalid`` (anything else) carry no value.
    """

    value: float
    valid: bool
    reason: str = ""
    imfs: tuple[ImfDn, ...] = field(default_factory=tuple)
    status: str = VALID
    raw: float = float("nan")  #: DN before any significance gate (NaN when not valid)
    significant: bool = False  #: passed the surrogate test (its DN is above the surrogates')

    @classmethod
    def invalid(cls, reason: str, status: str = "") -> DnResult:
        return cls(float("nan"), False, reason, status=status or status_of(reason))


def describe_result(result) -> str:
    """Operator text of a DN or CDN: the value and why it is what it is (log lines, diagnostics)."""
    status = getattr(result, "status", VALID if result.valid else INVALID)
    if not result.valid:
        return f"not available, {status.replace('_', ' ')} ({result.reason})"
    if status == NOT_SIGNIFICANT:
        return f"{result.value:.3f}, not significant ({result.reason})"
    return f"{result.value:.3f}" + (f" ({result.reason})" if result.reason else "")


def status_of(reason: str) -> str:
    """Status of an invalid window from its reason text (see ``check_window``)."""
    if reason.startswith(("too short", "too few extrema", "no analysable IMF")):
        return TOO_SHORT
    if reason.startswith(("quiet", "flat")):
        return BELOW_FLOOR
    return INVALID


def dn_stage(
    frequency: FloatArray,
    amplitude: FloatArray,
    mean_frequency: FloatArray,
    mean_amplitude: FloatArray,
    cap: float = 0.0,
) -> float:
    """DN of one mode from its instantaneous and local mean quantities.

    Inputs are already trimmed.  For constant amplitude this is the RMS
    relative frequency deviation.  ``cap`` > 0 bounds each sample's weighted
    deviation: one wave cannot swing its frequency by more than its mean
    frequency (the instantaneous frequency would reach zero), so a larger
    value means the IMF holds something else there -- two components in turn,
    a wave that dies out -- where IA and A_z disagree by orders of magnitude.
    Unbounded, a handful of such samples set the whole window's DN (seen: 1 %
    of the samples giving 93 % of the mean square, DN 79 where the rest read
    0.3).  The oracles (deviations up to 2 e = 0.4) are untouched.
    """
    dev = (frequency - mean_frequency) / mean_frequency
    dev = dev * (amplitude / mean_amplitude)
    if cap > 0.0:
        dev = np.clip(dev, -cap, cap)
    return float(np.sqrt(np.mean(dev * dev)))


def check_window(x: FloatArray, params: DnParams) -> str:
    """Reason the window cannot be analysed, or '' if it can.

    Cheap checks, done before any sifting, because emd raises on flat input
    and a window without oscillation has no meaningful DN.
    """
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


def mirror_extend(x: FloatArray, fraction: float) -> tuple[FloatArray, int]:
    """Extend x past each end by mirroring about its first/last extremum.

    Sifting grows spurious slow modes from the window ends, and with only a
    few per cent of the energy they can still add tens of per cent to the
    DN.  A signal continued by its mirror image about an extremum time is
    smooth there (zero slope), so the ends sift like the interior.  Mirror
    values come from a cubic spline, because the refined extremum time lies
    between samples.  Samples outside the outer extrema are replaced by the
    mirror too (they fall inside the trim).  Returns (extended, offset of
    x[0] in it).
    """
    ext = refined_extrema(x)
    n, length = x.size, int(fraction * x.size)
    if length < 1 or ext.count < 2:
        return x, 0
    t0, t1 = float(ext.times[0]), float(ext.times[-1])
    length = min(length, int(t1 - t0) - 1)
    if length < 1:
        return x, 0
    spline = CubicSpline(np.arange(n, dtype=float), x)
    grid = np.arange(-length, n + length, dtype=float)
    mirrored = np.where(grid < t0, 2.0 * t0 - grid, np.where(grid > t1, 2.0 * t1 - grid, grid))
    inside = (grid >= 0) & (grid < n) & (grid >= t0) & (grid <= t1)
    values = spline(mirrored)
    values[inside] = x[grid[inside].astype(int)]
    return values, length


#: Sifts a method can name: emd's plain, ensemble (EEMD), complete-ensemble (CEEMDAN) and masked sift.
SIFTS = {
    "sift": lambda x, n: emd.sift.sift(x, max_imfs=n, verbose="CRITICAL"),
    "ensemble": lambda x, n: emd.sift.ensemble_sift(x, nensembles=8, ensemble_noise=0.2, noise_seed=1,
                                                    max_imfs=n, verbose="CRITICAL"),
    "complete_ensemble": lambda x, n: emd.sift.complete_ensemble_sift(x, nensembles=8, ensemble_noise=0.2,
                                                                      noise_seed=1, max_imfs=n,
                                                                      verbose="CRITICAL")[0],
    "mask": lambda x, n: emd.sift.mask_sift(x, max_imfs=n, verbose="CRITICAL"),
}


def sift(x: FloatArray, max_imfs: int, extend_fraction: float = 0.0, kind: str = "sift") -> FloatArray:
    """IMFs of x as columns, residual excluded (emd's ``kind`` of sift, quietly).

    With ``extend_fraction`` > 0 the window is mirror-extended first (see
    ``mirror_extend``) and the IMFs cropped back to x's samples.
    """
    xe, offset = mirror_extend(x, extend_fraction)
    with warnings.catch_warnings(), fast_sifting():  # emd's sift without its per-call overhead
        warnings.simplefilter("ignore")
        imfs = SIFTS[kind](xe, max_imfs)
    imfs = imfs[offset:offset + x.size]
    return imfs[:, :-1] if imfs.shape[1] > 1 else imfs


def upsample_factor(imf: FloatArray, params: DnParams) -> int:
    """Integer factor bringing the IMF to ``min_samples_per_period``."""
    crossings = max(zero_crossings(imf).size, 1)
    per_period = 2.0 * imf.size / crossings
    factor = int(np.ceil(params.min_samples_per_period / per_period))
    return int(np.clip(factor, 1, params.max_upsample))


def upsample(x: FloatArray, factor: int) -> FloatArray:
    """Cubic-spline interpolation onto a grid ``factor`` times finer.

    Direct quadrature is limited by how well the peaks are located: at 16
    samples per period the parabolic peak refinement alone costs about 2 %
    of DN.  A spline (interpolation error ~ (w h)^4 / 384, local, no ringing
    at the ends) recovers the waveform between samples cheaply; only the
    IMF is upsampled, never the sifting.
    """
    if factor == 1:
        return x
    fine = (x.size - 1) * factor + 1
    if x.size < 4:
        return CubicSpline(np.arange(x.size, dtype=float), x)(np.arange(fine, dtype=float) / factor)
    # SciPy's default not-a-knot spline; in units of the fine grid, so that it is drawn on integers
    knots = np.arange(x.size, dtype=float) * factor
    return hermite_on_grid(knots, x, knot_slopes(knots, x), 0.0, fine)


def imf_trim(imf: FloatArray, fs: float, params: DnParams) -> int:
    """Samples to drop at each end: trim_periods of the IMF's period, at least trim_min_s.

    The period comes from the zero-crossing count, which is all that is
    needed to step clear of the sifting's end effects.  An IMF with fewer
    than ``min_periods`` periods in the window is trimmed away entirely: it
    is below the window's resolution (typically a slow mode sifting grows
    from the window ends) and an intra-wave measure needs whole waves.
    """
    crossings = zero_crossings(imf).size
    if crossings < max(2.0, 2.0 * params.min_periods):
        return imf.size
    period_s = 2.0 * imf.size / (crossings * fs)
    return int(np.ceil(max(params.trim_periods * period_s, params.trim_min_s) * fs))


def imf_dn(imf: FloatArray, fs: float, params: DnParams, trim: int) -> tuple[float, float]:
    """(DN, median local mean frequency in Hz) of one IMF, averaged inside the trim.

    Raises QuadratureError/GzcError/ValueError when the IMF cannot be analysed.
    """
    if params.band_factor > 0.0:
        imf = band_limit(imf, fs, params)
    factor = upsample_factor(imf, params)
    imf, fs, trim = upsample(imf, factor), fs * factor, trim * factor
    q = direct_quadrature(imf, fs, params.normalise_max_iter, params.normalise_tol)
    f_z, a_z = generalized_zero_crossing(imf).on_grid(imf.size, fs)
    keep = np.zeros(imf.size, dtype=bool)
    keep[trim:imf.size - trim] = True
    f_dom = float(np.median(f_z[keep]))
    if not f_dom > 0.0:
        raise ValueError("no positive mean frequency")
    if params.amplitude_floor > 0.0:
        keep &= q.amplitude >= params.amplitude_floor * float(np.median(q.amplitude[keep]))
        if np.count_nonzero(keep) < params.min_kept_samples:
            raise ValueError("below the amplitude floor")
    value = dn_stage(q.frequency[keep], q.amplitude[keep], f_z[keep], a_z[keep], params.deviation_cap)
    return value, f_dom


def band_limit(imf: FloatArray, fs: float, params: DnParams) -> FloatArray:
    """Zero-phase Butterworth low-pass of an IMF at ``band_factor`` times its mean frequency.

    White sensor noise that sifting leaves in a mode jitters its phase, and
    the instantaneous frequency, a derivative, amplifies the jitter by the
    noise's frequency offset: 1 % noise read DN 0.2 on a pure cosine.  The
    intra-wave modulation the DN measures lives in the mode's low harmonics
    (the oracle's third harmonic at 3 f), so a cut a few times f removes most
    of the noise and keeps the signal.  The mean frequency comes from the
    zero crossings; above 0.9 Nyquist the IMF is returned as it is.
    """
    crossings = max(zero_crossings(imf).size, 1)
    cutoff = params.band_factor * crossings * fs / (2.0 * imf.size)
    if cutoff >= 0.45 * fs:
        return imf
    sos = butter(params.band_order, cutoff, fs=fs, output="sos")
    return sosfiltfilt(sos, imf, padtype="even")


def interior_shares(imfs: FloatArray, trims: list[int], min_kept: int) -> FloatArray:
    """Share of each IMF in the mean power of its own trimmed interior.

    Measuring energy inside the trim, not over the whole window, keeps the
    spurious low-frequency modes that sifting grows at the window ends (a
    few per cent of the raw energy, almost none inside) from taking weight.
    IMFs too long for the window get no share.
    """
    power = np.zeros(imfs.shape[1])
    for j, trim in enumerate(trims):
        inner = imfs[trim:imfs.shape[0] - trim, j]
        if inner.size >= min_kept:
            power[j] = float(np.mean(inner * inner))
    total = power.sum()
    return power / total if total > 0 else power


def compile_kernels() -> float:
    """Build the DN's compiled loops (or load them from numba's cache) with one DN; seconds taken.

    Compiling takes some seconds of CPU, loading a fraction of one: done at
    set-up and when a monitor starts, so that no first update waits for it.
    """
    started = time.perf_counter()
    n = np.arange(1600, dtype=float)
    plain_dn(np.cos(2 * np.pi * n / 23.0) + 0.3 * np.cos(2 * np.pi * n / 7.1), 200.0)
    return time.perf_counter() - started


def signal_dn(x: ArrayLike, fs: float, params: DnParams | None = None, method: str | None = None,
              band_hz: float = 0.0) -> DnResult:
    """DN of a signal window sampled at fs by a DN method (default: the calibrated one).

    The calibrated method is what the monitor, the analysis and the sweeps
    use, so a library user reads what they read; ``method="plain"`` (or
    :func:`plain_dn`) is the published definition alone.  ``band_hz`` is the
    channel's band for the ``bandlimit`` part (0: none).
    """
    from .methods import DEFAULT_METHOD, DnMethod  # the methods build on this module's plain DN

    return DnMethod(method or DEFAULT_METHOD)(np.asarray(x, dtype=float).ravel(), fs, params or DnParams(), band_hz)


def plain_dn(x: ArrayLike, fs: float, params: DnParams | None = None, sift_kind: str = "sift") -> DnResult:
    """The DN as published: EMD, direct quadrature, GZC (no method part)."""
    params = params or DnParams()
    x = np.asarray(x, dtype=float).ravel()
    reason = check_window(x, params)
    if reason:
        return DnResult.invalid(reason)
    try:
        imfs = sift(x - x.mean(), params.max_imfs, params.extend_fraction, sift_kind)
    except Exception as exc:  # noqa: BLE001 -- emd raises assorted types; DN must not
        return DnResult.invalid(f"EMD failed: {type(exc).__name__}: {exc}")
    trims = [imf_trim(imfs[:, j], fs, params) for j in range(imfs.shape[1])]
    share = interior_shares(imfs, trims, params.min_kept_samples)
    parts: list[tuple[int, float, float, float, int]] = []
    skipped: list[str] = []
    for j in np.flatnonzero(share >= params.energy_share_min):
        try:
            value, f_dom = imf_dn(imfs[:, j], fs, params, trims[j])
        except (QuadratureError, GzcError, ValueError) as exc:
            skipped.append(f"IMF {j}: {exc}")
            continue
        parts.append((int(j), value, float(share[j]), f_dom, trims[j]))
    if not parts:
        return DnResult.invalid("no analysable IMF: " + ("; ".join(skipped) or "window too short"))
    kept_energy = sum(p[2] for p in parts)
    imf_results = tuple(
        ImfDn(j, v, s, s / kept_energy, f, t) for j, v, s, f, t in parts
    )
    total = float(np.sqrt(sum(r.weight * r.dn**2 for r in imf_results)))
    return DnResult(total, True, "; ".join(skipped), imf_results, raw=total)
