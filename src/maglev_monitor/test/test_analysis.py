"""The offline analysis CLI on bags written with the bag library from an in-process hs77 run.

The bag holds what the simulator node publishes (its own message builders,
serialized with rclpy), so the analysis reads exactly what it reads from a
recording; the reference is the stream monitor fed the run's arrays directly.
Needs the built workspace on the environment (the message types).
"""

from __future__ import annotations

import csv
import json
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("maglev_msgs.msg", reason="needs the built workspace (source scripts/env.sh)")

from rclpy.serialization import serialize_message  # noqa: E402
from std_msgs.msg import Header  # noqa: E402

from maglev_bag import BagWriter, TopicInfo, full_definition, qos  # noqa: E402
from maglev_common import topics  # noqa: E402
from maglev_common.arrays import doubles  # noqa: E402
from maglev_monitor import analysis  # noqa: E402
from maglev_monitor.comfort import record_comfort  # noqa: E402
from maglev_monitor.config import load_config, with_timing  # noqa: E402
from maglev_monitor.messages import layout_of  # noqa: E402
from maglev_monitor.rolling import CDN_SOURCE  # noqa: E402
from maglev_monitor.stream import StreamMonitor, StreamUpdate  # noqa: E402
from maglev_msgs.msg import BodyAccelerations, CdnStatus, MagnetForces, SensorFrame  # noqa: E402
from maglev_sim.runner import run  # noqa: E402
from maglev_sim.scenario import load_scenario  # noqa: E402
from maglev_sim.simulation import Simulation  # noqa: E402
from maglev_sim.simulator_node import layout_message, stamp  # noqa: E402
from maglev_sim.vehicle import body_kind  # noqa: E402

T0 = 1_767_268_800_000_000_000  # receive times: ns since epoch
WINDOW, HOP, DURATION = 4.0, 1.0, 6.0  # -> hops at 4, 5, 6 s
TYPES = {topics.LAYOUT: "maglev_msgs/msg/VehicleLayout", topics.SENSORS: "maglev_msgs/msg/SensorFrame",
         topics.BODY_ACCELERATIONS: "maglev_msgs/msg/BodyAccelerations",
         topics.MAGNET_FORCES: "maglev_msgs/msg/MagnetForces", topics.CDN_STATUS: "maglev_msgs/msg/CdnStatus"}


@dataclass
class Recording:
    """The messages of an in-process run, as the simulator node would publish them."""

    layout: object
    frames: list[tuple[SensorFrame, BodyAccelerations, MagnetForces]]
    reference: list[StreamUpdate]


def record() -> Recording:
    scenario = load_scenario("hs77_harmonic_600kmh").with_duration(DURATION)
    result = run(scenario)
    layout = layout_message(scenario, Simulation(scenario.model, scenario))
    series, ids = result.series, list(range(len(result.layout)))
    names = result.bodies
    kinds = [body_kind(n) for n in names]
    frames = []
    for k, t in enumerate(series["time"]):
        header = Header(stamp=stamp(float(t)), frame_id=scenario.model.name)
        frames.append((
            SensorFrame(header=header, step=k, control_point_ids=ids, gap=doubles(series["gap"][k]),
                        gap_rate=doubles(series["gap_rate"][k]), acceleration=doubles(series["accel"][k]),
                        current=doubles(series["current"][k])),
            BodyAccelerations(header=header, step=k, body_names=names, body_kinds=kinds,
                              vertical=doubles(series["body_accel_z"][k]),
                              lateral=doubles(series["body_accel_y"][k])),
            MagnetForces(header=header, step=k, control_point_ids=ids, force=doubles(series["force"][k]))))
    stream = StreamMonitor(with_timing(load_config("hs77"), WINDOW, HOP), layout_of(layout))
    reference = []
    for k, t in enumerate(series["time"]):
        ns = int(round(float(t) * 1e9))
        reference += stream.accelerations(k, ns, names, kinds, series["body_accel_z"][k], series["body_accel_y"][k])
        reference += stream.forces(k, ns, ids, series["force"][k])
    return Recording(layout, frames, reference)


