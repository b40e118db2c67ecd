"""System test of the offline analysis: a real network run recorded with ``ros2 bag record -a`` (lz4, as the demo),
analysed with ``ros2 run maglev_monitor analyze``, equals the live monitor's CDN status in the bag.

The hs77 runs at 600 km/h over a long, large harmonic (80 m, 5 mm) for 6 s
with 4 s windows every 1 s: three hops, the first CRITICAL (the run-in, see
test_monitor.py), so the alarm changes and shaded periods are exercised.
"""

from __future__ import annotations

import csv
import json
import math
import re
from pathlib import Path

import pytest
import yaml
from rclpy.serialization import deserialize_message
from rosproc import run_to_end, wait_until

from maglev_bag import BagReader
from maglev_bag.mcapfile import ScanResult, scan
from maglev_common import topics
from maglev_common.qos import MONITORING
from maglev_msgs.msg import CdnStatus

try:  # the test helper's node class (renamed so that pytest does not collect it)
    from rosnode import RosTestNode
except ImportError:
    from rosnode import TestNode as RosTestNode

pytestmark = pytest.mark.system

WINDOW, HOP, DURATION, HOPS = 4.0, 1.0, 6.0, 3
NEEDED = (topics.LAYOUT, topics.SENSORS, topics.BODY_ACCELERATIONS, topics.MAGNET_FORCES, topics.CDN_STATUS)


def scenario(folder: Path) -> Path:
    path = folder / "hs77_140m_5mm.yaml"
    path.write_text(yaml.safe_dump({
        "vehicle": "hs77", "magnet_type": "ems", "speed_kmh": 600.0, "duration": DURATION,
        "track": {"components": [{"type": "harmonic", "direction": "vertical", "wavelength": 140.0,
                                  "amplitude": 0.005}]}}))
    return path


def record_run(start, folder: Path) -> Path:
    """Monitor, recorder, simulator, then the PID containers once everyone listens; the bag when all hops are in."""
    bag = folder / "bag"
    # the run-in alarm is a linear transient (the linearised twin reads the same): band-limited DN, see test_monitor
    monitor = start("ros2", "run", "maglev_monitor", "monitor", "--ros-args", "-p", f"window:={WINDOW}",
                    "-p", f"hop:={HOP}", "-p", "method:=bandlimit")
    monitor.wait_for_line("monitor ready")
    recorder = start("ros2", "bag", "record", "--compression", "lz4", "-a", "-o", str(bag))  # as the demo records
    recorder.wait_for_line("Recording to")
    listener = RosTestNode("analysis_test")
    try:
        statuses = listener.listen(CdnStatus, topics.CDN_STATUS, MONITORING)
        simulator = start("ros2", "run", "maglev_sim", "simulator", "--ros-args", "-p",
                          f"scenario:={scenario(folder)}", "-p", f"duration:={DURATION}")
        # The lockstep simulator re-sends step 0 until the controllers answer: start them only when the
        # monitor and the recorder receive it, so both hold the run from its first step.
        monitor.wait_for_line(r"analysing vibration data from step 0 \(t = 0\.000 s\)", timeout=60)
        for topic in NEEDED:  # connected, not just subscribed: matching can take seconds here
            recorder.wait_for_line(rf"Matched \d+ publisher\(s\) on topic '{re.escape(topic)}'", timeout=30)
        wait_until(lambda: listener.matched_publishers(topics.CDN_STATUS) > 0, timeout=30,
                   message="the listener connected to the monitor")
        for k in range(2):
            start("ros2", "run", "maglev_control", "pid_container", "--ros-args", "-p", f"partition:={k}/2")
        assert simulator.wait(timeout=60) == 0, simulator.output
        wait_until(lambda: len(statuses.snapshot()) >= HOPS, timeout=30, message=f"{HOPS} live CDN statuses")
    finally:
        listener.close()
    # the recorder flushes every 0.5 s: stop it once the last status is on disk
    wait_until(lambda: recoverable(bag / "bag_0.mcap", topics.CDN_STATUS) >= HOPS, timeout=10,
               message="the live CDN statuses in the bag")
    assert recorder.stop() == 0, recorder.output
    return bag


def recoverable(path: Path, topic: str) -> int:
    """Messages of ``topic`` already on disk in a bag file being written."""
    return sum(1 for channel, _m in scan(path, ScanResult(path), recover=True) if channel.topic == topic)


def recorded_statuses(bag: Path) -> list[CdnStatus]:
    return [deserialize_message(m.data, CdnStatus) for m in BagReader(bag).messages([topics.CDN_STATUS])]


def test_offline_timeline_of_a_recorded_network_equals_the_live_cdn_status(start, tmp_path: Path) -> None:
    bag = record_run(start, tmp_path)
    live = recorded_statuses(bag)
    assert len(live) == HOPS, [s.header.stamp for s in live]

    out = tmp_path / "out"
    code, output = run_to_end("ros2", "run", "maglev_monitor", "analyze", str(bag), "-o", str(out),
                              "--window", str(WINDOW), "--hop", str(HOP), "--method", "bandlimit", timeout=60)
    assert code == 0, output
    assert "live monitor matched" in output, output

    with open(out / "timeline.csv", newline="") as stream:
        rows = list(csv.DictReader(stream))
    assert len(rows) == HOPS
    for row, status in zip(rows, live, strict=True):
        assert float(row["time_s"]) == status.header.stamp.sec + status.header.stamp.nanosec / 1e9
        assert abs(float(row["cdn"]) - status.cdn) <= 1e-9 and row["level"] == ("NORMAL", "WARNING", "CRITICAL")[
            status.level]
        for name, dn in zip(status.component_names, status.component_dn, strict=True):
            assert (math.isnan(dn) and row[name] == "nan") or abs(float(row[name]) - dn) <= 1e-9, name

    report = json.loads((out / "summary.json").read_text())
    assert report["live_monitor"]["matches"] is True and report["live_monitor"]["live_statuses"] == HOPS
    assert report["vehicle"] == "hs77" and report["stream"]["lost_steps"] == 0
    assert report["max_cdn"]["level"] == "CRITICAL" and report["max_cdn"]["time_s"] == pytest.approx(3.999)
    assert report["time_per_level_s"]["CRITICAL"] >= HOP
    cdn_changes = [(c["from"], c["to"]) for c in report["alarm_changes"] if c["source"] == "CDN"]
    assert cdn_changes[0] == ("NORMAL", "CRITICAL")
    # the gaps recorded with the forces, read as the live monitor reads them: a 140 m wave the magnets follow
    assert report["gap_margin"]["changes"] == [] and 0.001 < report["gap_margin"]["largest_excursion"] < 0.5
    for name in ("gaps.png", "currents.png", "accelerations.png", "dn_components.png", "cdn.png"):
        assert (out / name).stat().st_size > 5000, name
