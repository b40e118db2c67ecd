"""Stepwise vehicle simulation with a sensor frame per control period.

The step sequence is the contract shared by the in-process runner and the
ROS network: at control step ``k`` the simulator publishes a
:class:`SensorFrame` (:meth:`Simulation.sample`), every controller turns its
own point's values into a voltage, and :meth:`Simulation.advance` integrates
one control period with those voltages held (zero-order hold). Nothing else
feeds the physics, so a distributed run fed the same voltages reproduces an
in-process run.

The model is written about the vehicle's nominal geometry (all gaps at
their nominal value when ``q = 0``) with gravity as a constant load; the
guidance magnets' bias forces are balanced by a preload of their primary
springs. The initial state is the static equilibrium at nominal gaps
(solved once, see :func:`static_equilibrium`), so a smooth track and the
default controllers leave the vehicle at rest.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, field
from typing import Any

import numpy as np

from . import kernel
from .magnets import CoilParameters, build_coils, current_for_force
from .sensors import SensorModel
from .track import TrackTable
from .vehicle import VehicleModel

__all__ = [
    "ControlPointLayout",
    "Event",
    "SensorFrame",
    "Simulation",
    "SimulationSettings",
    "smooth_table",
    "static_equilibrium",
]


@dataclass(frozen=True)
class SimulationSettings:
    """Everything the physics needs besides the vehicle (a scenario provides it)."""

    magnet_type: str = "ems"
    speed: float = 0.0  # m/s
    duration: float = 1.0  # s, sizes the track table
    control_period: float = 1.0e-3  # s
    substeps: int = 4  # physics steps per control period
    track: Any = None  # maglev_sim.track.Track or None (smooth)
    track_dx: float = 0.05  # m, track table resolution
    track_fade_in: float = 0.0  # s, irregularities ramp in smoothly over this time
    gap_max_factor: float = 3.0  # gap above factor * nominal = levitation lost
    initial_drop: float = 0.0  # m, rigid downward offset of the whole vehicle at t = 0
    mechanical_only: bool = False  # switch magnet forces off (matrix checks)
    linearised: bool = False  # twin: magnet force and coil linearised at the operating point
    sensors: Any = None  # maglev_sim.sensors.SensorConfig or None (ideal sensors)
    guideway: Any = None  # maglev_sim.guideway.GuidewaySpec or None (rigid)
    guideway_scheme: str = "staggered"  # staggered | monolithic (see guideway.py)


@dataclass(frozen=True)
class ControlPointLayout:
    """What a controller or monitor needs to know about one control point."""

    id: int
    name: str
    kind: str
    body: str
    side: str
    x: float
    y: float
    z: float
    nominal_gap: float
    nominal_current: float
    resistance: float
    voltage_limit: float
    current_min: float
    current_max: float

    def to_dict(self) -> dict[str, Any]:
        """Plain mapping (for JSON sidecars and layout messages)."""
        return asdict(self)


@dataclass(frozen=True)
class SensorFrame:
    """Sensor values of all control points at one control step.

    Per control point (index = control point id): ``gap`` (m), ``gap_rate``
    (m/s), ``accel`` (absolute acceleration of the magnet at the point along
    the gap-opening direction, m/s^2), ``current`` (A), ``force`` (magnet
    force along the gap normal, N) and ``force_lateral`` (N, arctan model
    only). Per body (file order): ``body_accel_z``/``body_accel_y`` at the
    body's sensor point (m/s^2, z down, y left).
    """

    step: int
    time: float
    gap: np.ndarray
    gap_rate: np.ndarray
    accel: np.ndarray
    current: np.ndarray
    force: np.ndarray
    force_lateral: np.ndarray
    body_accel_z: np.ndarray
    body_accel_y: np.ndarray


@dataclass(frozen=True)
class Event:
    """Something the run must report: contact, lost levitation, divergence."""

    kind: str  # contact | levitation_lost | nonfinite
    step: int
    time: float
    control_point: int
    name: str
    gap: float

    def to_dict(self) -> dict[str, Any]:
        """Plain mapping for the results sidecar."""
        return asdict(self)

    def __str__(self) -> str:
        return (f"{self.kind} at t = {self.time:.4f} s (step {self.step}) on control point "
                f"{self.control_point} {self.name}, gap = {self.gap * 1e3:.3f} mm")


_EVENT_KINDS = {kernel.STATUS_CONTACT: "contact", kernel.STATUS_LOST: "levitation_lost",
                kernel.STATUS_NONFINITE: "nonfinite"}


def smooth_table(x_start: float = -1.0e3, x_end: float = 1.0e3) -> TrackTable:
    """Track table of a perfectly smooth track (zeros), for statics and tests."""
    z = np.zeros((2, 2))
    return TrackTable(x_start, x_end - x_start, z, z, z, z)


@dataclass
class _System:
    """Arrays handed to the compiled kernel (built once per simulation)."""

    n: int
    m: int
    minv: np.ndarray
    fpre: np.ndarray
    kmat: tuple
    cmat: tuple
    gmat: tuple
    jmat: tuple
    par: np.ndarray
    ipar: np.ndarray
    speed: float
    track: tuple
    magnets_on: bool
    extra: dict = field(default_factory=dict)

    def args(self) -> tuple:
        return (self.n, self.m, self.minv, self.fpre, self.kmat, self.cmat, self.gmat,
                self.jmat, self.par, self.ipar, self.speed, self.track, self.magnets_on)


def _track_tuple(table, fade: float = 0.0) -> tuple:
    return (float(table.x0), float(table.dx),
            np.ascontiguousarray(table.vertical, dtype=np.float64),
            np.ascontiguousarray(table.vertical_slope, dtype=np.float64),
            np.ascontiguousarray(table.lateral, dtype=np.float64),
            np.ascontiguousarray(table.lateral_slope, dtype=np.float64), float(fade))


def build_system(model: VehicleModel, coils: CoilParameters, *, speed: float, table,
                 gap_max_factor: float, damping: bool = True,
                 magnets_on: bool = True, fade: float = 0.0,
                 operating_current: np.ndarray | None = None) -> _System:
    """Kernel arrays for ``model`` with ``coils`` on ``table`` at ``speed``.

    With ``operating_current`` the magnets are the linearised twin about it and
    the nominal gaps, without the converter's voltage and current limits.
    """
    m = model.n_cp
    par = np.zeros((m, kernel.N_PAR))
    par[:, kernel.P_DELTA0] = coils.nominal_gap
    par[:, kernel.P_SIGN] = model.gap_sign
    par[:, kernel.P_C] = coils.c
    par[:, kernel.P_N] = coils.turns
    par[:, kernel.P_MMF] = coils.bias_mmf
    par[:, kernel.P_GX] = coils.g_extra
    par[:, kernel.P_R] = coils.resistance
    par[:, kernel.P_IMIN] = coils.current_min
    par[:, kernel.P_IMAX] = coils.current_max
    par[:, kernel.P_UMAX] = coils.voltage_limit
    par[:, kernel.P_W] = coils.pole_width
    par[:, kernel.P_X0] = model.cp_array("x")
    par[:, kernel.P_GAPMAX] = gap_max_factor * coils.nominal_gap
    if operating_current is not None:
        par[:, kernel.P_LIN] = 1.0
        par[:, kernel.P_I0] = operating_current
        par[:, kernel.P_IMIN], par[:, kernel.P_IMAX], par[:, kernel.P_UMAX] = -np.inf, np.inf, np.inf
    ipar = np.stack([model.track_channel, model.cp_array("rail")], axis=1).astype(np.int64)
    # guidance bias forces are carried by preloaded primary springs
    f_bias = coils.c * (coils.turns * coils.bias_current) ** 2 / (2.0 * coils.nominal_gap) ** 2
    fpre = model.gravity_force + model.gap_rows.T @ f_bias
    lateral = model.lateral_rows * (coils.pole_width > 0.0)[:, None]
    return _System(
        n=model.n_dof, m=m, minv=1.0 / model.mass, fpre=fpre, kmat=kernel.csr(model.K),
        cmat=kernel.csr(model.C if damping else np.zeros_like(model.C)),
        gmat=kernel.csr(model.gap_rows), jmat=kernel.csr(lateral), par=par, ipar=ipar,
        speed=float(speed), track=_track_tuple(table, fade), magnets_on=magnets_on)


def evaluate(system: _System, y: np.ndarray, u: np.ndarray, t: float = 0.0
             ) -> tuple[np.ndarray, np.ndarray]:
    """Derivative of ``y`` and the (4, m) per-point gap/rate/force work array."""
    out = np.zeros_like(y)
    work = np.zeros((4, system.m))
    kernel.rhs(t, y, u, out, work, *system.args())
    return out, work


def static_equilibrium(model: VehicleModel, coils: CoilParameters,
                       tol: float = 1e-10, max_iter: int = 30) -> tuple[np.ndarray, np.ndarray]:
    """Displacements ``q`` and currents ``i`` with every body at rest and every gap nominal.

    Newton iteration on ``[force balance (n); gap - nominal (m)]`` over the
    unknowns ``[q (n); i (m)]``; with one gap condition per control point the
    problem is determinate even though the vehicle floats freely.
    """
    system = build_system(model, coils, speed=0.0, table=smooth_table(), gap_max_factor=1e9)
    n, m = model.n_dof, model.n_cp
    mass = model.mass
    f0 = model.total_weight() / max(1, int(model.kind_mask("levitation").sum()))
    guess = np.where(model.kind_mask("levitation"),
                     current_for_force(f0, coils.nominal_gap, coils.c, coils.turns,
                                       coils.bias_mmf, coils.g_extra),
                     coils.bias_current)
    z = np.concatenate([np.zeros(n), guess])
    scale = np.concatenate([np.full(n, 1e-6), np.full(m, 1e-3)])

    def residual(zz: np.ndarray) -> np.ndarray:
        y = np.concatenate([zz[:n], np.zeros(n), zz[n:]])
        der, work = evaluate(system, y, np.zeros(m))
        return np.concatenate([der[n:2 * n] * mass / model.total_weight(),
                               (work[0] - coils.nominal_gap) / coils.nominal_gap])

    for _ in range(max_iter):
        r = residual(z)
        if np.max(np.abs(r)) < tol:
            break
        jac = np.empty((n + m, n + m))
        for j in range(n + m):
            dz = np.zeros(n + m)
            dz[j] = scale[j]
            jac[:, j] = (residual(z + dz) - residual(z - dz)) / (2.0 * scale[j])
        z = z - np.linalg.solve(jac, r)
    else:
        raise RuntimeError("static equilibrium did not converge")
    return z[:n], z[n:]


class Simulation:
    """Vehicle + magnets + coils stepped one control period at a time.

    ``settings`` may be a :class:`SimulationSettings` or any object with a
    ``settings`` attribute holding one (a loaded scenario).
    """

    def __init__(self, model: VehicleModel, settings: Any = None) -> None:
        settings = getattr(settings, "settings", settings) or SimulationSettings()
        self.model = model
        self.settings: SimulationSettings = settings
        self.coils = build_coils(model, settings.magnet_type)
        self.q_static, self.i_static = static_equilibrium(model, self.coils)
        self.control_period = float(settings.control_period)
        self.substeps = int(settings.substeps)
        self.h = self.control_period / self.substeps
        table = self._table()
        self.system = build_system(model, self.coils, speed=settings.speed, table=table,
                                   gap_max_factor=settings.gap_max_factor,
                                   damping=not settings.mechanical_only,
                                   magnets_on=not settings.mechanical_only,
                                   fade=settings.track_fade_in, operating_current=self._operating_current())
        self.layout = [self._layout(cp.id) for cp in model.control_points]
        self.sensors = None if settings.sensors is None else SensorModel(
            settings.sensors, self.layout, len(model.bodies), self.control_period)
        self._smat = kernel.csr(model.sensor_rows)
        self.nominal_voltage = self.coils.resistance * self.i_static
        self.guideway = None
        if settings.guideway is not None:
            from .guideway import GuidewayCoupling

            self.guideway = GuidewayCoupling(self, settings.guideway, settings.guideway_scheme)
        self.reset()

    # -------------------------------------------------------------- set-up
    def _operating_current(self) -> np.ndarray | None:
        """The linearised twin's operating currents (static equilibrium), None for the full model."""
        return self.i_static if self.settings.linearised else None

    def _table(self):
        track = self.settings.track
        xs = self.model.cp_array("x")
        x_start = float(xs.min()) - 5.0
        x_end = float(xs.max()) + self.settings.speed * self.settings.duration + 5.0
        if track is None or not getattr(track, "components", ()):
            return smooth_table(x_start, x_end)
        return track.tabulate(x_start, x_end, self.settings.track_dx)

    def _layout(self, k: int) -> ControlPointLayout:
        cp = self.model.control_points[k]
        c = self.coils
        return ControlPointLayout(
            id=cp.id, name=cp.name, kind=cp.kind, body=cp.body, side=cp.side,
            x=cp.position[0], y=cp.position[1], z=cp.position[2],
            nominal_gap=float(c.nominal_gap[k]), nominal_current=float(self.i_static[k]),
            resistance=float(c.resistance[k]), voltage_limit=float(c.voltage_limit[k]),
            current_min=float(c.current_min[k]), current_max=float(c.current_max[k]))

    def initial_state(self) -> np.ndarray:
        """State at t = 0: static equilibrium, optionally dropped as a rigid whole."""
        n = self.model.n_dof
        q = self.q_static.copy()
        for b in self.model.bodies:
            iz = b.dof_index("z")
            if iz is not None:
                q[iz] += self.settings.initial_drop
        return np.concatenate([q, np.zeros(n), self.i_static])

    def reset(self) -> None:
        """Back to the initial state at step 0."""
        self.y = self.initial_state()
        self.step = 0
        self.finished = False
        self.events: list[Event] = []
        if self.guideway is not None:
            self.guideway.clear()  # the rail of a previous run must not shape the initial state
        self._deriv, self._work = evaluate(self.system, self.y, self.nominal_voltage, 0.0)
        if self.sensors is not None:
            self.sensors.reset()
        if self.guideway is not None:
            self.guideway.reset()

    # -------------------------------------------------------------- stepping
    @property
    def time(self) -> float:
        """Simulated time of the current step, s."""
        return self.step * self.control_period

    @property
    def n_cp(self) -> int:
        """Number of control points."""
        return self.model.n_cp

    def sample(self) -> SensorFrame:
        """Sensor frame of the current state as the sensors read it (the truth without ``sensors``).

        The readings of a step are a function of the step alone: sampling twice gives the same frame.
        """
        return self.measure(self.sample_truth())

    def measure(self, truth: SensorFrame) -> SensorFrame:
        """What the sensors read of the true frame ``truth`` (``truth`` itself without sensors)."""
        return truth if self.sensors is None else self.sensors.measure(truth)

    def sample_truth(self) -> SensorFrame:
        """True sensor frame of the current state (no side effects)."""
        n, m = self.model.n_dof, self.model.n_cp
        accel = np.empty(m)
        body = np.empty(2 * len(self.model.bodies))
        kernel.frame_values(self.y, self._deriv, self._work, n, m, self.system.gmat, self._smat,
                            accel, body)
        return SensorFrame(
            step=self.step, time=self.time, gap=self._work[0].copy(),
            gap_rate=self._work[1].copy(), accel=accel,
            current=self.y[2 * n:].copy(), force=self._work[2].copy(),
            force_lateral=self._work[3].copy(), body_accel_z=body[1::2].copy(),
            body_accel_y=body[0::2].copy())

    def guideway_request(self) -> tuple[np.ndarray, np.ndarray]:
        """(loads, positions) the guideway steps from over the coming period (staggered
        scheme): what a separate guideway node needs, with the period and the speed."""
        if self.guideway is None or self.guideway.scheme != "staggered":
            raise RuntimeError("only a staggered flexible guideway is stepped apart from the vehicle")
        loads, x = self.guideway.request()
        return loads.copy(), x.copy()

    def advance(self, voltages, guideway_answer: tuple[np.ndarray, np.ndarray] | None = None
                ) -> list[Event]:
        """Integrate one control period with ``voltages`` (V, one per control point) held.

        ``guideway_answer``: the rail's (w, w_dot) at the control points at the
        period's end, from a guideway stepped elsewhere (``Guideway.step`` of
        :meth:`guideway_request`); None steps the simulation's own guideway.
        Returns the events of this period (empty when all is well); after an
        event the simulation is finished and further calls raise.
        """
        if self.finished:
            raise RuntimeError("simulation already ended: " + "; ".join(map(str, self.events)))
        u = np.asarray(voltages, dtype=np.float64)
        if u.shape != (self.model.n_cp,):
            raise ValueError(f"expected {self.model.n_cp} voltages, got shape {u.shape}")
        if self.guideway is not None:
            status, k, done = self.guideway.advance(u, guideway_answer)
        elif guideway_answer is not None:
            raise ValueError("a guideway answer for a run on a rigid guideway")
        else:
            status, k, done = kernel.advance(self.y, self.time, u, self.substeps, self.h,
                                             self._deriv, self._work, *self.system.args())
        if status == kernel.STATUS_OK:
            self.step += 1
            return []
        # the work array holds the offending state; report it and stop cleanly
        return self._fail(status, k, done)

    def _run_coupled(self, bank: Any, nsteps: int, every: int, rec: tuple) -> tuple[list[Event], int]:
        """:meth:`run_with_bank` for the monolithic scheme (a Python RK4 over vehicle and
        beam modes; the reference, not fast), with the bank's compiled control law."""
        n, m = self.model.n_dof, self.model.n_cp
        accel, body, u, i_cmd = np.empty(m), np.empty(2 * len(self.model.bodies)), np.empty(m), np.empty(m)
        nrec = 0
        for _ in range(nsteps):
            kernel.frame_values(self.y, self._deriv, self._work, n, m, self.system.gmat,
                                self._smat, accel, body)
            cur = self.y[2 * n:].copy()
            kernel.pid_update(self._work[0], self._work[1], accel, cur, bank.table, bank.integral, u, i_cmd)
            if self.step % every == 0 and nrec < rec[0].shape[0]:
                values = (self.time, self._work[0], self._work[1], accel, cur, u, self._work[2],
                          self._work[3], body[1::2], body[0::2])
                for arr, value in zip(rec, values, strict=True):
                    arr[nrec] = value
                nrec += 1
            events = self.advance(u)
            if events:
                return events, nrec
        return [], nrec

    def _fail(self, status: int, k: int, done: int) -> list[Event]:
        """Record an event for the step just integrated and finish the run."""
        self.step += 1
        self.finished = True
        event = Event(kind=_EVENT_KINDS[status], step=self.step,
                      time=(self.step - 1) * self.control_period + done * self.h,
                      control_point=int(k), name=self.model.control_points[k].name,
                      gap=float(self._work[0, k]))
        self.events.append(event)
        return [event]

    def run_with_bank(self, bank: Any, nsteps: int, every: int, rec: tuple) -> tuple[list[Event], int]:
        """Compiled equivalent of ``nsteps`` x (sample, ``bank.update``, advance).

        ``bank`` is a ``maglev_control.pid.PIDBank`` (its integrals are updated
        in place); frames of steps divisible by ``every`` go into ``rec`` (see
        :func:`kernel.run_loop`). Returns (events, frames recorded).
        """
        if self.finished:
            raise RuntimeError("simulation already ended")
        if self.sensors is not None:
            raise RuntimeError("the compiled loop feeds the controllers the truth: with sensors use sample/advance")
        if self.guideway is not None and self.guideway.scheme == "monolithic":
            return self._run_coupled(bank, nsteps, every, rec)
        pid = bank.table
        if self.guideway is not None:
            status, k, steps, done, nrec = self.guideway.run_fused(pid, bank.integral, nsteps,
                                                                   every, rec)
        else:
            status, k, steps, done, nrec = kernel.run_loop(
                self.y, self.step, nsteps, self.control_period, self.substeps, self.h,
                self._deriv, self._work, *self.system.args(), self._smat, pid, bank.integral,
                every, rec)
        if status == kernel.STATUS_OK:
            self.step += steps
            return [], nrec
        self.step += steps - 1
        return self._fail(status, k, done), nrec

    def _coupled_jacobians(self) -> tuple[np.ndarray, np.ndarray]:
        gw = self.guideway
        self.reset()
        z0 = gw.state()
        u0 = self.nominal_voltage
        n, m, nb = self.model.n_dof, self.model.n_cp, gw.beam.q.size
        scale = np.concatenate([np.full(n, 1e-7), np.full(n, 1e-6), np.full(m, 1e-4),
                                np.full(nb, 1e-7), np.full(nb, 1e-6)])
        return _central_jacobians(lambda z, u: gw.coupled_rhs(z, u)[0], z0, u0, scale)

    def gap_jacobians(self) -> tuple[np.ndarray, np.ndarray]:
        """Rows of the gap and gap rate over the linearised state (see :meth:`jacobians`)."""
        n, m = self.model.n_dof, self.model.n_cp
        gd = self.model.gap_rows
        if self.guideway is None:
            size = 2 * n + m
            s_gap, s_rate = np.zeros((m, size)), np.zeros((m, size))
            s_gap[:, :n] = gd
            s_rate[:, n:2 * n] = gd
            return s_gap, s_rate
        self.reset()
        z0 = self.guideway.state()
        s_gap, s_rate = np.zeros((m, z0.size)), np.zeros((m, z0.size))
        for j in range(z0.size):
            d = np.zeros(z0.size)
            d[j] = 1e-7
            hi = self.guideway.coupled_rhs(z0 + d, self.nominal_voltage)[1]
            lo = self.guideway.coupled_rhs(z0 - d, self.nominal_voltage)[1]
            s_gap[:, j] = (hi[0] - lo[0]) / 2e-7
            s_rate[:, j] = (hi[1] - lo[1]) / 2e-7
        return s_gap, s_rate

    # -------------------------------------------------------------- analysis
    def total_levitation_force(self) -> float:
        """Sum of the vertical magnet forces of the levitation points, N."""
        lev = self.model.kind_mask("levitation")
        return float(self._work[2][lev].sum())

    def body_displacement(self) -> np.ndarray:
        """DOF displacements relative to the static equilibrium."""
        return self.y[:self.model.n_dof] - self.q_static

    def jacobians(self, rel_step: float = 1e-6) -> tuple[np.ndarray, np.ndarray]:
        """Linearised plant ``dy/dt = A dy + B du`` about the static equilibrium (smooth track).

        Over a flexible guideway the state is ``[y, q_beam, qd_beam]`` about the
        initial (static) state of the coupled system (the simulation is reset).
        """
        if self.guideway is not None:
            return self._coupled_jacobians()
        system = build_system(self.model, self.coils, speed=0.0, table=smooth_table(),
                              gap_max_factor=1e9, damping=not self.settings.mechanical_only,
                              magnets_on=not self.settings.mechanical_only,
                              operating_current=self._operating_current())
        y0 = np.concatenate([self.q_static, np.zeros(self.model.n_dof), self.i_static])
        u0 = self.nominal_voltage
        n, m = self.model.n_dof, self.model.n_cp
        scale = np.concatenate([np.full(n, 1e-7), np.full(n, 1e-6), np.full(m, 1e-4)])
        return _central_jacobians(lambda y, u: evaluate(system, y, u)[0], y0, u0, scale)


def _central_jacobians(f, y0: np.ndarray, u0: np.ndarray, scale: np.ndarray
                       ) -> tuple[np.ndarray, np.ndarray]:
    """Central differences of ``f(y, u)``: (df/dy with steps ``scale``, df/du with 1 mV)."""
    size, m = y0.size, u0.size
    a = np.empty((size, size))
    for j in range(size):
        d = np.zeros(size)
        d[j] = scale[j]
        a[:, j] = (f(y0 + d, u0) - f(y0 - d, u0)) / (2 * scale[j])
    b = np.zeros((size, m))
    for j in range(m):
        du = np.zeros(m)
        du[j] = 1e-3
        b[:, j] = (f(y0, u0 + du) - f(y0, u0 - du)) / 2e-3
    return a, b

