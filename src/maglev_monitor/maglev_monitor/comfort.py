"""Ride comfort of a carbody: ISO 2631-1 weighted RMS and Sperling's ride index (no ROS).

ISO 2631-1 rates the comfort of seated passengers by the RMS of the
frequency-weighted acceleration: Wk for the vertical axis, Wd for the
horizontal ones.  Each weighting (ISO 2631-1 Annex A, realised as in
ISO 8041) is the product of four analog sections in s = j 2 pi f:

- band limiting, a 2nd-order Butterworth high-pass at f1 = 0.4 Hz and
  low-pass at f2 = 100 Hz (Q = 1/sqrt(2)):
  ``Hh = s^2 / (s^2 + w1 s / Q1 + w1^2)``, ``Hl = w2^2 / (s^2 + w2 s / Q2 + w2^2)``;
- the acceleration-velocity transition (proportional to acceleration below
  f3, to velocity above f4): ``Ht = (1 + s / w3) / (1 + s / (Q4 w4) + s^2 / w4^2)``;
- the upward step (Wk only; (f5 / f6)^2, about 1/2, at low frequency, 1 at
  high): ``Hs = (s^2 + w5 s / Q5 + w5^2) / (s^2 + w6 s / Q6 + w6^2)``.

A stream is weighted by the digital version of that filter (bilinear
transform, each section prewarped at its own corner frequency, as
second-order sections whose state is kept across calls), so a signal fed
in blocks of any size gives the samples it gives in one call.  The running
value is the linear (rectangular) 1 s RMS of the weighted signal; the
whole-run value its RMS from the first sample; the point vibration total
value of a carbody without seat factors is sqrt(a_wy^2 + a_wz^2)
(ISO 2631-1: k = 1 for comfort).  Comfort bands (ISO 2631-1 Annex C; they
overlap, and a value in an overlap belongs to both):

  < 0.315 m/s^2 not uncomfortable, 0.315-0.63 a little uncomfortable,
  0.5-1.0 fairly, 0.8-1.6 uncomfortable, 1.25-2.5 very, > 2 extremely.

Sperling's ride index (railway practice) rates one harmonic of peak
acceleration ``a`` **in cm/s^2** at frequency ``f`` in Hz as
``Wz = 0.896 (a^3 / f F(f))^0.1`` with the frequency correction F(f):

  vertical: 0.325 f^2 (0.5-5.9 Hz), 400 / f^2 (5.9-20 Hz), 1 (above 20 Hz);
  lateral:  0.8 f^2 (0.5-5.4 Hz),   650 / f^2 (5.4-26 Hz), 1 (above 26 Hz).

A broadband record is split into its FFT harmonics (one-sided amplitude
spectrum, rectangular window, the bins from 0.5 to 40 Hz) and combined as
``Wz = (sum Wz_i^10)^0.1``.  That sum depends on the record's length (the
bins' amplitudes do not add as energies), so compare Wz of records of equal
length.  Ratings (the Chinese standard): below 2.5 excellent, 2.5-2.75
good, 2.75-3.0 acceptable.
"""

from __future__ import annotations

import functools
import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike
from scipy.signal import bilinear, tf2sos

from .critical import FloatArray

Q_BUTTERWORTH = 1.0 / math.sqrt(2.0)
RUNNING_S = 1.0  #: s, integration time of the running RMS (ISO 2631-1 6.3.1)


@dataclass(frozen=True)
class Weighting:
    """Parameters of an ISO 2631-1 frequency weighting (Hz; ``f5 = f6 = inf``: no upward step)."""

    name: str
    f1: float
    f2: float
    f3: float
    f4: float
    q4: float
    f5: float = math.inf
    q5: float = 1.0
    f6: float = math.inf
    q6: float = 1.0

    def sections(self) -> list[tuple[tuple[float, ...], tuple[float, ...], float]]:
        """Analog (numerator, denominator, corner Hz) polynomials in s, highest power first, per section."""
        w1, w2, w3, w4 = (2 * math.pi * f for f in (self.f1, self.f2, self.f3, self.f4))
        q = Q_BUTTERWORTH
        out = [((1.0, 0.0, 0.0), (1.0, w1 / q, w1 ** 2), self.f1),
               ((0.0, 0.0, w2 ** 2), (1.0, w2 / q, w2 ** 2), self.f2),
               ((0.0, 1.0 / w3, 1.0), (1.0 / w4 ** 2, 1.0 / (self.q4 * w4), 1.0), self.f4)]
        if math.isfinite(self.f5):
            w5, w6 = 2 * math.pi * self.f5, 2 * math.pi * self.f6
            out.append(((1.0, w5 / self.q5, w5 ** 2), (1.0, w6 / self.q6, w6 ** 2),
                        math.sqrt(self.f5 * self.f6)))
        return out

    def magnitude(self, frequency: ArrayLike) -> FloatArray:
        """|W(j 2 pi f)| of the analog weighting (the standard's weighting factor)."""
        s = 2j * math.pi * np.asarray(frequency, dtype=float)
        h = np.ones_like(s)
        for numerator, denominator, _corner in self.sections():
            h = h * np.polyval(numerator, s) / np.polyval(denominator, s)
        return np.abs(h)

    def sos(self, rate_hz: float) -> FloatArray:
        """Digital second-order sections at ``rate_hz``: each section bilinear, prewarped at its corner."""
        return _sos(self, rate_hz).copy()


