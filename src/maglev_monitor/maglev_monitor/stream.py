"""Step-ordered monitoring of the simulator's message streams (no ROS).

The simulator publishes, per control step, one body-acceleration message and
one magnet-force message.  The monitor's result must depend only on what
those messages contain -- never on when or in which interleaving they
arrive -- so that a bag replayed into a fresh monitor reproduces the live
run exactly.  Hence:

- samples are joined by ``step`` and fed to the rolling :class:`Monitor` in
  step order; the window end of an update is the stamp of its last sample;
- a step already fed, or older than one already received on the same topic,
  is a duplicate (the lockstep simulator re-sends frames) and is dropped;
- a step is final once every topic has delivered it or a later step (each
  topic arrives in order, as DDS delivers one writer's samples); if a topic
  skipped it, it is lost;
- hops fall on the same steps as for a monitor fed from step 0 (window ends
  at ``window - 1 + k hop``): a monitor that joins late starts at the next
  hop boundary and skips the steps before it, so its updates are a subset of
  the full run's, equal value for value;
- lost steps are filled: a short run (``max_gap_fill`` steps) by linear
  interpolation between its neighbours, a longer one by NaN, which makes the
  affected channels read invalid until the window has passed the hole --
  never a DN of invented data.  At most one window of filler is inserted,
  which flushes every real sample; the stamps keep the true time.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from .config import MonitorConfig
from .critical import FloatArray
from .linearity import MAGNET_KEYS, MagnetLayout
from .rolling import Monitor, MonitorUpdate
from .sources import (
    ACCELERATIONS,
    FORCES,
    Binding,
    Layout,
    bind_accelerations,
    bind_forces,
    channels_of,
    check_vehicle,
    read_accelerations,
    read_forces,
)

#: the key of a force message's magnet rows among a step's values
MAGNETS = "\0magnets"


def magnet_layout(layout: Layout) -> MagnetLayout:
    """The magnet part's view of the layout: each point's kind and converter current range."""
    points = layout.control_points
    return MagnetLayout(tuple(p.kind for p in points), *(np.array([getattr(p, key) for p in points], dtype=float)
                                                         for key in ("current_min", "current_max", "voltage_limit")))


@dataclass(frozen=True)
class StreamUpdate:
    """One hop's results, stamped with the simulation time of the window end."""

    stamp_ns: int  #: sim time of the window's last sample
    step: int  #: step of the window's last sample
    update: MonitorUpdate


@dataclass
class StreamCounters:
    """What the stream handling did, for diagnostics."""

    steps: int = 0  #: real steps fed to the monitor
    duplicates: int = 0  #: messages dropped as already seen
    lost: int = 0  #: steps filled in (missing or incomplete)
    interpolated: int = 0  #: of those, filled by interpolation
    skipped: int = 0  #: steps before the first hop boundary of a monitor that joined late

    def as_dict(self) -> dict[str, int]:
        return {"steps": self.steps, "duplicates": self.duplicates, "lost_steps": self.lost,
                "interpolated_steps": self.interpolated, "skipped_steps": self.skipped}


