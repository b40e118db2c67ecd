"""The packaged launch files, as ``ros2 launch`` would read them: which nodes, with which arguments.

Reading a launch file starts nothing, so these check the command lines only;
the system tests that run the launch files check what the nodes then do.
"""

from __future__ import annotations

from pathlib import Path

import pytest
from ament_index_python.packages import get_package_share_directory

from maglev_ros2.launch_file import NodeSpec, load

pytestmark = pytest.mark.quick

OBSERVER_PREFIX = ["python3", "-m", "maglev_common.observer"]  # an observer: the control loop goes first
DEMO_ARGUMENTS = {"bag": "/tmp/unused"}  # the demo's one required argument


def launched_nodes(launch_file: str, arguments: dict[str, str], name: str) -> list[NodeSpec]:
    """The nodes called ``name`` that the packaged ``launch_file`` starts with these arguments."""
    path = Path(get_package_share_directory("maglev_bringup")) / "launch" / launch_file
    return [node for node in load(path, arguments).nodes if node.name == name]


def ros_arguments(node: NodeSpec) -> list[str]:
    return node.command[node.command.index("--ros-args") + 1:]


@pytest.mark.parametrize("launch_file", ["network.launch.yaml", "demo.launch.yaml"])
def test_launch_files_start_the_bridge_only_when_asked(launch_file: str) -> None:
    given = DEMO_ARGUMENTS if launch_file.startswith("demo") else {}
    assert launched_nodes(launch_file, given, "foxglove_bridge") == []
    (bridge,) = launched_nodes(launch_file, {**given, "foxglove": "true", "foxglove_address": "0.0.0.0",
                                             "foxglove_port": "9000"}, "foxglove_bridge")
    assert ros_arguments(bridge) == ["-r", "__node:=foxglove_bridge", "-p", "address:=0.0.0.0", "-p", "port:=9000"]
    assert bridge.command[:len(OBSERVER_PREFIX)] == OBSERVER_PREFIX


def test_demo_launch_records_every_topic_in_lz4_chunks_as_an_observer() -> None:
    (recorder,) = launched_nodes("demo.launch.yaml", DEMO_ARGUMENTS, "recorder")
    assert ros_arguments(recorder) == \
        ["-r", "__node:=recorder", "-p", "all:=true", "-p", "output:=/tmp/unused", "-p", "compression:=lz4"]
    assert recorder.command[:len(OBSERVER_PREFIX)] == OBSERVER_PREFIX
    (zstd,) = launched_nodes("demo.launch.yaml", {**DEMO_ARGUMENTS, "bag_compression": "zstd"}, "recorder")
    assert ros_arguments(zstd)[-2:] == ["-p", "compression:=zstd"]


def test_the_demo_container_reads_frames_once_the_recorder_reads_its_answers() -> None:
    (container,) = launched_nodes("demo.launch.yaml", DEMO_ARGUMENTS, "pid_container")
    assert ros_arguments(container) == ["-r", "__node:=pid_container", "-p", "wait_for_subscribers:=2"]
