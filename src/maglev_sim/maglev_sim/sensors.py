"""Sensors as measured: noise, bias and resolution between the truth and the controllers.

A scenario's ``sensors:`` block turns the ideal sensor frame into what real
sensors would read. Kinds (each optional; a kind not listed reads the truth):

* ``gap``        gap sensor of every control point (m)
* ``gap_rate``   its rate channel (m/s; the filtered derivative of the gap electronics)
* ``accel``      accelerometer of every control point (m/s^2)
* ``current``    coil current sensor of every control point (A)
* ``body_accel`` the bodies' accelerometers the monitor reads (m/s^2, vertical and lateral)

Per sensor the reading is ``quantise(truth + bias + b + noise)``: ``bias`` is a
constant offset shared by the kind, ``b`` a per-sensor constant drawn once
from ``N(0, bias_std^2)``, ``noise`` white and Gaussian with standard
deviation ``noise`` (accelerometers: ``noise_density * sqrt(bandwidth)``,
``bandwidth`` defaulting to the Nyquist band of the control rate), and
``quantise`` rounds to a multiple of ``resolution`` (0: none).

Defaults of a listed kind (a parameter left out takes them) each name the
sensor class they come from (``SENSOR_CLASSES``):

* ``gap``: an eddy-current / inductive gap sensor of EMS levitation, 20 um
  white noise at the control rate and a 2 um resolution (the electronics'
  12-bit converter over a 0-8 mm span of a few-um class);
* ``gap_rate``: the gap electronics' rate channel, a filtered derivative of
  the gap signal of about 100 Hz: 3 mm/s of noise;
* ``accel`` (at each control point): an industrial MEMS accelerometer of the
  +-2 g class, 100 ug/sqrt(Hz) over the Nyquist band of the control rate, a
  16-bit converter over +-2 g, a zero-g offset of 2 mg left after calibration;
* ``current``: a closed-loop Hall-effect current transducer, 0.5 % of its
  range of noise, read through a 12-bit converter over the point's converter
  range ``current_max - current_min``;
* ``body_accel`` (the bodies' accelerometers the monitor reads): a
  servo (force-balance) accelerometer of the ride-quality class used on
  railway car bodies, 5 ug/sqrt(Hz) over a 100 Hz band (ride comfort is
  weighted up to 80 Hz), a 24-bit converter over +-2 g and a 0.5 mg offset.
  A MEMS part of the control points' class would read 0.022 m/s^2 RMS, more
  than the carbody's own lateral vibration on a vertical track; this one
  reads 0.0005 m/s^2.

Reproducibility: each sensor has its own random stream, seeded from the
block's ``seed``, the kind and the sensor's index (``numpy.random.SeedSequence``
spawn keys), so a run is reproducible, a sensor's stream does not depend on
which other sensors are configured, and the readings of step ``k`` are a
function of ``k`` alone: sampling a frame twice gives the same readings, and
the simulator node and the in-process runner, which both call
:meth:`Simulation.sample` once per step, see the same numbers.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np

from maglev_common.validation import Fields

__all__ = ["KINDS", "SensorConfig", "SensorModel", "SensorSpec", "parse_sensors"]

KINDS = ("gap", "gap_rate", "accel", "current", "body_accel")
_ACCELEROMETERS = ("accel", "body_accel")
G = 9.80665  # m/s^2 per g, for the defaults
BLOCK_STEPS = 1000  # noise drawn per sensor in blocks of this many steps

# Defaults of a listed kind (None: derived per point from its current range).
DEFAULTS: dict[str, dict[str, float | None]] = {
    "gap": {"noise": 20.0e-6, "resolution": 2.0e-6, "bias": 0.0, "bias_std": 0.0},
    "gap_rate": {"noise": 3.0e-3, "resolution": 0.0, "bias": 0.0, "bias_std": 0.0},
    "accel": {"noise_density": 100.0e-6 * G, "bandwidth": None, "resolution": 4.0 * G / 65536,
              "bias": 0.0, "bias_std": 2.0e-3 * G},
    "current": {"noise": None, "resolution": None, "bias": 0.0, "bias_std": 0.0},
    "body_accel": {"noise_density": 5.0e-6 * G, "bandwidth": 100.0, "resolution": 4.0 * G / 2 ** 24,
                   "bias": 0.0, "bias_std": 0.5e-3 * G},
}
#: the real sensor class each kind's defaults come from (see the module text)
SENSOR_CLASSES: dict[str, str] = {
    "gap": "eddy-current / inductive EMS gap sensor (20 um noise, 2 um resolution)",
    "gap_rate": "the gap electronics' rate channel (about 100 Hz filtered derivative, 3 mm/s noise)",
    "accel": "industrial MEMS accelerometer, +-2 g, 100 ug/sqrt(Hz), 16 bit, 2 mg offset",
    "current": "closed-loop Hall-effect current transducer, 0.5 % of range noise, 12-bit converter",
    "body_accel": "servo (force-balance) ride-quality accelerometer, +-2 g, 5 ug/sqrt(Hz) over 100 Hz, 24 bit, "
                  "0.5 mg offset",
}
CURRENT_NOISE_OF_RANGE = 0.005  # Hall transducer noise, share of the range
CURRENT_RESOLUTION_OF_RANGE = 1.0 / 4096  # 12-bit converter over the range


@dataclass(frozen=True)
class SensorSpec:
    """One kind's parameters as given (None: the per-point default)."""

    noise: float | None = None  # standard deviation (units of the kind)
    noise_density: float | None = None  # accelerometers: (m/s^2)/sqrt(Hz)
    bandwidth: float | None = None  # accelerometers: Hz (None: Nyquist of the control rate)
    resolution: float | None = None
    bias: float = 0.0
    bias_std: float = 0.0


