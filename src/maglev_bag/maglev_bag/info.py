"""The summary ``ros2 bag info`` prints, in rosbag2's layout."""

from __future__ import annotations

import time
from pathlib import Path

from maglev_bag.reader import BagReader

_LABEL_WIDTH = len("Topic information: ")


def format_size(size: int) -> str:
    """rosbag2's file size: B without decimals, then KiB/MiB/GiB/TiB with one."""
    value, units = float(size), ["B", "KiB", "MiB", "GiB", "TiB"]
    index = 0
    while value >= 1024 and index < len(units) - 1:
        value /= 1024
        index += 1
    return f"{value:.{0 if index == 0 else 1}f} {units[index]}"


def format_time(nanoseconds: int) -> str:
    """``Jun 25 2024 10:39:10.123 (1719304750.123)`` in local time."""
    seconds, rest = divmod(nanoseconds, 10**9)
    stamp = time.strftime("%b %e %Y %H:%M:%S", time.localtime(seconds))
    return f"{stamp}.{rest // 10**6:03d} ({seconds}.{rest // 10**6:03d})"


def _row(label: str, lines: list[str]) -> str:
    head = f"{label}: ".ljust(_LABEL_WIDTH)
    first = lines[0] if lines else ""
    rest = [" " * _LABEL_WIDTH + line for line in lines[1:]]
    return "\n".join([f"{head}{first}", *rest])


def summary(path: Path | str) -> str:
    """The info table of a bag directory; raises BagError for a bad bag."""
    reader = BagReader(path)
    data = reader.metadata
    topics = [f"Topic: {t.name} | Type: {t.type} | Count: {t.message_count} | "
              f"Serialization Format: {t.serialization_format}" for t in data.topics]
    rows = [
        _row("Files", [f.path for f in data.files]),
        _row("Bag size", [format_size(reader.size())]),
        _row("Storage id", [data.storage_identifier]),
        _row("ROS Distro", [data.ros_distro]),
        _row("Duration", [f"{data.duration_ns / 1e9:.3f}s"]),
        _row("Start", [format_time(data.starting_time_ns)]),
        _row("End", [format_time(data.starting_time_ns + data.duration_ns)]),
        _row("Messages", [str(data.message_count)]),
        _row("Topic information", topics),
        _row("Service", ["0"]),
        _row("Service information", []),
    ]
    return "\n" + "\n".join(rows)
