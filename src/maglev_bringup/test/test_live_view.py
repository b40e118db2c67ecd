"""The Foxglove bridge's pure side: channel schemas, header log times, topic selection (no ROS context)."""

from __future__ import annotations

import json
import re
import struct
import sys
from pathlib import Path

import numpy as np
import pytest
from rosbags.typesys import Stores, get_types_from_msg, get_typestore

from maglev_bag import msgdef
from maglev_bringup import live_view
from maglev_common import topics

MAGLEV_MSG_DIR = Path(__file__).resolve().parents[2] / "maglev_msgs" / "msg"
SEPARATOR = "\n" + "=" * 80 + "\n"


def find_msg(package: str, name: str) -> str:
    """maglev_msgs from the source tree, everything else from the environment's ament prefix."""
    if package == "maglev_msgs":
        return (MAGLEV_MSG_DIR / f"{name}.msg").read_text(encoding="utf-8")
    return msgdef.ament_finder([sys.prefix])(package, name)


def spec(type_name: str, topic: str = "/t") -> live_view.ChannelSpec:
    return live_view.channel_spec(topic, type_name, find_msg)


def test_sensor_frame_schema_is_its_msg_text_then_each_nested_type_once() -> None:
    frame = spec("maglev_msgs/msg/SensorFrame", topics.SENSORS)
    assert (frame.topic, frame.schema_name, frame.stamped) == (topics.SENSORS, "maglev_msgs/msg/SensorFrame", True)
    sections = frame.schema_text.split(SEPARATOR)
    assert sections[0] == find_msg("maglev_msgs", "SensorFrame")
    assert sections[1:] == [f"MSG: std_msgs/Header\n{find_msg('std_msgs', 'Header')}",
                            f"MSG: builtin_interfaces/Time\n{find_msg('builtin_interfaces', 'Time')}"]
    assert frame.schema_data == frame.schema_text.encode("utf-8")


def test_diagnostics_schema_carries_the_status_and_key_value_types() -> None:
    diagnostics = spec("diagnostic_msgs/DiagnosticArray", topics.DIAGNOSTICS)  # the graph's short form too
    assert diagnostics.schema_name == "diagnostic_msgs/msg/DiagnosticArray"
    names = [s.split("\n", 1)[0] for s in diagnostics.schema_text.split(SEPARATOR)[1:]]
    assert sorted(names) == ["MSG: builtin_interfaces/Time", "MSG: diagnostic_msgs/DiagnosticStatus",
                             "MSG: diagnostic_msgs/KeyValue", "MSG: std_msgs/Header"]


def test_every_default_topics_type_has_a_complete_schema() -> None:
    """The types the bridge relays by default: each decodable by rosbags from the schema text alone."""
    defaults = {topics.SENSORS: "SensorFrame", topics.BODY_ACCELERATIONS: "BodyAccelerations",
                topics.MAGNET_FORCES: "MagnetForces", topics.LAYOUT: "VehicleLayout", topics.EVENTS: "SimulationEvent",
                topics.DN: "DnArray", topics.CDN_STATUS: "CdnStatus", topics.CDN_ALARM: "CdnAlarm",
                topics.COMFORT: "RideComfort"}
    assert set(live_view.DEFAULT_TOPICS) == {*defaults, topics.DIAGNOSTICS}
    for topic, name in defaults.items():
        text = spec(f"maglev_msgs/msg/{name}", topic).schema_text
        store = get_typestore(Stores.EMPTY)
        for section in text.split(SEPARATOR):
            header, _, body = section.partition("\n")
            type_name = header[5:] if header.startswith("MSG: ") else f"maglev_msgs/{name}"
            store.register(get_types_from_msg(body if header.startswith("MSG: ") else section, type_name))
        assert f"maglev_msgs/msg/{name}" in store.fielddefs, topic


def test_a_missing_definition_names_the_topic() -> None:
    with pytest.raises(live_view.LiveViewError, match="cannot relay '/x'.*nope_msgs/msg/Thing"):
        live_view.channel_spec("/x", "nope_msgs/msg/Thing", msgdef.ament_finder([]))
    with pytest.raises(live_view.LiveViewError, match="not a message type name"):
        live_view.schema_name("Thing")