def status_of(update: StreamUpdate, components: list[str], offset: float = 0.0) -> CdnStatus:
    """The CdnStatus the live node publishes for ``update`` (``offset`` added to the CDN)."""
    u = update.update
    header = Header()
    header.stamp.sec, header.stamp.nanosec = divmod(update.stamp_ns, 1_000_000_000)
    return CdnStatus(header=header, cdn=u.cdn.value + offset, valid=u.cdn.valid, level=int(u.levels[CDN_SOURCE]),
                     component_names=components, component_dn=[u.channels[n].value for n in components],
                     component_levels=[int(u.levels[n]) for n in components])


def write_bag(path: Path, rec: Recording, *, layout: bool = True, skip: tuple[str, ...] = (),
              live_offset: float | None = None, with_gaps: bool = False) -> Path:
    """The recording as a bag; ``skip`` leaves topics out, ``live_offset`` adds the live CDN status,
    ``with_gaps`` has the force messages carry the gaps (as the simulator sends them today)."""
    writer = BagWriter(path)
    wanted = [t for t in TYPES if t not in skip and (t != topics.CDN_STATUS or live_offset is not None)]
    for topic in wanted:
        profile = qos.LATCHED if topic == topics.LAYOUT else qos.profile()
        writer.add_topic(TopicInfo(topic, TYPES[topic], [profile]), full_definition(TYPES[topic]))
    if layout and topics.LAYOUT in wanted:
        writer.write(topics.LAYOUT, T0, serialize_message(rec.layout))
    statuses = {} if live_offset is None else {u.step: u for u in rec.reference}
    components = [c.channel for c in load_config("hs77").cdn.components]
    for k, messages in enumerate(rec.frames):
        at = T0 + 1000 + k * 1_000_000
        if with_gaps:
            frame, bodies, forces = messages
            messages = (frame, bodies, MagnetForces(header=forces.header, step=forces.step, force=forces.force,
                                                    control_point_ids=forces.control_point_ids, gap=frame.gap))
        for topic, message in zip((topics.SENSORS, topics.BODY_ACCELERATIONS, topics.MAGNET_FORCES), messages,
                                  strict=True):
            if topic in wanted:
                writer.write(topic, at, serialize_message(message))
        if k in statuses:
            writer.write(topics.CDN_STATUS, at + 500, serialize_message(
                status_of(statuses[k], components, live_offset)))
    writer.close()
    return path


@pytest.fixture(scope="module")
def recording() -> Recording:
    return record()


@pytest.fixture(scope="module")
def analysed(recording: Recording, tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, int]:
    folder = tmp_path_factory.mktemp("analysis")
    bag = write_bag(folder / "bag", recording, live_offset=0.0)
    return folder / "out", analysis.main([str(bag), "-o", str(folder / "out"), "--config", "hs77",
                                          "--window", str(WINDOW), "--hop", str(HOP)])


def test_timeline_has_one_row_per_hop_equal_to_the_monitor_fed_directly(recording, analysed) -> None:
    out, code = analysed
    assert code == 0
    assert len(recording.reference) == 3
    with open(out / "timeline.csv", newline="") as stream:
        rows = list(csv.DictReader(stream))
    assert len(rows) == len(recording.reference)
    components = [c.channel for c in load_config("hs77").cdn.components]
    assert list(rows[0]) == ["time_s", "step", "cdn", "cdn_valid", "level", *components]
    for row, ref in zip(rows, recording.reference, strict=True):
        assert float(row["time_s"]) == ref.stamp_ns / 1e9 and int(row["step"]) == ref.step
        assert ref.update.cdn.valid and float(row["cdn"]) == ref.update.cdn.value  # exact: full precision
        assert row["level"] == ref.update.levels[CDN_SOURCE].name
        for name in components:
            value = ref.update.channels[name].value
            assert float(row[name]) == value or (math.isnan(value) and row[name] == "nan")


