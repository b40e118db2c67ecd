"""Vehicle model assembled from a YAML description.

A vehicle file lists rigid bodies (mass, inertias, reference position and
which of the small-motion DOFs ``z, y, phi, theta, psi`` each body has),
linear spring-damper connections between attachment points of two bodies,
control points (one magnet half each, with its gap sensor and coil) and the
coil/magnet data per control-point kind. Everything the dynamics needs is
derived here from that data:

* the global DOF vector (bodies in file order, each body's DOFs in its
  listed order), the diagonal mass matrix,
* stiffness and damping matrices ``K = sum J^T k J`` from the attachment
  point Jacobians of each connection,
* per control point the gap Jacobian row, the lateral Jacobian row and the
  track channel/rail/sign it sees.

Coordinates: x along travel, y left, z down; small angles. A point at offset
``r`` from a body's reference position moves by
``u_y = y + psi r_x - phi r_z`` and ``u_z = z + phi r_y - theta r_x``.
A missing DOF simply contributes nothing (e.g. a suspension magnet without
``y`` is carried laterally by nothing but its connections' other ends).
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from maglev_common.validation import ConfigError, Fields, load_named_yaml, packaged_names

__all__ = [
    "DOF_NAMES",
    "MU0",
    "Body",
    "Connection",
    "ControlPoint",
    "MagnetData",
    "VehicleModel",
    "available_vehicles",
    "load_vehicle",
]

MU0 = 4.0e-7 * math.pi
DOF_NAMES = ("z", "y", "phi", "theta", "psi")
KINDS = ("levitation", "guidance")
SIDES = ("left", "right")
_NAME_RE = re.compile(r"^[A-Za-z][A-Za-z0-9_]*$")
_INERTIA_OF = {"phi": 0, "theta": 1, "psi": 2}


@dataclass(frozen=True)
class Body:
    """One rigid body; ``first`` is the index of its first DOF in the global vector."""

    name: str
    mass: float
    inertia: tuple[float, float, float]
    position: tuple[float, float, float]
    dofs: tuple[str, ...]
    sensor: tuple[float, float, float]
    first: int

    def dof_index(self, dof: str) -> int | None:
        """Global index of ``dof`` or None when the body lacks it."""
        return self.first + self.dofs.index(dof) if dof in self.dofs else None


@dataclass(frozen=True)
class Connection:
    """Linear spring-damper between a point of ``body_a`` and a point of ``body_b``."""

    name: str
    body_a: str
    point_a: tuple[float, float, float]
    body_b: str
    point_b: tuple[float, float, float]
    stiffness: tuple[float, float]  # (y, z) N/m
    damping: tuple[float, float]  # (y, z) N s/m


@dataclass(frozen=True)
class ControlPoint:
    """One magnet half: its gap sensor, accelerometer, coil and controller.

    ``id`` is the index into every per-control-point array; ``name`` is a
    valid ROS node name. ``position`` is in vehicle coordinates (x, y, z).
    """

    id: int
    name: str
    kind: str  # levitation | guidance
    body: str
    side: str  # left | right
    position: tuple[float, float, float]

    @property
    def rail(self) -> int:
        """Rail index seen by this point (0 left, 1 right)."""
        return SIDES.index(self.side)


@dataclass(frozen=True)
class MagnetData:
    """Coil and magnet parameters shared by all control points of one kind."""

    kind: str
    nominal_gap: float
    turns: float
    pole_area: float
    resistance: float
    voltage_limit: float
    current_limit_factor: float
    bias_current: float | None = None  # guidance only
    lateral_model: str = "none"  # none | arctan
    pole_width: float | None = None
    pm_coercivity: float | None = None
    pm_relative_permeability: float | None = None
    pm_bias_fraction: float | None = None
    sc_turns: float | None = None
    sc_bias_fraction: float | None = None


@dataclass
class VehicleModel:
    """Assembled linear mechanical model plus control-point geometry."""

    name: str
    source: str
    gravity: float
    bodies: list[Body]
    connections: list[Connection]
    control_points: list[ControlPoint]
    magnets: dict[str, MagnetData]
    n_dof: int = 0
    dof_labels: list[str] = field(default_factory=list)
    mass: np.ndarray = field(default_factory=lambda: np.zeros(0))
    K: np.ndarray = field(default_factory=lambda: np.zeros((0, 0)))
    C: np.ndarray = field(default_factory=lambda: np.zeros((0, 0)))
    gap_rows: np.ndarray = field(default_factory=lambda: np.zeros((0, 0)))
    lateral_rows: np.ndarray = field(default_factory=lambda: np.zeros((0, 0)))
    gap_sign: np.ndarray = field(default_factory=lambda: np.zeros(0))
    track_channel: np.ndarray = field(default_factory=lambda: np.zeros(0, dtype=np.int64))
    sensor_rows: np.ndarray = field(default_factory=lambda: np.zeros((0, 0)))
    gravity_force: np.ndarray = field(default_factory=lambda: np.zeros(0))

    # ------------------------------------------------------------------ geometry
    def body(self, name: str) -> Body:
        """Body by name."""
        for b in self.bodies:
            if b.name == name:
                return b
        raise KeyError(name)

    def point_jacobian(self, body: Body, point: tuple[float, float, float]) -> np.ndarray:
        """Rows (u_y, u_z) of a body point's displacement w.r.t. the global DOFs."""
        rx, ry, rz = (p - c for p, c in zip(point, body.position, strict=True))
        jac = np.zeros((2, self.n_dof))
        terms = {
            "y": ((0, 1.0),),
            "z": ((1, 1.0),),
            "phi": ((0, -rz), (1, ry)),
            "theta": ((1, -rx),),
            "psi": ((0, rx),),
        }
        for dof in body.dofs:
            col = body.dof_index(dof)
            for row, coeff in terms[dof]:
                jac[row, col] += coeff
        return jac

    @property
    def n_cp(self) -> int:
        """Number of control points."""
        return len(self.control_points)

    def cp_array(self, attr: str) -> np.ndarray:
        """Per-control-point array of a ControlPoint attribute or position coordinate."""
        if attr in ("x", "y", "z"):
            return np.array([cp.position["xyz".index(attr)] for cp in self.control_points])
        return np.array([getattr(cp, attr) for cp in self.control_points])

    def kind_mask(self, kind: str) -> np.ndarray:
        """Boolean mask of the control points of one kind."""
        return np.array([cp.kind == kind for cp in self.control_points], dtype=bool)

    def total_weight(self) -> float:
        """Weight of all bodies, N."""
        return self.gravity * sum(b.mass for b in self.bodies)

    def _weight_load(self, b: Body) -> np.ndarray:
        """Generalized gravity load of one body (z is down).

        A body without a vertical DOF (e.g. a guide magnet that follows its
        brackets vertically) hangs its weight, shared equally, on the other
        ends of its connections.
        """
        load = np.zeros(self.n_dof)
        weight = b.mass * self.gravity
        if "z" in b.dofs:
            load[b.dof_index("z")] = weight
            return load
        ends = [(c.body_b, c.point_b) if c.body_a == b.name else (c.body_a, c.point_a)
                for c in self.connections if b.name in (c.body_a, c.body_b)]
        carriers = [(other, p) for other, p in ends if "z" in self.body(other).dofs]
        if not carriers:
            raise ConfigError(self.source, f"bodies[{self.bodies.index(b)}].dofs",
                              f"body {b.name!r} has no z DOF and no connection to carry its weight")
        for other, p in carriers:
            load += weight / len(carriers) * self.point_jacobian(self.body(other), p)[1]
        return load

    # ------------------------------------------------------------------ assembly
    def assemble(self) -> None:
        """Build DOF labels, M, K, C and the control point Jacobians."""
        self.n_dof = sum(len(b.dofs) for b in self.bodies)
        self.dof_labels = [f"{b.name}.{d}" for b in self.bodies for d in b.dofs]
        self.mass = np.zeros(self.n_dof)
        self.gravity_force = np.zeros(self.n_dof)
        for b in self.bodies:
            for d in b.dofs:
                i = b.dof_index(d)
                self.mass[i] = b.mass if d in ("z", "y") else b.inertia[_INERTIA_OF[d]]
        for b in self.bodies:
            self.gravity_force += self._weight_load(b)
        self.K = np.zeros((self.n_dof, self.n_dof))
        self.C = np.zeros((self.n_dof, self.n_dof))
        for c in self.connections:
            rel = (self.point_jacobian(self.body(c.body_b), c.point_b)
                   - self.point_jacobian(self.body(c.body_a), c.point_a))
            self.K += rel.T @ np.diag(c.stiffness) @ rel
            self.C += rel.T @ np.diag(c.damping) @ rel
        m = self.n_cp
        self.gap_rows = np.zeros((m, self.n_dof))
        self.lateral_rows = np.zeros((m, self.n_dof))
        self.gap_sign = np.zeros(m)
        self.track_channel = np.zeros(m, dtype=np.int64)
        for cp in self.control_points:
            jac = self.point_jacobian(self.body(cp.body), cp.position)
            if cp.kind == "levitation":
                # gap = delta0 + u_z - h: the magnet hangs below its rail
                sign, channel, row = 1.0, 0, jac[1]
            else:
                # left magnet faces a rail on its left: gap = delta0 - u_y + y_rail
                sign, channel, row = (-1.0 if cp.side == "left" else 1.0), 1, jac[0]
            self.gap_sign[cp.id] = sign
            self.track_channel[cp.id] = channel
            self.gap_rows[cp.id] = sign * row
            self.lateral_rows[cp.id] = jac[0]
        self.sensor_rows = np.vstack([self.point_jacobian(b, b.sensor) for b in self.bodies])


