"""The simulator's reply book: the compiled update against a plain NumPy statement of the same rules."""

from __future__ import annotations

import numpy as np
import pytest

from maglev_sim.replies import ReplyBook


class ReferenceBook:
    """The rules in NumPy, one array operation each (how the book was first written)."""

    def __init__(self, n: int, initial: np.ndarray) -> None:
        self.n, self.voltage = n, initial.astype(np.float64).copy()
        self.voltage_step = np.full(n, -1, dtype=np.int64)
        self.reply_step = np.full(n, -1, dtype=np.int64)
        self.answered = np.zeros(n, dtype=bool)
        self.counts = {"replies": 0, "stale": 0, "late": 0, "rejected_nan": 0, "rejected_unknown": 0}

    def new_step(self) -> None:
        self.answered[:] = False

    def take(self, step: int, current_step: int, points: np.ndarray, voltages: np.ndarray) -> None:
        points, voltages = np.asarray(points, dtype=np.intp), np.asarray(voltages, dtype=np.float64)
        known = (points >= 0) & (points < self.n)
        usable = known & np.isfinite(voltages)
        self.counts["rejected_unknown"] += int(np.count_nonzero(~known))
        self.counts["rejected_nan"] += int(np.count_nonzero(known & ~usable))
        points, voltages = points[usable], voltages[usable]
        if step != current_step:
            self.reply_step[points] = np.maximum(self.reply_step[points], step)
            self.counts["stale"] += len(points)
        else:
            self.reply_step[points] = step
            self.counts["replies"] += len(points)
            self.answered[points] = True
        if current_step >= step:
            newer = step > self.voltage_step[points]
            self.voltage[points[newer]], self.voltage_step[points[newer]] = voltages[newer], step


def random_replies(rng: np.random.Generator, n: int, steps: int):
    """Per step: several messages answering this, an older or a future frame, some ids unknown, some NaN."""
    for current in range(steps):
        messages = []
        for _ in range(rng.integers(1, 5)):
            points = rng.permutation(n)[: rng.integers(0, n + 1)]  # distinct ids, as one sender's are
            if rng.random() < 0.2:
                points = np.append(points, rng.choice([-1, n, n + 7]))
            voltages = rng.normal(0.0, 50.0, len(points))
            voltages[rng.random(len(points)) < 0.1] = rng.choice([np.nan, np.inf, -np.inf])
            step = current + int(rng.choice([0, 0, 0, -1, -3, 1]))
            messages.append((step, points.astype(rng.choice([np.uint16, np.int64, np.int32])), voltages))
        yield current, messages


@pytest.mark.parametrize("seed", range(5))
def test_compiled_book_keeps_the_same_record_as_the_numpy_rules(seed: int) -> None:
    n, rng = 12, np.random.default_rng(seed)
    initial = rng.normal(100.0, 5.0, n)
    book, reference = ReplyBook(n, initial), ReferenceBook(n, initial)
    for current, messages in random_replies(rng, n, steps=60):
        book.new_step()
        reference.new_step()
        for step, points, voltages in messages:
            if step < 0:
                continue
            book.take(step, current, points, voltages)
            reference.take(step, current, points, voltages)
            for name in ("voltage", "voltage_step", "reply_step", "answered"):
                np.testing.assert_array_equal(getattr(book, name), getattr(reference, name), err_msg=name)
            assert book.counts == reference.counts
            assert book.answered_count == int(reference.answered.sum())
            assert book.all_answered == bool(reference.answered.all())


def test_every_point_answering_completes_the_step_and_a_new_step_starts_empty() -> None:
    book = ReplyBook(3, np.zeros(3))
    book.take(0, 0, np.array([0, 2], dtype=np.uint16), np.array([1.0, 2.0]))
    assert not book.all_answered
    book.take(0, 0, np.array([2, 1]), np.array([5.0, 3.0]))  # point 2 again: not counted twice, first kept
    assert book.all_answered and book.answered_count == 3
    np.testing.assert_array_equal(book.voltage, [1.0, 3.0, 2.0])
    book.new_step()
    assert not book.all_answered and not book.answered.any()


def test_ids_and_voltages_of_different_lengths_are_an_error() -> None:
    with pytest.raises(ValueError, match="2 control point ids for 1 voltages"):
        ReplyBook(3, np.zeros(3)).take(0, 0, np.array([0, 1]), np.array([1.0]))
