"""Consecutive control steps of a stream, sent as one message.

The vibration streams (body accelerations, magnet forces) are sampled every
control period but read by monitors and recorders that need no per-step
latency. One message per stream and step made them the bulk of the network's
messages; a batch of ``size`` steps per message divides that cost by
``size`` and delays the monitor by ``size`` control periods at most.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class Batch:
    """``count`` samples from ``first_step`` on, one row per step in each series."""

    first_step: int
    first_time: float  #: s, sim time of the first sample
    count: int
    series: tuple[np.ndarray, ...]  #: each ``[count, width]``


class SampleBatcher:
    """Collects per-step rows of one or more series until ``size`` steps are held."""

    def __init__(self, size: int, widths: tuple[int, ...]) -> None:
        if size < 1:
            raise ValueError(f"a batch holds at least one step, got {size}")
        self.size = size
        self._rows = tuple(np.empty((size, width)) for width in widths)
        self._count = 0
        self._first: tuple[int, float] = (0, 0.0)

    def add(self, step: int, time: float, *rows: np.ndarray) -> Batch | None:
        """Add one step's rows (steps must be consecutive); the full batch once ``size`` are held."""
        if self._count == 0:
            self._first = (step, time)
        elif step != self._first[0] + self._count:
            raise ValueError(f"step {step} does not follow step {self._first[0] + self._count - 1} of the batch")
        for series, row in zip(self._rows, rows, strict=True):
            series[self._count] = row
        self._count += 1
        return self.flush() if self._count == self.size else None

    def flush(self) -> Batch | None:
        """The steps held so far as a batch (None when empty), and start a new one."""
        if self._count == 0:
            return None
        batch = Batch(self._first[0], self._first[1], self._count,
                      tuple(series[:self._count].copy() for series in self._rows))
        self._count = 0
        return batch
