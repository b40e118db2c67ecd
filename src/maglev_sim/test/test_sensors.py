"""Sensors as measured: noise statistics, resolution, bias, seeding, and what the runs keep."""

from __future__ import annotations

import json
import math
from dataclasses import replace
from types import SimpleNamespace

import numpy as np
import pytest
from simtools import scenario_from

from maglev_common.validation import ConfigError, Fields
from maglev_sim.runner import MEASURED, run, write_results
from maglev_sim.scenario import load_scenario
from maglev_sim.sensors import KINDS, G, SensorModel, parse_sensors
from maglev_sim.simulation import SensorFrame, Simulation

M, BODIES, PERIOD = 6, 3, 1.0e-3


def layout(current_max: float = 70.0) -> list[SimpleNamespace]:
    return [SimpleNamespace(current_min=0.0, current_max=current_max) for _ in range(M)]


def config(block: dict):
    return parse_sensors(Fields({"sensors": block}, "<test>"))


def truth(step: int, value: float = 0.0) -> SensorFrame:
    v = np.full(M, value)
    b = np.full(BODIES, value)
    return SensorFrame(step=step, time=step * PERIOD, gap=v + 0.01, gap_rate=v.copy(), accel=v.copy(),
                       current=v + 35.0, force=v + 2e4, force_lateral=v.copy(), body_accel_z=b.copy(),
                       body_accel_y=b.copy())


def readings(model: SensorModel, steps: int, key: str) -> np.ndarray:
    return np.stack([getattr(model.measure(truth(k)), key) for k in range(steps)])


def test_noise_std_bias_and_independence() -> None:
    """Over 20 000 steps each sensor's std is within 3 % of the configured one, the mean is the bias,
    and different sensors (and kinds) are uncorrelated."""
    model = SensorModel(config({"gap": {"noise": 2e-5, "resolution": 0.0, "bias": 5e-6},
                                "accel": {"noise_density": 1e-3, "resolution": 0.0, "bias_std": 0.0},
                                "body_accel": {"noise_density": 1e-3, "bandwidth": 100.0, "resolution": 0.0,
                                               "bias_std": 0.0}}),
                        layout(), BODIES, PERIOD)
    steps = 20_000
    gap = readings(model, steps, "gap") - 0.01
    np.testing.assert_allclose(gap.std(axis=0), 2e-5, rtol=0.03)
    np.testing.assert_allclose(gap.mean(axis=0), 5e-6, atol=4 * 2e-5 / math.sqrt(steps))
    accel = readings(model, steps, "accel")  # 1e-3 (m/s^2)/sqrt(Hz) over the 500 Hz Nyquist band
    np.testing.assert_allclose(accel.std(axis=0), 1e-3 * math.sqrt(500.0), rtol=0.03)
    body = np.hstack([readings(model, steps, "body_accel_z"), readings(model, steps, "body_accel_y")])
    np.testing.assert_allclose(body.std(axis=0), 1e-3 * math.sqrt(100.0), rtol=0.03)
    corr = np.corrcoef(np.hstack([gap, accel, body]).T)
    off = corr[~np.eye(corr.shape[0], dtype=bool)]
    assert np.abs(off).max() < 5.0 / math.sqrt(steps)


def test_resolution_quantises_readings_and_bias_std_draws_one_offset_per_sensor() -> None:
    model = SensorModel(config({"gap": {"noise": 2e-5, "resolution": 2e-6, "bias_std": 1e-4},
                                "current": {}}), layout(70.0), BODIES, PERIOD)
    gap = readings(model, 4000, "gap")
    units = gap / 2e-6
    np.testing.assert_allclose(units, np.round(units), atol=1e-6)
    assert len(np.unique(gap)) > 20
    offsets = gap.mean(axis=0) - 0.01
    assert np.ptp(offsets) > 3e-5  # each sensor has its own constant offset (std 0.1 mm)
    assert np.all(np.abs(offsets) < 5e-4)
    # current defaults: 0.5 % of the 70 A range as noise, 12-bit steps over it
    current = readings(model, 4000, "current")
    np.testing.assert_allclose(current.std(axis=0), 0.005 * 70.0, rtol=0.06)
    units = current / (70.0 / 4096)
    np.testing.assert_allclose(units, np.round(units), atol=1e-6)


def test_readings_are_a_function_of_seed_kind_and_step() -> None:
    block = {"seed": 3, "gap": {}, "accel": {}}
    a = SensorModel(config(block), layout(), BODIES, PERIOD)
    b = SensorModel(config(block), layout(), BODIES, PERIOD)
    only_gap = SensorModel(config({"seed": 3, "gap": {}}), layout(), BODIES, PERIOD)
    other = SensorModel(config({**block, "seed": 4}), layout(), BODIES, PERIOD)
    late = a.measure(truth(2500)).gap  # a jump ahead, then back: the same readings as in order
    first = [a.measure(truth(k)).gap for k in range(3)]
    assert np.array_equal(a.measure(truth(2500)).gap, late)
    for k in range(3):
        assert np.array_equal(first[k], b.measure(truth(k)).gap)
        assert np.array_equal(first[k], a.measure(truth(k)).gap)  # sampling twice: same frame
        assert np.array_equal(first[k], only_gap.measure(truth(k)).gap)  # other kinds do not shift the streams
        assert not np.array_equal(first[k], other.measure(truth(k)).gap)
    assert not np.array_equal(first[0], first[1])


def test_measuring_leaves_the_true_frame_and_the_forces_alone() -> None:
    model = SensorModel(config({kind: {} for kind in ("gap", "gap_rate", "accel", "current", "body_accel")}),
                        layout(), BODIES, PERIOD)
    true = truth(7, 0.5)
    copies = {k: np.copy(getattr(true, k)) for k in ("gap", "gap_rate", "accel", "current", "body_accel_z")}
    read = model.measure(true)
    for key, value in copies.items():
        assert np.array_equal(getattr(true, key), value)
        assert not np.array_equal(getattr(read, key), value)
    assert read.force is true.force and read.force_lateral is true.force_lateral


