"""``heartbeat``: publishes a parameterised text at a parameterised rate.

A liveness probe for a ROS graph: proves that a node started, that its
parameters (from the command line, a params file or a launch file) took
effect, and that its output crosses the network.
"""

from __future__ import annotations

from collections.abc import Sequence

from rclpy.node import Node
from std_msgs.msg import String

from maglev_common.qos import MONITORING
from maglev_common.runtime import StartupError, run_nodes


class Heartbeat(Node):
    """Publishes ``~/heartbeat`` (std_msgs/String) with the ``message`` parameter."""

    def __init__(self) -> None:
        super().__init__("heartbeat")
        self.declare_parameter("message", "alive")
        self.declare_parameter("rate", 10.0)
        rate = float(self.get_parameter("rate").value)
        if not rate > 0.0:
            raise StartupError(f"parameter 'rate' must be > 0 Hz, got {rate}")
        self._publisher = self.create_publisher(String, "~/heartbeat", MONITORING)
        self.create_timer(1.0 / rate, self._beat)
        self.get_logger().info(f"publishing '{self._message()}' at {rate:g} Hz")

    def _message(self) -> str:
        return str(self.get_parameter("message").value)

    def _beat(self) -> None:
        self._publisher.publish(String(data=self._message()))


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of ``ros2 run maglev_common heartbeat``."""
    return run_nodes(lambda _args: [Heartbeat()], argv)