@functools.lru_cache(maxsize=16)
def _sos(weighting: Weighting, rate_hz: float) -> FloatArray:
    """See :meth:`Weighting.sos` (cached: a design costs milliseconds)."""
    rows = []
    for numerator, denominator, corner in weighting.sections():
        # prewarping: H(s) -> H(s r), r = (pi fc / fs) / tan(pi fc / fs), so the corner maps exactly
        r = (math.pi * corner / rate_hz) / math.tan(math.pi * corner / rate_hz)
        num = [c * r ** (2 - k) for k, c in enumerate(numerator)]
        den = [c * r ** (2 - k) for k, c in enumerate(denominator)]
        b, a = bilinear(num, den, fs=rate_hz)
        rows.append(tf2sos(b, a))
    return np.vstack(rows)


#: ISO 2631-1 Table A.2: Wk (vertical, z) and Wd (horizontal, x and y) for comfort and health.
WK = Weighting("Wk", f1=0.4, f2=100.0, f3=12.5, f4=12.5, q4=0.63, f5=2.37, q5=0.91, f6=3.35, q6=0.91)
WD = Weighting("Wd", f1=0.4, f2=100.0, f3=2.0, f4=2.0, q4=0.63)

#: (lower, upper m/s^2, reaction) of ISO 2631-1 Annex C; overlapping.
COMFORT_BANDS = ((0.0, 0.315, "not uncomfortable"), (0.315, 0.63, "a little uncomfortable"),
                 (0.5, 1.0, "fairly uncomfortable"), (0.8, 1.6, "uncomfortable"),
                 (1.25, 2.5, "very uncomfortable"), (2.0, math.inf, "extremely uncomfortable"))
COMFORT_LIMIT = COMFORT_BANDS[0][1]  #: m/s^2, the upper end of "not uncomfortable"


def comfort_band(rms: float) -> str:
    """The reaction(s) of ISO 2631-1 Annex C to a weighted RMS (m/s^2); an overlap names both."""
    if not math.isfinite(rms):
        return "not available"
    names = [name for low, high, name in COMFORT_BANDS if low <= rms < high]
    return " to ".join(names)


def total_value(vertical: float, lateral: float) -> float:
    """Point vibration total value of a carbody (ISO 2631-1, k = 1 on both axes; no x here)."""
    return math.hypot(vertical, lateral)


class WeightingFilter:
    """One weighting applied to a stream, its state kept across calls."""

    def __init__(self, weighting: Weighting, rate_hz: float) -> None:
        self.weighting, self.rate_hz = weighting, rate_hz
        self._sos = weighting.sos(rate_hz)
        self._state = np.zeros((self._sos.shape[0], 2))  # starts at rest: a run starts from zero input

    def __call__(self, samples: ArrayLike) -> FloatArray:
        from scipy.signal import sosfilt

        y, self._state = sosfilt(self._sos, np.asarray(samples, dtype=float), zi=self._state)
        return y


def weighted(weighting: Weighting, samples: ArrayLike, rate_hz: float) -> FloatArray:
    """A whole record weighted by the digital filter from rest."""
    return WeightingFilter(weighting, rate_hz)(samples)


def rms(samples: ArrayLike) -> float:
    x = np.asarray(samples, dtype=float)
    return float(np.sqrt(np.mean(x * x))) if x.size else math.nan


def running_rms(samples: ArrayLike, rate_hz: float, seconds: float = RUNNING_S) -> FloatArray:
    """Linear running RMS over the last ``seconds`` at every sample (fewer samples at the start)."""
    x = np.asarray(samples, dtype=float)
    n = max(1, round(seconds * rate_hz))
    sums = np.concatenate([[0.0], np.cumsum(x * x)])
    ends = np.arange(1, x.size + 1)
    starts = np.maximum(0, ends - n)
    return np.sqrt(np.maximum(sums[ends] - sums[starts], 0.0) / (ends - starts))


