"""``publish_burst``: a test tool publishing exactly ``count`` String messages, then exiting.

System tests and benchmarks need a publisher whose message count is known:
it waits until ``subscribers`` subscriptions have matched (the recorder
found the topic), publishes ``count`` messages ``burst <i>`` at ``rate``
(0: as fast as possible), waits until all are acknowledged and exits 0.
"""

from __future__ import annotations

import time
from collections.abc import Sequence

from rclpy.duration import Duration
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
from std_msgs.msg import String

from maglev_bag.ros_params import declare
from maglev_common.runtime import request_stop, run_nodes
from maglev_common.timers import create_timer

ACK_TIMEOUT = Duration(seconds=10)


class PublishBurst(Node):
    """Publishes a fixed number of messages once enough subscribers matched."""

    def __init__(self) -> None:
        super().__init__("publish_burst")
        topic = str(declare(self, "topic", "/burst", bool, "must be a topic name"))
        self._count = int(declare(self, "count", 100, lambda v: v >= 0, "must be >= 0"))
        rate = float(declare(self, "rate", 0.0, lambda v: v >= 0, "must be >= 0 Hz (0: as fast as possible)"))
        self._subscribers = int(declare(self, "subscribers", 1, lambda v: v >= 0, "must be >= 0"))
        self._payload = "x" * int(declare(self, "payload", 0, lambda v: v >= 0, "must be >= 0 bytes"))
        latched = bool(declare(self, "latched", False))
        self._publisher = self.create_publisher(String, topic, QoSProfile(
            history=HistoryPolicy.KEEP_ALL, depth=1, reliability=ReliabilityPolicy.RELIABLE,
            durability=DurabilityPolicy.TRANSIENT_LOCAL if latched else DurabilityPolicy.VOLATILE))
        self._sent = 0
        self._started = 0.0
        self._batch = 1 if rate else 200
        create_timer(self, 1.0 / rate if rate else 0.001, self._tick)
        self.get_logger().info(f"waiting for {self._subscribers} subscriber(s) on {topic}")

    def _tick(self) -> None:
        if self._sent == 0 and self._publisher.get_subscription_count() < self._subscribers:
            return
        if self._sent == 0:
            self._started = time.monotonic()
        for _ in range(min(self._batch, self._count - self._sent)):
            self._publisher.publish(String(data=f"burst {self._sent}{self._payload}"))
            self._sent += 1
        if self._sent >= self._count:
            acked = self._publisher.wait_for_all_acked(ACK_TIMEOUT)
            elapsed = time.monotonic() - self._started
            self.get_logger().info(f"published {self._sent} messages in {elapsed:.3f} s"
                                   f"{'' if acked else ' (not all acknowledged)'}")
            request_stop(0 if acked else 1, "burst published")


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of ``ros2 run maglev_bag publish_burst``."""
    return run_nodes(lambda _args: [PublishBurst()], argv)
