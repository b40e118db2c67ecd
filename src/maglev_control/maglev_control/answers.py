"""Answering sensor frames: the per-frame bookkeeping around the control law.

The simulator re-sends a frame while it waits for late joiners, so an answer
must be cached and repeated without integrating twice; a frame with NaN
values for a point is refused for that point and leaves its state alone; a
frame with a lower step than the last one means a new run (state reset).
:class:`ControlPointAnswer` does this for one point (a standalone node),
:class:`BankAnswer` for many points at once with the vectorised bank (a
container), with bit-identical voltages. Pure: frames are any objects with
``step``, ``control_point_ids``, ``gap``, ``gap_rate``, ``acceleration`` and
``current`` sequences.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import numpy as np

from .pid import CascadePID, PIDBank


class ControlPointAnswer:
    """The voltage one control point gives for the latest frame."""

    def __init__(self, controller: CascadePID, control_point_id: int) -> None:
        self.controller = controller
        self.control_point_id = control_point_id
        self.last_step: int | None = None
        self.voltage = math.nan
        self.current_reference = math.nan
        self.rejected = 0

    def answer(self, frame: Any, index: int) -> bool:
        """Update for ``frame`` (this point at ``index``); False when its values are unusable."""
        if self.last_step is not None and frame.step == self.last_step:
            return True
        values = (frame.gap[index], frame.gap_rate[index], frame.acceleration[index], frame.current[index])
        if not all(math.isfinite(v) for v in values):
            self.rejected += 1
            return False
        if self.last_step is not None and frame.step < self.last_step:
            self.controller.reset()  # the simulator started a new run
        self.voltage = self.controller.update(*values)
        self.current_reference = self.controller.last_current_reference
        self.last_step = frame.step
        return True


class BankAnswer:
    """The voltages of many control points for the latest frame, computed together."""

    def __init__(self, bank: PIDBank, control_point_ids: Sequence[int]) -> None:
        self.bank = bank
        self.ids = np.asarray(control_point_ids, dtype=np.int64)
        self.last_step: int | None = None
        self.rejected = 0
        self._frame_ids: bytes | None = None
        self._rows = np.zeros(0, dtype=np.int64)
        self._take: slice | np.ndarray = self._rows
        self._present = np.zeros(len(self.ids), dtype=bool)
        self.answered_ids = self.ids[:0]
        self.voltage = np.zeros(0)
        self.current_reference = np.zeros(0)

    def _locate(self, frame_ids: Sequence[int]) -> None:
        """Where each hosted point sits in the frame (cached while the frame layout stays)."""
        ids = np.asarray(frame_ids)
        key = ids.tobytes() + ids.dtype.str.encode()
        if key == self._frame_ids:
            return
        position = {int(point): row for row, point in enumerate(ids)}
        self._present = np.array([int(p) in position for p in self.ids], dtype=bool)
        self._rows = np.array([position.get(int(p), 0) for p in self.ids], dtype=np.int64)
        contiguous = len(self._rows) and np.array_equal(self._rows, np.arange(self._rows[0],
                                                                              self._rows[0] + len(self._rows)))
        # The usual case, a slice of the frame in order: read it as a view instead of gathering.
        self._take = slice(int(self._rows[0]), int(self._rows[0]) + len(self._rows)) \
            if contiguous and self._present.all() else self._rows
        self._frame_ids = key

    def answer(self, frame: Any) -> None:
        """Update for ``frame``; afterwards ``answered_ids``/``voltage``/``current_reference`` hold the answer."""
        if self.last_step is not None and frame.step == self.last_step:
            return
        self._locate(frame.control_point_ids)
        gap, gap_rate, accel, current = (np.asarray(getattr(frame, name), dtype=np.float64)[self._take]
                                         for name in ("gap", "gap_rate", "acceleration", "current"))
        # NaN or inf in any input makes the sum non-finite (finite sensor values cannot overflow it).
        usable = self._present & np.isfinite(gap + gap_rate + accel + current)
        if self.last_step is not None and frame.step < self.last_step:
            self.bank.integral[:] = 0.0  # the simulator started a new run
        self.last_step = frame.step
        if usable.all():
            self.voltage = self.bank.update(gap, gap_rate, accel, current)
            self.answered_ids, self.current_reference = self.ids, self.bank.last_current_reference
            return
        before = self.bank.integral.copy()
        voltage = self.bank.update(gap, gap_rate, accel, current)
        self.bank.integral = np.where(usable, self.bank.integral, before)
        self.rejected += int((~usable).sum())
        self.answered_ids = self.ids[usable]
        self.voltage = voltage[usable]
        self.current_reference = self.bank.last_current_reference[usable]