class WeightedRms:
    """Running 1 s and whole-run RMS of one weighted stream, fed in blocks.

    Blocks are filtered when a value is read, or once they hold a second of
    samples: a live monitor feeds 10-sample blocks 100 times a second, and one
    filter call per report instead of one per block is most of its comfort CPU.
    The filter's recurrence runs over the same samples in the same order
    either way, so the weighted samples are the same.
    """

    def __init__(self, weighting: Weighting, rate_hz: float, seconds: float = RUNNING_S) -> None:
        self.filter = WeightingFilter(weighting, rate_hz)
        self._last = np.zeros(max(1, round(seconds * rate_hz)))  # ring buffer of weighted samples
        self._head = 0
        self.count = 0
        self._sum_squares = 0.0
        self._pending: list[FloatArray] = []
        self._pending_count = 0

    def push(self, samples: ArrayLike) -> None:
        block = np.asarray(samples, dtype=float)
        self._pending.append(block)
        self.count += block.size
        self._pending_count += block.size
        if self._pending_count >= self._last.size:
            self._settle()

    def _settle(self) -> None:
        """Filter the blocks pushed since the last read into the running and whole-run sums."""
        if not self._pending:
            return
        y = self.filter(self._pending[0] if len(self._pending) == 1 else np.concatenate(self._pending))
        self._pending, self._pending_count = [], 0
        self._sum_squares += float(np.dot(y, y))
        n = self._last.size
        tail = y[-n:]  # a block longer than the buffer: only its last n samples stay, at their own places
        index = (self._head + y.size - tail.size + np.arange(tail.size)) % n
        self._last[index] = tail
        self._head = (self._head + y.size) % n

    @property
    def running(self) -> float:
        """RMS over the last second (over all samples before a second is full)."""
        self._settle()
        if not self.count:
            return math.nan
        window = self._last if self.count >= self._last.size else self._last[:self.count]
        return rms(window)

    @property
    def overall(self) -> float:
        """RMS from the first sample."""
        self._settle()
        return math.sqrt(self._sum_squares / self.count) if self.count else math.nan


# ------------------------------------------------------------ Sperling
SPERLING_BAND_HZ = (0.5, 40.0)  #: bins of the spectral sum
SPERLING_CORRECTIONS = {  # direction -> (f_a, low factor, f_b, high numerator): F = c f^2 | n / f^2 | 1
    "vertical": (5.9, 0.325, 20.0, 400.0),
    "lateral": (5.4, 0.8, 26.0, 650.0),
}
SPERLING_RATINGS = ((2.5, "excellent"), (2.75, "good"), (3.0, "acceptable"), (math.inf, "not acceptable"))


def sperling_correction(frequency: ArrayLike, direction: str) -> FloatArray:
    """Sperling's frequency correction F(f) for ``vertical`` or ``lateral`` vibration."""
    f_a, low, f_b, high = SPERLING_CORRECTIONS[direction]
    f = np.asarray(frequency, dtype=float)
    return np.where(f < f_a, low * f * f, np.where(f < f_b, high / np.maximum(f, 1e-300) ** 2, 1.0))


def sperling_harmonic(amplitude_cm_s2: ArrayLike, frequency: ArrayLike, direction: str) -> FloatArray:
    """Wz of single harmonics: peak amplitude in cm/s^2, frequency in Hz."""
    a, f = np.asarray(amplitude_cm_s2, dtype=float), np.asarray(frequency, dtype=float)
    return 0.896 * (a ** 3 / f * sperling_correction(f, direction)) ** 0.1


def sperling(samples: ArrayLike, rate_hz: float, direction: str,
             band_hz: tuple[float, float] = SPERLING_BAND_HZ) -> float:
    """Wz of a record in m/s^2: the spectral sum over its FFT harmonics in ``band_hz`` (NaN: none)."""
    x = np.asarray(samples, dtype=float)
    if x.size < 2:
        return math.nan
    spectrum = np.fft.rfft(x - x.mean())
    f = np.fft.rfftfreq(x.size, 1.0 / rate_hz)
    amplitude = 2.0 * np.abs(spectrum) / x.size * 100.0  # peak, cm/s^2
    if x.size % 2 == 0:
        amplitude[-1] /= 2.0  # the Nyquist bin is not doubled
    keep = (f >= band_hz[0]) & (f <= band_hz[1])
    if not keep.any():
        return math.nan
    terms = sperling_harmonic(amplitude[keep], f[keep], direction) ** 10
    return float(np.sum(terms) ** 0.1)


def sperling_rating(wz: float) -> str:
    if not math.isfinite(wz):
        return "not available"
    return next(name for limit, name in SPERLING_RATINGS if wz < limit)


# ------------------------------------------------------------ a carbody
@dataclass(frozen=True)
class ComfortValues:
    """Ride comfort of one carbody at one instant."""

    body: str
    vertical_running: float  #: m/s^2, Wk, last 1 s
    lateral_running: float  #: m/s^2, Wd, last 1 s
    vertical_overall: float  #: m/s^2, Wk, whole run
    lateral_overall: float  #: m/s^2, Wd, whole run
    sperling_vertical: float  #: Wz of the whole run
    sperling_lateral: float

    @property
    def total_overall(self) -> float:
        return total_value(self.vertical_overall, self.lateral_overall)

    @property
    def band(self) -> str:
        """Comfort band of the whole run's point vibration total value."""
        return comfort_band(self.total_overall)


