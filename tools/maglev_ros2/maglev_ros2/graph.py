"""A short-lived ROS node that looks at the graph, as ros2cli's direct node does."""

from __future__ import annotations

import importlib
import os
import time
from collections.abc import Iterator
from contextlib import contextmanager
from typing import Any

import rclpy
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy

DEFAULT_SPIN_TIME = 0.5  # s spent discovering before the graph is read at all
SETTLE_TIME = 0.5  # s the graph must stay unchanged to count as discovered
MAX_EXTRA_TIME = 3.0  # s beyond the spin time to wait for the graph to settle
NODE_TIMEOUT = 10.0  # s a verb naming a node waits for it to be discovered (a loaded machine is slow)


@contextmanager
def graph_node(spin_time: float = DEFAULT_SPIN_TIME, name: str | None = None) -> Iterator[Node]:
    """An initialised rclpy context and a hidden node (or one called ``name``), torn down on exit."""
    rclpy.init()
    node = Node(name or f"_ros2cli_{os.getpid()}", enable_rosout=False, start_parameter_services=False)
    try:
        if spin_time > 0:
            _settle(node, spin_time)
        yield node
    finally:
        node.destroy_node()
        rclpy.try_shutdown()


def _graph_snapshot(node: Node) -> tuple:
    return (
        tuple(sorted((name, tuple(types)) for name, types in node.get_topic_names_and_types())),
        tuple(sorted(node.get_node_names_and_namespaces())),
        tuple(sorted(name for name, _types in node.get_service_names_and_types())),
    )


def _settle(node: Node, spin_time: float) -> None:
    """Spin until discovery has run ``spin_time`` and the graph stopped changing.

    Without a daemon that has been listening all along, a fresh participant
    learns the graph piece by piece; reading it too early misses endpoints.
    """
    start = time.monotonic()
    snapshot, stable_since = None, start
    while time.monotonic() - start < spin_time + MAX_EXTRA_TIME:
        rclpy.spin_once(node, timeout_sec=0.05)
        now, current = time.monotonic(), _graph_snapshot(node)
        if current != snapshot:
            snapshot, stable_since = current, now
        elif now - start >= spin_time and now - stable_since >= SETTLE_TIME:
            return


def is_own(node: Node, node_name: str) -> bool:
    return node_name == node.get_name()


def node_names(node: Node) -> list[str]:
    """Fully qualified names of the other nodes on the graph."""
    return sorted({f"{ns.rstrip('/')}/{n}" for n, ns in node.get_node_names_and_namespaces() if not is_own(node, n)})


def wait_for_node(node: Node, name: str, timeout: float = NODE_TIMEOUT) -> bool:
    """Whether node ``name`` is (or, within ``timeout`` s, comes) on the graph: a fresh participant may
    not have discovered it when the graph first looks settled."""
    deadline = time.monotonic() + timeout
    while name not in node_names(node):
        if time.monotonic() >= deadline:
            return False
        rclpy.spin_once(node, timeout_sec=0.1)
    return True


def message_class(type_name: str) -> type:
    """``pkg/msg/Type`` (or ``pkg/Type``) to its Python class."""
    parts = type_name.split("/")
    if len(parts) == 2:
        parts = [parts[0], "msg", parts[1]]
    if len(parts) != 3:
        raise ValueError(f"The passed message type '{type_name}' is invalid")
    try:
        return getattr(importlib.import_module(f"{parts[0]}.{parts[1]}"), parts[2])
    except (ImportError, AttributeError):
        raise ValueError(f"The message type '{type_name}' is invalid") from None


def topic_types(node: Node) -> dict[str, list[str]]:
    return dict(node.get_topic_names_and_types())


def wait_for_topic(node: Node, topic: str, timeout: float) -> list[str]:
    """The types of ``topic`` once it is on the graph, or [] after ``timeout`` s."""
    deadline = time.monotonic() + timeout
    while True:
        types = topic_types(node).get(topic, [])
        if types or time.monotonic() >= deadline:
            return types
        rclpy.spin_once(node, timeout_sec=0.1)


def compatible_qos(node: Node, topic: str, depth: int = 10) -> QoSProfile:
    """A subscription QoS that matches every publisher (ros2cli's rule).

    Reliable only if all publishers are; transient-local only if all are, so
    a latched topic delivers its last message to the late subscriber.
    """
    publishers = [info for info in node.get_publishers_info_by_topic(topic) if not is_own(node, info.node_name)]
    qos = QoSProfile(depth=depth)
    if publishers and all(p.qos_profile.reliability == ReliabilityPolicy.RELIABLE for p in publishers):
        qos.reliability = ReliabilityPolicy.RELIABLE
    elif publishers:
        qos.reliability = ReliabilityPolicy.BEST_EFFORT
    if publishers and all(p.qos_profile.durability == DurabilityPolicy.TRANSIENT_LOCAL for p in publishers):
        qos.durability = DurabilityPolicy.TRANSIENT_LOCAL
    return qos


def to_plain(value: Any) -> Any:
    """A message as nested dicts/lists of plain values, for YAML printing."""
    if hasattr(value, "get_fields_and_field_types"):
        return {name: to_plain(getattr(value, name)) for name in value.get_fields_and_field_types()}
    if isinstance(value, (list, tuple)) or type(value).__name__ in ("ndarray", "array"):
        return [to_plain(item) for item in value]
    if hasattr(value, "item"):
        return value.item()
    if isinstance(value, bytes) and len(value) == 1:
        return value[0]  # a ROS byte/uint8 field: print the number, not YAML binary
    return value


def print_names_and_types(entries: list[tuple[str, list[str]]], count_only: bool, show_types: bool) -> int:
    """ros2cli's listing of topics or services: a count, or one name per line (with ``[types]``)."""
    if count_only:
        print(len(entries))
        return 0
    for name, types in entries:
        print(f"{name} [{', '.join(types)}]" if show_types else name)
    return 0


def visible(entries: list[tuple[str, list[str]]], include_hidden: bool) -> list[tuple[str, list[str]]]:
    """ros2cli hides names with a part that starts with ``_`` (such as this command's own node's services)."""
    return sorted((n, t) for n, t in entries
                  if include_hidden or not any(part.startswith("_") for part in n.split("/")))
