"""ROS-side helpers shared by the bag nodes: parameters, message classes, QoS conversion."""

from __future__ import annotations

import importlib
from collections.abc import Callable

from rclpy.duration import Duration
from rclpy.node import Node
from rclpy.parameter import Parameter
from rclpy.qos import DurabilityPolicy, HistoryPolicy, LivelinessPolicy, QoSProfile, ReliabilityPolicy

from maglev_bag import qos
from maglev_bag.msgdef import split_type
from maglev_common.runtime import StartupError


def declare(node: Node, name: str, default: object, check: Callable[[object], bool] | None = None,
            rule: str = "") -> object:
    """Declare a parameter and return its value; StartupError naming it if ``check`` fails."""
    value = node.declare_parameter(name, default).value
    if check is not None and not check(value):
        raise StartupError(f"parameter '{name}' {rule}, got {value!r}")
    return value


def declare_string_list(node: Node, name: str) -> list[str]:
    """A string-array parameter that may be left unset (an empty list has no type on the command line)."""
    value = node.declare_parameter(name, Parameter.Type.STRING_ARRAY).value
    return [str(item) for item in value or []]


def message_class(type_name: str) -> type:
    """The Python class of ``pkg/msg/Type`` (raw pub/sub still needs it for the type support)."""
    package, name = split_type(type_name)
    try:
        return getattr(importlib.import_module(f"{package}.msg"), name)
    except (ImportError, AttributeError):
        raise LookupError(f"message type '{type_name}' is not installed") from None


def _ns(duration: Duration) -> int:
    return int(duration.nanoseconds)


def profile_dict(profile: QoSProfile) -> qos.QosDict:
    """An rclpy profile (e.g. a publisher's, from the graph) as rosbag2 stores it."""
    return qos.profile(
        reliability=profile.reliability.name.lower(), durability=profile.durability.name.lower(),
        history=profile.history.name.lower(), depth=profile.depth, liveliness=profile.liveliness.name.lower(),
        deadline_ns=_ns(profile.deadline), lifespan_ns=_ns(profile.lifespan),
        liveliness_lease_duration_ns=_ns(profile.liveliness_lease_duration),
        avoid_ros_namespace_conventions=profile.avoid_ros_namespace_conventions,
    )


def matching_qos(offered: list[qos.QosDict], depth: int, keep_all: bool = False) -> QoSProfile:
    """A profile compatible with every offer, keeping latching when all offers latch.

    rosbag2's rule, used both to subscribe (recorder) and to publish again
    (player): reliable only if all offers are, transient-local only if all are.
    ``keep_all`` makes a reliable reader push back on fast writers instead
    of overwriting samples it has not taken yet (the recorder must not lose any).
    """
    reliable = qos.all_have(offered, "reliability", "reliable") or not offered
    latched = qos.all_have(offered, "durability", "transient_local")
    return QoSProfile(
        history=HistoryPolicy.KEEP_ALL if keep_all else HistoryPolicy.KEEP_LAST, depth=depth,
        reliability=ReliabilityPolicy.RELIABLE if reliable else ReliabilityPolicy.BEST_EFFORT,
        durability=DurabilityPolicy.TRANSIENT_LOCAL if latched else DurabilityPolicy.VOLATILE,
        liveliness=LivelinessPolicy.AUTOMATIC,
    )