class CarbodyComfort:
    """Ride comfort of one carbody from its vertical and lateral accelerations (m/s^2), fed in blocks."""

    def __init__(self, body: str, rate_hz: float) -> None:
        self.body, self.rate_hz = body, rate_hz
        self.vertical, self.lateral = WeightedRms(WK, rate_hz), WeightedRms(WD, rate_hz)
        self._raw: list[tuple[FloatArray, FloatArray]] = []

    def push(self, vertical: ArrayLike, lateral: ArrayLike) -> None:
        v, y = np.asarray(vertical, dtype=float).ravel(), np.asarray(lateral, dtype=float).ravel()
        self.vertical.push(v)
        self.lateral.push(y)
        self._raw.append((v.copy(), y.copy()))

    def values(self) -> ComfortValues:
        v = np.concatenate([r[0] for r in self._raw]) if self._raw else np.empty(0)
        y = np.concatenate([r[1] for r in self._raw]) if self._raw else np.empty(0)
        self._raw = [(v, y)]
        return ComfortValues(self.body, self.vertical.running, self.lateral.running, self.vertical.overall,
                             self.lateral.overall, sperling(v, self.rate_hz, "vertical"),
                             sperling(y, self.rate_hz, "lateral"))


def record_comfort(body: str, vertical: ArrayLike, lateral: ArrayLike, rate_hz: float) -> ComfortValues:
    """Comfort of a whole record (what a stream fed the same samples reports at its end)."""
    tracker = CarbodyComfort(body, rate_hz)
    tracker.push(vertical, lateral)
    return tracker.values()


@dataclass(frozen=True)
class ComfortReport:
    """Every carbody's comfort at the end of one reporting period."""

    stamp_ns: int  #: sim time of the last sample included
    step: int  #: its step
    duration_s: float  #: samples in the whole-run values, in s
    bodies: tuple[ComfortValues, ...]


class ComfortStream:
    """Carbody comfort from the body-acceleration stream, reported every ``period_s`` of sim time.

    Samples are taken in step order; a step already seen (the lockstep
    simulator re-sends) is dropped, a skipped one counted as lost and not
    filled (the weighting runs on as if the record were contiguous).  A
    report falls after each step ``k`` with ``(k + 1) % period_steps == 0``,
    so it depends on the samples only, never on how they were batched.
    """

    def __init__(self, rate_hz: float, period_s: float = 1.0) -> None:
        self.rate_hz = rate_hz
        self.period_steps = max(1, round(period_s * rate_hz))
        self.bodies: dict[str, CarbodyComfort] = {}
        self._columns: tuple[tuple[str, ...], list[int]] | None = None
        self._next_step: int | None = None
        self.lost = self.duplicates = 0

    def carbodies(self, names: Sequence[str], kinds: Sequence[str]) -> list[int]:
        """Columns of the carbodies in a message's body list (cached while the list is unchanged)."""
        key = tuple(names)
        if self._columns is None or self._columns[0] != key:
            self._columns = (key, [i for i, kind in enumerate(kinds) if kind == "carbody"])
        return self._columns[1]

    def push(self, step: int, stamps_ns: Sequence[int], names: Sequence[str], kinds: Sequence[str],
             vertical: FloatArray, lateral: FloatArray) -> list[ComfortReport]:
        """``[samples, bodies]`` rows of consecutive steps from ``step``; returns the reports they complete."""
        columns = self.carbodies(names, kinds)
        start = 0 if self._next_step is None else max(0, self._next_step - step)
        if start >= len(stamps_ns):
            self.duplicates += 1
            return []
        if self._next_step is not None and step > self._next_step:
            self.lost += step - self._next_step
        for index in columns:
            if names[index] not in self.bodies:
                self.bodies[names[index]] = CarbodyComfort(names[index], self.rate_hz)
        reports = []
        k = start
        while k < len(stamps_ns):
            to_report = self.period_steps - (step + k) % self.period_steps  # samples up to the report's step
            end = min(len(stamps_ns), k + to_report)
            for index in columns:
                self.bodies[names[index]].push(vertical[k:end, index], lateral[k:end, index])
            k = end
            if (step + k) % self.period_steps == 0 and self.bodies:
                samples = next(iter(self.bodies.values())).vertical.count
                reports.append(ComfortReport(int(stamps_ns[k - 1]), step + k - 1, samples / self.rate_hz,
                                             tuple(b.values() for b in self.bodies.values())))
        self._next_step = step + len(stamps_ns)
        return reports
