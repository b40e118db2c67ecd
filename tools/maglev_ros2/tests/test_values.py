"""Messages from YAML values, messages to CSV, interface definitions and params files (no ROS graph)."""

from __future__ import annotations

import pytest
from diagnostic_msgs.msg import DiagnosticArray, KeyValue
from geometry_msgs.msg import Pose
from std_msgs.msg import Header, String

from maglev_ros2.interface import interfaces, render
from maglev_ros2.param import ParamError, file_parameters
from maglev_ros2.values import message_to_csv, set_message_fields


def test_yaml_values_fill_nested_messages_sequences_and_widen_numbers() -> None:
    pose = set_message_fields(Pose(), {"position": {"x": 1, "z": 2.5}, "orientation": {"w": 1}})
    assert (pose.position.x, pose.position.y, pose.position.z, pose.orientation.w) == (1.0, 0.0, 2.5, 1.0)
    assert isinstance(pose.position.x, float)
    array = set_message_fields(DiagnosticArray(), {"status": [{"name": "a", "level": b"\x02",
                                                               "values": [{"key": "k", "value": "v"}]}]})
    assert array.status[0].name == "a" and array.status[0].values == [KeyValue(key="k", value="v")]


def test_unknown_field_is_named() -> None:
    with pytest.raises(AttributeError, match="String has no field 'date'"):
        set_message_fields(String(), {"date": "x"})


def test_csv_flattens_nested_fields_in_order() -> None:
    header = Header(frame_id="hs77")
    header.stamp.sec, header.stamp.nanosec = 12, 34
    assert message_to_csv(header) == "12,34,hs77"
    assert message_to_csv(Pose()) == "0.0,0.0,0.0,0.0,0.0,0.0,1.0"


def test_show_expands_nested_types_one_tab_deeper_and_keeps_only_top_comments() -> None:
    text = "# top comment\nstd_msgs/Header header  # the stamp\nfloat64 x\n"
    lines = render(text, "maglev_msgs")
    assert lines[:3] == ["# top comment", "std_msgs/Header header  # the stamp", "\tbuiltin_interfaces/Time stamp"]
    assert lines[3:] == ["\t\tint32 sec", "\t\tuint32 nanosec", "\tstring frame_id", "float64 x"]
    bare = render(text, "maglev_msgs", no_comments=True)
    assert bare[:2] == ["std_msgs/Header header", "\tbuiltin_interfaces/Time stamp"]


def test_interface_list_has_installed_messages_and_services() -> None:
    found = interfaces()
    assert "std_msgs/msg/String" in found["msg"] and "rcl_interfaces/srv/SetParameters" in found["srv"]
    assert found["msg"] == sorted(found["msg"])


def test_params_file_section_for_a_node_wildcard_first() -> None:
    document = {"/**": {"ros__parameters": {"kp": 1.0, "ki": 2.0}},
                "cp05": {"ros__parameters": {"kp": 3.0, "limits": {"u": 4.0}}}}
    assert file_parameters(document, "/maglev/control/cp05") == {"kp": 3.0, "ki": 2.0, "limits.u": 4.0}
    assert file_parameters(document, "/maglev/control/cp05", use_wildcard=False) == {"kp": 3.0, "limits.u": 4.0}
    with pytest.raises(ParamError, match="only for nodes: /\\*\\*, cp05"):
        file_parameters(document, "/other", use_wildcard=False)
