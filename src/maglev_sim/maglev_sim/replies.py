"""The simulator's book of controller answers, with its per-message update compiled.

Every lockstep step takes one answer message per PID process; recording it
with NumPy cost a dozen small array operations (20-40 us per message, measured
for hs77). The compiled loop does the same, and the whole update with its
Python wrapper takes 7-10 us; it also counts the points that answered the
current frame, so "has everyone answered?" needs no array operation either.
"""

from __future__ import annotations

import math
import time

import numba
import numpy as np

__all__ = ["ReplyBook", "warm_up"]


@numba.njit(cache=True, nogil=True)
def take_replies(points, voltages, n, step, current_step, now, voltage, voltage_step, reply_step, answered,
                 last_answer_wall):
    """Record the answers ``(points[i], voltages[i])`` to frame ``step`` while frame ``current_step`` waits.

    Unknown ids and non-finite voltages are refused. A stale answer (to an older
    frame) only moves the point's ``reply_step``; the newest answer to a frame
    not in the future is the voltage to hold. Returns the counts (replies,
    stale, unknown, non-finite, points that newly answered the current frame).
    """
    replies = stale = unknown = not_finite = newly = 0
    for i in range(points.shape[0]):
        point, value = points[i], voltages[i]
        if point < 0 or point >= n:
            unknown += 1
            continue
        if not math.isfinite(value):
            not_finite += 1
            continue
        last_answer_wall[point] = now
        if step != current_step:
            reply_step[point] = max(reply_step[point], step)
            stale += 1
        else:
            reply_step[point] = step
            replies += 1
            if not answered[point]:
                answered[point] = True
                newly += 1
        if current_step >= step > voltage_step[point]:
            voltage[point], voltage_step[point] = value, step
    return replies, stale, unknown, not_finite, newly


class ReplyBook:
    """Which control points answered the current step, and what was refused.

    Keeps the voltages of the current step and the last voltage of each point
    (the hold used in real-time mode), plus the counters the diagnostics show.
    """

    def __init__(self, n_points: int, initial_voltage: np.ndarray) -> None:
        self.n = n_points
        self.voltage = initial_voltage.astype(np.float64).copy()
        self.voltage_step = np.full(n_points, -1, dtype=np.int64)  # frame the held voltage answers
        self.reply_step = np.full(n_points, -1, dtype=np.int64)  # latest frame each point answered at all
        self.answered = np.zeros(n_points, dtype=bool)
        self.answered_count = 0  # points in ``answered``
        self.last_answer_wall = np.full(n_points, time.monotonic())
        self.counts = {"replies": 0, "stale": 0, "late": 0, "rejected_nan": 0, "rejected_unknown": 0}

    def new_step(self) -> None:
        self.answered[:] = False
        self.answered_count = 0

    @property
    def all_answered(self) -> bool:
        """Every point answered the current frame."""
        return self.answered_count == self.n

    def take(self, step: int, current_step: int, points: np.ndarray, voltages: np.ndarray) -> None:
        """Record replies to frame ``step``; refuse NaN and unknown ids; count stale ones."""
        # Own copies in one type each: one compiled signature, whatever the message's arrays were.
        points = np.array(points, dtype=np.int64)
        voltages = np.array(voltages, dtype=np.float64)
        if points.shape != voltages.shape:
            raise ValueError(f"{len(points)} control point ids for {len(voltages)} voltages")
        replies, stale, unknown, not_finite, newly = take_replies(
            points, voltages, self.n, step, current_step, time.monotonic(), self.voltage, self.voltage_step,
            self.reply_step, self.answered, self.last_answer_wall)
        counts = self.counts
        counts["replies"] += replies
        counts["stale"] += stale
        counts["rejected_unknown"] += unknown
        counts["rejected_nan"] += not_finite
        self.answered_count += newly


def warm_up() -> None:
    """Compile (or load from numba's cache) the update, so a run's first answer does not wait for it."""
    ReplyBook(1, np.zeros(1)).take(0, 0, np.zeros(1, dtype=np.int64), np.zeros(1))
