"""Ride comfort: ISO 2631-1 weightings against the standard's table, running RMS, Sperling's Wz."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.signal import sosfreqz

from maglev_monitor.comfort import (
    WD,
    WK,
    CarbodyComfort,
    ComfortStream,
    WeightedRms,
    comfort_band,
    record_comfort,
    running_rms,
    sperling,
    sperling_correction,
    sperling_harmonic,
    sperling_rating,
    weighted,
)

FS = 1000.0
#: ISO 2631-1 Table 3, weighting factors x 1000 at the one-third-octave bands 10^(n/10) Hz, n = -10 .. 21
#: (0.1 .. 125 Hz).
THIRD_OCTAVES = 10.0 ** (np.arange(-10, 22) / 10.0)
TABLE_WK = (31.2, 48.6, 79.0, 121, 182, 263, 352, 418, 459, 477, 482, 484, 494, 531, 631, 804, 967, 1039, 1054,
            1036, 988, 902, 768, 636, 513, 405, 314, 246, 186, 132, 88.7, 54.0)
TABLE_WD = (62.4, 97.3, 158, 243, 365, 530, 713, 853, 944, 992, 1011, 1008, 968, 890, 776, 642, 512, 409, 323, 253,
            202, 161, 125, 100, 80.0, 63.2, 49.4, 38.8, 29.5, 21.1, 14.1, 8.63)


@pytest.mark.parametrize(("weighting", "table"), [(WK, TABLE_WK), (WD, TABLE_WD)], ids=["Wk", "Wd"])
def test_analog_weighting_matches_the_standard_table_within_2_percent(weighting, table) -> None:
    factors = weighting.magnitude(THIRD_OCTAVES)
    np.testing.assert_allclose(factors, np.array(table) / 1000.0, rtol=0.02)


def test_reference_factors_of_the_design() -> None:
    wk = WK.magnitude([1.0, 4.0, 6.3, 31.5])
    wd = WD.magnitude([1.0, 4.0])
    np.testing.assert_allclose(wk, [0.482, 0.967, 1.054, 0.405], rtol=0.02)
    np.testing.assert_allclose(wd, [1.011, 0.512], rtol=0.02)


@pytest.mark.parametrize("weighting", [WK, WD], ids=["Wk", "Wd"])
def test_digital_filter_follows_the_analog_one(weighting) -> None:
    """At 1 kHz: within 0.5 % up to 31.5 Hz (the carbody's band) and 2 % up to 50 Hz."""
    f = THIRD_OCTAVES[THIRD_OCTAVES <= 50.0]
    _, h = sosfreqz(weighting.sos(FS), worN=f, fs=FS)
    ratio = np.abs(h) / weighting.magnitude(f)
    np.testing.assert_allclose(ratio[f <= 31.7], 1.0, atol=0.005)
    np.testing.assert_allclose(ratio, 1.0, atol=0.02)


@pytest.mark.parametrize(("weighting", "frequency"), [(WK, 1.0), (WK, 6.0), (WD, 1.0), (WD, 4.0), (WK, 20.0)])
def test_running_rms_of_a_sine_is_weight_times_amplitude_over_root_two(weighting, frequency) -> None:
    amplitude = 0.7
    t = np.arange(round(12 * FS)) / FS
    x = amplitude * np.sin(2 * np.pi * frequency * t)
    tracker = WeightedRms(weighting, FS)
    for block in np.array_split(x, 97):  # uneven blocks: the filter state carries over
        tracker.push(block)
    _, h = sosfreqz(weighting.sos(FS), worN=[frequency], fs=FS)
    expected = abs(h[0]) * amplitude / math.sqrt(2)
    assert tracker.running == pytest.approx(expected, rel=2e-3)  # the 0.4 Hz high-pass has decayed after 12 s
    assert tracker.running == pytest.approx(weighting.magnitude(frequency)[()] * amplitude / math.sqrt(2), rel=5e-3)
    series = running_rms(weighted(weighting, x, FS), FS)
    assert series[-1] == pytest.approx(tracker.running, rel=1e-12)


def test_running_rms_keeps_the_last_second_for_any_block_sizes() -> None:
    x = np.random.default_rng(5).normal(size=7000)
    reference = running_rms(weighted(WD, x, FS), FS)
    tracker = WeightedRms(WD, FS)
    done = 0
    for size in (300, 2500, 7, 1800, 999, 1394):  # blocks shorter and longer than the 1 s buffer
        tracker.push(x[done:done + size])
        done += size
        assert tracker.running == pytest.approx(reference[done - 1], rel=1e-9), done
    assert tracker.overall == pytest.approx(math.sqrt(np.mean(weighted(WD, x, FS) ** 2)), rel=1e-12)


def test_blocks_give_the_samples_of_one_call() -> None:
    x = np.random.default_rng(3).normal(size=5000)
    whole = weighted(WK, x, FS)
    tracker = WeightedRms(WK, FS)
    parts = [tracker.filter(b) for b in np.array_split(x, 13)]
    np.testing.assert_array_equal(np.concatenate(parts), whole)


def test_whole_run_rms_and_band() -> None:
    t = np.arange(round(20 * FS)) / FS
    a = 0.6 * np.sin(2 * np.pi * 5.0 * t)  # Wk(5 Hz) 1.04: about 0.44 m/s^2
    values = record_comfort("carbody", a, np.zeros_like(a), FS)
    expected = WK.magnitude(5.0)[()] * 0.6 / math.sqrt(2)
    assert values.vertical_overall == pytest.approx(expected, rel=0.02)  # includes the start transient
    assert values.lateral_overall == 0.0
    assert values.band == "a little uncomfortable"


@pytest.mark.parametrize(("value", "band"), [
    (0.2, "not uncomfortable"), (0.4, "a little uncomfortable"),
    (0.55, "a little uncomfortable to fairly uncomfortable"),
    (0.9, "fairly uncomfortable to uncomfortable"), (1.4, "uncomfortable to very uncomfortable"),
    (2.2, "very uncomfortable to extremely uncomfortable"), (3.0, "extremely uncomfortable"),
    (math.nan, "not available")])
def test_comfort_bands_overlap_as_in_the_standard(value: float, band: str) -> None:
    assert comfort_band(value) == band


@pytest.mark.parametrize(("direction", "frequency"), [("vertical", 1.0), ("vertical", 8.0), ("vertical", 25.0),
                                                      ("lateral", 2.0), ("lateral", 10.0), ("lateral", 30.0)])
def test_sperling_of_a_pure_sine_is_the_per_harmonic_formula(direction: str, frequency: float) -> None:
    amplitude = 0.3  # m/s^2 peak = 30 cm/s^2
    duration = 10.0  # a whole number of periods: the sine is one FFT bin
    t = np.arange(round(duration * FS)) / FS
    wz = sperling(amplitude * np.sin(2 * np.pi * frequency * t), FS, direction)
    correction = sperling_correction(frequency, direction)[()]
    assert wz == pytest.approx(0.896 * ((30.0 ** 3) / frequency * correction) ** 0.1, rel=1e-9)


def test_sperling_corrections_and_spectral_sum() -> None:
    assert sperling_correction(2.0, "vertical") == pytest.approx(0.325 * 4)
    assert sperling_correction(10.0, "vertical") == pytest.approx(4.0)
    assert sperling_correction(30.0, "vertical") == 1.0
    assert sperling_correction(2.0, "lateral") == pytest.approx(3.2)
    assert sperling_correction(10.0, "lateral") == pytest.approx(6.5)
    t = np.arange(round(10 * FS)) / FS
    two = 0.2 * np.sin(2 * np.pi * 1.5 * t) + 0.1 * np.sin(2 * np.pi * 7.0 * t)
    each = sperling_harmonic([20.0, 10.0], [1.5, 7.0], "vertical")
    assert sperling(two, FS, "vertical") == pytest.approx(float(np.sum(each ** 10) ** 0.1), rel=1e-9)
    assert sperling_rating(2.4) == "excellent" and sperling_rating(2.8) == "acceptable"


def test_stream_reports_each_second_independently_of_batching() -> None:
    rng = np.random.default_rng(7)
    steps = 3500
    names, kinds = ["carbody", "bogie1"], ["carbody", "bogie"]
    vertical, lateral = rng.normal(size=(steps, 2)), rng.normal(size=(steps, 2))

    def run(batch: int) -> list:
        stream = ComfortStream(FS)
        reports = []
        for start in range(0, steps, batch):
            rows = slice(start, start + batch)
            stamps = [k * 1_000_000 for k in range(start, min(steps, start + batch))]
            reports += stream.push(start, stamps, names, kinds, vertical[rows], lateral[rows])
            if start == 0:
                reports += stream.push(0, stamps, names, kinds, vertical[rows], lateral[rows])  # re-sent: dropped
        return reports

    ten, seven = run(10), run(7)
    assert [r.step for r in ten] == [999, 1999, 2999] == [r.step for r in seven]
    assert [r.stamp_ns for r in ten] == [999_000_000, 1_999_000_000, 2_999_000_000]
    for a, b in zip(ten, seven, strict=True):
        assert a.bodies[0].vertical_overall == pytest.approx(b.bodies[0].vertical_overall, rel=1e-12)
        assert a.bodies[0].sperling_lateral == pytest.approx(b.bodies[0].sperling_lateral, rel=1e-12)
    tracker = CarbodyComfort("carbody", FS)
    tracker.push(vertical[:3000, 0], lateral[:3000, 0])
    expected = tracker.values()
    last = ten[-1].bodies
    assert [b.body for b in last] == ["carbody"]
    for field in ("vertical_running", "lateral_running", "vertical_overall", "lateral_overall", "sperling_vertical",
                  "sperling_lateral"):
        assert getattr(last[0], field) == pytest.approx(getattr(expected, field), rel=1e-12), field