# ---------------------------------------------------------------------- loading
def available_vehicles() -> list[str]:
    """Names of the vehicle files shipped with the package."""
    return packaged_names("maglev_sim", "vehicles")


def load_vehicle(name_or_path: str | Path, base_dir: Path | None = None) -> VehicleModel:
    """Load and assemble a vehicle by package name (``hs77``) or YAML path.

    Relative paths are resolved against ``base_dir`` (e.g. the scenario's folder).
    """
    return build_vehicle(*load_named_yaml("maglev_sim", "vehicles", name_or_path, base_dir, "vehicle", "vehicle"))


def build_vehicle(data: dict, source: str) -> VehicleModel:
    """Validate a parsed vehicle mapping and assemble the model."""
    root = Fields(data, source)
    name = root.string("name")
    root.raw("description", "")
    gravity = root.number("gravity", 9.81, positive=True)
    mags = root.sub("magnets")
    magnets = {kind: _magnet(mags.sub(kind), kind) for kind in KINDS if mags.has(kind)}
    mags.finish()
    if not magnets:
        raise mags.error("levitation", "missing required field")
    bodies = _bodies(root)
    names = {b.name for b in bodies}
    connections = [_connection(f, names) for f in root.items("connections")]
    cps = _control_points(root, names, bodies, magnets)
    root.finish()
    if not cps:
        raise ConfigError(source, "control_points", "at least one control point is required")
    model = VehicleModel(name=name, source=source, gravity=gravity, bodies=bodies,
                         connections=connections, control_points=cps, magnets=magnets)
    model.assemble()
    return model


