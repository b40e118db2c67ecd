"""Alarm state machine and CDN combination."""

from __future__ import annotations

import math

import numpy as np
import pytest

from maglev_monitor.alarm import AlarmStateMachine, AlarmThresholds, Level
from maglev_monitor.cdn import CdnComponent, combine
from maglev_monitor.dn import DnResult

N, W, C = Level.NORMAL, Level.WARNING, Level.CRITICAL


def levels(series: list[float], hysteresis: float = 0.01) -> list[tuple[Level, Level]]:
    machine = AlarmStateMachine("CDN", AlarmThresholds(0.1, 0.2, hysteresis))
    return [(e.previous, e.level) for e in machine.feed(series)]


def test_crossings_up_and_down() -> None:
    series = [0.05, 0.09, 0.12, 0.15, 0.23, 0.25, 0.21, 0.18, 0.12, 0.08, 0.05]
    assert levels(series) == [(N, W), (W, C), (C, W), (W, N)]


def test_thresholds_are_inclusive_upper_bounds() -> None:
    assert levels([0.1, 0.2]) == [(N, W)]
    assert levels([0.1000001]) == [(N, W)]
    assert levels([0.2000001]) == [(N, C)]


def test_hysteresis_band_is_honoured() -> None:
    # 0.195 and 0.191 are within 0.01 of 0.2: stay CRITICAL; 0.19 leaves.
    assert levels([0.25, 0.195, 0.191, 0.19]) == [(N, C), (C, W)]
    assert levels([0.15, 0.095, 0.091, 0.09]) == [(N, W), (W, N)]
    # Without hysteresis the first value below the threshold leaves.
    assert levels([0.25, 0.195], hysteresis=0.0) == [(N, C), (C, W)]


def test_large_drop_skips_levels() -> None:
    assert levels([0.3, 0.05]) == [(N, C), (C, N)]
    assert levels([0.3, 0.15]) == [(N, C), (C, W)]


def test_no_chatter_when_dithering_around_threshold() -> None:
    rng = np.random.default_rng(1)
    series = list(0.1 + rng.uniform(-0.005, 0.005, 500))
    assert levels(series) == [(N, W)]
    series = list(0.2 + 0.004 * np.sin(np.arange(1, 300)))
    assert levels(series) == [(N, C)]


def test_invalid_values_do_not_change_level() -> None:
    machine = AlarmStateMachine("carbody_vertical_accel")
    assert machine.update(0.25) is not None
    assert machine.update(math.nan, valid=False, reason="flat: constant signal") is None
    assert machine.update(0.01, valid=False, reason="too short") is None
    assert machine.level == C
    assert machine.last_invalid_reason == "too short"
    event = machine.update(0.01)
    assert event is not None and event.level == N
    assert machine.last_invalid_reason == ""


def test_event_text_is_operator_readable() -> None:
    machine = AlarmStateMachine("CDN")
    up = machine.update(0.23, time=12.0)
    assert up is not None and up.time == 12.0
    assert up.text == "CDN 0.23 > 0.2: vibration may be unstable"
    down = machine.update(0.15)
    assert down is not None
    assert down.text == "CDN 0.15 <= 0.19 (warning): high attention required"


def test_bad_thresholds_rejected() -> None:
    with pytest.raises(ValueError):
        AlarmThresholds(0.2, 0.1)
    with pytest.raises(ValueError):
        AlarmThresholds(0.1, 0.2, 0.15)


def _dn(value: float) -> DnResult:
    return DnResult(value, True)


DNS = {"a": _dn(0.1), "b": _dn(0.3), "c": _dn(0.2), "bad": DnResult.invalid("flat")}
ABC = [CdnComponent("a"), CdnComponent("b"), CdnComponent("c")]


def test_weighted_mean_equal_weights() -> None:
    result = combine(DNS, ABC, "weighted_mean")
    assert result.valid and result.value == pytest.approx(0.2)
    assert result.used == ("a", "b", "c") and result.missing == ()


def test_weighted_mean_with_weights() -> None:
    comps = [CdnComponent("a", 3.0), CdnComponent("b", 1.0)]
    assert combine(DNS, comps).value == pytest.approx((0.3 + 0.3) / 4.0)


def test_rms_rule() -> None:
    comps = [CdnComponent("a", 1.0), CdnComponent("b", 3.0)]
    expected = math.sqrt((0.01 + 3 * 0.09) / 4.0)
    assert combine(DNS, comps, "rms").value == pytest.approx(expected)


def test_max_rule_ignores_zero_weight() -> None:
    comps = [CdnComponent("a"), CdnComponent("b", 0.0), CdnComponent("c")]
    assert combine(DNS, comps, "max").value == pytest.approx(0.2)


def test_invalid_components_are_dropped_and_reported() -> None:
    comps = [*ABC, CdnComponent("bad"), CdnComponent("absent")]
    result = combine(DNS, comps, "weighted_mean")
    assert result.valid and result.value == pytest.approx(0.2)
    assert result.missing == ("bad", "absent")
    assert "bad" in result.reason


def test_too_few_valid_components_is_invalid() -> None:
    result = combine(DNS, [CdnComponent("a"), CdnComponent("bad")], min_components=2)
    assert not result.valid and math.isnan(result.value)
    assert "missing: bad" in result.reason


def test_unknown_rule_rejected() -> None:
    with pytest.raises(ValueError, match="unknown CDN rule"):
        combine(DNS, ABC, "median")
