"""Batches of consecutive steps for the vibration streams."""

from __future__ import annotations

import numpy as np
import pytest

from maglev_sim.batching import SampleBatcher


def test_full_batches_hold_consecutive_rows_and_flush_sends_the_rest() -> None:
    batcher = SampleBatcher(3, (2, 1))
    batches = [batcher.add(step, step * 1e-3, np.array([step, -step]), np.array([10.0 * step]))
               for step in range(7)]
    full = [b for b in batches if b is not None]
    assert [b.first_step for b in full] == [0, 3] and all(b.count == 3 for b in full)
    assert np.array_equal(full[1].series[0], [[3, -3], [4, -4], [5, -5]])
    assert full[1].first_time == pytest.approx(3e-3)
    rest = batcher.flush()
    assert rest.first_step == 6 and rest.count == 1 and np.array_equal(rest.series[1], [[60.0]])
    assert batcher.flush() is None


def test_a_skipped_step_is_refused() -> None:
    batcher = SampleBatcher(4, (1,))
    batcher.add(0, 0.0, np.zeros(1))
    with pytest.raises(ValueError, match="step 2 does not follow step 0"):
        batcher.add(2, 2e-3, np.zeros(1))