def test_summary_reports_peak_levels_and_the_live_match(recording, analysed) -> None:
    out, _ = analysed
    report = json.loads((out / "summary.json").read_text())
    cdns = [u.update.cdn.value for u in recording.reference]
    peak = int(np.nanargmax(cdns))
    assert report["vehicle"] == "hs77" and report["hops"] == 3
    assert report["gap_margin"] is None  # force messages without gaps, as recorded before they carried them
    assert report["config"]["name"] == "hs77" and report["config"]["window_s"] == WINDOW
    assert report["max_cdn"]["value"] == cdns[peak]
    assert set(report["max_cdn"]["components"]) == set(report["config"]["components"])
    assert all(sum(c.values()) == report["hops"] for c in report["windows_per_status"].values())
    assert report["max_cdn"]["time_s"] == recording.reference[peak].stamp_ns / 1e9
    assert sum(report["time_per_level_s"].values()) == pytest.approx(3 * HOP)
    assert report["duration_s"] == pytest.approx(len(recording.frames) * 1e-3)
    changes = [(e.source, e.level.name) for u in recording.reference for e in u.update.events if e.level != e.previous]
    assert [(c["source"], c["to"]) for c in report["alarm_changes"]] == changes
    assert all(c["text"] for c in report["alarm_changes"])
    assert report["live_monitor"]["matches"] is True and report["live_monitor"]["live_statuses"] == 3


def test_summary_comfort_is_the_comfort_module_on_the_carbody_record(recording, analysed) -> None:
    out, _ = analysed
    report = json.loads((out / "summary.json").read_text())
    accelerations = [frame[1] for frame in recording.frames]
    column = list(accelerations[0].body_kinds).index("carbody")
    vertical = np.array([m.vertical[column] for m in accelerations])
    lateral = np.array([m.lateral[column] for m in accelerations])
    expected = record_comfort("carbody", vertical, lateral, 1000.0)
    comfort = report["comfort"]["carbody"]
    assert list(report["comfort"]) == ["carbody"]
    assert comfort["vertical_rms"] == pytest.approx(expected.vertical_overall, rel=1e-12)
    assert comfort["lateral_rms"] == pytest.approx(expected.lateral_overall, rel=1e-12)
    assert comfort["sperling_vertical"] == pytest.approx(expected.sperling_vertical, rel=1e-12)
    assert comfort["band"] == expected.band and 0.0 < comfort["vertical_rms"] < 5.0


def test_all_figures_written_and_non_empty(analysed) -> None:
    out, _ = analysed
    for name in analysis.FIGURES:
        data = (out / name).read_bytes()
        assert data.startswith(b"\x89PNG") and len(data) > 5000, name
    assert not [p for p in out.parent.iterdir() if p.name.startswith(".out.")]  # staging folder removed


def test_live_statuses_that_differ_are_reported(recording, tmp_path: Path) -> None:
    bag = write_bag(tmp_path / "bag", recording, live_offset=1e-6)
    assert analysis.main([str(bag), "-o", str(tmp_path / "out"), "--window", str(WINDOW), "--hop", str(HOP)]) == 0
    live = json.loads((tmp_path / "out" / "summary.json").read_text())["live_monitor"]
    assert live["matches"] is False and live["max_abs_difference"] == pytest.approx(1e-6, rel=1e-3)


def test_bag_without_live_status_says_so(recording, tmp_path: Path) -> None:
    bag = write_bag(tmp_path / "bag", recording)
    assert analysis.main([str(bag), "-o", str(tmp_path / "out"), "--window", str(WINDOW), "--hop", str(HOP)]) == 0
    assert json.loads((tmp_path / "out" / "summary.json").read_text())["live_monitor"] == {"recorded": False}


