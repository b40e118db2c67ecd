"""The simulator's ROS messages as calls of the pure stream monitor.

One translation shared by the live ``monitor`` node and the offline
``analyze`` tool, so that a bag analysed offline is read exactly as the
node read the live messages (same fields, same stamps, same arrays).
Works on any object with the message's fields (rclpy messages as received
or as deserialized from a bag).
"""

from __future__ import annotations

from array import array

import numpy as np

from maglev_msgs.msg import ControlPoint

from .sources import ControlPointInfo, Layout
from .stream import StreamMonitor, StreamUpdate

KIND_NAMES = {ControlPoint.KIND_LEVITATION: "levitation", ControlPoint.KIND_GUIDANCE: "guidance"}
ACCELERATIONS, FORCES = "accelerations", "forces"  #: message kinds of :func:`feed`


def stamp_ns(header) -> int:
    """A header's stamp in ns (sim time: the monitor's clock)."""
    return header.stamp.sec * 1_000_000_000 + header.stamp.nanosec


def layout_of(message) -> Layout:
    """What the monitor needs of a ``VehicleLayout`` message."""
    points = tuple(ControlPointInfo(p.id, p.name, KIND_NAMES.get(p.kind, str(p.kind)), p.body)
                   for p in message.control_points)
    return Layout(message.vehicle, message.control_period, points)


def float_array(field) -> np.ndarray:
    """A float64[] field as NumPy: a view of rclpy's array.array (no copy), else a conversion."""
    return np.frombuffer(field, dtype=np.float64) if isinstance(field, array) else np.asarray(field, dtype=np.float64)


def feed(stream: StreamMonitor, kind: str, message) -> list[StreamUpdate]:
    """Hand one ``BodyAccelerations`` (kind ``accelerations``) or ``MagnetForces`` message to ``stream``.

    Raises :class:`~maglev_monitor.sources.SourceError` when the message does not fit the configuration.
    """
    if kind == ACCELERATIONS:
        return stream.accelerations(message.step, stamp_ns(message.header), message.body_names,
                                    message.body_kinds, float_array(message.vertical), float_array(message.lateral))
    if kind == FORCES:
        return stream.forces(message.step, stamp_ns(message.header), message.control_point_ids,
                             float_array(message.force))
    raise ValueError(f"unknown message kind {kind!r}")