class StreamMonitor:
    """Joins the acceleration and force streams by step and runs the rolling monitor."""

    def __init__(self, config: MonitorConfig, layout: Layout, max_gap_fill: int = 5, workers: int = 1,
                 worker_niceness: int = 0) -> None:
        check_vehicle(config, layout)
        self.config, self.layout, self.max_gap_fill = config, layout, max_gap_fill
        self.monitor = Monitor(config, workers=workers, worker_niceness=worker_niceness,
                               magnets=magnet_layout(layout))
        self.names = [c.name for c in config.channels]
        #: with the magnet part each step's row ends with every point's gap, current and force
        self.magnet_points = len(layout.control_points) if self.monitor.magnets is not None else 0
        self._point_index = {p.id: k for k, p in enumerate(layout.control_points)}
        self.topics = tuple(t for t in (ACCELERATIONS, FORCES)
                            if channels_of(config, t) or (t == FORCES and self.magnet_points))
        self.counters = StreamCounters()
        self._last_on_topic = dict.fromkeys(self.topics, -1)
        self._pending: dict[int, dict[str, dict[str, FloatArray]]] = {}
        self._stamps: dict[int, int] = {}
        self._bound: dict[str, tuple[tuple, list[Binding]]] = {}
        self._next_step: int | None = None
        self.first: tuple[int, int] | None = None  #: (step, stamp_ns) of the first sample fed
        self._last: tuple[int, FloatArray] | None = None  # (stamp_ns, row) of the last real step
        self._rows: list[FloatArray] = []
        self._row_stamps: list[int] = []
        self._row_steps: list[int] = []

    # ------------------------------------------------------------ input
    def accelerations(self, step: int, stamp_ns: int, names: Sequence[str], kinds: Sequence[str],
                      vertical: ArrayLike, lateral: ArrayLike) -> list[StreamUpdate]:
        """One body-acceleration message; returns the updates it completes."""
        return self.acceleration_rows(step, [stamp_ns], names, kinds, np.atleast_2d(vertical),
                                      np.atleast_2d(lateral))

    def forces(self, step: int, stamp_ns: int, ids: Sequence[int], force: ArrayLike, gap: ArrayLike | None = None,
               current: ArrayLike | None = None, voltage: ArrayLike | None = None) -> list[StreamUpdate]:
        """One magnet-force message; returns the updates it completes."""
        rows = [None if a is None else np.atleast_2d(a) for a in (gap, current, voltage)]
        return self.force_rows(step, [stamp_ns], ids, np.atleast_2d(force), *rows)

    def acceleration_rows(self, step: int, stamps_ns: Sequence[int], names: Sequence[str], kinds: Sequence[str],
                          vertical: FloatArray, lateral: FloatArray) -> list[StreamUpdate]:
        """``[samples, bodies]`` rows of consecutive steps from ``step`` (a batched message), each
        taken as its own message; the channels are read from all rows at once."""
        if ACCELERATIONS not in self.topics:
            return []
        bindings = self._binding(ACCELERATIONS, (tuple(names), tuple(kinds)),
                                 lambda: bind_accelerations(self.config, names, kinds))
        return self._take_rows(ACCELERATIONS, step, stamps_ns, read_accelerations(bindings, vertical, lateral))

    def force_rows(self, step: int, stamps_ns: Sequence[int], ids: Sequence[int], force: FloatArray,
                   gap: FloatArray | None = None, current: FloatArray | None = None,
                   voltage: FloatArray | None = None) -> list[StreamUpdate]:
        """``[samples, control points]`` rows of consecutive steps from ``step`` (see :meth:`acceleration_rows`).

        ``gap``, ``current`` and ``voltage`` (same shape; absent in bags from before them) feed the magnet part.
        """
        if FORCES not in self.topics:
            return []
        bindings = self._binding(FORCES, (tuple(ids),), lambda: bind_forces(self.config, self.layout, ids))
        channels = read_forces(bindings, force)
        if self.magnet_points:
            channels[MAGNETS] = self._magnet_rows(ids, gap, current, force, voltage)
        return self._take_rows(FORCES, step, stamps_ns, channels)

    def _magnet_rows(self, ids: Sequence[int], *parts: FloatArray | None) -> FloatArray:
        """Per sample: every layout point's gap, current, force and voltage (NaN where the message lacks them)."""
        m, n = self.magnet_points, parts[2].shape[0]
        rows = np.full((n, len(MAGNET_KEYS), m), np.nan)
        columns = [self._point_index.get(int(i), -1) for i in ids]
        known = np.array([c >= 0 for c in columns])
        if known.any():
            target = np.array([c for c in columns if c >= 0])
            for part, values in enumerate(parts):
                if values is not None and np.shape(values)[-1] == len(ids):
                    rows[:, part, target] = np.asarray(values, dtype=float)[:, known]
        return rows.reshape(n, len(MAGNET_KEYS) * m)

    # ------------------------------------------------------------ joining
    def _binding(self, topic: str, key: tuple, make) -> list[Binding]:
        """Bindings for this message's element list, rebuilt only when it changes."""
        cached = self._bound.get(topic)
        if cached is None or cached[0] != key:
            cached = (key, make())
            self._bound[topic] = cached
        return cached[1]

    def _take_rows(self, topic: str, step: int, stamps_ns: Sequence[int],
                   channels: dict[str, FloatArray]) -> list[StreamUpdate]:
        """Row k of every channel's samples is step ``step + k``."""
        updates: list[StreamUpdate] = []
        for k, stamp_ns in enumerate(stamps_ns):
            updates += self._take(topic, step + k, stamp_ns, {name: values[k] for name, values in channels.items()})
        return updates

    def _take(self, topic: str, step: int, stamp_ns: int, values: dict[str, float]) -> list[StreamUpdate]:
        if step <= self._last_on_topic[topic] or (self._next_step is not None and step < self._next_step):
            self.counters.duplicates += 1
            return []
        self._last_on_topic[topic] = step
        self._pending.setdefault(step, {})[topic] = values
        self._stamps.setdefault(step, stamp_ns)
        return self._release()

    def _release(self) -> list[StreamUpdate]:
        """Feed every final step, in step order."""
        settled = min(self._last_on_topic.values())
        updates: list[StreamUpdate] = []
        for step in sorted(s for s in self._pending if s <= settled):
            parts, stamp_ns = self._pending.pop(step), self._stamps.pop(step)
            if len(parts) < len(self.topics):
                continue  # one topic lost it: the gap is filled when the next full step arrives
            values = {k: v for part in parts.values() for k, v in part.items()}
            row = np.array([values[name] for name in self.names], dtype=float)
            if self.magnet_points:
                row = np.concatenate([row, values[MAGNETS]])
            updates += self._feed(step, stamp_ns, row)
        return updates

    # ------------------------------------------------------------ feeding
    def _feed(self, step: int, stamp_ns: int, row: FloatArray) -> list[StreamUpdate]:
        if self.first is None:
            if step % self.config.hop_samples:  # not a hop boundary: wait for one (see module doc)
                self.counters.skipped += 1
                self._next_step = step + 1
                return []
            self.first = (step, stamp_ns)
        if self._next_step is not None and step > self._next_step and self._last is not None:
            self._fill(step, stamp_ns, row)
        self._queue(step, stamp_ns, row)
        self._last = (stamp_ns, row)
        self._next_step = step + 1
        self.counters.steps += 1
        return self._flush()

    def _fill(self, step: int, stamp_ns: int, row: FloatArray) -> None:
        """Fill the steps between the last fed one and ``step`` (see module doc)."""
        missing = step - self._next_step
        self.counters.lost += missing
        last_stamp, last_row = self._last
        first = self._next_step - 1  # step of last_row
        interpolate = missing <= self.max_gap_fill
        if interpolate:
            self.counters.interpolated += missing
        for k in range(max(self._next_step, step - self.config.window_samples), step):
            frac = (k - first) / (step - first)
            filler = last_row + frac * (row - last_row) if interpolate else np.full_like(row, np.nan)
            self._queue(k, int(round(last_stamp + frac * (stamp_ns - last_stamp))), filler)

    def _queue(self, step: int, stamp_ns: int, row: FloatArray) -> None:
        self._rows.append(row)
        self._row_stamps.append(stamp_ns)
        self._row_steps.append(step)

    def _flush(self) -> list[StreamUpdate]:
        """Push whole hops into the monitor; each update ends at its last pushed row."""
        updates = []
        while len(self._rows) >= (need := self.monitor.samples_to_next_hop()):
            block = np.stack(self._rows[:need])
            samples = {name: block[:, i] for i, name in enumerate(self.names)}
            if self.magnet_points:
                m, first = self.magnet_points, len(self.names)
                for part, key in enumerate(MAGNET_KEYS):
                    samples[key] = block[:, first + part * m:first + (part + 1) * m]
            (update,) = self.monitor.push(samples)
            updates.append(StreamUpdate(self._row_stamps[need - 1], self._row_steps[need - 1], update))
            del self._rows[:need], self._row_stamps[:need], self._row_steps[:need]
        return updates
