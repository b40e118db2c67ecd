"""Controller gain sets: YAML files, validated on load.

A gains file holds the control period and one gain block per control-point
kind; the per-point plant data (nominal gap and current, resistance,
limits) come from the simulator's control point layout::

    control_period: 0.001          # s
    levitation: {kp: 8000.0, ki: 40000.0, kd: 90.0, ka: 0.0, kc: 300.0}
    guidance:   {kp: 8000.0, ki: 20000.0, kd: 40.0, ka: 0.0, kc: 60.0}
    magnet_types:                  # optional changes per magnet type
      ems_pm: {levitation: {kc: 150.0}}

A permanent magnet lengthens the air path and so lowers the coil
inductance; the current-loop gain must shrink with it or the sampled loop
becomes unstable, hence the per-type blocks.

Packaged sets are found by name (``hs77``), anything else by path.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

from maglev_common.validation import ConfigError, Fields, load_named_yaml, packaged_names

from .pid import CascadePID, Gains, PIDBank, PIDParams

__all__ = ["GAIN_KEYS", "GainSet", "available_gains", "build_params", "load_gains",
           "make_bank", "make_controllers"]

GAIN_KEYS = ("kp", "ki", "kd", "ka", "kc")
KINDS = ("levitation", "guidance")
MAGNET_TYPES = ("ems", "ems_pm", "ems_sc")


@dataclass(frozen=True)
class GainSet:
    """Gains per control-point kind plus the control period."""

    control_period: float
    by_kind: dict[str, Gains]
    source: str = "<gains>"
    by_magnet_type: dict[str, dict[str, dict[str, float]]] = field(default_factory=dict)

    def for_magnet_type(self, magnet_type: str) -> GainSet:
        """The set with the file's changes for ``magnet_type`` applied."""
        return replace(self.with_overrides(self.by_magnet_type.get(magnet_type, {})),
                       by_magnet_type={})

    def with_overrides(self, overrides: Mapping[str, Mapping[str, float]]) -> GainSet:
        """Copy with some gains of some kinds replaced (already validated)."""
        by_kind = dict(self.by_kind)
        for kind, values in overrides.items():
            by_kind[kind] = replace(by_kind[kind], **values)
        return replace(self, by_kind=by_kind)


def available_gains() -> list[str]:
    """Names of the packaged gain sets."""
    return packaged_names("maglev_control", "gains")


def load_gains(name_or_path: str | Path, base_dir: Path | None = None) -> GainSet:
    """Load a gain set by packaged name or path (relative to ``base_dir``)."""
    data, source = load_named_yaml("maglev_control", "gains", name_or_path, base_dir, "gains", "gain set")
    return parse_gains(data, source)


def parse_gains(data: Mapping[str, Any], source: str) -> GainSet:
    """Validate a gains mapping."""
    root = Fields(data, source)
    root.raw("description", "")
    period = root.number("control_period", positive=True)
    by_kind = {}
    for kind in KINDS:
        if root.has(kind):
            by_kind[kind] = Gains(**parse_gain_block(root.sub(kind), partial=False))
    by_type: dict[str, dict[str, dict[str, float]]] = {}
    if root.has("magnet_types"):
        types = root.sub("magnet_types")
        for mtype in MAGNET_TYPES:
            if types.has(mtype):
                block = types.sub(mtype)
                by_type[mtype] = {kind: parse_gain_block(block.sub(kind), partial=True)
                                  for kind in KINDS if block.has(kind) and kind in by_kind}
                block.finish()
        types.finish()
    root.finish()
    if not by_kind:
        raise ConfigError(source, "levitation", "missing required field")
    return GainSet(control_period=period, by_kind=by_kind, source=source, by_magnet_type=by_type)


def parse_gain_block(f: Fields, partial: bool) -> dict[str, float]:
    """Gain values of one block (all required unless ``partial``); all must be >= 0."""
    values = {}
    for key in GAIN_KEYS:
        if partial and not f.has(key):
            continue
        values[key] = f.number(key, nonnegative=True)
    f.finish()
    return values


def build_params(layout: Sequence[Any], gains: GainSet) -> list[PIDParams]:
    """One PIDParams per control point, in control point id order."""
    params = []
    for cp in layout:
        kind = cp["kind"] if isinstance(cp, Mapping) else cp.kind
        if kind not in gains.by_kind:
            raise ConfigError(gains.source, kind, f"no gains for {kind} control points")
        params.append(PIDParams.from_layout(cp, gains.by_kind[kind], gains.control_period))
    return params


def make_controllers(layout: Sequence[Any], gains: GainSet) -> list[CascadePID]:
    """One independent controller per control point (what the PID nodes run)."""
    return [CascadePID(p) for p in build_params(layout, gains)]


def make_bank(layout: Sequence[Any], gains: GainSet) -> PIDBank:
    """All control points in one vectorised bank (in-process runner)."""
    return PIDBank(build_params(layout, gains))
