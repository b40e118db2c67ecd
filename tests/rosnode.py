"""A ROS node inside the test process: listens, calls services, publishes.

The executor spins in a background thread; tests read what arrived through
:class:`Inbox` objects and wait on conditions with timeouts.
"""

from __future__ import annotations

import threading
import time
from collections.abc import Callable
from typing import Any

import rclpy
from pace import Patience
from rclpy.executors import SingleThreadedExecutor
from rclpy.node import Node
from rclpy.qos import QoSProfile


class Inbox:
    """Messages of one subscription, in arrival order."""

    def __init__(self) -> None:
        self.messages: list[Any] = []
        self._lock = threading.Lock()

    def put(self, message: Any) -> None:
        with self._lock:
            self.messages.append(message)

    def snapshot(self) -> list[Any]:
        with self._lock:
            return list(self.messages)

    def wait_for(self, predicate: Callable[[Any], bool], timeout: float) -> Any:
        """The first message satisfying ``predicate``.

        Fails after ``scaled(timeout)`` s in which no new message arrived.
        """
        patience = Patience(timeout, lambda: len(self.messages))
        checked = 0
        while True:
            messages = self.snapshot()
            for message in messages[checked:]:
                if predicate(message):
                    return message
            checked = len(messages)
            if patience.expired():
                raise AssertionError(f"no matching message after {patience.describe()} ({checked} received)")
            time.sleep(0.02)


class RosTestNode:
    """One rclpy context and node for a test, spinning until closed."""

    def __init__(self, name: str = "system_test") -> None:
        self.context = rclpy.Context()
        rclpy.init(context=self.context)
        self.node = Node(name, context=self.context)
        self.subscriptions: dict[str, object] = {}
        # Single-threaded: rclpy's multi-threaded executor here can stop serving a subscription whose
        # reader history filled up (seen: 5400 of 8000 replayed messages taken, then none).
        self.executor = SingleThreadedExecutor(context=self.context)
        self.executor.add_node(self.node)
        self._thread = threading.Thread(target=self._spin, daemon=True)
        self._thread.start()

    def _spin(self) -> None:
        try:
            self.executor.spin()
        except Exception as error:  # noqa: BLE001 - report, the test will fail on missing data
            if self.context.ok():
                print(f"test node executor stopped: {error!r}")

    def listen(self, message_type: type, topic: str, qos: QoSProfile) -> Inbox:
        inbox = Inbox()
        self.subscriptions[topic] = self.node.create_subscription(message_type, topic, inbox.put, qos)
        return inbox

    def matched_publishers(self, topic: str) -> int:
        """Publishers this node's reader of ``topic`` is connected to (not merely discovered)."""
        subscription = self.subscriptions.get(topic)
        return subscription.get_publisher_count() if subscription is not None else self.node.count_publishers(topic)

    def close(self) -> None:
        self.executor.shutdown(timeout_sec=2.0)
        self.node.destroy_node()
        rclpy.try_shutdown(context=self.context)
        self._thread.join(timeout=5.0)
