"""A side context: its nodes get the process's ROS arguments and are served on its own thread."""

from __future__ import annotations

import os
import threading
import time

import rclpy
from rclpy.node import Node
from std_msgs.msg import String

from maglev_common import runtime
from maglev_common.runtime import SideContext

#: s to wait for discovery and delivery, at this run's measured pace (see the repository's conftest)
PATIENCE = 60.0 * float(os.environ.get("MAGLEV_TEST_PACE", "1"))
TOPIC = "side_context_test"


def test_side_nodes_take_the_process_arguments_and_are_served_on_their_own_thread(monkeypatch) -> None:
    monkeypatch.setattr(runtime, "_process_args", ["container", "--ros-args", "-p", "kp:=5.0"])
    side = SideContext()
    served_on: list[str] = []
    try:
        node = Node("side_context_test", context=side.context)
        assert node.declare_parameter("kp", 1.0).value == 5.0  # the process's -p applies here too
        node.create_subscription(String, TOPIC, lambda _m: served_on.append(threading.current_thread().name), 10)
        side.add_node(node)
        side.start()
        publish_until(lambda: bool(served_on))  # nothing else spins that node
        assert served_on[0] == "side-context"
    finally:
        side.close()
    assert not side.context.ok() and side.nodes == [node]


def publish_until(received) -> None:
    """Publish on TOPIC from a context of the test's own until ``received()`` (a reader may match late)."""
    context = rclpy.Context()
    rclpy.init(context=context)
    publisher_node = Node("side_context_test_publisher", context=context)
    try:
        publisher = publisher_node.create_publisher(String, TOPIC, 10)
        deadline = time.monotonic() + PATIENCE
        while not received():
            assert time.monotonic() < deadline, f"no message taken by the side context in {PATIENCE:.0f} s"
            publisher.publish(String(data="hello"))
            time.sleep(0.05)  # the publishing period, not a synchronisation: the loop waits on received()
    finally:
        publisher_node.destroy_node()
        context.try_shutdown()


def test_side_nodes_keep_their_own_names_when_the_process_is_renamed(monkeypatch) -> None:
    """``ros2 launch`` names a container by ``-r __node:=...``: its side nodes must keep their own names."""
    args = ["container", "--ros-args", "-r", "__node:=pid_container_0", "--remap", "__name:=x", "-r", "a:=b",
            "-p", "kp:=5.0"]
    assert runtime.without_node_name(args) == ["container", "--ros-args", "-r", "a:=b", "-p", "kp:=5.0"]
    monkeypatch.setattr(runtime, "_process_args", args)
    side = SideContext()
    try:
        node = Node("cp07_front_left", namespace="/maglev/control", context=side.context)
        assert node.get_fully_qualified_name() == "/maglev/control/cp07_front_left"
        assert node.declare_parameter("kp", 1.0).value == 5.0  # the rest of the arguments still apply
        node.destroy_node()
    finally:
        side.close()