@pytest.mark.parametrize(("text", "stamped"), [
    ("# comment\nuint8 LEVEL_NORMAL=0\n\nstd_msgs/Header header  # stamp\nfloat64 cdn\n", True),
    ("Header header\n", True),
    ("float64 x\nstd_msgs/Header header\n", False),
    ("uint8 A = 1\nstring name\n", False),
])
def test_header_detection_skips_comments_and_constants(text: str, stamped: bool) -> None:
    assert live_view.starts_with_header(text) is stamped


def test_header_stamp_is_read_from_the_cdr_bytes_in_either_byte_order() -> None:
    store = get_typestore(Stores.ROS2_KILTED)
    store.register(get_types_from_msg(find_msg("maglev_msgs", "CdnStatus"), "maglev_msgs/msg/CdnStatus"))
    CdnStatus = store.types["maglev_msgs/msg/CdnStatus"]  # noqa: N806 - a message class
    Header, Time = store.types["std_msgs/msg/Header"], store.types["builtin_interfaces/msg/Time"]  # noqa: N806
    status = CdnStatus(header=Header(stamp=Time(sec=12, nanosec=345), frame_id="hs77"), cdn=0.15, valid=True,
                       level=1, component_names=[], component_dn=np.zeros(0), component_levels=np.zeros(0, np.uint8),
                       component_status=np.zeros(0, np.uint8), reason="")
    little = bytes(store.serialize_cdr(status, "maglev_msgs/msg/CdnStatus"))
    assert live_view.header_stamp_ns(little) == 12_000_000_345
    big = b"\x00\x00\x00\x00" + struct.pack(">iI", 7, 999_999_999)
    assert live_view.header_stamp_ns(big) == 7_999_999_999
    with pytest.raises(live_view.LiveViewError, match="6 bytes"):
        live_view.header_stamp_ns(b"\x00\x01\x00\x00\x01\x02")


def test_log_time_is_the_receive_time_unless_header_stamps_are_asked_for_and_present() -> None:
    stamped = spec("maglev_msgs/msg/CdnStatus")
    plain = live_view.ChannelSpec("/plain", "pkg/msg/Plain", "float64 x\n", stamped=False)
    cdr = b"\x00\x01\x00\x00" + struct.pack("<iI", 3, 5) + b"\x00" * 8
    assert live_view.log_time_ns("receive", stamped, cdr, 42) == 42
    assert live_view.log_time_ns("header", stamped, cdr, 42) == 3_000_000_005
    assert live_view.log_time_ns("header", plain, cdr, 42) == 42


def test_topic_selection_defaults_and_makes_names_absolute() -> None:
    assert live_view.normalise_topics([]) == live_view.DEFAULT_TOPICS
    assert live_view.normalise_topics(["maglev/sensors", "/diagnostics", "/maglev/sensors"]) == \
        ("/maglev/sensors", "/diagnostics")


LAYOUT = Path(__file__).resolve().parents[3] / "docs" / "foxglove_layout.json"
TYPES = {topics.SENSORS: "SensorFrame", topics.BODY_ACCELERATIONS: "BodyAccelerations",
         topics.CDN_STATUS: "CdnStatus", topics.CDN_ALARM: "CdnAlarm"}


def panel_paths(config: dict) -> list[str]:
    """Every message path or constant a panel config reads."""
    values = [p["value"] for p in config.get("paths", [])]
    return values + [config[key] for key in ("path", "topicPath") if key in config]


def layout_leaves(node: object) -> list[str]:
    return [node] if isinstance(node, str) else layout_leaves(node["first"]) + layout_leaves(node["second"])


def test_shipped_layout_reads_relayed_fields_and_draws_the_cdn_thresholds() -> None:
    layout = json.loads(LAYOUT.read_text(encoding="utf-8"))
    panels = layout["configById"]
    assert sorted(layout_leaves(layout["layout"])) == sorted(panels)
    for panel, config in panels.items():
        for value in panel_paths(config):
            if value in ("0.1", "0.2"):
                continue
            topic, _, rest = value.partition(".")
            assert topic in live_view.DEFAULT_TOPICS, (panel, value)
            field_name = re.match(r"\w+", rest).group(0)
            assert re.search(rf"^\S+\s+{field_name}\b", find_msg("maglev_msgs", TYPES[topic]), re.M), (panel, value)
    assert panel_paths(panels["Plot!cdn"]) == ["/maglev/monitor/cdn.cdn", "0.1", "0.2"]
    assert panels["Indicator!level"]["path"] == "/maglev/monitor/cdn.level"
    assert panels["RawMessages!alarm"]["topicPath"] == "/maglev/monitor/alarm.text"
