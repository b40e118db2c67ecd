"""Map configured channels onto the simulator's messages (or its recorded series).

A channel's ``source`` names a body, a control point or a kind; the vehicle
layout (control point ids, names, kinds, bodies) and the body list of the
acceleration messages turn that into column indices once, so every sample
afterwards is a plain indexed read.  Names are checked when they are bound,
and an unknown one raises :class:`SourceError` naming the channel -- a typo
in the configuration must stop the monitor, not silently monitor nothing.

The same binding serves the live node (one message row at a time) and the
offline sweep (whole ``[steps, elements]`` arrays), so both read exactly the
same signal for a channel.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from .config import ChannelConfig, MonitorConfig
from .critical import FloatArray

ACCELERATIONS = "body_accelerations"
FORCES = "magnet_forces"
CONTROL_POINT_KINDS = ("levitation", "guidance")


class SourceError(ValueError):
    """A channel's source does not exist in the vehicle's layout or messages."""


@dataclass(frozen=True)
class ControlPointInfo:
    """What the monitor needs of one control point of the layout."""

    id: int
    name: str
    kind: str  #: 'levitation' | 'guidance'
    body: str
    nominal_gap: float = math.nan  #: m (the gap-margin alarm's reference)
    current_min: float = -math.inf  #: A, the converter's current range (the magnet part's saturation)
    current_max: float = math.inf
    voltage_limit: float = math.inf  #: V, symmetric


@dataclass(frozen=True)
class Layout:
    """The vehicle layout as the monitor sees it (from the latched layout message)."""

    vehicle: str
    control_period: float  #: s
    control_points: tuple[ControlPointInfo, ...]


@dataclass(frozen=True)
class Binding:
    """Columns of one channel in its topic's arrays, and how they are reduced."""

    channel: str
    columns: tuple[int, ...]
    reduce: str
    axis: str = ""  #: accelerations: 'vertical' | 'lateral'

    def read(self, values: FloatArray) -> FloatArray:
        """The channel's sample(s) from a row or a ``[steps, elements]`` array."""
        picked = values[..., list(self.columns)]
        if len(self.columns) == 1:
            return picked[..., 0]
        return picked.sum(axis=-1) if self.reduce == "sum" else picked.mean(axis=-1)


def _fail(channel: ChannelConfig, message: str) -> SourceError:
    return SourceError(f"channel '{channel.name}' ({channel.source.describe()}): {message}")


def _columns(channel: ChannelConfig, keys: Sequence[str], known: str) -> tuple[int, ...]:
    columns = tuple(i for i, key in enumerate(keys) if key == channel.source.name)
    if not columns:
        choices = ", ".join(sorted(set(keys)))
        raise _fail(channel, f"no {channel.source.select} '{channel.source.name}' in {known} ({choices})")
    return columns


def check_vehicle(config: MonitorConfig, layout: Layout) -> None:
    """The configuration must be for this vehicle and its control rate."""
    if layout.vehicle != config.vehicle:
        raise SourceError(f"monitor configuration is for vehicle '{config.vehicle}', "
                          f"the layout is vehicle '{layout.vehicle}'")
    rate = 1.0 / layout.control_period if layout.control_period > 0 else float("nan")
    if not np.isclose(rate, config.source_rate_hz, rtol=1e-9):
        raise SourceError(f"monitor source_rate_hz {config.source_rate_hz:g} differs from the simulator's "
                          f"control rate {rate:g} Hz")


def bind_accelerations(config: MonitorConfig, names: Sequence[str], kinds: Sequence[str]) -> list[Binding]:
    """Bindings of the acceleration channels to a body list (message order)."""
    bindings = []
    for channel in channels_of(config, ACCELERATIONS):
        keys = names if channel.source.select == "body" else kinds
        known = "the body accelerations' " + ("bodies" if channel.source.select == "body" else "body kinds")
        bindings.append(Binding(channel.name, _columns(channel, keys, known), channel.source.reduce,
                                channel.source.axis))
    return bindings


def bind_forces(config: MonitorConfig, layout: Layout, ids: Sequence[int]) -> list[Binding]:
    """Bindings of the force channels to the control point ids of a force message."""
    by_id = {c.id: c for c in layout.control_points}
    unknown = sorted(set(ids) - set(by_id))
    if unknown:
        raise SourceError(f"magnet forces carry control point ids {unknown} absent from the layout")
    points = [by_id[i] for i in ids]
    bindings = []
    for channel in channels_of(config, FORCES):
        attribute = {"control_point": "name", "body": "body", "kind": "kind"}[channel.source.select]
        keys = [getattr(p, attribute) for p in points]
        bindings.append(Binding(channel.name, _columns(channel, keys, "the layout's control points"),
                                channel.source.reduce))
    return bindings


def channels_of(config: MonitorConfig, topic: str) -> list[ChannelConfig]:
    """Configured channels read from ``topic``, in configuration order."""
    return [c for c in config.channels if c.source.topic == topic]


def read_forces(bindings: Sequence[Binding], force: ArrayLike) -> dict[str, FloatArray]:
    """Channel name -> samples, from a force row or a ``[steps, control points]`` array."""
    array = np.asarray(force, dtype=float)
    return {b.channel: b.read(array) for b in bindings}


def read_accelerations(bindings: Sequence[Binding], vertical: ArrayLike,
                       lateral: ArrayLike) -> dict[str, FloatArray]:
    """Channel name -> samples, from acceleration rows or ``[steps, bodies]`` arrays."""
    axes = {"vertical": np.asarray(vertical, dtype=float), "lateral": np.asarray(lateral, dtype=float)}
    return {b.channel: b.read(axes[b.axis]) for b in bindings}
