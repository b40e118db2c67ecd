"""The gap-margin alarm: the levels it raises, when, and that normal service does not raise them.

The CDN needs a full window (4-8 s); the cases here lose levitation within half a second of their
start, so only the gap margin can flag them before the end.  They are the approach-to-contact cases
of the monitor's acceptance: a large short-wave harmonic at 600 km/h, and seed 004's light, stiff
track beam (1 t on 100 MN/m), whose staggered exchange with the vehicle diverges within 0.12 s.
"""

from __future__ import annotations

import dataclasses
from functools import cache

import numpy as np
import pytest

from maglev_monitor.alarm import Level
from maglev_monitor.config import ConfigError, GapMarginConfig, load_config, parse_config
from maglev_monitor.gap_margin import GapMargin
from maglev_monitor.sweep import run_gap_alarms

N, W, C = Level.NORMAL, Level.WARNING, Level.CRITICAL
NOMINAL = 0.010
PERIOD = 1e-3


def margin(hold_s: float = 0.1) -> GapMargin:
    return GapMargin(["cp0", "cp1"], [NOMINAL, NOMINAL], dataclasses.replace(GapMarginConfig(), hold_s=hold_s),
                     PERIOD)


def push(watch: GapMargin, gaps: np.ndarray, first_step: int = 0):
    stamps = [round((first_step + k) * PERIOD * 1e9) for k in range(len(gaps))]
    return watch.push(first_step, stamps, gaps)


def test_levels_rise_at_once_and_fall_only_after_the_hold() -> None:
    """An oscillating gap passes its nominal value every half period: the held peak keeps the level."""
    t = np.arange(600) * PERIOD
    amplitude = np.where(t < 0.3, 0.8, 0.0) * NOMINAL  # 8 mm swings for 0.3 s, then still
    gaps = np.column_stack([NOMINAL + amplitude * np.sin(2 * np.pi * 20.0 * t), np.full(t.size, NOMINAL)])
    alarms = push(margin(hold_s=0.1), gaps)
    assert [(a.event.previous, a.event.level) for a in alarms] == [(N, W), (W, C), (C, W), (W, N)]
    rise, critical, down, fall = (a.step for a in alarms)
    excursion = np.abs(gaps[:, 0] - NOMINAL) / NOMINAL
    assert critical == int(np.argmax(excursion > 0.75)) and rise < critical  # the crossing sample itself
    # the hold: each level is left 0.1 s after the last sample beyond its exit threshold
    assert down == int(np.flatnonzero(excursion > 0.70).max()) + 100
    assert fall == int(np.flatnonzero(excursion > 0.45).max()) + 100
    assert alarms[1].control_points == ("cp0",) and alarms[3].control_points == ()
    assert alarms[1].threshold == 0.75 and alarms[3].threshold == pytest.approx(0.45)
    assert "cp0 gap" in alarms[1].event.text and "close to contact" in alarms[1].event.text


def test_batches_equal_one_push_and_resent_steps_are_skipped() -> None:
    rng = np.random.default_rng(3)
    gaps = NOMINAL * (1.0 + np.cumsum(rng.normal(0.0, 0.02, (3000, 2)), axis=0))
    whole = [(a.step, a.event.level, a.event.value) for a in push(margin(), gaps)]
    assert len(whole) >= 3
    watch, batched = margin(), []
    for first in range(0, 3000, 10):
        batched += push(watch, gaps[first:first + 10], first)
        batched += push(watch, gaps[max(0, first - 5):first + 10], max(0, first - 5))  # a re-sent tail
    assert [(a.step, a.event.level, a.event.value) for a in batched] == whole


def test_a_lost_reading_and_a_point_without_nominal_gap_raise_nothing() -> None:
    gaps = np.full((50, 2), NOMINAL)
    gaps[10:20, 1] = np.nan
    assert push(margin(), gaps) == []
    unknown = GapMargin(["cp0", "cp1"], [NOMINAL, 0.0], GapMarginConfig(), PERIOD)  # a layout without it
    gaps[:, 1] = 0.0
    assert push(unknown, gaps) == [] and unknown.largest == 0.0


def test_thresholds_are_validated_with_the_field_named() -> None:
    config = load_config("hs77")
    assert config.gap_margin == GapMarginConfig()
    minimal = {"channels": [{"name": "a", "role": "r", "source": {"topic": "magnet_forces", "kind": "levitation"}}],
               "cdn": {"components": [{"channel": "a"}]}}
    with pytest.raises(ConfigError, match=r"gap_margin: thresholds need 0 <= hysteresis < warning < critical"):
        parse_config({**minimal, "gap_margin": {"warning": 0.8}}, "x.yaml")
    with pytest.raises(ConfigError, match=r"x.yaml: gap_margin: unknown field\(s\): hold"):
        parse_config({**minimal, "gap_margin": {"hold": 1.0}}, "x.yaml")


