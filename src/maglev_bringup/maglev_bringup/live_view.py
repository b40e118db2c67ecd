"""What the Foxglove bridge relays, and how, without rclpy.

The bridge forwards each ROS message as the CDR bytes it arrived in, so a
viewer (Foxglove, Lichtblick) decodes it from the channel's schema alone:
the ``ros2msg`` text of the type with every nested type appended, exactly as
rosbag2 stores it in a bag (:func:`maglev_bag.msgdef.full_definition`).
"""

from __future__ import annotations

import struct
from dataclasses import dataclass

from maglev_bag import msgdef
from maglev_bag.errors import BagError
from maglev_common import topics

MESSAGE_ENCODING = "cdr"
SCHEMA_ENCODING = msgdef.ENCODING  # "ros2msg"

# Everything an operator watches live; /clock and the lockstep voltages are left out (high rate, no insight).
DEFAULT_TOPICS = (
    topics.SENSORS, topics.BODY_ACCELERATIONS, topics.MAGNET_FORCES, topics.LAYOUT, topics.EVENTS,
    topics.DN, topics.CDN_STATUS, topics.CDN_ALARM, topics.COMFORT, topics.DIAGNOSTICS,
)

LOG_TIMES = ("receive", "header")

# A CDR message starts with a 4-byte encapsulation header; a leading std_msgs/Header's stamp
# (int32 sec, uint32 nanosec) follows at once, aligned. Byte 1 says the byte order (1 = little endian).
_ENCAPSULATION = 4


class LiveViewError(ValueError):
    """A topic that cannot be relayed; the text says which and why."""


@dataclass(frozen=True)
class ChannelSpec:
    """One Foxglove channel: the ROS topic, its schema name (``pkg/msg/Type``) and full ``ros2msg`` text."""

    topic: str
    schema_name: str
    schema_text: str
    stamped: bool  # the type's first field is a std_msgs/Header, so header log times are available

    @property
    def schema_data(self) -> bytes:
        return self.schema_text.encode("utf-8")


def schema_name(type_name: str) -> str:
    """``pkg/msg/Type`` whatever form the graph gives (``pkg/Type`` too): the name ros2 bridges advertise."""
    try:
        package, name = msgdef.split_type(type_name)
    except BagError as error:
        raise LiveViewError(str(error)) from None
    return f"{package}/msg/{name}"


def starts_with_header(msg_text: str) -> bool:
    """Whether the first field (constants and comments skipped) is a ``std_msgs/Header``."""
    for line in msg_text.splitlines():
        tokens = line.split("#", 1)[0].split()
        if len(tokens) < 2 or "=" in tokens[1] or "=" in tokens[0]:
            continue  # blank, comment or constant
        return tokens[0] in ("std_msgs/Header", "Header", "std_msgs/msg/Header")
    return False


def channel_spec(topic: str, type_name: str, find: msgdef.MsgFinder | None = None) -> ChannelSpec:
    """The channel of ``topic``; LiveViewError when a .msg file of the type (or a nested one) is missing."""
    name = schema_name(type_name)
    try:
        text = msgdef.full_definition(name, find)
    except BagError as error:
        raise LiveViewError(f"cannot relay '{topic}': {error}") from None
    return ChannelSpec(topic, name, text, starts_with_header(text))


def header_stamp_ns(cdr: bytes) -> int:
    """The stamp of the leading std_msgs/Header of a serialized message, in ns."""
    if len(cdr) < _ENCAPSULATION + 8:
        raise LiveViewError(f"a CDR message of {len(cdr)} bytes holds no header stamp")
    order = "<" if cdr[1] & 1 else ">"
    sec, nanosec = struct.unpack_from(f"{order}iI", cdr, _ENCAPSULATION)
    return sec * 1_000_000_000 + nanosec


def log_time_ns(mode: str, spec: ChannelSpec, cdr: bytes, received_ns: int) -> int:
    """The message's log time: receive time, or its header stamp (``mode == 'header'``) when it has one."""
    if mode == "header" and spec.stamped:
        return header_stamp_ns(cdr)
    return received_ns


def normalise_topics(names: list[str]) -> tuple[str, ...]:
    """The topics to relay: the given names made absolute, or :data:`DEFAULT_TOPICS` when none is given."""
    if not names:
        return DEFAULT_TOPICS
    return tuple(dict.fromkeys(name if name.startswith("/") else f"/{name}" for name in names))
