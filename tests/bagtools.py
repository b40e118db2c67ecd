"""Helpers of the bag system tests: what ``ros2 bag info`` lists, what a recording bag holds so far."""

from __future__ import annotations

import re
from collections import Counter
from pathlib import Path

from maglev_bag.mcapfile import ScanResult, scan


def info_counts(info_output: str) -> dict[str, int]:
    """``{topic: message count}`` from ``ros2 bag info`` output."""
    return {m.group(1): int(m.group(2)) for m in re.finditer(r"Topic: (\S+) \| Type: \S+ \| Count: (\d+)", info_output)}


def recoverable_counts(path: Path) -> Counter[str]:
    """Messages per topic that a reader gets from ``path`` as it is on disk now (open or cut short)."""
    return Counter(channel.topic for channel, _message in scan(path, ScanResult(path), recover=True))


def recoverable(path: Path, topic: str) -> int:
    """Messages of ``topic`` readable from ``path`` as it is on disk now."""
    return recoverable_counts(path)[topic]