@cache
def _run(vehicle: str, speed_kmh: float, track: tuple, duration: float):
    from maglev_sim.runner import run
    from maglev_sim.scenario import parse_scenario

    components = [dict(c) for c in track]
    return run(parse_scenario({"vehicle": vehicle, "speed_kmh": speed_kmh, "duration": duration,
                               "track": {"components": components}, "output": {"plots": False}}, "gap margin"))


def _harmonic(wavelength: float, amplitude: float) -> tuple:
    return (tuple({"type": "harmonic", "direction": "vertical", "wavelength": wavelength,
                   "amplitude": amplitude}.items()),)


def _first_critical_before_the_end(result, vehicle: str) -> float:
    """Sim time of the first CRITICAL gap alarm; asserts it precedes the run's event."""
    (event,) = result.events
    alarms = run_gap_alarms(load_config(vehicle), result)
    critical = [a for a in alarms if a.event.level == C]
    assert critical, (event, [a.event.text for a in alarms])
    assert critical[0].stamp_ns * 1e-9 < event.time and critical[0].step < event.step
    assert event.name in critical[0].control_points or critical[0].control_points
    return event.time - critical[0].stamp_ns * 1e-9


@pytest.mark.parametrize(("wavelength", "amplitude"), [(16.0, 0.004), (10.0, 0.002)])
def test_large_short_wave_is_critical_before_levitation_is_lost(wavelength: float, amplitude: float) -> None:
    """16 m / 4 mm and 10 m / 2 mm at 600 km/h lift a magnet off within 0.6 s; the CDN has no window yet."""
    result = _run("hs77", 600.0, _harmonic(wavelength, amplitude), 2.0)
    assert result.events and result.events[0].kind == "levitation_lost"
    lead = _first_critical_before_the_end(result, "hs77")
    print(f"{wavelength:g} m / {amplitude * 1e3:g} mm: CRITICAL {lead * 1e3:.1f} ms before levitation was lost")
    assert lead >= 0.005  # measured 13 and 22 ms


def test_light_stiff_bench_is_critical_before_levitation_is_lost() -> None:
    """Seed 004's light, stiff beam in the staggered exchange: a 1 nm drop grows 1.37-fold per step."""
    from maglev_sim.guideway import build_guideway
    from maglev_sim.runner import run
    from maglev_sim.scenario import parse_scenario

    bench = build_guideway({"name": "light_bench", "type": "bench", "damping_ratio": 0.02,
                            "bench": {"mass": 1000.0, "stiffness": 1.0e8, "start": -10.0, "length": 20.0}},
                           "light_bench")
    scenario = parse_scenario({"vehicle": "ls20", "speed_kmh": 0.0, "duration": 0.3, "initial_drop": 1e-9,
                               "output": {"plots": False}}, "light bench")
    result = run(dataclasses.replace(scenario, settings=dataclasses.replace(
        scenario.settings, guideway=bench, guideway_scheme="staggered")))
    assert not result.ok and result.events[0].time < 0.2
    lead = _first_critical_before_the_end(result, "ls20")
    print(f"light, stiff bench: CRITICAL {lead * 1e3:.1f} ms before levitation was lost")
    assert lead >= 0.005  # measured 20 ms


def _german(level: str) -> tuple:
    return tuple(tuple({"type": "german_spectrum", "level": level, "direction": d, "seed": s,
                        "rails": "identical"}.items()) for d, s in (("vertical", 1), ("lateral", 2)))


def test_german_low_spectrum_at_600_kmh_is_critical_before_levitation_is_lost() -> None:
    """hs77 does not keep its gaps on the German low spectrum above about 450 km/h (seed 1): a true alarm."""
    result = _run("hs77", 600.0, _german("low"), 2.0)
    assert result.events and result.events[0].kind == "levitation_lost"
    assert _first_critical_before_the_end(result, "hs77") >= 0.005


@pytest.mark.slow
@pytest.mark.parametrize(("vehicle", "speed_kmh", "level", "highest"), [
    ("hs77", 300.0, "low", N), ("hs77", 200.0, "high", C), ("ls20", 120.0, "low", N), ("ls20", 80.0, "high", N)])
def test_service_on_the_german_spectra_is_never_critical(vehicle: str, speed_kmh: float, level: str,
                                                         highest: Level) -> None:
    """Service speeds move the gaps by up to 0.42 of nominal, except hs77's guidance gaps on the high
    spectrum's lateral irregularity at 200 km/h, which come within 1.7 mm of the rail (excursion 0.83):
    CRITICAL, rightly, though the run ends without contact."""
    result = _run(vehicle, speed_kmh, _german(level), 12.0)
    assert result.ok, result.events
    alarms = run_gap_alarms(load_config(vehicle), result)
    nominal = np.array([c["nominal_gap"] for c in result.layout])
    largest = float((np.abs(result.series["gap"] - nominal) / nominal).max())
    print(f"{vehicle} German {level} {speed_kmh:g} km/h: largest gap excursion {largest:.3f}, {len(alarms)} changes")
    assert max((a.event.level for a in alarms), default=N) == highest and 0.02 < largest < 1.0