def truncate(bag: Path) -> None:
    mcap = bag / "bag_0.mcap"
    mcap.write_bytes(mcap.read_bytes()[:-100])


@pytest.mark.parametrize(("case", "expected"), [
    ("missing", "no such bag directory"),
    ("truncated", "bag_0.mcap: truncated"),
    ("no_forces", "the bag has no /maglev/magnet_forces"),
    ("no_layout", "no vehicle layout message on /maglev/layout"),
    ("bad_config", "monitor configuration"),
    ("short_window", "shorter than one 60 s window"),
])
def test_bad_input_is_one_line_status_2_and_writes_nothing(recording, tmp_path: Path, capsys, case, expected) -> None:
    bag, args = tmp_path / "bag", ["--window", str(WINDOW), "--hop", str(HOP)]
    if case == "truncated":
        truncate(write_bag(bag, recording))
    elif case == "no_forces":
        write_bag(bag, recording, skip=(topics.MAGNET_FORCES,))
    elif case == "no_layout":
        write_bag(bag, recording, layout=False)
    elif case != "missing":
        write_bag(bag, recording)
    if case == "bad_config":
        args = ["--config", "no_such_vehicle"]
    elif case == "short_window":
        args = ["--window", "60"]
    out = tmp_path / "out"
    assert analysis.main([str(bag), "-o", str(out), *args]) == 2
    err = capsys.readouterr().err  # progress lines may precede the error on a slow machine
    errors = [line for line in err.splitlines() if line.startswith("error: ")]
    assert len(errors) == 1 and err.strip().endswith(errors[0]) and expected in errors[0], err
    assert "Traceback" not in err
    if case not in ("bad_config", "short_window"):
        assert str(bag) in errors[0]
    assert sorted(p.name for p in tmp_path.iterdir()) == (["bag"] if case != "missing" else [])


def test_gaps_with_the_forces_give_the_gap_margin_and_a_bag_too_short_for_a_cdn_still_says_it(
        recording, tmp_path: Path, capsys) -> None:
    bag = write_bag(tmp_path / "bag", recording, with_gaps=True)
    assert analysis.main([str(bag), "-o", str(tmp_path / "out"), "--window", str(WINDOW), "--hop", str(HOP)]) == 0
    report = json.loads((tmp_path / "out" / "summary.json").read_text())
    gaps = np.array([np.asarray(frame.gap) for frame, _, _ in recording.frames])
    nominal = np.array([p.nominal_gap for p in recording.layout.control_points])
    largest = float((np.abs(gaps - nominal) / nominal).max())
    assert report["gap_margin"] == {"largest_excursion": pytest.approx(largest, rel=1e-12), "changes": []}
    assert 0.001 < largest < 0.5
    assert analysis.main([str(bag), "-o", str(tmp_path / "short"), "--window", "60"]) == 2
    assert (f"shorter than one 60 s window: no DN / CDN to report (gap margin NORMAL throughout, largest "
            f"excursion {largest:.2f})") in capsys.readouterr().err


def test_failure_while_writing_is_status_1_and_leaves_the_outdir_as_it_was(recording, tmp_path: Path, capsys,
                                                                          monkeypatch) -> None:
    bag = write_bag(tmp_path / "bag", recording)
    out = tmp_path / "out"
    out.mkdir()
    (out / "timeline.csv").write_text("previous\n")

    def broken(*_args) -> None:
        raise RuntimeError("no space left")

    monkeypatch.setattr(analysis, "plot", broken)
    assert analysis.main([str(bag), "-o", str(out), "--window", str(WINDOW), "--hop", str(HOP)]) == 1
    err = capsys.readouterr().err
    assert "error: analysis failed: RuntimeError: no space left" in err and "Traceback" not in err
    assert [p.name for p in out.iterdir()] == ["timeline.csv"] and (out / "timeline.csv").read_text() == "previous\n"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["bag", "out"]

