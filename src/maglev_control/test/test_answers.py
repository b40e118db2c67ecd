"""Frame answering: the container's bank equals one controller per point, bit for bit."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from maglev_control.answers import BankAnswer, ControlPointAnswer
from maglev_control.pid import CascadePID, Gains, PIDBank, PIDParams

POINTS = 6


@dataclass
class Frame:
    step: int
    gap: np.ndarray
    gap_rate: np.ndarray
    acceleration: np.ndarray
    current: np.ndarray
    control_point_ids: list[int] = field(default_factory=lambda: list(range(POINTS)))


def params(k: int) -> PIDParams:
    return PIDParams(gains=Gains(kp=8000.0 + 100 * k, ki=4.0e4, kd=90.0, ka=1.0, kc=300.0), nominal_gap=0.01,
                     nominal_current=35.0 + k, resistance=0.5, voltage_limit=300.0, current_min=0.0,
                     current_max=70.0, dt=1e-3)


def frames(count: int, seed: int = 3) -> list[Frame]:
    rng = np.random.default_rng(seed)
    return [Frame(step, 0.01 + 1e-3 * rng.standard_normal(POINTS), rng.standard_normal(POINTS) * 0.01,
                  rng.standard_normal(POINTS), 35.0 + rng.standard_normal(POINTS)) for step in range(count)]


def test_bank_answers_equal_single_point_answers_including_repeats_nan_and_retuning() -> None:
    singles = [ControlPointAnswer(CascadePID(params(k)), k) for k in range(POINTS)]
    hosted = [4, 1, 5]  # a container hosts a subset, in any order
    bank = BankAnswer(PIDBank([params(k) for k in hosted]), hosted)
    run = frames(200)
    run[50].gap[1] = np.nan  # point 1 gets an unusable frame
    for frame in run:
        if frame.step == 120:
            new = params(5).with_gains(kp=20000.0)
            singles[5].controller.set_params(new)
            bank.bank.set_params(hosted.index(5), new)
        usable = {k for k in range(POINTS) if singles[k].answer(frame, k)}
        for _ in range(2 if frame.step % 7 == 0 else 1):  # a re-sent frame must not integrate twice
            bank.answer(frame)
        expected = [k for k in hosted if k in usable]
        assert list(bank.answered_ids) == expected
        assert list(bank.voltage) == [singles[k].voltage for k in expected]
        assert list(bank.current_reference) == [singles[k].current_reference for k in expected]
    assert bank.rejected == 1
    assert [bank.bank.integral[hosted.index(k)] for k in hosted] == [singles[k].controller.integral for k in hosted]


def test_a_lower_step_starts_a_new_run() -> None:
    bank = BankAnswer(PIDBank([params(0)]), [0])
    run = frames(30)
    for frame in run:
        bank.answer(frame)
    fresh = BankAnswer(PIDBank([params(0)]), [0])
    fresh.answer(run[0])
    bank.answer(run[0])
    assert list(bank.voltage) == list(fresh.voltage)