def _check_name(f: Fields, key: str) -> str:
    value = f.string(key)
    if not _NAME_RE.match(value):
        raise f.error(key, f"must match {_NAME_RE.pattern} (it becomes part of ROS names), got {value!r}")
    return value


def _bodies(root: Fields) -> list[Body]:
    bodies: list[Body] = []
    first = 0
    for f in root.items("bodies"):
        name = _check_name(f, "name")
        if any(b.name == name for b in bodies):
            raise f.error("name", f"duplicate body name {name!r}")
        dofs = f.raw("dofs")
        if (not isinstance(dofs, list) or not dofs or len(set(dofs)) != len(dofs)
                or any(d not in DOF_NAMES for d in dofs)):
            raise f.error("dofs", f"must be a non-empty list of distinct names from {list(DOF_NAMES)}, got {dofs!r}")
        mass = f.number("mass", positive=True)
        needs_inertia = any(d in _INERTIA_OF for d in dofs)
        inertia = f.vector("inertia", 3, ... if needs_inertia else (0.0, 0.0, 0.0))
        for d in dofs:
            if d in _INERTIA_OF and inertia[_INERTIA_OF[d]] <= 0.0:
                raise f.error("inertia", f"inertia for {d} must be > 0, got {inertia[_INERTIA_OF[d]]}")
        position = f.vector("position", 3)
        sensor = f.vector("sensor", 3, position)
        f.finish()
        bodies.append(Body(name, mass, inertia, position, tuple(dofs), sensor, first))
        first += len(dofs)
    if not bodies:
        raise root.error("bodies", "at least one body is required")
    return bodies


