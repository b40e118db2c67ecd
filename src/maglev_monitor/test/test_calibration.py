"""The calibration corpus and report, and the calibrated default on corpus cases of each class."""

from __future__ import annotations

import math
from functools import cache

import pytest

from maglev_common.validation import ConfigError
from maglev_monitor.calibrate import load_corpus, parse_corpus, run_case, stability_bound, window_table
from maglev_monitor.calibration_report import confusion, magnet_value, meets, spearman, status, targets, truth_class
from maglev_monitor.methods import DEFAULT_METHOD
from maglev_sim.scenario import parse_scenario

DEFAULT = DEFAULT_METHOD
OLD = "bandlimit+surrogate+periodic"


def test_the_packaged_corpus_covers_every_family_and_holds_a_third_back() -> None:
    corpus = load_corpus("hs77")
    families = {c["family"] for c in corpus.cases}
    assert families == {"harmonic", "sections", "defect", "random", "kp", "magnet_type", "sensors"}
    for family in families:
        cases = [c for c in corpus.cases if c["family"] == family]
        held = sum(c["split"] == "holdout" for c in cases)
        assert held == len(cases) // 3, (family, held, len(cases))
    assert corpus.methods[0] == DEFAULT


def test_case_keys_become_the_scenario() -> None:
    corpus = parse_corpus({"families": [
        {"name": "s", "base": {"vehicle": "hs77", "speed_kmh": 360.0},
         "vary": {"amplitude": [0.002]}, "fixed": {"wavelength": 50.0, "section": [2.0, 5.0]}},
        {"name": "d", "base": {"vehicle": "hs77", "speed_kmh": 360.0}, "vary": {"depth": [0.01]},
         "fixed": {"at": 3.0, "sensors": "default", "seed": 4}},
    ]}, "c.yaml")
    section, defect = (c["scenario"] for c in corpus.cases)
    assert section["track"]["components"] == [{"type": "harmonic", "direction": "vertical", "wavelength": 50.0,
                                               "amplitude": 0.002, "start": 200.0, "end": 500.0}]
    assert defect["track"]["components"][0] == {"type": "local_defect", "depth": 0.01, "length": 4.0,
                                                "position": 300.0}
    # every kind listed: a kind left out of a sensors block reads the truth
    assert defect["sensors"] == {"seed": 4, "gap": {}, "gap_rate": {}, "accel": {}, "current": {}, "body_accel": {}}
    scenario = parse_scenario(defect, "d")
    assert set(scenario.settings.sensors.kinds) == {"gap", "gap_rate", "accel", "current", "body_accel"}


@pytest.mark.parametrize(("data", "message"), [
    ({"families": []}, "c.yaml: families: expected a non-empty list"),
    ({"families": [{"vary": {}}]}, r"c.yaml: families\[0\]: expected a mapping with a name"),
    ({"families": [{"name": "a", "vary": {"amplitude": 3}}]}, r"families\[0\].vary: expected a mapping of non-empty"),
    ({"methods": ["hilbert"], "families": [{"name": "a"}]}, "c.yaml: methods: hilbert: unknown part"),
    ({"holdout": 1, "families": [{"name": "a"}]}, "c.yaml: holdout: every holdout-th case"),
    ({"families": [{"name": "a", "base": {"vehicle": "hs77"}, "vary": {"sensors": ["perfect"]}}]},
     "sensors: expected ideal or default"),
])
def test_a_bad_corpus_names_the_field(data: dict, message: str) -> None:
    with pytest.raises(ConfigError, match=message):
        parse_corpus(data, "c.yaml")


def test_the_stability_bound_separates_stable_from_unstable() -> None:
    from maglev_sim.stability import check_stability

    bound = stability_bound("hs77", "ems")
    assert 3000.0 < bound < 6000.0  # kp must exceed about i0 / delta0 (3.5e3 A/m)
    assert check_stability("hs77", None, "ems", {"levitation": {"kp": bound}}).stable
    assert not check_stability("hs77", None, "ems", {"levitation": {"kp": bound - 2.0}}).stable


def row(nu: float, score: float, split: str = "train", forced: bool = False) -> dict:
    return {"nu": nu, "twin_out_of_range": forced, "twin_lost": False, "split": split, "case_id": 0, "s": score}


def test_report_figures_follow_their_definitions() -> None:
    rows = [row(0.001, 0.05), row(0.002, 0.15), row(0.05, 0.08), row(0.12, 0.15), row(0.3, 0.3),
            row(0.01, 0.25, forced=True)]
    assert [truth_class(r) for r in rows] == ["linear", "linear", "between", "nonlinear", "strong", "nonlinear"]
    figures = targets(rows, lambda r: r["s"])
    assert figures["false_alarms"] == 1 and figures["detected"] == 1.0 and figures["critical"] == 1.0
    assert not meets(figures)
    assert confusion(rows, lambda r: r["s"])["linear"] == [1, 1, 0]
    assert [status(v) for v in (0.1, 0.1001, 0.2, 0.21, math.nan)] == [0, 1, 1, 2, 0]
    assert spearman([1, 2, 3, 4], [10, 20, 30, 40]) == pytest.approx(1.0)
    assert spearman([1, 2, 3, 4], [4, 3, 2, 1]) == pytest.approx(-1.0)
    assert magnet_value({"levitation_share": 0.05, "levitation_saturation": 0.01}) == pytest.approx(
        2.0 * math.sqrt(2.0) * 0.05 + 0.1)


