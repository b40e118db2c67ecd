"""How long a test may wait, on a machine of whatever speed the day gives.

The root ``conftest.py`` measures the machine once per test run (a fixed
amount of plain Python work on every core) against the same work on the
development machine, and exports the ratio as ``MAGLEV_TEST_PACE`` (never
below 1). Every timeout of the system tests goes through :func:`scaled`, and
the waits on processes and messages extend while the awaited thing makes
progress (new output, new messages), so a slow day makes the suite slower,
not red. A timeout is a safety net for a hang, never a speed requirement.
"""

from __future__ import annotations

import os
import time
from collections.abc import Callable, Hashable

PACE_VARIABLE = "MAGLEV_TEST_PACE"
PATIENCE_CAP = 20  # timeouts a wait may last in all while progress keeps extending it


def pace() -> float:
    """This run's slowness against the development machine (1.0 or more)."""
    try:
        return max(1.0, float(os.environ.get(PACE_VARIABLE, "1")))
    except ValueError:
        return 1.0


def scaled(seconds: float) -> float:
    """``seconds`` of a normal day, on today's machine."""
    return seconds * pace()


class Patience:
    """A wait's deadline, ``scaled(timeout)`` away, that moves on while ``progress()`` changes.

    ``progress`` returns anything comparable (a count of output lines or of
    messages): each change restarts the timeout, so a slow but working
    process is waited for. A cap of :data:`PATIENCE_CAP` timeouts in all
    still ends a wait on something that keeps talking but never arrives.
    """

    def __init__(self, timeout: float, progress: Callable[[], Hashable] | None = None) -> None:
        self.timeout = scaled(timeout)
        self._progress = progress
        self._seen = progress() if progress is not None else None
        now = time.monotonic()
        self._deadline = now + self.timeout
        self._cap = now + PATIENCE_CAP * self.timeout

    def expired(self) -> bool:
        """Whether the wait has lasted ``timeout`` without progress (or the cap)."""
        now = time.monotonic()
        if self._progress is not None:
            seen = self._progress()
            if seen != self._seen:
                self._seen, self._deadline = seen, now + self.timeout
        return now >= min(self._deadline, self._cap)

    def remaining(self) -> float:
        """Seconds to the current deadline (0 when expired)."""
        return max(0.0, min(self._deadline, self._cap) - time.monotonic())

    def describe(self) -> str:
        """How long was waited, for a failure message."""
        return f"{self.timeout:.0f} s without progress (pace {pace():.2f})" if self._progress is not None \
            else f"{self.timeout:.0f} s (pace {pace():.2f})"
