"""Gap-margin alarm: how far any control point's air gap has moved from its nominal value.

The DN and CDN read the shape of a window of vibration (seconds long) and
cannot exist before a window is full; a vehicle can lose its gap faster than
that (a resonance with a light, stiff track beam grows from nothing to contact
in a tenth of a second) or approach its limits with a response the CDN reads
as nearly linear (a large short-wave irregularity).  So the monitor also
watches the gaps themselves, sample by sample: the excursion

    e = max over control points of |gap - nominal gap| / nominal gap

is 1 at contact (and at twice the nominal gap, on the way to losing
levitation).  Its peak over the last ``hold_s`` goes through the same level
state machine as the CDN, with its own thresholds (``gap_margin`` in the
monitor configuration; WARNING above 0.5 and CRITICAL above 0.75 by default).
The hold keeps an oscillating gap, which passes its nominal value twice a
period, from raising and clearing the alarm every cycle.  Service on the
German low spectrum moves the gaps by up to about 0.4 of nominal (hs77 at
300 km/h); hs77's guidance gaps on the high spectrum at 200 km/h reach 0.83.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numpy.lib.stride_tricks import sliding_window_view
from numpy.typing import ArrayLike

from .alarm import AlarmEvent, AlarmStateMachine, Level
from .config import GapMarginConfig
from .critical import FloatArray
from .sources import Layout

SOURCE = "gap_margin"
MEANING = {Level.NORMAL: "gaps within their margin", Level.WARNING: "a gap has used half its margin",
           Level.CRITICAL: "a gap is close to contact or to losing levitation"}


@dataclass(frozen=True)
class GapAlarm:
    """A level change of the gap margin, with the control points beyond the threshold crossed."""

    event: AlarmEvent
    step: int
    stamp_ns: int  #: sim time of the sample that changed the level
    threshold: float
    control_points: tuple[str, ...]  #: over the threshold of the new level (empty when it fell)


class GapMargin:
    """Level of the gap excursion, fed the gaps of every control point in step order."""

    def __init__(self, names: Sequence[str], nominal: ArrayLike, config: GapMarginConfig,
                 sample_period: float) -> None:
        self.names = tuple(names)
        nominal = np.asarray(nominal, dtype=float)
        if nominal.shape != (len(self.names),):
            raise ValueError(f"{len(self.names)} control points, {nominal.size} nominal gaps")
        self.nominal = np.where(nominal > 0.0, nominal, np.nan)  # a point without a nominal gap is not watched
        self.machine = AlarmStateMachine(SOURCE, config.thresholds)
        self.hold = max(1, round(config.hold_s / sample_period))
        self.recent = np.zeros(self.hold - 1)  # the excursions of the last hold - 1 samples
        self.last_step = -1
        self.largest = 0.0  #: largest excursion seen so far

    def excursion(self, gaps: FloatArray) -> FloatArray:
        """Per-sample, per-point excursion of ``[samples, points]`` gaps (NaN reads as 0: no reading)."""
        return np.nan_to_num(np.abs(gaps - self.nominal) / self.nominal, nan=0.0)

    def push(self, first_step: int, stamps_ns: Sequence[int], gaps: ArrayLike) -> list[GapAlarm]:
        """Consecutive samples from ``first_step`` (``[samples, points]``); returns the level changes.

        Samples of steps already seen (a re-sent message) are skipped.
        """
        start = max(0, self.last_step + 1 - first_step)
        rows = np.atleast_2d(np.asarray(gaps, dtype=float))[start:]
        if rows.shape[0] == 0:
            return []
        per_point = self.excursion(rows)
        worst = per_point.max(axis=1)
        self.last_step = first_step + start + worst.size - 1
        self.largest = max(self.largest, float(worst.max()))
        history = np.concatenate([self.recent, worst])
        self.recent = history[history.size - (self.hold - 1):] if self.hold > 1 else self.recent
        if self.machine.level == Level.NORMAL and worst.max() <= self.machine.thresholds.warning:
            return []  # the common case (the held peak is at most the warning threshold too)
        held = sliding_window_view(history, self.hold).max(axis=1)
        alarms = []
        for k in range(worst.size):
            stamp = int(stamps_ns[start + k])
            event = self.machine.update(float(held[k]), time=stamp * 1e-9)
            if event is not None:
                alarms.append(self._alarm(event, first_step + start + k, stamp, rows[k], per_point[k]))
        return alarms

    def _alarm(self, event: AlarmEvent, step: int, stamp_ns: int, gaps: FloatArray,
               excursions: FloatArray) -> GapAlarm:
        th = self.machine.thresholds
        rising = event.level > event.previous
        threshold = th.entry(event.level) if rising else th.entry(Level(event.level + 1)) - th.hysteresis
        over = tuple(self.names[i] for i in np.flatnonzero(excursions > threshold)) if rising else ()
        worst = int(np.argmax(excursions))
        text = (f"gap margin {event.value:.2f} {'>' if rising else '<='} {threshold:g}: {self.names[worst]} gap "
                f"{1e3 * gaps[worst]:.2f} mm (nominal {1e3 * self.nominal[worst]:.1f}): {MEANING[event.level]}")
        return GapAlarm(dataclasses.replace(event, text=text), step, stamp_ns, threshold, over)


def gap_margin_of(layout: Layout, config: GapMarginConfig) -> GapMargin:
    """The gap margin of a vehicle layout's control points, in layout order."""
    points = layout.control_points
    return GapMargin([p.name for p in points], [p.nominal_gap for p in points], config, layout.control_period)
