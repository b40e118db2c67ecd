"""The real-time guard: when the share of late voltages over its window passes the limit, once per episode."""

from __future__ import annotations

import pytest

from maglev_sim.realtime_guard import RealtimeGuard


def test_the_guard_fires_once_the_windows_share_exceeds_the_limit_and_rearms_below_half() -> None:
    guard = RealtimeGuard(window=10, limit=0.1, points=20)
    assert [guard.update(2) for _ in range(10)] == [False] * 10  # exactly 10 %: not above the limit
    assert guard.update(3) is True and guard.share == pytest.approx(21 / 200)
    assert not any(guard.update(3) for _ in range(20))  # the same episode: said once
    assert not any(guard.update(0) for _ in range(10)) and guard.share == 0.0  # below half: re-armed
    assert [guard.update(40) for _ in range(1)] == [True]  # a new episode


def test_a_partial_window_never_fires_and_bad_settings_are_refused() -> None:
    guard = RealtimeGuard(window=100, limit=0.05, points=4)
    assert not any(guard.update(4) for _ in range(99))  # every voltage late, but the window is not full yet
    assert guard.update(4) is True
    with pytest.raises(ValueError, match="0 < limit < 1"):
        RealtimeGuard(window=10, limit=1.5, points=4)
