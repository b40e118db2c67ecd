"""Monitor configuration: load and validate the YAML description.

Everything an operator may want to tune -- channels and their decimated
rates, CDN components, weights and rule, alarm thresholds and hysteresis,
window, hop and the DN estimator's numerical settings -- is data in
``config/<vehicle>.yaml`` (packaged for the hs77 and ls20 vehicles) or in a
file of the same schema.  Validation happens once, on load, and every error
names the file and the offending field, e.g.
``hs77.yaml: channels[2].rate_hz: must be > 0``.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping
from dataclasses import dataclass
from fractions import Fraction
from importlib import resources
from pathlib import Path
from typing import Any

import yaml

from .alarm import AlarmThresholds
from .cdn import RULES, CdnComponent
from .dn import DnParams
from .linearity import MagnetConfig
from .methods import DEFAULT_METHOD, method_problem

DEFAULT_VEHICLE = "hs77"
CDN_THRESHOLDS = AlarmThresholds()
#: Gap excursion |gap - nominal| / nominal: WARNING past half the nominal gap, CRITICAL past three quarters.
GAP_THRESHOLDS = AlarmThresholds(warning=0.5, critical=0.75, hysteresis=0.05)
#: Packaged configurations, one per vehicle model, named after it (config/<vehicle>.yaml).
PACKAGED_DIR = "config"


class ConfigError(ValueError):
    """Invalid monitor configuration; the message names file and field."""


#: Topics a channel can come from, and what selects elements in each.
SOURCE_TOPICS: dict[str, tuple[str, ...]] = {
    "body_accelerations": ("body", "kind"),
    "magnet_forces": ("control_point", "body", "kind"),
}
AXES = ("vertical", "lateral")
#: How several selected elements become one sample (mean: the common motion; sum: a total force).
REDUCTIONS = ("mean", "sum")


@dataclass(frozen=True)
class ChannelSource:
    """Where a channel lives in the simulator's messages.

    ``select`` is what ``name`` refers to: a body name (``bogie1``), a control
    point name (``cp00_smag1L_front``, forces only) or a kind -- a body kind
    (``suspension_magnet``) for accelerations, a control point kind
    (``levitation`` | ``guidance``) for forces.  Several matching elements
    are reduced to one sample by ``reduce``.
    """

    topic: str  #: 'body_accelerations' | 'magnet_forces'
    select: str  #: 'body' | 'control_point' | 'kind'
    name: str
    axis: str = ""  #: 'vertical' | 'lateral' (accelerations only)
    reduce: str = "mean"

    def describe(self) -> str:
        axis = f" {self.axis}" if self.axis else ""
        return f"{self.topic}{axis} of {self.select} {self.name!r}"


@dataclass(frozen=True)
class ChannelConfig:
    """One monitored signal."""

    name: str
    role: str  #: what it measures, e.g. 'vertical_carbody'
    source: ChannelSource
    rate_hz: float  #: rate the channel is decimated to before the DN
    noise_floor: float = 0.0  #: RMS (channel units) below which a window is too quiet for a DN
    band_hz: float = 0.0  #: upper edge of the band the channel monitors (method bandlimit; 0: none)


@dataclass(frozen=True)
class CdnConfig:
    components: tuple[CdnComponent, ...]
    rule: str = "weighted_mean"
    min_components: int = 1


@dataclass(frozen=True)
class GapMarginConfig:
    """The gap-margin alarm (maglev_monitor.gap_margin): thresholds on the gap excursion, and its hold."""

    thresholds: AlarmThresholds = GAP_THRESHOLDS
    hold_s: float = 1.0  #: a level is left only once the excursion has stayed below its exit this long


@dataclass(frozen=True)
class MonitorConfig:
    """Validated monitor configuration."""

    vehicle: str
    source_rate_hz: float
    window_s: float
    hop_s: float
    channels: tuple[ChannelConfig, ...]
    cdn: CdnConfig
    alarm: AlarmThresholds
    dn: DnParams
    method: str = DEFAULT_METHOD  #: DN method (see maglev_monitor.methods)
    gap_margin: GapMarginConfig = GapMarginConfig()
    magnets: MagnetConfig = MagnetConfig()  #: the magnet value (method part ``magnet``)

    @property
    def window_samples(self) -> int:
        return round(self.window_s * self.source_rate_hz)

    @property
    def hop_samples(self) -> int:
        return round(self.hop_s * self.source_rate_hz)

    def ratio(self, channel: ChannelConfig) -> Fraction:
        """Decimation ratio target/source as an exact fraction."""
        return Fraction(channel.rate_hz / self.source_rate_hz).limit_denominator(10_000)


class _Node:
    """A mapping in the YAML tree that knows its path, for error messages."""

    def __init__(self, data: Any, origin: str, path: str) -> None:
        self.origin, self.path = origin, path
        if not isinstance(data, Mapping):
            self.fail("", f"expected a mapping, got {type(data).__name__}")
        self.data = data
        self.used: set[str] = set()

    def fail(self, key: str, message: str) -> None:
        where = f"{self.path}.{key}" if self.path and key else (self.path or key)
        raise ConfigError(f"{self.origin}: {where or '<top>'}: {message}")

    def raw(self, key: str, default: Any = dataclasses.MISSING) -> Any:
        self.used.add(key)
        if key in self.data:
            return self.data[key]
        if default is dataclasses.MISSING:
            self.fail(key, "required field missing")
        return default

    def number(self, key: str, default: Any = dataclasses.MISSING, *, positive: bool = False,
               minimum: float | None = None, integer: bool = False) -> Any:
        value = self.raw(key, default)
        kind = int if integer else (int, float)
        if isinstance(value, bool) or not isinstance(value, kind) or not math.isfinite(value):
            self.fail(key, f"expected {'an integer' if integer else 'a number'}, got {value!r}")
        if positive and value <= 0:
            self.fail(key, f"must be > 0, got {value!r}")
        if minimum is not None and value < minimum:
            self.fail(key, f"must be >= {minimum}, got {value!r}")
        return value if integer else float(value)

    def text(self, key: str, default: Any = dataclasses.MISSING) -> str:
        value = self.raw(key, default)
        if not isinstance(value, str) or not value:
            self.fail(key, f"expected a non-empty string, got {value!r}")
        return value

    def child(self, key: str, default: Any = dataclasses.MISSING) -> _Node:
        return _Node(self.raw(key, default), self.origin, self._sub(key))

    def items(self, key: str) -> list[_Node]:
        value = self.raw(key)
        if not isinstance(value, list) or not value:
            self.fail(key, "expected a non-empty list")
        return [_Node(v, self.origin, f"{self._sub(key)}[{i}]") for i, v in enumerate(value)]

    def done(self) -> None:
        """Reject unknown keys (they are usually typos)."""
        extra = sorted(set(map(str, self.data)) - self.used)
        if extra:
            self.fail("", f"unknown field(s): {', '.join(extra)}")

    def _sub(self, key: str) -> str:
        return f"{self.path}.{key}" if self.path else key


def _dn_params(node: _Node) -> DnParams:
    values: dict[str, Any] = {}
    for f in dataclasses.fields(DnParams):
        integer = isinstance(f.default, int)
        values[f.name] = node.number(f.name, f.default, integer=integer, minimum=0)
    if values["surrogate_quantile"] > 1:
        node.fail("surrogate_quantile", f"must be at most 1, got {values['surrogate_quantile']}")
    if values["surrogate_persist"] < 1:
        node.fail("surrogate_persist", f"must be at least 1 (window), got {values['surrogate_persist']}")
    node.done()
    return DnParams(**values)


def _method(node: _Node) -> str:
    method = node.text("method", DEFAULT_METHOD)
    problem = method_problem(method)
    if problem:
        node.fail("method", f"{method!r}: {problem}")
    return method


def _alarm(node: _Node, defaults: AlarmThresholds = CDN_THRESHOLDS) -> AlarmThresholds:
    args = {k: node.number(k, getattr(defaults, k), minimum=0)
            for k in ("warning", "critical", "hysteresis")}
    node.done()
    try:
        return AlarmThresholds(**args)
    except ValueError as exc:
        node.fail("", str(exc))
        raise


def _gap_margin(node: _Node) -> GapMarginConfig:
    hold = node.number("hold_s", GapMarginConfig.hold_s, minimum=0)
    return GapMarginConfig(_alarm(node, GAP_THRESHOLDS), hold)


def _magnets(node: _Node) -> MagnetConfig:
    return MagnetConfig(scale=node.number("scale", MagnetConfig.scale, positive=True),
                        saturation_scale=node.number("saturation_scale", MagnetConfig.saturation_scale, minimum=0),
                        saturation_cap=node.number("saturation_cap", MagnetConfig.saturation_cap, minimum=0),
                        gate=node.number("gate", MagnetConfig.gate, minimum=0),
                        alarm_window_s=node.number("alarm_window_s", MagnetConfig.alarm_window_s, positive=True),
                        alarm_step_s=node.number("alarm_step_s", MagnetConfig.alarm_step_s, positive=True),
                        alarm_hold_s=node.number("alarm_hold_s", MagnetConfig.alarm_hold_s, minimum=0))


def _choice(node: _Node, key: str, choices: tuple[str, ...], default: Any = dataclasses.MISSING) -> str:
    value = node.text(key, default)
    if value not in choices:
        node.fail(key, f"{value!r} is not one of {', '.join(choices)}")
    return value


def _source(node: _Node) -> ChannelSource:
    topic = _choice(node, "topic", tuple(SOURCE_TOPICS))
    selectors = [k for k in SOURCE_TOPICS[topic] if k in node.data]
    if len(selectors) != 1:
        node.fail("", f"give exactly one of {', '.join(SOURCE_TOPICS[topic])} for topic {topic}")
    select = selectors[0]
    axis = _choice(node, "axis", AXES) if topic == "body_accelerations" else ""
    source = ChannelSource(topic, select, node.text(select), axis, _choice(node, "reduce", REDUCTIONS, "mean"))
    node.done()
    return source


def _channel(node: _Node, source_rate: float) -> ChannelConfig:
    source = _source(node.child("source"))
    rate = node.number("rate_hz", source_rate, positive=True)
    if rate > source_rate:
        node.fail("rate_hz", f"{rate} exceeds source_rate_hz {source_rate}")
    ratio = Fraction(rate / source_rate).limit_denominator(10_000)
    if not math.isclose(float(ratio) * source_rate, rate, rel_tol=1e-9):
        node.fail("rate_hz", f"{rate} is not a rational fraction of {source_rate}")
    band = node.number("band_hz", 0.0, minimum=0)
    if band >= rate / 2:
        node.fail("band_hz", f"{band} is not below the Nyquist frequency {rate / 2:g} of rate_hz {rate:g}")
    channel = ChannelConfig(node.text("name"), node.text("role"), source, rate,
                            node.number("noise_floor", 0.0, minimum=0), band)
    node.done()
    return channel


def _cdn(node: _Node, channels: set[str]) -> CdnConfig:
    rule = node.text("rule", "weighted_mean")
    if rule not in RULES:
        node.fail("rule", f"{rule!r} is not one of {', '.join(sorted(RULES))}")
    components = []
    for item in node.items("components"):
        name = item.text("channel")
        if name not in channels:
            item.fail("channel", f"{name!r} is not a configured channel")
        components.append(CdnComponent(name, item.number("weight", 1.0, minimum=0)))
        item.done()
    if sum(c.weight for c in components) <= 0:
        node.fail("components", "weights must not all be zero")
    if len({c.channel for c in components}) != len(components):
        node.fail("components", "a channel is listed twice")
    count = node.number("min_components", 1, integer=True, minimum=1)
    if count > len(components):
        node.fail("min_components", f"{count} exceeds the {len(components)} components")
    node.done()
    return CdnConfig(tuple(components), rule, count)


def timing_problem(window: float, hop: float, source_rate: float) -> tuple[str, str] | None:
    """(field, message) when window/hop are not usable at ``source_rate``, else None."""
    for key, seconds in (("window_s", window), ("hop_s", hop)):
        if not seconds > 0:
            return key, f"must be > 0, got {seconds!r}"
        if not math.isclose(seconds * source_rate, round(seconds * source_rate)):
            return key, f"{seconds} s is not a whole number of source samples"
    if hop > window:
        return "hop_s", f"{hop} exceeds window_s {window}"
    return None


def with_timing(config: MonitorConfig, window: float | None = None, hop: float | None = None,
                origin: str = "parameters") -> MonitorConfig:
    """Copy with window and/or hop replaced (node parameters), validated like the file."""
    window = config.window_s if window is None else float(window)
    hop = config.hop_s if hop is None else float(hop)
    problem = timing_problem(window, hop, config.source_rate_hz)
    if problem:
        raise ConfigError(f"{origin}: {problem[0]}: {problem[1]}")
    return dataclasses.replace(config, window_s=window, hop_s=hop)


def parse_config(data: Any, origin: str = "<config>") -> MonitorConfig:
    """Validate a parsed YAML tree; ``origin`` names the file in errors."""
    root = _Node(data, origin, "")
    source_rate = root.number("source_rate_hz", 1000.0, positive=True)
    window = root.number("window_s", 8.0, positive=True)
    hop = root.number("hop_s", 1.0, positive=True)
    problem = timing_problem(window, hop, source_rate)
    if problem:
        root.fail(*problem)
    channels = tuple(_channel(n, source_rate) for n in root.items("channels"))
    names = [c.name for c in channels]
    if len(set(names)) != len(names):
        root.fail("channels", "channel names must be unique")
    config = MonitorConfig(
        vehicle=root.text("vehicle", "hs77"),
        source_rate_hz=source_rate,
        window_s=window,
        hop_s=hop,
        channels=channels,
        cdn=_cdn(root.child("cdn"), set(names)),
        alarm=_alarm(root.child("alarm", {})),
        dn=_dn_params(root.child("dn", {})),
        method=_method(root),
        gap_margin=_gap_margin(root.child("gap_margin", {})),
        magnets=_magnets(root.child("magnets", {})),
    )
    root.done()
    return config


def packaged_configs() -> list[str]:
    """Names of the packaged configurations (one per vehicle model)."""
    folder = resources.files(__package__).joinpath(PACKAGED_DIR)
    return sorted(p.name[:-5] for p in folder.iterdir() if p.name.endswith(".yaml"))


def load_config(path: str | Path | None = None) -> MonitorConfig:
    """Load and validate a monitor YAML file: a path, or a packaged name (``hs77``, ``ls20``).

    A plain name (no ``/``, no ``.yaml``) is looked up among the packaged
    configurations; ``None`` is the default vehicle's.
    """
    name = DEFAULT_VEHICLE if path is None else str(path)
    if "/" not in name and not name.endswith((".yaml", ".yml")):
        resource = resources.files(__package__).joinpath(PACKAGED_DIR, f"{name}.yaml")
        if not resource.is_file():
            raise ConfigError(f"{name}: no such packaged monitor configuration "
                              f"(packaged: {', '.join(packaged_configs())}) and not a YAML path")
        text, origin = resource.read_text(encoding="utf-8"), f"{PACKAGED_DIR}/{name}.yaml"
    else:
        origin = name
        try:
            text = Path(name).read_text(encoding="utf-8")
        except OSError as exc:
            raise ConfigError(f"{origin}: cannot read: {exc.strerror}") from exc
    try:
        data = yaml.safe_load(text)
    except yaml.YAMLError as exc:
        raise ConfigError(f"{origin}: invalid YAML: {exc}") from exc
    return parse_config(data, origin)
