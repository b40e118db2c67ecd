"""Alarm levels for DN/CDN values, with hysteresis.

Levels follow the maglev CDN study: NORMAL up to 0.1, WARNING ('high
attention') above 0.1 up to 0.2, CRITICAL ('vibration may be unstable')
above 0.2.  A level is entered as soon as the value exceeds its threshold,
but left only when the value falls a hysteresis band below it, so a value
dithering around a threshold produces one event, not a stream of them.
Invalid values leave the level unchanged; the state machine remembers the
last invalid reason so the caller can report it.
"""

from __future__ import annotations

import enum
import math
from collections.abc import Iterable
from dataclasses import dataclass


class Level(enum.IntEnum):
    """Alarm level, ordered by severity."""

    NORMAL = 0
    WARNING = 1
    CRITICAL = 2


MEANING: dict[Level, str] = {
    Level.NORMAL: "vibration nearly linear",
    Level.WARNING: "high attention required",
    Level.CRITICAL: "vibration may be unstable",
}


@dataclass(frozen=True)
class AlarmThresholds:
    """Upper bounds of NORMAL and WARNING, and the hysteresis band."""

    warning: float = 0.1
    critical: float = 0.2
    hysteresis: float = 0.01

    def __post_init__(self) -> None:
        if not 0.0 <= self.hysteresis < self.warning < self.critical:
            raise ValueError(
                "thresholds need 0 <= hysteresis < warning < critical, got "
                f"{self.hysteresis}, {self.warning}, {self.critical}"
            )

    def entry(self, level: Level) -> float:
        """Value that must be exceeded to enter ``level`` (NORMAL: -inf)."""
        return {Level.NORMAL: -math.inf, Level.WARNING: self.warning,
                Level.CRITICAL: self.critical}[level]

    def classify(self, value: float, offset: float = 0.0) -> Level:
        """Level of ``value`` against thresholds shifted down by ``offset``."""
        if value > self.critical - offset:
            return Level.CRITICAL
        if value > self.warning - offset:
            return Level.WARNING
        return Level.NORMAL


@dataclass(frozen=True)
class AlarmEvent:
    """A level change of one monitored quantity."""

    source: str  #: 'CDN' or a channel name
    level: Level
    previous: Level
    value: float
    text: str  #: operator-readable explanation
    time: float | None = None  #: s, window end time when known


class AlarmStateMachine:
    """Level of one quantity fed a sequence of values."""

    def __init__(self, source: str, thresholds: AlarmThresholds | None = None,
                 initial: Level = Level.NORMAL) -> None:
        self.source = source
        self.thresholds = thresholds or AlarmThresholds()
        self.level = initial
        self.last_value = math.nan
        self.last_invalid_reason = ""

    def update(self, value: float, valid: bool = True, reason: str = "",
               time: float | None = None) -> AlarmEvent | None:
        """Feed one value; return the level-change event, if any."""
        if not valid or not math.isfinite(value):
            self.last_invalid_reason = reason or "invalid value"
            return None
        self.last_value = value
        self.last_invalid_reason = ""
        new = self._next_level(value)
        if new == self.level:
            return None
        event = AlarmEvent(self.source, new, self.level, value,
                           self._text(new, self.level, value), time)
        self.level = new
        return event

    def feed(self, values: Iterable[float]) -> list[AlarmEvent]:
        """Feed a sequence of values (NaN = invalid); return all events."""
        events = (self.update(v) for v in values)
        return [e for e in events if e is not None]

    def _next_level(self, value: float) -> Level:
        raw = self.thresholds.classify(value)
        if raw >= self.level:
            return raw
        # Going down: every threshold must be cleared by the hysteresis band.
        return min(self.level, self.thresholds.classify(value, self.thresholds.hysteresis))

    def _text(self, new: Level, old: Level, value: float) -> str:
        th = self.thresholds
        if new > old:
            return f"{self.source} {value:.2f} > {th.entry(new):g}: {MEANING[new]}"
        cleared = th.entry(Level(new + 1)) - th.hysteresis
        return (f"{self.source} {value:.2f} <= {cleared:g} "
                f"({new.name.lower()}): {MEANING[new]}")
