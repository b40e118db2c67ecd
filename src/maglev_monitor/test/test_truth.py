"""Ground truth of nonlinearity (the twin's share) and the magnet force share the monitor computes."""

from __future__ import annotations

import math

import numpy as np
import pytest

from maglev_monitor.config import load_config
from maglev_monitor.linearity import DN_SCALE, force_share, magnet_linearity, saturation_share
from maglev_monitor.truth import (
    WindowTruth,
    combine_shares,
    ground_truth,
    nonlinearity_share,
    run_pair,
    share_of_quadratic,
    window_bounds,
)

T = np.arange(0.0, 8.0, 1e-3)  #: 8 s at 1 kHz: whole periods of 1 Hz and 2 Hz


@pytest.mark.parametrize("coefficient", [0.01, 0.1, 0.5, 2.0])
def test_a_known_quadratic_term_gives_its_analytic_share(coefficient: float) -> None:
    x = 1.5 * np.cos(2.0 * np.pi * T)
    share = nonlinearity_share(x + coefficient * x * x, x)
    assert share == pytest.approx(share_of_quadratic(1.5, coefficient), rel=1e-9)
    # small terms: the share is the quadratic's RMS over the linear part's, a A^2 sqrt(3/8) / (A / sqrt 2)
    if coefficient <= 0.01:
        assert share == pytest.approx(coefficient * 1.5 * math.sqrt(0.75), rel=0.01)


def test_a_signal_against_itself_and_shares_that_cannot_be_measured() -> None:
    x = np.sin(2.0 * np.pi * 3.0 * T) + 0.2 * np.sin(2.0 * np.pi * 7.0 * T)
    assert nonlinearity_share(x, x) == 0.0
    assert math.isnan(nonlinearity_share(np.ones(10), np.zeros(10)))  # no response to compare
    with pytest.raises(ValueError, match="shape"):
        nonlinearity_share(x, x[:-1])
    assert combine_shares({"a": 0.1, "b": 0.3, "c": math.nan}, {"a": 1.0, "b": 3.0, "c": 1.0}) == pytest.approx(0.25)
    assert math.isnan(combine_shares({}, {"a": 1.0}))


def test_windows_end_where_the_monitor_updates() -> None:
    assert window_bounds(10_000, 8_000, 1_000) == [(0, 8_000), (1_000, 9_000), (2_000, 10_000)]
    assert window_bounds(7_999, 8_000, 1_000) == []


def test_labels_follow_the_share_and_the_twin() -> None:
    assert WindowTruth(8.0, 0.005).label() == "linear"
    assert WindowTruth(8.0, 0.05).label() == "between"
    assert WindowTruth(8.0, 0.001, twin_out_of_range=True).label() == "nonlinear"
    assert WindowTruth(8.0, math.nan, twin_lost=True).forced_nonlinear


def test_a_plane_in_current_and_gap_has_no_force_share_and_a_square_law_has_its_own() -> None:
    rng = np.random.default_rng(1)
    current = 30.0 + rng.normal(0.0, 1.0, (4000, 3))
    gap = 0.01 + rng.normal(0.0, 1e-4, (4000, 3))
    assert force_share(gap, current, 100.0 + 5.0 * current - 3e4 * gap) < 1e-9
    # F = i^2 for a small sine of i: the second-order part is the square's second harmonic
    i = 30.0 + 3.0 * np.sin(2.0 * np.pi * T)
    share = force_share(np.full_like(i, 0.01), i, i * i)
    # i^2 = 900 + 180 s + 9 s^2: the plane takes 180 s, the second order 9 (s^2 - 1/2), RMS 9 / sqrt 8
    # against RMS(F)
    expected = (9.0 / math.sqrt(8.0)) / math.sqrt((180.0 ** 2) / 2.0 + 81.0 / 8.0)
    assert share == pytest.approx(expected, rel=1e-6)
    # white noise on the gap and current read by sensors does not read as curvature (a plane's residual
    # would be the noise): a linear law stays near 0, a curved one is attenuated, never inflated
    noise = rng.normal(0.0, 2e-5, i.size), rng.normal(0.0, 0.35, i.size)
    assert force_share(0.01 + noise[0], i + noise[1], 10.0 * i) < 0.01  # DN scale 0.03: a third of the gate
    noisy = force_share(0.01 + noise[0], i + noise[1], i * i)
    assert 0.75 * expected < noisy < 1.02 * expected
    assert math.isnan(force_share(np.full((100, 2), 0.01), np.full((100, 2), 30.0), np.full((100, 2), 1e4)))


def test_saturation_counts_samples_at_a_converter_limit() -> None:
    current = np.array([[10.0, 20.0], [0.0, 20.0], [10.0, 60.0], [10.0, 20.0]])
    voltage = np.array([[0.0, 0.0], [0.0, 0.0], [0.0, 0.0], [300.0, 0.0]])
    limits = np.array([0.0, 0.0]), np.array([60.0, 60.0]), np.array([300.0, 300.0])
    assert saturation_share(current, voltage, *limits) == 0.75
    assert saturation_share(current, None, *limits) == 0.5
    current, voltage = np.tile(current, (3, 1)), np.tile(voltage, (3, 1))  # enough samples for a share
    m = magnet_linearity(np.full((12, 2), 0.01), current, current ** 2, voltage, *limits)
    assert m.saturation == 0.75 and m.points == 2
    assert m.dn_equivalent() == pytest.approx(DN_SCALE * m.share)


