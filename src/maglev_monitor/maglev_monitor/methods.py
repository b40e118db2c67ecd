"""DN estimation methods: what is done to a window besides the plain DN, by name.

The plain DN (EMD, direct quadrature, GZC: :func:`~maglev_monitor.dn.plain_dn`)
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
  ``not_significant``; with ``surrogate_quantile`` 1 the test is a rank
  test (19 surrogates: p = 0.05), stopped at the first surrogate that reads
  at least the window's DN (the verdict is then already known);
- ``periodic`` (with ``surrogate``): the surrogate test is a test of
  stochastic windows only: a periodic window (its correlation with itself
  shifted by the whole periods nearest half its length at least
  ``periodic_min``) is deterministic, a line spectrum whose phase-randomised
  copies keep its harmonics and so its DN.  It is not tested; its DN is
  that of its periodic part, the least-squares fit of its period's harmonics
  below 0.45 times the sampling rate (the fit is itself the band limit:
  what does not repeat, sensor noise or random vibration, is no harmonic
  distortion; 10 % noise on a cosine read DN 0.10 after bandlimit alone);
- ``ensemble`` | ``complete_ensemble`` | ``mask``: emd's noise-assisted or
  masked sifts instead of the plain sift;
- ``magnet``: a window-level part of the rolling monitor, not of one signal
  (:mod:`maglev_monitor.linearity`): the window's magnets are tested against
  a linear law in (current, gap); where they keep to one (magnet value below
  ``magnets.gate``), no DN is attributed to nonlinearity and every channel
  reads 0; the magnet value itself enters the CDN undiluted and raises the
  ``magnet_linearity`` alarm.  Calibrated against the linearised twin
  (``ros2 run maglev_monitor calibrate``), it is the default.

The default, ``bandlimit+surrogate+periodic+magnet``, is the calibrated
method; ``plain`` stays available by name as the published definition.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Iterable

import numpy as np
from scipy.optimize import minimize_scalar
from scipy.signal import butter, sosfiltfilt

from .critical import FloatArray
from .dn import NOT_SIGNIFICANT, SIFTS, DnParams, DnResult, plain_dn

PARTS = ("plain", "bandlimit", "floor", "surrogate", "periodic", "magnet", *(k for k in SIFTS if k != "sift"))
#: the calibrated method: of a file without ``method:``, of ``DnMethod()``, the sweeps and the analysis
DEFAULT_METHOD = "bandlimit+surrogate+periodic+magnet"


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
    if "periodic" in parts and "surrogate" not in parts:
        return "periodic exempts windows from the surrogate test: it needs surrogate"
    return ""


def periodicity(x: FloatArray) -> tuple[float, float]:
    """(correlation, period in samples): how well x repeats after whole periods of its strongest line.

    The period is the Hann-windowed spectrum's peak (parabolic interpolation
    between bins); the lag is the multiple of it nearest half the window,
    refined to the best lag within a quarter period.  A periodic signal reads
    its share of periodic power (1 clean, 0.99 at 20 dB SNR); a random one
    reads its autocorrelation after many periods, which decays with its
    bandwidth (a lightly damped mode's narrowband response too).
    """
    x = np.asarray(x, dtype=float) - np.mean(x)
    n = x.size
    power = np.abs(np.fft.rfft(x * np.hanning(n))) ** 2
    peak = int(np.argmax(power[1:])) + 1
    if peak < 2 or peak >= power.size - 1 or not np.any(x):
        return 0.0, 0.0
    la, lb, lc = np.log(power[peak - 1:peak + 2] + 1e-300)
    curvature = la - 2.0 * lb + lc
    offset = 0.5 * (la - lc) / curvature if curvature < 0.0 else 0.0
    period = n / (peak + float(np.clip(offset, -0.5, 0.5)))
    centre = max(1, round(0.5 * n / period)) * period
    best = 0.0
    for lag in range(max(1, int(centre - 0.25 * period)), min(n - 2, int(centre + 0.25 * period)) + 1):
        a, b = x[:-lag], x[lag:]
        denom = np.sqrt(np.dot(a, a) * np.dot(b, b))
        if denom > 0.0:
            best = max(best, float(np.dot(a, b) / denom))
    return best, period


#: chi-square (2 degrees of freedom) 0.999 quantile: a harmonic of noise alone is this strong once in 1000
HARMONIC_DETECTION = 13.8


def periodic_part(x: FloatArray, period: float, top: float) -> FloatArray:
    """Least-squares fit to x of the detected harmonics of ``period`` (samples) up to ``top`` (cycles/sample).

    The fundamental is refined (within half a spectral bin) to the frequency
    whose line holds the most of x's energy: an error of a fraction of a bin
    would drift the harmonics' phases across the window.  A harmonic above
    the fundamental is kept only where it is detected: its fitted power
    above ``HARMONIC_DETECTION`` times the power noise of the residual's
    variance alone would give it (the DN weighs a harmonic by its order, so
    noise fitted at high orders would read as distortion).
    """
    x = np.asarray(x, dtype=float) - np.mean(x)
    n = x.size
    t = np.arange(n, dtype=float)

    def fit(f0: float, orders: int) -> tuple[FloatArray, FloatArray]:
        phase = 2.0 * np.pi * f0 * np.outer(t, np.arange(1, orders + 1))
        basis = np.hstack([np.cos(phase), np.sin(phase)])
        return basis, np.linalg.lstsq(basis, x, rcond=None)[0]

    def energy(f0: float) -> float:  # of the fundamental alone: one line, cheap to refine on
        basis, coef = fit(f0, 1)
        fitted = basis @ coef
        return -float(np.dot(fitted, fitted))

    f0 = 1.0 / period
    best = minimize_scalar(energy, method="bounded", bounds=(f0 - 0.5 / n, f0 + 0.5 / n),
                           options={"xatol": 1e-4 / n})
    f0 = float(best.x)
    basis, coef = fit(f0, max(1, int(top / f0)))
    residual = x - basis @ coef
    orders = coef.size // 2
    power = coef[:orders] ** 2 + coef[orders:] ** 2
    keep = power > HARMONIC_DETECTION * 2.0 * float(np.var(residual)) / n
    keep[0] = True
    return basis @ (coef * np.concatenate([keep, keep]))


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

    @property
    def uses_magnets(self) -> bool:
        """Whether the method gates the window by its magnets (a rolling monitor's part, see the module text)."""
        return "magnet" in self.parts

    def params(self, params: DnParams) -> DnParams:
        """``params`` with the settings of the parts not chosen switched off."""
        return dataclasses.replace(
            params,
            band_factor=params.band_factor if "bandlimit" in self.parts else 0.0,
            amplitude_floor=params.amplitude_floor if "floor" in self.parts else 0.0,
        )

    def __call__(self, x: FloatArray, fs: float, params: DnParams, band_hz: float = 0.0) -> DnResult:
        """DN of window x at fs; ``band_hz`` is the channel's band (0: none)."""
        screened = self.screen(x, fs, params, band_hz)
        if isinstance(screened, DnResult):
            return screened
        return screened.verdict(self.surrogate_dn(s, fs, screened.own) for s in screened.surrogates)

    def screen(self, x: FloatArray, fs: float, params: DnParams, band_hz: float = 0.0) -> DnResult | SurrogateTest:
        """The window's DN, or the surrogate test it still needs (whose surrogates may run elsewhere)."""
        own = self.params(params)
        raw = x
        if "bandlimit" in self.parts and 0.0 < band_hz < 0.45 * fs:
            x = sosfiltfilt(butter(params.band_order, band_hz, fs=fs, output="sos"), x - np.mean(x),
                            padtype="even")
        if "periodic" in self.parts:
            correlation, period = periodicity(x)
            if correlation >= params.periodic_min:
                result = plain_dn(periodic_part(raw, period, 0.45), fs, own, self.sift_kind)
                return dataclasses.replace(result, reason=_join(
                    result.reason, f"periodic (correlation {correlation:.3f} after whole periods of "
                                   f"{period / fs:.3g} s): DN of its harmonics, no surrogate test"))
        result = plain_dn(x, fs, own, self.sift_kind)
        if "surrogate" not in self.parts or not result.valid or result.value <= params.surrogate_gate:
            return result
        return SurrogateTest.of(result, np.asarray(x, dtype=float), own, params)

    def surrogate_dn(self, surrogate: FloatArray, fs: float, own: DnParams) -> DnResult:
        """The DN of one surrogate, computed exactly as the window's."""
        return plain_dn(surrogate, fs, own, self.sift_kind)

    def surrogate_dns(self, surrogates: Iterable[FloatArray], fs: float, own: DnParams,
                      stop_at: float) -> list[DnResult]:
        """DNs of ``surrogates`` in order, up to the first valid one reading at least ``stop_at``."""
        out = []
        for surrogate in surrogates:
            out.append(self.surrogate_dn(surrogate, fs, own))
            if decides(out[-1], stop_at):
                break
        return out


@dataclasses.dataclass(frozen=True)
class SurrogateTest:
    """A window's DN still to be tested against the DNs of its surrogates, taken in order.

    The surrogates are seeded by the window's length, so a window always gets
    the same verdict (reproducible runs, lockstep equals in-process), and they
    are drawn up front, so their DNs may be computed in any process and order:
    :meth:`verdict` reads them in order and stops where a sequential test does.
    """

    result: DnResult
    surrogates: tuple[FloatArray, ...]
    own: DnParams  #: the DN settings of the method (for the surrogates' DNs)
    quantile: float

    @property
    def stop_at(self) -> float:
        """A rank test is decided by the first valid surrogate DN at least this (other quantiles: none)."""
        return self.result.value if self.quantile >= 1.0 else math.inf

    @classmethod
    def of(cls, result: DnResult, x: FloatArray, own: DnParams, params: DnParams) -> SurrogateTest:
        rng = np.random.default_rng(x.size)
        surrogates = tuple(phase_randomised(x, rng) for _ in range(max(int(params.surrogates), 1)))
        return cls(result, surrogates, own, params.surrogate_quantile)

    def verdict(self, surrogate_dns: Iterable[DnResult]) -> DnResult:
        """``result`` if its DN is above the surrogates' quantile, else 0 and ``not_significant``.

        With quantile 1 (a rank test) the first valid surrogate reading at
        least the window's DN decides, and no further surrogate DN is read.
        """
        result, values = self.result, []
        for r in surrogate_dns:
            if r.valid:
                values.append(r.value)
                if decides(r, self.stop_at):
                    break  # the window's DN is not above every surrogate: not significant
        if not values:
            return result
        level = float(np.quantile(values, self.quantile))
        if result.value > level:
            return dataclasses.replace(result, significant=True,
                                       reason=_join(result.reason, f"surrogate level {level:.3f}"))
        return dataclasses.replace(result, value=0.0, status=NOT_SIGNIFICANT, reason=_join(
            result.reason, f"not significant: DN {result.value:.3f} <= surrogate level {level:.3f} "
                           f"({self.quantile:g} quantile of {len(values)})"))


def decides(surrogate: DnResult, stop_at: float) -> bool:
    """Whether this surrogate DN ends a rank test (the window's DN is not above it)."""
    return surrogate.valid and surrogate.value >= stop_at


def _join(a: str, b: str) -> str:
    return f"{a}; {b}" if a else b