@cache
def case(family: str, **keys) -> dict:
    """One corpus case of hs77 (16 s), as the calibration runs it."""
    base = {"harmonic": {"speed_kmh": 600.0}, "sections": {"speed_kmh": 600.0}, "random": {"speed_kmh": 200.0},
            "kp": {"speed_kmh": 350.0}, "defect": {"speed_kmh": 200.0}}[family]
    corpus = parse_corpus({"methods": [DEFAULT, OLD], "families": [
        {"name": family, "base": {"vehicle": "hs77", **base}, "vary": {k: [v] for k, v in keys.items()}}]}, "t")
    (spec,) = corpus.cases
    return run_case({**spec, "monitor": corpus.monitor, "methods": list(corpus.methods), "version": 0})


def levels(result: dict, method: str = DEFAULT) -> list[int]:
    return [w[f"level[{method}]"] for w in result["rows"]]


@pytest.mark.slow
def test_a_linear_transient_stays_normal_where_the_dn_alone_alarms() -> None:
    """3 mm / 140 m waves entered at 4 s and left at 10 s: linear (nu below 1 %), yet the DN reads it."""
    result = case("sections", amplitude=0.003, wavelength=140.0, section=(4.0, 10.0))
    rows = window_table([result])
    assert all(truth_class(r) == "linear" for r in rows), [r["nu"] for r in rows]
    assert max(levels(result)) == 0
    assert all(r["magnet_linearity_value"] < 0.1 for r in rows) if "magnet_linearity_value" in rows[0] else True


@pytest.mark.slow
def test_short_waves_on_hybrid_magnets_warn_and_a_gain_below_the_bound_is_critical() -> None:
    strong = case("harmonic", amplitude=0.005, wavelength=20.0, magnet_type="ems_pm")
    assert all(0.03 < w["nu"] < 0.1 for w in strong["rows"])  # material, below the forced class
    assert min(levels(strong)) >= 1 and max(levels(strong, OLD)) == 0  # the DN alone read 0.05
    below = case("kp", kp_factor=0.98, level="low", seed=1)  # the twin unstable, the vehicle holds (not in the corpus)
    assert not below["twin_stable"] and not below["vehicle_events"]
    assert all(truth_class(r) == "nonlinear" or truth_class(r) == "strong" for r in window_table([below]))
    assert min(levels(below)) == 2


@pytest.mark.slow
def test_a_deep_defect_is_critical_and_a_shallow_long_one_normal() -> None:
    deep = case("defect", depth=0.015, length=8.0)
    assert max(levels(deep)) == 2
    shallow = case("defect", depth=0.002, length=8.0)
    rows = window_table([shallow])
    assert all(truth_class(r) == "linear" for r in rows), [r["nu"] for r in rows]
    assert max(levels(shallow)) == 0 and max(levels(shallow, OLD)) >= 1  # the DN alone alarmed here


@pytest.mark.slow
def test_a_german_spectrum_and_the_packaged_sensors_clip_the_converters_and_read_critical() -> None:
    """Both clip their converters on the vehicle and the twin: forced nonlinear, and the monitor says so."""
    for result in (case("random", level="low", seed=2),
                   case("harmonic", amplitude=0.001, wavelength=100.0, sensors="default", seed=3)):
        rows = window_table([result])
        assert all(r["twin_out_of_range"] and truth_class(r) == "nonlinear" for r in rows)
        assert all(r["levitation_saturation"] > 0.3 for r in rows) and set(levels(result)) == {2}
        assert not result["vehicle_events"]


@pytest.mark.slow
def test_the_demo_scenario_tells_the_truth() -> None:
    """The default demo: its linear transient stays NORMAL, its nonlinear section raises CRITICAL before contact."""
    from maglev_monitor.sweep import monitor_config
    from maglev_monitor.twin_report import peaks, scenario_mapping, timeline

    config = monitor_config({"config": "hs77", "window": 4.0, "hop": 1.0})
    rows = timeline(config, scenario_mapping("hs77_demo_sections"))
    first_section = [r for r in rows if 5.0 <= r["end_s"] <= 12.0]  # windows over the 80 m / 3 mm waves
    assert {r["label"] for r in first_section} == {"linear"} and {r["level"] for r in first_section} == {"NORMAL"}
    second = [r for r in rows if 14.0 <= r["end_s"] <= 18.0]  # windows inside the 20 m / 6 mm waves
    assert min(r["nu"] for r in second) > 0.02 and {r["level"] for r in second} == {"CRITICAL"}
    assert {r["twin_level"] for r in rows} == {"NORMAL"}  # the twin is linear: no alarm on it anywhere
    alarmed = [r["end_s"] for r in rows if r["level"] != "NORMAL"]
    assert alarmed[0] >= 13.0  # not before the nonlinear section
    summary = peaks(rows)
    assert summary["linear_windows_above_warning"] == 0 and summary["max_gap_excursion"] < 0.5  # far from contact
