"""Scenario files: which vehicle, magnet type, speed, track, gains and duration.

::

    description: free text                      # optional
    vehicle: hs77                # packaged vehicle name or YAML path (relative to this file)
    magnet_type: ems             # ems | ems_pm | ems_sc            (default ems)
    speed_kmh: 600.0             # >= 0
    duration: 10.0               # s, > 0
    gains: hs77                  # packaged gain set or YAML path  (default: the vehicle's name)
    gain_overrides:              # optional, per kind, any of kp ki kd ka kc
      levitation: {kp: 12000.0}
    control_period: 0.001        # s, optional (default: the gain set's)
    physics_substeps: 2          # RK4 steps per control period (default 2)
    initial_drop: 0.0            # m, rigid downward offset of the vehicle at t = 0
    gap_max_factor: 3.0          # gap above factor * nominal ends the run (levitation lost)
    track_dx: 0.05               # m, track table resolution
    track_fade_in: 0.5           # s, irregularities ramp in over this time (default 0.5)
    track: {components: [...]}   # see maglev_sim.track; absent = smooth
    model: nonlinear             # nonlinear | linearised (magnet force and coil linearised at
                                 # the operating point, no converter limits: the linear twin)
    sensors:                     # optional: sensors as measured (see maglev_sim.sensors); absent = ideal
      seed: 0                    # integer >= 0, seeds every sensor's own noise stream
      gap: {noise: 20.0e-6, resolution: 2.0e-6, bias: 0.0, bias_std: 0.0}
      accel: {noise_density: 9.8e-4, bandwidth: 500.0, bias_std: 0.02}
      ...                        # gap_rate, current, body_accel likewise
    guideway: ls20_girder        # packaged guideway or YAML path; absent = rigid
    guideway_scheme: staggered   # staggered | monolithic (see maglev_sim.guideway)
    guideway_start: 20.0         # m, optional: moves the guideway's first support
    output: {record_every: 1, plots: true}

Everything is validated before any simulation runs or any file is written;
errors name the file and the field.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

from maglev_common.validation import ConfigError, Fields, load_yaml_file, parse_yaml_text
from maglev_control.gains import KINDS, GainSet, load_gains, parse_gain_block

from .magnets import MAGNET_TYPES, build_coils
from .sensors import parse_sensors
from .simulation import SimulationSettings
from .track import TrackError, load_track
from .vehicle import VehicleModel, load_vehicle

__all__ = ["MODELS", "Scenario", "load_scenario", "parse_scenario"]

MODELS = ("nonlinear", "linearised")


@dataclass(frozen=True)
class Scenario:
    """A validated scenario: model, physics settings, gains and output options."""

    name: str
    source: str
    description: str
    model: VehicleModel
    settings: SimulationSettings
    gains: GainSet
    record_every: int
    plots: bool

    def with_duration(self, duration: float) -> Scenario:
        """Copy with another duration (CLI override)."""
        if not duration > 0.0:
            raise ConfigError("--duration", "duration", f"must be > 0, got {duration}")
        return replace(self, settings=replace(self.settings, duration=float(duration)))


def load_scenario(path: str | Path) -> Scenario:
    """Read and validate a scenario file (packaged name such as ``hs77_smooth`` or a path)."""
    data, source, base_dir = read_scenario(path)
    return parse_scenario(data, source, base_dir)


def read_scenario(path: str | Path) -> tuple[dict[str, Any], str, Path]:
    """A scenario file's mapping, unvalidated, with its source name and folder (for a packaged name or a path).

    For those who change the mapping before it is parsed (the linearised twin of a scenario).
    """
    text = str(path)
    if not text.endswith((".yaml", ".yml")) and "/" not in text:
        from importlib import resources

        res = resources.files("maglev_sim") / "scenarios" / f"{text}.yaml"
        if not res.is_file():
            raise ConfigError(text, "<file>", "no such scenario file or packaged scenario")
        source = f"scenarios/{text}.yaml"
        return parse_yaml_text(res.read_text(encoding="utf-8"), source), source, Path(str(res)).parent
    p = Path(text)
    return load_yaml_file(p), str(p), p.parent


def parse_scenario(data: dict[str, Any], source: str, base_dir: Path | None = None) -> Scenario:
    """Validate a parsed scenario mapping."""
    f = Fields(data, source)
    description = str(f.raw("description", ""))
    vehicle_ref = f.string("vehicle")
    try:
        model = load_vehicle(vehicle_ref, base_dir)
    except ConfigError as exc:
        if exc.field == "vehicle":  # unknown packaged name: the scenario's field is at fault
            raise f.error("vehicle", exc.reason) from exc
        raise
    magnet_type = f.choice("magnet_type", MAGNET_TYPES, "ems")
    speed = f.number("speed_kmh", nonnegative=True) / 3.6
    duration = f.number("duration", positive=True)
    gains = _gains(f, model, base_dir, magnet_type)
    period = f.number("control_period", gains.control_period, positive=True)
    gains = replace(gains, control_period=period)
    substeps = f.integer("physics_substeps", 2, minimum=1)
    track_dx = f.number("track_dx", 0.05, positive=True)
    track = _track(f, source, track_dx)
    settings = SimulationSettings(
        magnet_type=magnet_type, speed=speed, duration=duration, control_period=period,
        substeps=substeps, track=track, track_dx=track_dx,
        track_fade_in=f.number("track_fade_in", 0.5, nonnegative=True),
        gap_max_factor=f.number("gap_max_factor", 3.0, positive=True),
        initial_drop=f.number("initial_drop", 0.0),
        linearised=f.choice("model", MODELS, "nonlinear") == "linearised",
        sensors=parse_sensors(f), **_guideway(f, base_dir))
    out = f.sub("output", {})
    record_every = out.integer("record_every", 1, minimum=1)
    plots = out.boolean("plots", True)
    out.finish()
    f.finish()
    if settings.gap_max_factor <= 1.0:
        raise f.error("gap_max_factor", f"must be > 1, got {settings.gap_max_factor}")
    try:
        build_coils(model, magnet_type)
    except ConfigError as exc:
        raise ConfigError(exc.file, exc.field, f"{exc.reason} (scenario {source})") from exc
    name = Path(source).stem
    return Scenario(name=name, source=source, description=description, model=model,
                    settings=settings, gains=gains, record_every=record_every, plots=plots)


def _guideway(f: Fields, base_dir: Path | None) -> dict[str, Any]:
    """Guideway settings; nothing (rigid, the old path) when the scenario names none."""
    if not f.has("guideway"):
        return {}
    from .guideway import SCHEMES, load_guideway

    ref = f.string("guideway")
    try:
        spec = load_guideway(ref, base_dir)
    except ConfigError as exc:
        if exc.field == "guideway":
            raise f.error("guideway", exc.reason) from exc
        raise
    scheme = f.choice("guideway_scheme", SCHEMES, "staggered")
    if f.has("guideway_start"):
        spec = spec.with_start(f.number("guideway_start"))
    return {"guideway": spec, "guideway_scheme": scheme}


def _gains(f: Fields, model: VehicleModel, base_dir: Path | None, magnet_type: str) -> GainSet:
    ref = f.string("gains", model.name)
    try:
        gains = load_gains(ref, base_dir).for_magnet_type(magnet_type)
    except ConfigError as exc:
        if exc.field == "gains":
            raise f.error("gains", exc.reason) from exc
        raise
    if f.has("gain_overrides"):
        ov = f.sub("gain_overrides")
        overrides = {kind: parse_gain_block(ov.sub(kind), partial=True)
                     for kind in KINDS if ov.has(kind)}
        ov.finish()
        for kind in overrides:
            if kind not in gains.by_kind:
                raise ov.error(kind, f"gain set {gains.source} has no {kind} gains to override")
        gains = gains.with_overrides(overrides)
    kinds = {cp.kind for cp in model.control_points}
    missing = kinds - set(gains.by_kind)
    if missing:
        raise f.error("gains", f"gain set {gains.source} lacks gains for {sorted(missing)}")
    return gains


def _track(f: Fields, source: str, dx: float):
    spec = f.raw("track", None)
    try:
        track = load_track(spec, source)
        track.tabulate(0.0, 1.0, dx)  # checks that track_dx resolves every component
    except TrackError as exc:
        field = "track_dx" if exc.field == "dx" else (
            exc.field if exc.field.startswith("track") else f"track.{exc.field}")
        raise ConfigError(source, field, str(exc).split(": ", 2)[-1]) from exc
    return track