@pytest.mark.parametrize(("block", "field"), [
    ({"gap": {"noise": -1.0}}, "sensors.gap.noise"),
    ({"gap": {"noise": 1e-5, "nosie": 1.0}}, "sensors.gap.nosie"),
    ({"accel": {"noise": 1e-3}}, "sensors.accel.noise"),
    ({"accel": {"bandwidth": 0.0}}, "sensors.accel.bandwidth"),
    ({"thermometer": {}}, "sensors.thermometer"),
    ({"seed": -1}, "sensors.seed"),
    ({"current": {"resolution": "fine"}}, "sensors.current.resolution"),
])
def test_bad_sensor_fields_are_named(block: dict, field: str) -> None:
    with pytest.raises(ConfigError) as error:
        scenario_from({"vehicle": "ls20", "speed_kmh": 0.0, "duration": 0.1, "sensors": block})
    assert error.value.field == field


BASE = {"vehicle": "ls20", "speed_kmh": 80.0, "duration": 0.4, "track_fade_in": 0.1,
        "track": {"components": [{"type": "harmonic", "direction": "vertical", "wavelength": 20.0,
                                  "amplitude": 0.002}]}}
REALISTIC = {"seed": 11, "gap": {}, "gap_rate": {}, "accel": {}, "current": {}, "body_accel": {}}


def test_runs_with_sensors_are_reproducible_and_fused_equals_stepwise(tmp_path) -> None:
    sc = scenario_from({**BASE, "sensors": REALISTIC})
    a, b = run(sc, mode="fused"), run(sc, mode="stepwise")
    for key in a.series:
        np.testing.assert_array_equal(a.series[key], b.series[key], err_msg=key)
        np.testing.assert_array_equal(a.truth[key], b.truth[key], err_msg=key)
    assert a.measured is a.series and a.truth is not a.series
    gap_error = a.series["gap"] - a.truth["gap"]
    assert abs(gap_error.std() / 20e-6 - 1.0) < 0.1  # the default gap sensor's 20 um, 2 um steps
    np.testing.assert_array_equal(a.series["force"], a.truth["force"])
    other = run(replace(sc, settings=replace(sc.settings, sensors=replace(sc.settings.sensors, seed=12))))
    assert not np.array_equal(other.series["gap"], a.series["gap"])
    write_results(a, tmp_path, plots=False)
    saved = np.load(tmp_path / "results.npz")
    np.testing.assert_array_equal(saved["true_gap"], a.truth["gap"])
    np.testing.assert_array_equal(saved["gap"], a.series["gap"])
    assert json.loads((tmp_path / "results.json").read_text())["sensors"]["seed"] == 11


def test_packaged_demo_with_sensors_configures_every_kind() -> None:
    config = load_scenario("hs77_demo_sections_sensors").settings.sensors
    assert set(config.kinds) == {"gap", "gap_rate", "accel", "current", "body_accel"}
    assert config.kinds["gap"].noise == 20e-6 and config.kinds["body_accel"].noise_density == 5e-6 * 9.80665
    assert load_scenario("hs77_demo_sections").settings.sensors is None


def test_without_effective_sensors_a_run_is_bit_identical() -> None:
    """Zero noise, bias and resolution read the truth exactly; the monitor's accelerometers alone do
    not change the control, so the truth is that of the run without sensors."""
    plain = run(scenario_from(BASE))
    assert plain.truth is plain.series
    ideal = {"noise": 0.0, "resolution": 0.0, "bias": 0.0, "bias_std": 0.0}
    zero = run(scenario_from({**BASE, "sensors": {"gap": ideal, "gap_rate": ideal, "current": ideal}}))
    monitor_only = run(scenario_from({**BASE, "sensors": {"body_accel": {}}}))
    for key in plain.series:
        np.testing.assert_array_equal(zero.series[key], plain.series[key], err_msg=key)
        np.testing.assert_array_equal(monitor_only.truth[key], plain.series[key], err_msg=key)
    assert not np.array_equal(monitor_only.series["body_accel_z"], plain.series["body_accel_z"])
    np.testing.assert_array_equal(monitor_only.series["gap"], plain.series["gap"])


def test_simulation_sample_reads_the_sensors_and_sample_truth_the_state() -> None:
    sc = scenario_from({**BASE, "sensors": REALISTIC})
    sim = Simulation(sc.model, sc)
    measured, again, true = sim.sample(), sim.sample(), sim.sample_truth()
    for key in MEASURED:
        assert np.array_equal(getattr(measured, key), getattr(again, key))
        assert not np.array_equal(getattr(measured, key), getattr(true, key))
    assert np.abs(measured.accel - true.accel).max() < 10 * (100e-6 * G * math.sqrt(500) + 2e-3 * G)


def test_every_default_names_its_sensor_class_and_the_body_accelerometer_is_quieter_than_the_carbody() -> None:
    from maglev_sim.sensors import DEFAULTS, SENSOR_CLASSES

    assert set(SENSOR_CLASSES) == set(DEFAULTS) == set(KINDS)
    body = DEFAULTS["body_accel"]
    rms = body["noise_density"] * math.sqrt(body["bandwidth"])
    # the carbody's lateral vibration on a vertical-only 1 mm track is a few 1e-3 m/s^2: the sensor must read less
    assert rms < 1e-3, rms
    assert "servo" in SENSOR_CLASSES["body_accel"] and "MEMS" in SENSOR_CLASSES["accel"]
