"""Offered QoS profiles as rosbag2 stores them, without rclpy.

A profile is a plain dict with rosbag2's (metadata version 9) keys and
lower-case policy names, so the library can write, read and compare them
without a ROS context; the nodes convert to and from ``rclpy`` profiles.
"""

from __future__ import annotations

from typing import Any

import yaml

QosDict = dict[str, Any]

# rmw's "infinite" duration (2**63 - 1 ns) as rosbag2 writes it.
INFINITE_SEC, INFINITE_NSEC = divmod(2**63 - 1, 10**9)


def duration_dict(nanoseconds: int) -> dict[str, int]:
    """A duration as rosbag2's ``{sec, nsec}``."""
    sec, nsec = divmod(min(int(nanoseconds), 2**63 - 1), 10**9)
    return {"sec": sec, "nsec": nsec}


def profile(
    reliability: str = "reliable",
    durability: str = "volatile",
    history: str = "keep_last",
    depth: int = 10,
    liveliness: str = "automatic",
    deadline_ns: int = 2**63 - 1,
    lifespan_ns: int = 2**63 - 1,
    liveliness_lease_duration_ns: int = 2**63 - 1,
    avoid_ros_namespace_conventions: bool = False,
) -> QosDict:
    """One profile in rosbag2's key order."""
    return {
        "history": history,
        "depth": int(depth),
        "reliability": reliability,
        "durability": durability,
        "deadline": duration_dict(deadline_ns),
        "lifespan": duration_dict(lifespan_ns),
        "liveliness": liveliness,
        "liveliness_lease_duration": duration_dict(liveliness_lease_duration_ns),
        "avoid_ros_namespace_conventions": bool(avoid_ros_namespace_conventions),
    }


LATCHED = profile(durability="transient_local", depth=1)


def to_yaml_string(profiles: list[QosDict]) -> str:
    """The YAML text rosbag2 puts in an MCAP channel's ``offered_qos_profiles``."""
    if not profiles:
        return ""
    return yaml.safe_dump(profiles, sort_keys=False, default_flow_style=False).strip()


def from_yaml(value: str | list | None) -> list[QosDict]:
    """Profiles from metadata (a list in v9, a YAML string before) or channel metadata.

    Older bags wrote policies as integers; they are kept as written because
    only :func:`all_have` reads them and it accepts both spellings.
    """
    if not value:
        return []
    loaded = yaml.safe_load(value) if isinstance(value, str) else value
    if not isinstance(loaded, list) or not all(isinstance(item, dict) for item in loaded):
        raise ValueError("offered_qos_profiles is not a list of QoS profiles")
    return loaded


_POLICY_NUMBERS = {
    "reliability": {1: "reliable", 2: "best_effort"},
    "durability": {1: "transient_local", 2: "volatile"},
}


def policy(entry: QosDict, key: str) -> str:
    """A policy of one profile by name, whether stored as a name or as rmw's integer."""
    value = entry.get(key)
    if isinstance(value, int):
        return _POLICY_NUMBERS.get(key, {}).get(value, "unknown")
    return str(value or "unknown").lower()


def all_have(profiles: list[QosDict], key: str, value: str) -> bool:
    """Whether every offered profile has ``key == value`` (False for none)."""
    return bool(profiles) and all(policy(entry, key) == value for entry in profiles)
