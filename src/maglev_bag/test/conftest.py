"""Fixtures of the pure bag-library tests: the source tree on sys.path, types, serialization.

Messages are serialized with the rosbags typestore (byte-identical CDR to
rclpy), so these tests need no ROS context.
"""

from __future__ import annotations

import sys
from pathlib import Path

import pytest

PACKAGE_ROOT = Path(__file__).resolve().parent.parent
REPO = PACKAGE_ROOT.parent.parent
sys.path.insert(0, str(PACKAGE_ROOT))

from rosbags.typesys import Stores, get_types_from_msg, get_typestore  # noqa: E402

from maglev_bag import msgdef  # noqa: E402

MAGLEV_MSG_DIR = REPO / "src" / "maglev_msgs" / "msg"


def find_msg(package: str, name: str) -> str:
    """maglev_msgs from the source tree, everything else from the venv's ament prefix."""
    if package == "maglev_msgs":
        return (MAGLEV_MSG_DIR / f"{name}.msg").read_text(encoding="utf-8")
    return msgdef.ament_finder([sys.prefix])(package, name)


@pytest.fixture(scope="session")
def typestore():
    store = get_typestore(Stores.ROS2_KILTED)
    types = {}
    for path in sorted(MAGLEV_MSG_DIR.glob("*.msg")):
        types.update(get_types_from_msg(path.read_text(encoding="utf-8"), f"maglev_msgs/msg/{path.stem}"))
    store.register(types)
    return store


@pytest.fixture(scope="session")
def definition():
    return lambda type_name: msgdef.full_definition(type_name, find_msg)
