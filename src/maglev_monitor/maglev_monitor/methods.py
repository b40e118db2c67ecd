"""DN estimation methods: what is done to a window besides the plain DN, by name.

The plain DN (EMD, direct quadrature, GZC: :func:`~maglev_monitor.dn.signal_dn`)
was defined on clean harmonic responses.  On a noisy or broadband window it
reads large values for linear signals, so an alarm on it does not mean
nonlinear vibration.  A method is a ``+``-joined set of parts, each
countering one cause (``bench/bench_dn_methods.py`` measures them):

- ``plain``: the DN as defined, nothing else;
- ``bandlimit``: the window low-passed to its channel's band (``band_hz``,
  zero-phase Butterworth of order ``band_order``) before sifting: white
  sensor noise above the band otherwise mixes into the modes (1 % noise on a
  cosine gave spurious slow IMFs and DN 0.23); with ``band_factor`` > 0 each
  IMF is also low-passed at that many times its mean frequency;
- ``floor``: samples where a mode's amplitude is below ``amplitude_floor``
  times its median amplitude are left out (a dying wave's phase is noise);
- ``surrogate``: a linear null hypothesis: the same DN of ``surrogates``
  phase-randomised copies of the window (same amplitude spectrum, so the same
  linear autocorrelation, random phases); the DN counts only when it exceeds
  their ``surrogate_quantile`` quantile, else the window reads 0 with status
  ``not_significant``;
- ``ensemble`` | ``complete_ensemble`` | ``mask``: emd's noise-assisted or
  masked sifts instead of the plain sift.
"""

from __future__ import annotations

import dataclasses

import numpy as np
from scipy.signal import butter, sosfiltfilt

from .critical import FloatArray
from .dn import NOT_SIGNIFICANT, SIFTS, DnParams, DnResult, signal_dn

PARTS = ("plain", "bandlimit", "floor", "surrogate", *(k for k in SIFTS if k != "sift"))
DEFAULT_METHOD = "plain"  #: of a file without ``method:`` (the packaged ones choose bandlimit)


def method_problem(method: str) -> str:
    """Why ``method`` is not a valid method name, or ''."""
    parts = method.split("+")
    unknown = [p for p in parts if p not in PARTS]
    if unknown or not method:
        return f"unknown part(s) {', '.join(unknown) or repr(method)}; a method joins {', '.join(PARTS)} with '+'"
    if len(set(parts)) != len(parts):
        return "a part is named twice"
    if "plain" in parts and len(parts) > 1:
        return "plain takes no other part"
    if sum(p in SIFTS for p in parts) > 1:
        return "at most one sift"
    return ""


def phase_randomised(x: FloatArray, rng: np.random.Generator) -> FloatArray:
    """A surrogate of x: same amplitude spectrum (so same linear autocorrelation), uniform random phases."""
    spectrum = np.fft.rfft(x - x.mean())
    phases = rng.uniform(0.0, 2.0 * np.pi, spectrum.size)
    phases[0] = 0.0
    if x.size % 2 == 0:
        phases[-1] = 0.0
    return np.fft.irfft(np.abs(spectrum) * np.exp(1j * phases), x.size)


class DnMethod:
    """A parsed method: ``DnMethod('bandlimit+surrogate')(x, fs, params)`` -> DnResult."""

    def __init__(self, method: str = DEFAULT_METHOD) -> None:
        problem = method_problem(method)
        if problem:
            raise ValueError(f"DN method {method!r}: {problem}")
        self.name = method
        self.parts = frozenset(method.split("+"))
        self.sift_kind = next((p for p in self.parts if p in SIFTS), "sift")

    def params(self, params: DnParams) -> DnParams:
        """``params`` with the settings of the parts not chosen switched off."""
        return dataclasses.replace(
            params,
            band_factor=params.band_factor if "bandlimit" in self.parts else 0.0,
            amplitude_floor=params.amplitude_floor if "floor" in self.parts else 0.0,
        )

    def __call__(self, x: FloatArray, fs: float, params: DnParams, band_hz: float = 0.0) -> DnResult:
        """DN of window x at fs; ``band_hz`` is the channel's band (0: none)."""
        own = self.params(params)
        if "bandlimit" in self.parts and 0.0 < band_hz < 0.45 * fs:
            x = sosfiltfilt(butter(params.band_order, band_hz, fs=fs, output="sos"), x - np.mean(x),
                            padtype="even")
        result = signal_dn(x, fs, own, self.sift_kind)
        if "surrogate" not in self.parts or not result.valid or result.value <= params.surrogate_gate:
            return result
        return self.significance(result, np.asarray(x, dtype=float), fs, own, params)

    def significance(self, result: DnResult, x: FloatArray, fs: float, own: DnParams,
                     params: DnParams) -> DnResult:
        """``result`` if its DN is above the surrogates' quantile, else 0 and ``not_significant``.

        The surrogates are seeded by the window's length, so a window always
        gets the same verdict (reproducible runs, lockstep equals in-process).
        """
        rng = np.random.default_rng(x.size)
        values = []
        for _ in range(max(int(params.surrogates), 1)):
            r = signal_dn(phase_randomised(x, rng), fs, own, self.sift_kind)
            if r.valid:
                values.append(r.value)
        if not values:
            return result
        level = float(np.quantile(values, params.surrogate_quantile))
        if result.value > level:
            return dataclasses.replace(result, reason=_join(result.reason, f"surrogate level {level:.3f}"))
        return dataclasses.replace(result, value=0.0, status=NOT_SIGNIFICANT, reason=_join(
            result.reason, f"not significant: DN {result.value:.3f} <= surrogate level {level:.3f} "
                           f"({params.surrogate_quantile:g} quantile of {len(values)})"))


def _join(a: str, b: str) -> str:
    return f"{a}; {b}" if a else b
