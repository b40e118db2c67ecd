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

from .comfort import ComfortReport, ComfortStream
from .gap_margin import GapAlarm, GapMargin
from .magnet_alarm import MagnetAlarm
from .sources import ControlPointInfo, Layout, SourceError
from .stream import StreamMonitor, StreamUpdate

KIND_NAMES = {ControlPoint.KIND_LEVITATION: "levitation", ControlPoint.KIND_GUIDANCE: "guidance"}
ACCELERATIONS, FORCES = "accelerations", "forces"  #: message kinds of :func:`feed`


def stamp_ns(header) -> int:
    """A header's stamp in ns (sim time: the monitor's clock)."""
    return header.stamp.sec * 1_000_000_000 + header.stamp.nanosec


def layout_of(message) -> Layout:
    """What the monitor needs of a ``VehicleLayout`` message."""
    points = tuple(ControlPointInfo(p.id, p.name, KIND_NAMES.get(p.kind, str(p.kind)), p.body, p.nominal_gap,
                                    p.current_min, p.current_max, p.voltage_limit)
                   for p in message.control_points)
    return Layout(message.vehicle, message.control_period, points)


def float_array(field) -> np.ndarray:
    """A float64[] field as NumPy: a view of rclpy's array.array (no copy), else a conversion."""
    return np.frombuffer(field, dtype=np.float64) if isinstance(field, array) else np.asarray(field, dtype=np.float64)


def samples_in(message) -> int:
    """How many control periods a vibration message carries (messages from before batching carry one)."""
    return max(1, int(getattr(message, "sample_count", 0) or 0))


def sample_stamps_ns(message, samples: int) -> list[int]:
    """Each sample's sim time: the header stamp is the first's, the rest follow at ``sample_period``."""
    first = stamp_ns(message.header)
    period_ns = float(getattr(message, "sample_period", 0.0) or 0.0) * 1e9
    return [first + int(round(k * period_ns)) for k in range(samples)]


def rows(field, samples: int) -> np.ndarray:
    """A batched float64[] field as ``[samples, elements]`` rows."""
    values = float_array(field)
    if values.size % samples:
        raise SourceError(f"a batch of {samples} samples carries {values.size} values, not a multiple of it")
    return values.reshape(samples, -1)


def feed_gaps(margin: GapMargin, message) -> list[GapAlarm]:
    """Hand the gaps of one (batched) ``MagnetForces`` message to the gap margin, sample by sample.

    Force messages from before the gaps were added carry none: nothing is fed
    (``margin.last_step`` stays -1 when no message had any).
    """
    if not len(getattr(message, "gap", ())):
        return []
    samples = samples_in(message)
    return margin.push(message.step, sample_stamps_ns(message, samples), rows(message.gap, samples))


def feed_magnets(alarm: MagnetAlarm, message) -> list[GapAlarm]:
    """Hand the gaps, currents and forces of one (batched) ``MagnetForces`` message to the magnet alarm.

    Messages from before the currents were added carry none: nothing is fed.
    """
    if not len(getattr(message, "current", ())) or not len(getattr(message, "gap", ())):
        return []
    samples = samples_in(message)
    voltage = getattr(message, "voltage", ())
    return alarm.push(message.step, sample_stamps_ns(message, samples), rows(message.gap, samples),
                      rows(message.current, samples), rows(message.force, samples),
                      rows(voltage, samples) if len(voltage) else None)


def feed(stream: StreamMonitor, kind: str, message) -> list[StreamUpdate]:
    """Hand one ``BodyAccelerations`` (kind ``accelerations``) or ``MagnetForces`` message to ``stream``.

    A batched message is fed sample by sample, each with its own step and stamp (its channels read at once).
    Raises :class:`~maglev_monitor.sources.SourceError` when the message does not fit the configuration.
    """
    samples = samples_in(message)
    stamps = sample_stamps_ns(message, samples)
    if kind == ACCELERATIONS:
        return stream.acceleration_rows(message.step, stamps, message.body_names, message.body_kinds,
                                        rows(message.vertical, samples), rows(message.lateral, samples))
    if kind == FORCES:
        extra = [rows(field, samples) if len(field) else None
                 for field in (getattr(message, "gap", ()), getattr(message, "current", ()),
                               getattr(message, "voltage", ()))]
        return stream.force_rows(message.step, stamps, message.control_point_ids, rows(message.force, samples),
                                 *extra)
    raise ValueError(f"unknown message kind {kind!r}")


def feed_comfort(stream: ComfortStream, message) -> list[ComfortReport]:
    """Hand one ``BodyAccelerations`` message to the carbody comfort ``stream``; returns its reports."""
    samples = samples_in(message)
    return stream.push(message.step, sample_stamps_ns(message, samples), message.body_names, message.body_kinds,
                       rows(message.vertical, samples), rows(message.lateral, samples))
