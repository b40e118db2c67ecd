"""The ``simulator`` node (skeleton: starts, logs, stops cleanly)."""

from __future__ import annotations

from collections.abc import Sequence

from rclpy.node import Node

from maglev_common.runtime import run_nodes


class SimulatorNode(Node):
    """Placeholder until the node's behaviour lands."""

    def __init__(self) -> None:
        super().__init__("simulator")
        self.get_logger().info("simulator ready")


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of ``ros2 run maglev_sim simulator``."""
    return run_nodes(lambda _args: [SimulatorNode()], argv)