def _yz(f: Fields, key: str) -> tuple[float, float]:
    sub = f.sub(key, {})
    value = (sub.number("y", 0.0, nonnegative=True), sub.number("z", 0.0, nonnegative=True))
    sub.finish()
    return value


def _connection(f: Fields, names: set[str]) -> Connection:
    name = f.string("name")
    ends = []
    for end in ("a", "b"):
        body = f.string(f"body_{end}")
        if body not in names:
            raise f.error(f"body_{end}", f"unknown body {body!r}")
        ends.append(body)
    if ends[0] == ends[1]:
        raise f.error("body_b", "a connection needs two different bodies")
    if f.has("point"):
        pa = pb = f.vector("point", 3)
    else:
        pa, pb = f.vector("point_a", 3), f.vector("point_b", 3)
    k, c = _yz(f, "stiffness"), _yz(f, "damping")
    if k == (0.0, 0.0):
        raise f.error("stiffness", "at least one of y, z must be > 0")
    f.finish()
    return Connection(name, ends[0], pa, ends[1], pb, k, c)


def _control_points(root: Fields, names: set[str], bodies: list[Body],
                    magnets: dict[str, MagnetData]) -> list[ControlPoint]:
    cps: list[ControlPoint] = []
    for i, f in enumerate(root.items("control_points")):
        body = f.string("body")
        if body not in names:
            raise f.error("body", f"unknown body {body!r}")
        kind = f.choice("kind", KINDS)
        if kind not in magnets:
            raise f.error("kind", f"no magnets.{kind} data in this vehicle file")
        side = f.choice("side", SIDES)
        position = f.vector("position", 3)
        b = next(bb for bb in bodies if bb.name == body)
        need = ("z", "theta") if kind == "levitation" else ("y", "psi")
        if need[0] not in b.dofs:
            raise f.error("body", f"a {kind} point needs a body with DOF {need[0]!r}")
        half = "front" if position[0] >= b.position[0] else "rear"
        default = f"cp{i:02d}_{body}_{half}"
        name = f.string("name", default)
        if not _NAME_RE.match(name) or any(c.name == name for c in cps):
            raise f.error("name", f"must be a unique identifier, got {name!r}")
        f.finish()
        cps.append(ControlPoint(i, name, kind, body, side, position))
    return cps


def _magnet(f: Fields, kind: str) -> MagnetData:
    values = dict(
        kind=kind,
        nominal_gap=f.number("nominal_gap", positive=True),
        turns=f.number("turns", positive=True),
        pole_area=f.number("pole_area", positive=True),
        resistance=f.number("resistance", positive=True),
        voltage_limit=f.number("voltage_limit", positive=True),
        current_limit_factor=f.number("current_limit_factor", 2.0, positive=True),
    )
    if kind == "guidance":
        values["bias_current"] = f.number("bias_current", positive=True)
    lateral = f.choice("lateral_model", ("none", "arctan"), "none")
    values["lateral_model"] = lateral
    if lateral == "arctan":
        values["pole_width"] = f.number("pole_width", positive=True)
    if f.has("permanent_magnet"):
        pm = f.sub("permanent_magnet")
        values["pm_coercivity"] = pm.number("coercivity", positive=True)
        values["pm_relative_permeability"] = pm.number("relative_permeability", positive=True)
        values["pm_bias_fraction"] = _fraction(pm, "bias_fraction")
        pm.finish()
    if f.has("superconducting"):
        sc = f.sub("superconducting")
        values["sc_turns"] = sc.number("turns", positive=True)
        values["sc_bias_fraction"] = _fraction(sc, "bias_fraction")
        sc.finish()
    f.finish()
    return MagnetData(**values)


def _fraction(f: Fields, key: str) -> float:
    value = f.number(key, positive=True)
    if value >= 1.0:
        raise f.error(key, f"must be in (0, 1), got {value}")
    return value


# Body kinds the monitor selects channels by, from the naming convention of
# the vehicle files (carbody, bogie1, smag3L, gmag2R, mod4L).
BODY_KINDS = {"carbody": "carbody", "bogie": "bogie", "frame": "frame", "smag": "suspension_magnet",
              "gmag": "guide_magnet", "mod": "module"}


def body_kind(name: str) -> str:
    """The kind of a body from its name's leading letters (``smag3L`` -> suspension_magnet)."""
    prefix = re.match(r"[a-z]+", name)
    return BODY_KINDS.get(prefix.group(0) if prefix else "", "body")
