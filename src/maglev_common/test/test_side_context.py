"""A side context: its nodes get the process's ROS arguments and are served on its own thread."""

from __future__ import annotations

import os

import rclpy
from rcl_interfaces.srv import GetParameters
from rclpy.executors import SingleThreadedExecutor
from rclpy.node import Node

from maglev_common import runtime
from maglev_common.runtime import SideContext

#: s to wait for discovery and an answer, at this run's measured pace (see the repository's conftest)
PATIENCE = 60.0 * float(os.environ.get("MAGLEV_TEST_PACE", "1"))


def test_side_nodes_take_the_process_arguments_and_answer_from_their_own_thread(monkeypatch) -> None:
    monkeypatch.setattr(runtime, "_process_args", ["container", "--ros-args", "-p", "kp:=5.0"])
    side = SideContext()
    try:
        node = Node("side_context_test", context=side.context)
        assert node.declare_parameter("kp", 1.0).value == 5.0  # the process's -p applies here too
        side.add_node(node)
        side.start()
        # Only the side thread spins this node: the answer comes from it while this thread waits.
        assert parameter_through_service("/side_context_test", "kp") == 5.0
    finally:
        side.close()
    assert not side.context.ok() and side.nodes == [node]


def parameter_through_service(node_name: str, name: str) -> float:
    """A node's double parameter, read through its get_parameters service from a context of the test's own."""
    context = rclpy.Context()
    rclpy.init(context=context)
    client_node = Node("side_context_test_client", context=context)
    executor = SingleThreadedExecutor(context=context)
    try:
        executor.add_node(client_node)
        client = client_node.create_client(GetParameters, f"{node_name}/get_parameters")
        assert client.wait_for_service(timeout_sec=PATIENCE), f"no {node_name}/get_parameters service"
        future = client.call_async(GetParameters.Request(names=[name]))
        executor.spin_until_future_complete(future, timeout_sec=PATIENCE)
        assert future.done(), f"no answer from {node_name} in {PATIENCE:.0f} s"
        return future.result().values[0].double_value
    finally:
        executor.shutdown()
        client_node.destroy_node()
        context.try_shutdown()
