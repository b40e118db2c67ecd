"""The ``pid_controller`` node (skeleton: starts, logs, stops cleanly)."""

from __future__ import annotations

from collections.abc import Sequence

from rclpy.node import Node

from maglev_common.runtime import run_nodes


class PidControllerNode(Node):
    """Placeholder until the node's behaviour lands."""

    def __init__(self) -> None:
        super().__init__("pid_controller")
        self.get_logger().info("pid_controller ready")


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of ``ros2 run maglev_control pid_controller``."""
    return run_nodes(lambda _args: [PidControllerNode()], argv)
