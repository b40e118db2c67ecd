"""The magnet-linearity alarm: the magnet value over a short trailing window, sample by sample.

A CDN needs a full window (8 s) before its first value and reads a window
once a second; a vehicle driven into its magnets' nonlinear range (a gain
near the stability bound, a deep defect, short waves near contact) can be
lost within a second.  So the magnet value (:mod:`maglev_monitor.linearity`:
the force share outside a linear law in current and gap, plus the share of
samples at a current limit) is also formed over the last ``alarm_window_s``
of every point's gap, current and force, every ``alarm_step_s``, and its
peak over the last ``alarm_hold_s`` goes through the CDN's level state
machine (WARNING above 0.1, CRITICAL above 0.2).  It is raised on the alarm
topic as source ``magnet_linearity``; its lead time before a loss is
measured on the calibration corpus.
"""

from __future__ import annotations

import dataclasses
import math
from collections import deque
from collections.abc import Sequence

import numpy as np
from numpy.typing import ArrayLike

from .alarm import AlarmStateMachine, AlarmThresholds, Level
from .gap_margin import GapAlarm
from .linearity import MAGNET_KEYS, MAGNET_SOURCE, MagnetConfig, MagnetLayout, magnet_value

MEANING = {Level.NORMAL: "magnets within a linear law",
           Level.WARNING: "magnets outside their linear range: high attention required",
           Level.CRITICAL: "magnets far outside their linear range: vibration may be unstable"}


class MagnetAlarm:
    """Level of the magnet value over a trailing window, fed every point's gap, current and force in step order."""

    def __init__(self, layout: MagnetLayout, names: Sequence[str], config: MagnetConfig,
                 thresholds: AlarmThresholds, sample_period: float) -> None:
        self.layout, self.names, self.config = layout, tuple(names), config
        self.window = max(3, round(config.alarm_window_s / sample_period))
        self.every = max(1, round(config.alarm_step_s / sample_period))
        self.held = deque(maxlen=max(1, round(config.alarm_hold_s / config.alarm_step_s)))
        self.rows = np.full((len(MAGNET_KEYS), self.window, layout.points), np.nan)  # circular: order is immaterial
        self.machine = AlarmStateMachine(MAGNET_SOURCE, thresholds)
        self.seen = 0  #: samples taken
        self.last_step = -1
        self.largest = 0.0  #: largest value so far
        self.last_reason = ""

    def push(self, first_step: int, stamps_ns: Sequence[int], gap: ArrayLike, current: ArrayLike,
             force: ArrayLike, voltage: ArrayLike | None = None) -> list[GapAlarm]:
        """Consecutive samples from ``first_step`` (``[samples, points]`` each; no voltage: older data, only the
        current limits count); returns the level changes."""
        start = max(0, self.last_step + 1 - first_step)
        blocks = [np.atleast_2d(np.asarray(a, dtype=float))[start:] for a in (gap, current, force)]
        blocks.append(np.full_like(blocks[0], np.nan) if voltage is None
                      else np.atleast_2d(np.asarray(voltage, dtype=float))[start:])
        alarms = []
        for k in range(blocks[0].shape[0]):
            slot = self.seen % self.window
            for part, block in enumerate(blocks):
                self.rows[part, slot] = block[k]
            self.seen += 1
            step = first_step + start + k
            self.last_step = step
            if self.seen >= self.window and (step + 1) % self.every == 0:
                alarm = self._evaluate(step, int(stamps_ns[start + k]))
                if alarm is not None:
                    alarms.append(alarm)
        return alarms

    def _evaluate(self, step: int, stamp_ns: int) -> GapAlarm | None:
        value, self.last_reason = magnet_value(self.layout, self.config, *self.rows)
        if not math.isfinite(value):
            return None
        self.largest = max(self.largest, value)
        self.held.append(value)
        event = self.machine.update(max(self.held), time=stamp_ns * 1e-9)
        if event is None:
            return None
        th = self.machine.thresholds
        rising = event.level > event.previous
        threshold = th.entry(event.level) if rising else th.entry(Level(event.level + 1)) - th.hysteresis
        text = (f"magnet linearity {event.value:.2f} {'>' if rising else '<='} {threshold:g} over the last "
                f"{self.config.alarm_window_s:g} s ({self.last_reason}): {MEANING[event.level]}")
        return GapAlarm(dataclasses.replace(event, text=text), step, stamp_ns, threshold, ())


def magnet_alarm_of(layout, config: MagnetConfig, thresholds: AlarmThresholds) -> MagnetAlarm:
    """The magnet alarm of a vehicle layout (``maglev_monitor.sources.Layout``), in layout order."""
    from .stream import magnet_layout

    return MagnetAlarm(magnet_layout(layout), [p.name for p in layout.control_points], config, thresholds,
                       layout.control_period)
