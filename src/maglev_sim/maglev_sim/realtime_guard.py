"""What a real-time run does when the machine falls behind the rate: the late voltages, watched.

The capacity line at the start measures the machine once; a busy machine may
lose the rate later (seen: 1.40x at the start, then 24.7 % late voltages and
contact 1.7 s into the run). The guard counts every real-time step's late
voltages over a trailing window and says when their share exceeds a limit,
so the simulator can act, by the user's policy, before the vehicle is lost:

- ``warn``: a warning, on the log, ``/diagnostics`` and the event topic (again
  after the share has fallen below half the limit and risen once more);
- ``lockstep``: the same, and every later step waits for its answers (no
  voltage is late any more; the run goes on slower than real time);
- ``stop``: the same, and the run ends cleanly (bag closed, status 1).

Pure Python (no ROS): the simulator node feeds it one count per step.
"""

from __future__ import annotations

from collections import deque
from dataclasses import dataclass, field

POLICIES = ("warn", "lockstep", "stop")


@dataclass
class RealtimeGuard:
    """The share of late voltages over the last ``window`` steps against ``limit``."""

    window: int  #: steps
    limit: float  #: share of the voltages due over the window (0-1)
    points: int  #: control points (voltages due per step)
    _late: deque[int] = field(init=False, repr=False)
    _sum: int = field(default=0, init=False, repr=False)
    _armed: bool = field(default=True, init=False, repr=False)

    def __post_init__(self) -> None:
        if self.window < 1 or not 0.0 < self.limit < 1.0 or self.points < 1:
            raise ValueError(f"a real-time guard needs window >= 1, 0 < limit < 1 and points >= 1, got "
                             f"{self.window}, {self.limit}, {self.points}")
        self._late = deque(maxlen=self.window)

    @property
    def share(self) -> float:
        """Late voltages per voltage due over the steps seen of the window."""
        return self._sum / (len(self._late) * self.points) if self._late else 0.0

    def update(self, late: int) -> bool:
        """Count one step's late voltages; True when the share over a full window first exceeds the limit."""
        if len(self._late) == self.window:
            self._sum -= self._late[0]
        self._late.append(int(late))
        self._sum += int(late)
        if len(self._late) < self.window:
            return False
        if self._armed and self.share > self.limit:
            self._armed = False
            return True
        if not self._armed and self.share < 0.5 * self.limit:
            self._armed = True
        return False
