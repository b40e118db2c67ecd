"""Full message definitions in rosbag2's ``ros2msg`` schema encoding.

rosbag2 embeds, for every recorded type, the type's .msg text followed by
the .msg text of every type it uses (recursively), each introduced by an
80-character ``=`` line and ``MSG: pkg/Type``. Readers such as Foxglove and
mcap_ros2 decode messages from that text alone, so it must be complete.
The .msg files are found the way rosbag2 finds them: under
``<prefix>/share/<pkg>/msg/`` of every prefix on ``AMENT_PREFIX_PATH``.
"""

from __future__ import annotations

import os
import re
from collections.abc import Callable, Sequence
from pathlib import Path

from maglev_bag.errors import BagError

ENCODING = "ros2msg"
SEPARATOR = "=" * 80

PRIMITIVES = frozenset({
    "bool", "byte", "char", "float32", "float64", "int8", "uint8", "int16", "uint16",
    "int32", "uint32", "int64", "uint64", "string", "wstring",
})

MsgFinder = Callable[[str, str], str]  # (package, type) -> .msg text


def split_type(type_name: str) -> tuple[str, str]:
    """``pkg/msg/Type`` or ``pkg/Type`` -> ``(pkg, Type)``."""
    parts = type_name.split("/")
    if len(parts) == 3 and parts[1] == "msg":
        return parts[0], parts[2]
    if len(parts) == 2:
        return parts[0], parts[1]
    raise BagError(f"'{type_name}' is not a message type name (expected pkg/msg/Type)")


def ament_finder(prefixes: Sequence[str] | None = None) -> MsgFinder:
    """A finder reading ``share/<pkg>/msg/<Type>.msg`` under the ament prefixes."""
    roots = list(prefixes) if prefixes is not None else \
        [p for p in os.environ.get("AMENT_PREFIX_PATH", "").split(os.pathsep) if p]

    def find(package: str, name: str) -> str:
        for root in roots:
            path = Path(root) / "share" / package / "msg" / f"{name}.msg"
            if path.is_file():
                return path.read_text(encoding="utf-8")
        raise BagError(f"no definition of {package}/msg/{name}: {package}/msg/{name}.msg is not "
                       f"under share/ of any AMENT_PREFIX_PATH entry")
    return find


_FIELD = re.compile(r"^\s*([A-Za-z_][\w/]*)")


def dependencies(text: str, package: str) -> list[tuple[str, str]]:
    """The (package, Type) of every non-primitive field type, in order of use."""
    found: list[tuple[str, str]] = []
    for line in text.splitlines():
        code = line.split("#", 1)[0].strip()
        if not code:
            continue
        tokens = code.split()
        if len(tokens) < 2 or "=" in tokens[1]:
            continue  # a constant: primitive by definition
        match = _FIELD.match(tokens[0])
        base = match.group(1) if match else tokens[0]
        if base in PRIMITIVES:
            continue
        if base == "Header":
            dep = ("std_msgs", "Header")
        elif "/" in base:
            dep = split_type(base)
        else:
            dep = (package, base)
        if dep not in found:
            found.append(dep)
    return found


def full_definition(type_name: str, find: MsgFinder | None = None) -> str:
    """The type's .msg text and all its dependencies, as rosbag2 writes the schema."""
    find = find or ament_finder()
    package, name = split_type(type_name)
    root = find(package, name)
    parts, seen = [root], {(package, name)}
    pending = dependencies(root, package)
    while pending:
        dep = pending.pop(0)
        if dep in seen:
            continue
        seen.add(dep)
        text = find(*dep)
        parts.append(f"{SEPARATOR}\nMSG: {dep[0]}/{dep[1]}\n{text}")
        pending.extend(d for d in dependencies(text, dep[0]) if d not in seen)
    return "\n".join(parts)