@pytest.fixture(scope="module")
def hs77_pairs():
    """hs77 at 600 km/h: a 1 mm / 80 m section entered and left (linear) and ems_pm over 20 m / 5 mm (not)."""
    speed = 600.0 / 3.6
    section = {"vehicle": "hs77", "speed_kmh": 600.0, "duration": 12.0, "track": {"components": [
        {"type": "harmonic", "direction": "vertical", "wavelength": 80.0, "amplitude": 0.001,
         "start": 3.0 * speed, "end": 7.0 * speed}]}}
    strong = {"vehicle": "hs77", "speed_kmh": 600.0, "duration": 10.0, "magnet_type": "ems_pm", "track": {
        "components": [{"type": "harmonic", "direction": "vertical", "wavelength": 20.0, "amplitude": 0.005}]}}
    return run_pair(section), run_pair(strong)


def test_the_twin_truth_reads_a_linear_transient_linear_and_short_waves_on_hybrid_magnets_not(hs77_pairs) -> None:
    config = load_config("hs77")
    section, strong = (ground_truth(config, p) for p in hs77_pairs)
    assert [round(w.end, 6) for w in section] == [8.0, 9.0, 10.0, 11.0, 12.0]
    assert all(w.label() == "linear" for w in section), [w.nu for w in section]
    assert all(0.03 < w.nu < 0.1 and not w.forced_nonlinear for w in strong), [w.nu for w in strong]
    # the twin against itself: nothing is nonlinear
    twin = hs77_pairs[0].twin
    self_pair = type(hs77_pairs[0])(twin, twin)
    assert all(w.nu == 0.0 for w in ground_truth(config, self_pair))


def synthetic_magnets(seconds: float, curvature: float, points: int = 4) -> tuple[np.ndarray, ...]:
    """Gap, current, force of ``points`` magnets at 1 kHz: a 2 Hz sway, force linear plus ``curvature`` x i^2."""
    t = np.arange(0.0, seconds, 1e-3)[:, None] + np.arange(points)[None, :] * 0.01
    current = 30.0 + 3.0 * np.sin(2.0 * np.pi * 2.0 * t)
    gap = 0.01 + 1e-4 * np.sin(2.0 * np.pi * 2.0 * t + 0.5)
    force = 2e4 + 500.0 * (current - 30.0) - 4e6 * (gap - 0.01) + curvature * (current - 30.0) ** 2
    return gap, current, force


def magnet_layout(points: int = 4):
    from maglev_monitor.linearity import MagnetLayout

    return MagnetLayout(("levitation",) * points, np.zeros(points), np.full(points, 60.0), np.full(points, 300.0))


def test_the_magnet_alarm_rises_with_the_curvature_and_falls_with_a_hold() -> None:
    from maglev_monitor.alarm import AlarmThresholds, Level
    from maglev_monitor.linearity import MagnetConfig
    from maglev_monitor.magnet_alarm import MagnetAlarm

    config = MagnetConfig(alarm_window_s=0.5, alarm_step_s=0.05, alarm_hold_s=0.5)
    alarm = MagnetAlarm(magnet_layout(), ["a", "b", "c", "d"], config, AlarmThresholds(), 1e-3)
    quiet, bent = synthetic_magnets(2.0, 0.0), synthetic_magnets(2.0, 40.0)
    stamps = np.arange(6000) * 1_000_000
    assert alarm.push(0, stamps, *quiet) == [] and alarm.machine.level == Level.NORMAL
    raised = alarm.push(2000, stamps[2000:], *bent)
    # 40 (i - 30)^2 against the 500 A^-1 slope: a share of 40 * 4.5 / sqrt(2 * 500^2 * 4.5) = 0.17 -> DN scale 0.48
    # the window fills with the bent law: WARNING first, then CRITICAL, both within the window's length
    assert [a.event.level for a in raised] == [Level.WARNING, Level.CRITICAL]
    assert "magnet linearity" in raised[0].event.text and raised[-1].stamp_ns < 2_500_000_000
    assert alarm.push(2000, stamps[2000:], *bent) == []  # a re-sent batch is skipped
    fallen = alarm.push(4000, stamps[4000:], *quiet)
    levels = [a.event.level for a in fallen]  # down to NORMAL (through WARNING or not: windows mix both laws)
    assert levels[-1] == Level.NORMAL and levels == sorted(levels, reverse=True)
    assert fallen[-1].stamp_ns >= 4_000_000_000 + 1e9 * config.alarm_hold_s  # held at least the hold


def test_the_magnet_part_gates_the_dns_and_raises_the_cdn_undiluted() -> None:
    import dataclasses

    from maglev_monitor.dn import NOT_SIGNIFICANT
    from maglev_monitor.rolling import Monitor

    config = dataclasses.replace(load_config("hs77"), window_s=2.0, hop_s=1.0)
    t = np.arange(0.0, 2.0, 1e-3)
    # every channel a strongly modulated wave (DN about 0.28), yet linear magnets: the DNs read 0
    wave = np.cos(2.0 * np.pi * 5.0 * t + 0.2 * np.sin(4.0 * np.pi * 5.0 * t))
    channels = {c.name: wave for c in config.channels}
    for curvature, expect_gated in ((0.0, True), (40.0, False)):
        gap, current, force = synthetic_magnets(2.0, curvature)
        monitor = Monitor(config, magnets=magnet_layout())
        (update,) = monitor.push({**channels, "magnet_gap": gap, "magnet_current": current, "magnet_force": force})
        magnet = update.channels["magnet_linearity"]
        if expect_gated:
            assert magnet.value < 1e-6 and update.cdn.value < 1e-6
            assert all(r.status == NOT_SIGNIFICANT for n, r in update.channels.items() if n != "magnet_linearity")
        else:
            assert magnet.value > 0.4 and update.cdn.value >= magnet.value
            assert "magnet_linearity" in update.cdn.used
    # no magnet layout: the monitor of channels alone is not gated
    ungated = Monitor(config).push(channels)[0]
    assert "magnet_linearity" not in ungated.channels and ungated.cdn.value > 0.1