@dataclass(frozen=True)
class SensorConfig:
    """The scenario's ``sensors:`` block."""

    seed: int = 0
    kinds: dict[str, SensorSpec] = field(default_factory=dict)

    def to_dict(self) -> dict[str, Any]:
        """Plain mapping (results sidecar)."""
        return {"seed": self.seed, **{k: vars(s) for k, s in self.kinds.items()}}


def parse_sensors(f: Fields) -> SensorConfig | None:
    """The ``sensors`` block of a scenario (None when absent)."""
    if not f.has("sensors") or f.raw("sensors", None) is None:
        return None
    block = f.sub("sensors")
    seed = block.integer("seed", 0, minimum=0)
    kinds = {kind: _spec(block.sub(kind, {}), kind) for kind in KINDS if block.has(kind)}
    block.finish()
    return SensorConfig(seed=seed, kinds=kinds)


def _spec(f: Fields, kind: str) -> SensorSpec:
    d = DEFAULTS[kind]
    values: dict[str, Any] = {}
    names = ("noise_density", "bandwidth") if kind in _ACCELEROMETERS else ("noise",)
    for name in (*names, "resolution", "bias_std"):
        default = d[name]
        positive = name == "bandwidth"
        if default is None:  # derived per point
            values[name] = f.number(name, positive=positive, nonnegative=not positive) if f.has(name) else None
        else:
            values[name] = f.number(name, default, nonnegative=True)
    values["bias"] = f.number("bias", d["bias"])
    f.finish()
    return SensorSpec(**values)


class _Kind:
    """The sensors of one kind: per-sensor std, offset, resolution and random stream."""

    def __init__(self, code: int, width: int, std: np.ndarray, offset_mean: float, offset_std: float,
                 resolution: np.ndarray, seed: int) -> None:
        self.code, self.width = code, width
        self.std = std
        self.resolution = resolution
        self.quantised = resolution > 0.0
        self._step = np.where(self.quantised, resolution, 1.0)
        self._seeds = [np.random.SeedSequence(seed, spawn_key=(code, j)) for j in range(width)]
        self.noisy = bool(np.any(std > 0.0))
        # each sensor's first draw is its constant offset, the rest its noise
        draws = np.array([gen.standard_normal() for gen in self._streams()])
        self.offset = offset_mean + offset_std * draws
        self.reset()

    def _streams(self) -> list[np.random.Generator]:
        return [np.random.Generator(np.random.PCG64(s)) for s in self._seeds]

    def reset(self) -> None:
        """Back to the noise of step 0."""
        self._gens = self._streams()
        for gen in self._gens:
            gen.standard_normal()  # the offset's draw
        self._block_index = -1
        self._block = np.zeros((BLOCK_STEPS, self.width))

    def noise(self, step: int) -> np.ndarray:
        """Unit-variance noise row of ``step`` (one value per sensor)."""
        index = step // BLOCK_STEPS
        if index < self._block_index:
            self.reset()
        while self._block_index < index:
            self._block = np.stack([g.standard_normal(BLOCK_STEPS) for g in self._gens], axis=1)
            self._block_index += 1
        return self._block[step % BLOCK_STEPS]

    def measure(self, truth: np.ndarray, step: int) -> np.ndarray:
        """Readings of all sensors of this kind at ``step``."""
        value = truth + self.offset
        if self.noisy:
            value = value + self.std * self.noise(step)
        if self.quantised.any():
            value = np.where(self.quantised, self._step * np.round(value / self._step), value)
        return value


class SensorModel:
    """Measured frames from true ones, for one vehicle layout."""

    def __init__(self, config: SensorConfig, layout: Sequence[Any], n_bodies: int, control_period: float) -> None:
        self.config = config
        m = len(layout)
        span = np.array([c.current_max - c.current_min for c in layout], dtype=np.float64)
        widths = {"gap": m, "gap_rate": m, "accel": m, "current": m, "body_accel": 2 * n_bodies}
        self.kinds: dict[str, _Kind] = {}
        for kind, spec in config.kinds.items():
            width = widths[kind]
            if kind in _ACCELEROMETERS:
                bandwidth = spec.bandwidth if spec.bandwidth is not None else 0.5 / control_period
                std = spec.noise_density * math.sqrt(bandwidth)
                resolution = spec.resolution
            elif kind == "current":
                std = CURRENT_NOISE_OF_RANGE * span if spec.noise is None else spec.noise
                resolution = CURRENT_RESOLUTION_OF_RANGE * span if spec.resolution is None else spec.resolution
            else:
                std, resolution = spec.noise, spec.resolution
            self.kinds[kind] = _Kind(KINDS.index(kind), width, np.broadcast_to(np.asarray(std, float), (width,)),
                                     spec.bias, spec.bias_std,
                                     np.broadcast_to(np.asarray(resolution, float), (width,)).copy(), config.seed)

    def reset(self) -> None:
        """Back to step 0 (the same readings again)."""
        for kind in self.kinds.values():
            kind.reset()

    def measure(self, frame: Any) -> Any:
        """The frame as the sensors read it (forces stay true: no force sensors)."""
        changes = {}
        step = frame.step
        for kind, model in self.kinds.items():
            if kind == "body_accel":
                # sensor 2 b + 0: body b vertical, 2 b + 1: lateral
                both = np.empty(model.width)
                both[0::2], both[1::2] = frame.body_accel_z, frame.body_accel_y
                read = model.measure(both, step)
                changes["body_accel_z"], changes["body_accel_y"] = read[0::2].copy(), read[1::2].copy()
            else:
                changes[kind] = model.measure(getattr(frame, kind), step)
        return replace(frame, **changes)
