"""Flexible guideway: simply supported spans (or a bench beam on springs) by modal superposition.

Pure numpy, no ROS. A guideway file (``guideways/*.yaml``) describes the
spans; :class:`Guideway` holds the modal state and advances it with
:meth:`Guideway.step` from the magnet loads at given track positions. That
step is the whole guideway side of a co-simulation: the in-process
simulation calls it (``staggered`` scheme) exactly as a separate guideway
node would, with loads and positions in and rail deflection and its rate
at each load point out. The ``monolithic`` scheme instead integrates the
modal coordinates together with the vehicle in one RK4 state
(:class:`GuidewayCoupling`); it is the reference the staggered scheme
converges to.

Model (per span of length L, bending stiffness EI, mass per metre m,
modal damping ratio zeta): shapes ``phi_n(s) = sin(n pi s / L)``, modal mass
``m L / 2``, ``omega_n = (n pi / L)^2 sqrt(EI / m)``,
``q'' + 2 zeta omega q' + omega^2 q = (1 / M) sum_k p_k phi_n(s_k)``.
A bench is one rigid beam of mass M on springs of total stiffness K: one
mode, shape 1 over its length, ``omega = sqrt(K / M)``. Deflection is
counted from the dead-load state, positive along the load direction of its
channel: vertical +z (down), lateral +y (left). A levitation magnet pulls
its rail down with its force; a guidance magnet pulls its rail toward
itself (``load = sign * F`` with the gap sign of the point, so that the
gap shrinks by ``sign * w``). Points off every span see a rigid rail.

YAML::

    name: ls20_girder
    description: free text
    type: spans                 # spans | bench
    spans:
      lengths: [25.0]           # m, repeated in turn along the track
      count: 3                  # optional; absent = as many as the run needs
      start: 30.0               # m, track position of the first support (default 0)
    mass_per_metre: 4775.0      # kg/m, girder plus secondary dead load
    vertical: {EI: 4.2e10}      # N m^2
    lateral: {EI: 2.0e10}       # optional: guidance points load lateral bending
    modes: 10                   # modes per span and direction
    damping_ratio: 0.02
    window_behind: 2            # spans behind the vehicle still integrated (ringing)

    type: bench
    bench: {mass: 5000.0, stiffness: 2.0e7, start: -10.0, length: 20.0}
    damping_ratio: 0.02

The time step is exact for loads held over the step (zero-order hold of each
mode's forcing, applied at the loads' mid-step positions), so the guideway
step is unconditionally stable and its only error is the co-simulation lag.
"""

from __future__ import annotations

import bisect
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numba
import numpy as np

from maglev_common.validation import ConfigError, Fields, load_named_yaml, packaged_names

from . import kernel

__all__ = [
    "DIRECTIONS",
    "SCHEMES",
    "Guideway",
    "GuidewayCoupling",
    "GuidewaySpec",
    "available_guideways",
    "build_guideway",
    "load_guideway",
]

DIRECTIONS = ("vertical", "lateral")  # index = kernel track channel of the loading points
SCHEMES = ("staggered", "monolithic")
_MAX_SPANS = 100_000
_jit = numba.njit(cache=True, nogil=True)


# ------------------------------------------------------------------------ compiled core
@_jit
def _locate(starts, lengths, x):
    """(span index clipped to the layout, position in it, whether x lies on it)."""
    lo, hi = 0, starts.shape[0]
    while hi - lo > 1:  # last start <= x
        mid = (lo + hi) // 2
        if starts[mid] <= x:
            lo = mid
        else:
            hi = mid
    s = x - starts[lo]
    return lo, s, 0.0 <= s <= lengths[lo]


@_jit
def _shape(bench, n, s, length):
    """phi_n and d phi_n / dx at ``s`` on a span (bench: the rigid beam, 1 and 0)."""
    if bench:
        return 1.0, 0.0
    k = (n + 1) * math.pi / length
    return math.sin(k * s), k * math.cos(k * s)


@_jit
def modal_step(q, qd, mf, maps, mass, starts, lengths, bench, slot, behind, loads, x, dt, vel,
               w, rate):
    """The guideway step (see :meth:`Guideway.step`): advance the modal state ``q, qd``
    (directions, spans, modes) over ``dt`` with point ``loads`` held at their mid-step
    positions, then write deflection and rate at the end positions into ``w, rate``.
    Modal forces of the step go to ``mf``. Only the spans from ``behind`` spans behind the
    rearmost point to the foremost one are integrated (the sliding window); returns that
    window's span range (lo, hi)."""
    p11, p12, p21, p22, g1, g2 = maps
    nd, nj, nm = q.shape
    m = x.shape[0]
    jmin, jmax = nj, -1
    for k in range(m):
        for xx in (x[k], x[k] + vel * dt):
            j, _, _ = _locate(starts, lengths, xx)
            jmin, jmax = min(jmin, j), max(jmax, j)
    lo, hi = max(0, jmin - behind), jmax + 1
    mf[:] = 0.0
    for k in range(m):
        d = slot[k]
        if d < 0:
            continue
        j, s, on = _locate(starts, lengths, x[k] + 0.5 * vel * dt)
        if not on:
            continue
        for n in range(nm):
            mf[d, j, n] += loads[k] * _shape(bench, n, s, lengths[j])[0]
    for d in range(nd):
        for j in range(lo, hi):
            for n in range(nm):
                a = mf[d, j, n] / mass[d, j, n]
                q0, v0 = q[d, j, n], qd[d, j, n]
                q[d, j, n] = p11[d, j, n] * q0 + p12[d, j, n] * v0 + g1[d, j, n] * a
                qd[d, j, n] = p21[d, j, n] * q0 + p22[d, j, n] * v0 + g2[d, j, n] * a
    for k in range(m):
        w[k] = 0.0
        rate[k] = 0.0
        d = slot[k]
        if d < 0:
            continue
        j, s, on = _locate(starts, lengths, x[k] + vel * dt)
        if not on:
            continue
        for n in range(nm):
            phi, dphi = _shape(bench, n, s, lengths[j])
            w[k] += q[d, j, n] * phi
            rate[k] += qd[d, j, n] * phi + vel * q[d, j, n] * dphi
    return lo, hi


@_jit
def _capture(work, par, sign, speed, t, loads, x):
    """Loads and positions at the start of an exchange step (forces of the state at t)."""
    for k in range(loads.shape[0]):
        loads[k] = sign[k] * work[2, k]
        x[k] = par[k, kernel.P_X0] + speed * t


@_jit
def apply_deflection(t1, y, u, deriv, work, scratch, n, m, minv, fpre, kmat, cmat, gmat, jmat, par,
                     ipar, speed, track, magnets_on, w, rate):
    """The vehicle's side of an exchange: the guideway's answer ``w, rate`` (valid from
    ``t1``) goes to the kernel's columns and the derivative and per-point values are
    evaluated again with it. Returns the kernel status of the state."""
    for k in range(m):
        par[k, kernel.P_GW] = w[k]
        par[k, kernel.P_GWRATE] = rate[k]
        par[k, kernel.P_GWT0] = t1
    kernel.rhs(t1, y, u, scratch, work, n, m, minv, fpre, kmat, cmat, gmat, jmat, par, ipar,
               speed, track, magnets_on)
    for r in range(scratch.shape[0]):
        deriv[r] = scratch[r]
    return kernel._check(work, par, m)


@_jit
def _exchange(t, period, y, u, deriv, work, scratch, n, m, minv, fpre, kmat, cmat, gmat, jmat,
              par, ipar, speed, track, magnets_on, gw):
    """Guideway step over [t, t + period] from the captured loads (:func:`modal_step`), then
    :func:`apply_deflection` of its answer: the two halves a guideway node splits."""
    q, qd, mf, maps, mass, starts, lengths, bench, slot, behind, loads, x, w, rate = gw
    modal_step(q, qd, mf, maps, mass, starts, lengths, bench, slot, behind, loads, x, period,
               speed, w, rate)
    return apply_deflection(t + period, y, u, deriv, work, scratch, n, m, minv, fpre, kmat, cmat,
                            gmat, jmat, par, ipar, speed, track, magnets_on, w, rate)


@_jit
def run_loop_staggered(y, step0, nsteps, period, nsub, h, deriv, work, n, m, minv, fpre, kmat,
                       cmat, gmat, jmat, par, ipar, speed, track, magnets_on, smat, pid, integral,
                       every, rec, u_hold, scratch, sign, gw):
    """:func:`kernel.run_loop` one control step at a time with the guideway exchange after
    each (the staggered scheme, compiled). ``u_hold`` stands in for the held voltages in
    the re-evaluation (it only affects the current derivative, which no sample reads)."""
    loads, x = gw[10], gw[11]
    nrec = 0
    for j in range(nsteps):
        step = step0 + j
        t = step * period
        _capture(work, par, sign, speed, t, loads, x)
        sub = (rec[0][nrec:], rec[1][nrec:], rec[2][nrec:], rec[3][nrec:], rec[4][nrec:],
               rec[5][nrec:], rec[6][nrec:], rec[7][nrec:], rec[8][nrec:], rec[9][nrec:])
        status, k, _, done, got = kernel.run_loop(
            y, step, 1, period, nsub, h, deriv, work, n, m, minv, fpre, kmat, cmat, gmat, jmat,
            par, ipar, speed, track, magnets_on, smat, pid, integral, every, sub)
        nrec += got
        if status != kernel.STATUS_OK:
            return status, k, j + 1, done, nrec
        status, k = _exchange(t, period, y, u_hold, deriv, work, scratch, n, m, minv, fpre, kmat,
                              cmat, gmat, jmat, par, ipar, speed, track, magnets_on, gw)
        if status != kernel.STATUS_OK:
            return status, k, j + 1, nsub, nrec
    return kernel.STATUS_OK, -1, nsteps, nsub, nrec


@dataclass(frozen=True)
class GuidewaySpec:
    """A validated guideway file."""

    name: str
    source: str
    description: str
    kind: str  # spans | bench
    lengths: tuple[float, ...]
    count: int | None
    start: float
    mass_per_metre: float  # spans; bench: beam mass / length
    bending_stiffness: dict[str, float]  # direction -> EI (spans); absent direction = rigid
    modes: int
    damping_ratio: float
    window_behind: int = 2
    bench_mass: float = 0.0
    bench_stiffness: float = 0.0

    @property
    def directions(self) -> tuple[str, ...]:
        """Flexible directions."""
        if self.kind == "bench":
            return ("vertical",)
        return tuple(d for d in DIRECTIONS if d in self.bending_stiffness)

    def omega(self, direction: str, length: float) -> np.ndarray:
        """Circular frequencies (rad/s) of the modes of one span of ``length``."""
        if self.kind == "bench":
            return np.array([math.sqrt(self.bench_stiffness / self.bench_mass)])
        n = np.arange(1, self.modes + 1)
        ei = self.bending_stiffness[direction]
        return (n * math.pi / length) ** 2 * math.sqrt(ei / self.mass_per_metre)

    def modal_mass(self, length: float) -> float:
        """Modal mass of every mode of one span, kg."""
        return self.bench_mass if self.kind == "bench" else self.mass_per_metre * length / 2.0

    def frequencies(self, direction: str = "vertical") -> np.ndarray:
        """Natural frequencies (Hz) of the first span."""
        return self.omega(direction, self.lengths[0]) / (2.0 * math.pi)

    def with_start(self, start: float) -> GuidewaySpec:
        """Copy with the first support (or the bench) at ``start``."""
        from dataclasses import replace

        return replace(self, start=float(start))


def available_guideways() -> list[str]:
    """Names of the guideway files shipped with the package."""
    return packaged_names("maglev_sim", "guideways")


def load_guideway(name_or_path: str | Path, base_dir: Path | None = None) -> GuidewaySpec:
    """Load a guideway by package name (``ls20_girder``) or YAML path."""
    return build_guideway(*load_named_yaml("maglev_sim", "guideways", name_or_path, base_dir,
                                           "guideway", "guideway"))


def build_guideway(data: dict, source: str) -> GuidewaySpec:
    """Validate a parsed guideway mapping."""
    f = Fields(data, source)
    name = f.string("name")
    description = str(f.raw("description", ""))
    kind = f.choice("type", ("spans", "bench"))
    zeta = f.number("damping_ratio", 0.02, nonnegative=True)
    if zeta >= 1.0:
        raise f.error("damping_ratio", f"must be < 1 (underdamped modes), got {zeta}")
    if kind == "bench":
        b = f.sub("bench")
        mass = b.number("mass", positive=True)
        stiffness = b.number("stiffness", positive=True)
        start = b.number("start", 0.0)
        length = b.number("length", positive=True)
        b.finish()
        f.finish()
        return GuidewaySpec(name, source, description, kind, (length,), 1, start, mass / length,
                            {}, 1, zeta, 0, mass, stiffness)
    s = f.sub("spans")
    lengths = s.raw("lengths")
    if not isinstance(lengths, list) or not lengths:
        raise s.error("lengths", f"must be a non-empty list of span lengths, got {lengths!r}")
    lengths = tuple(Fields({"v": v}, source, s.where(f"lengths[{i}]")).number("v", positive=True)
                    for i, v in enumerate(lengths))
    count = s.integer("count", None, minimum=1) if s.raw("count", None) is not None else None
    start = s.number("start", 0.0)
    s.finish()
    mass = f.number("mass_per_metre", positive=True)
    ei = {}
    for d in DIRECTIONS:
        if f.has(d):
            sub = f.sub(d)
            ei[d] = sub.number("EI", positive=True)
            sub.finish()
    if "vertical" not in ei:
        raise f.error("vertical", "missing required field")
    modes = f.integer("modes", 10, minimum=1)
    behind = f.integer("window_behind", 2, minimum=0)
    f.finish()
    return GuidewaySpec(name, source, description, kind, lengths, count, start, mass, ei, modes,
                        zeta, behind)


def _zoh(omega: np.ndarray, zeta: float, dt: float) -> tuple[np.ndarray, ...]:
    """Exact one-step maps of ``q'' + 2 zeta w q' + w^2 q = a`` with ``a`` held.

    Returns (P11, P12, P21, P22, G1, G2): ``q+ = P11 q + P12 q' + G1 a``,
    ``q'+ = P21 q + P22 q' + G2 a``.
    """
    wd = omega * math.sqrt(1.0 - zeta * zeta)
    e = np.exp(-zeta * omega * dt)
    c, s = np.cos(wd * dt), np.sin(wd * dt)
    p11 = e * (c + zeta * omega / wd * s)
    p12 = e * s / wd
    p21 = -e * omega * omega / wd * s
    p22 = e * (c - zeta * omega / wd * s)
    return p11, p12, p21, p22, (1.0 - p11) / (omega * omega), p12


class Guideway:
    """Modal state of the spans under a run and the pure step of the guideway.

    ``channels`` (one per load point): 0 vertical, 1 lateral. ``extent``
    (x_min, x_max) is the stretch of track the load points will cover; spans
    are laid out over it. State arrays ``q``/``qd`` have shape (directions,
    spans, modes); rigid directions have no slot and always return zero.
    """

    def __init__(self, spec: GuidewaySpec, channels, extent: tuple[float, float]) -> None:
        self.spec = spec
        self.channels = np.asarray(channels, dtype=np.int64)
        self.starts, self.lengths = self._layout(extent)
        self._start_list = self.starts.tolist()
        dirs = spec.directions
        self._slot = np.array([dirs.index(d) if d in dirs else -1 for d in DIRECTIONS])
        self.point_slot = self._slot[self.channels]
        nd, nj = len(dirs), self.starts.size
        nm = 1 if spec.kind == "bench" else spec.modes
        self.omega = np.zeros((nd, nj, nm))
        self.mass = np.ones((nd, nj, nm))
        for i, d in enumerate(dirs):
            for j, length in enumerate(self.lengths):
                self.omega[i, j] = spec.omega(d, length)
                self.mass[i, j] = spec.modal_mass(length)
        self.n_modes = nm
        self._mid = np.ones(nm) if spec.kind == "bench" else np.sin(0.5 * np.arange(1, nm + 1) * math.pi)
        self._nmode = np.arange(1, nm + 1) * math.pi
        self._zoh_dt = None
        self.last_window = (0, 0)  # span range [lo, hi) the last step integrated
        self._zoh_maps: tuple[np.ndarray, ...] = ()
        self.q = None
        self.reset()

    # ---------------------------------------------------------------- layout
    def _layout(self, extent: tuple[float, float]) -> tuple[np.ndarray, np.ndarray]:
        spec = self.spec
        if spec.kind == "bench":
            return np.array([spec.start]), np.array([spec.lengths[0]])
        starts, lengths = [], []
        x = spec.start
        j = 0
        while x < extent[1] and (spec.count is None or j < spec.count):
            length = spec.lengths[j % len(spec.lengths)]
            if x + length > extent[0]:
                starts.append(x)
                lengths.append(length)
            x += length
            j += 1
            if j > _MAX_SPANS:
                raise ConfigError(spec.source, "spans", f"more than {_MAX_SPANS} spans over the run")
        if not starts:  # the run never reaches the guideway: one span out of reach
            starts, lengths = [extent[1] + 1.0], [spec.lengths[0]]
        return np.array(starts), np.array(lengths)

    @property
    def n_spans(self) -> int:
        """Spans laid out over the run."""
        return self.starts.size

    def reset(self) -> None:
        """Guideway at rest in its dead-load state."""
        if getattr(self, "q", None) is None:
            self.q = np.zeros_like(self.omega)
            self.qd = np.zeros_like(self.omega)
            self.modal_force = np.zeros_like(self.omega)
        self.q[...] = 0.0
        self.qd[...] = 0.0
        self.modal_force[...] = 0.0
        self.time = 0.0

    # ---------------------------------------------------------------- shapes
    def shapes(self, positions) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """(span index, on-guideway mask, phi (m, modes), d phi / dx) at track ``positions``."""
        x = np.asarray(positions, dtype=np.float64)
        j = np.clip(np.searchsorted(self.starts, x, side="right") - 1, 0, self.n_spans - 1)
        s = x - self.starts[j]
        length = self.lengths[j]
        on = (s >= 0.0) & (s <= length) & (self.point_slot >= 0)
        if self.spec.kind == "bench":
            phi = on[:, None].astype(np.float64)
            return j, on, phi, np.zeros_like(phi)
        k = self._nmode[None, :] / length[:, None]
        arg = k * s[:, None]
        phi = np.where(on[:, None], np.sin(arg), 0.0)
        dphi = np.where(on[:, None], k * np.cos(arg), 0.0)
        return j, on, phi, dphi

    def window(self, *position_sets) -> tuple[int, int]:
        """Span range [lo, hi) integrated for loads at these positions (sliding window)."""
        if self.spec.kind == "bench":
            return 0, 1
        lo = min(float(np.min(p)) for p in position_sets)
        hi = max(float(np.max(p)) for p in position_sets)
        last = self.n_spans - 1  # span index of x: the last start <= x, clipped to the layout (monotone in x)
        j_lo = min(max(bisect.bisect_right(self._start_list, lo) - 1, 0), last)
        j_hi = min(max(bisect.bisect_right(self._start_list, hi) - 1, 0), last)
        return max(0, j_lo - self.spec.window_behind), j_hi + 1

    # ---------------------------------------------------------------- pure pieces
    def modal_forces(self, loads, positions, lo: int, hi: int) -> np.ndarray:
        """Modal forces (directions, hi - lo, modes) of point ``loads`` at ``positions``."""
        j, on, phi, _ = self.shapes(positions)
        nd, width = self.q.shape[0], hi - lo
        out = np.zeros((nd * width, self.n_modes))
        sel = on & (j >= lo) & (j < hi)
        idx = self.point_slot[sel] * width + (j[sel] - lo)
        np.add.at(out, idx, np.asarray(loads)[sel, None] * phi[sel])
        return out.reshape(nd, width, self.n_modes)

    def evaluate(self, q: np.ndarray, qd: np.ndarray, positions, velocity: float = 0.0
                 ) -> tuple[np.ndarray, np.ndarray]:
        """Deflection ``w`` and its rate along a point moving at ``velocity``
        (``w_t + v w_x``) at ``positions`` for modal state (q, qd)."""
        j, on, phi, dphi = self.shapes(positions)
        slot = np.maximum(self.point_slot, 0)
        qk, qdk = q[slot, j], qd[slot, j]
        w = np.einsum("kn,kn->k", qk, phi)
        rate = np.einsum("kn,kn->k", qdk, phi) + velocity * np.einsum("kn,kn->k", qk, dphi)
        return w, rate

    def deflection(self, positions, velocity: float = 0.0) -> tuple[np.ndarray, np.ndarray]:
        """(w, w_dot) at the load points' ``positions`` in the current state."""
        return self.evaluate(self.q, self.qd, positions, velocity)

    def step(self, loads, positions, dt: float, velocity: float = 0.0
             ) -> tuple[np.ndarray, np.ndarray]:
        """Advance ``dt`` with point ``loads`` (N, one per load point, along its channel's +axis)
        held, the points starting at track ``positions`` and moving at ``velocity``.

        Returns (w, w_dot) at the points' positions at the end of the step.
        This is the co-simulation step: the state it needs lives in this object.
        """
        gw = self.compiled(dt)
        gw[10][:] = loads
        gw[11][:] = positions
        self.last_window = modal_step(*gw[:12], float(dt), float(velocity), gw[12], gw[13])
        self.time += dt
        return gw[12].copy(), gw[13].copy()

    def compiled(self, dt: float) -> tuple:
        """The state and maps handed to :func:`modal_step` (arrays shared with this object;
        slots 10-13 are the loads, positions, w and rate buffers)."""
        if self._zoh_dt != dt:
            self._zoh_maps = _zoh(self.omega, self.spec.damping_ratio, dt)
            self._zoh_dt = dt
            m = self.channels.size
            self._buffers = (np.zeros(m), np.zeros(m), np.zeros(m), np.zeros(m))
        return (self.q, self.qd, self.modal_force, self._zoh_maps, self.mass, self.starts,
                self.lengths, self.spec.kind == "bench", self.point_slot,
                0 if self.spec.kind == "bench" else self.spec.window_behind, *self._buffers)

    def midspan(self, lo: int, hi: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Vertical mid-span deflection and acceleration of spans [lo, hi) in the current
        state (the acceleration from the modal forces of the last step), with their starts."""
        q, qd, f = self.q[0, lo:hi], self.qd[0, lo:hi], self.modal_force[0, lo:hi]
        om = self.omega[0, lo:hi]
        qdd = f / self.mass[0, lo:hi] - (2.0 * self.spec.damping_ratio) * om * qd - om * om * q
        return self.starts[lo:hi], q @ self._mid, qdd @ self._mid

    def set_static(self, loads, positions) -> None:
        """Put the guideway at rest in static equilibrium under ``loads`` (modal statics)."""
        lo, hi = 0, self.n_spans
        f = self.modal_forces(loads, positions, lo, hi)
        self.q[...] = f / (self.mass * self.omega ** 2)
        self.qd[...] = 0.0
        self.modal_force[...] = f

    def modal_acceleration(self, q: np.ndarray, qd: np.ndarray, f: np.ndarray, lo: int = 0,
                           hi: int | None = None) -> np.ndarray:
        """q'' of spans [lo, hi) for state (q, qd) and modal forces ``f`` of that range."""
        sl = slice(lo, hi)
        om = self.omega[:, sl]
        return f / self.mass[:, sl] - 2.0 * self.spec.damping_ratio * om * qd - om * om * q

    def response(self, x: float, direction: str = "vertical") -> tuple[float, float, float]:
        """Deflection, velocity and acceleration of the guideway at fixed track position ``x``
        (the acceleration from the modal forces of the last step)."""
        if direction not in self.spec.directions:
            return 0.0, 0.0, 0.0
        slot = self.spec.directions.index(direction)
        j = int(np.clip(np.searchsorted(self.starts, x, side="right") - 1, 0, self.n_spans - 1))
        s = x - self.starts[j]
        if not 0.0 <= s <= self.lengths[j]:
            return 0.0, 0.0, 0.0
        phi = (np.ones(1) if self.spec.kind == "bench"
               else np.sin(self._nmode * s / self.lengths[j]))
        q, qd = self.q[slot, j], self.qd[slot, j]
        qdd = self.modal_acceleration(self.q, self.qd, self.modal_force)[slot, j]
        return float(q @ phi), float(qd @ phi), float(qdd @ phi)


# ------------------------------------------------------------------------ coupling
@dataclass
class GuidewayCoupling:
    """A :class:`Guideway` under a :class:`~maglev_sim.simulation.Simulation`'s control points.

    Owns the exchange: the kernel sees each point's deflection and rate in the
    ``P_GW*`` columns of its parameter matrix (a straight line in time from
    the exchange time), and the guideway sees ``sign * force`` at each point's
    track position ``x0 + v t``.
    """

    sim: Any
    spec: GuidewaySpec
    scheme: str = "staggered"
    beam: Guideway = field(init=False)

    def __post_init__(self) -> None:
        if self.scheme not in SCHEMES:
            raise ValueError(f"guideway scheme must be one of {SCHEMES}, got {self.scheme!r}")
        self._k = kernel
        sim = self.sim
        par = sim.system.par
        self.sign = par[:, kernel.P_SIGN].copy()
        self.x0 = par[:, kernel.P_X0].copy()
        self.speed = float(sim.settings.speed)
        reach = self.speed * sim.settings.duration
        extent = (float(self.x0.min()) - 1.0, float(self.x0.max()) + reach + 1.0)
        self.beam = Guideway(self.spec, sim.model.track_channel, extent)
        self.lev = sim.model.kind_mask("levitation")
        self.u_hold = sim.nominal_voltage.copy()
        self._scratch = np.zeros(2 * sim.model.n_dof + sim.model.n_cp)

    def positions(self, t: float) -> np.ndarray:
        """Track positions of the control points at time ``t``."""
        return self.x0 + self.speed * t

    def loads(self, forces: np.ndarray) -> np.ndarray:
        """Rail loads along each channel's +axis from the magnet forces along the gap normal."""
        return self.sign * forces

    def _set_columns(self, w: np.ndarray, rate: np.ndarray, t: float) -> None:
        par, k = self.sim.system.par, self._k
        par[:, k.P_GW] = w
        par[:, k.P_GWRATE] = rate
        par[:, k.P_GWT0] = t

    def clear(self) -> None:
        """A rigid rail in the kernel's columns (before the initial state is evaluated)."""
        zero = np.zeros(self.sim.model.n_cp)
        self._set_columns(zero, zero, 0.0)

    def reset(self) -> None:
        """Guideway in static equilibrium under the vehicle's static forces; the vehicle
        lowered rigidly with it (exact for a bench, where every point sees the same rail)."""
        sim = self.sim
        self.beam.reset()
        x = self.positions(0.0)
        self.beam.set_static(self.loads(sim._work[2]), x)
        w, _ = self.beam.deflection(x, self.speed)
        on_lev = self.lev & (w != 0.0)
        if on_lev.any():
            shift = float(w[on_lev].mean())
            for b in sim.model.bodies:
                iz = b.dof_index("z")
                if iz is not None:
                    sim.y[iz] += shift
        w, rate = self.beam.deflection(x, self.speed)
        self._set_columns(w, rate, 0.0)
        sim._deriv, sim._work = _evaluate(sim, sim.y, sim.nominal_voltage, 0.0)

    # -------------------------------------------------------------- schemes
    def advance(self, u: np.ndarray, answer: tuple[np.ndarray, np.ndarray] | None = None
                ) -> tuple[int, int, int]:
        """One control period with voltages ``u``; returns the kernel's (status, point, substeps).

        ``answer`` (staggered only): the guideway's (w, rate) for this period, computed
        elsewhere (a guideway node) from :meth:`request`; None steps :attr:`beam` here."""
        if self.scheme == "staggered":
            return self._staggered(u, answer)
        if answer is not None:
            raise ValueError("a guideway answer from outside needs the staggered scheme")
        return self._monolithic(u)

    def request(self) -> tuple[np.ndarray, np.ndarray]:
        """Loads and positions of the exchange step starting now (the forces of the current
        state): what the guideway needs for its step. Views of the step buffers."""
        sim = self.sim
        gw = self.beam.compiled(sim.control_period)
        _capture(sim._work, sim.system.par, self.sign, self.speed, sim.time, gw[10], gw[11])
        return gw[10], gw[11]

    def _staggered(self, u: np.ndarray, answer: tuple[np.ndarray, np.ndarray] | None = None
                   ) -> tuple[int, int, int]:
        """Vehicle over the period with the guideway's last answer, then the guideway step
        from the forces at the period's start (:meth:`Guideway.step`, or ``answer``: what a
        guideway node computed from :meth:`request`), then its answer applied."""
        sim, k = self.sim, self._k
        t, period = sim.time, sim.control_period
        args = sim.system.args()
        if answer is None:
            loads, x = self.request()  # before the vehicle moves: the forces at the period's start
        status, kk, done = k.advance(sim.y, t, u, sim.substeps, sim.h, sim._deriv, sim._work, *args)
        if status != k.STATUS_OK:
            return status, kk, done
        w, rate = self.beam.step(loads, x, period, self.speed) if answer is None else answer
        status, kk = apply_deflection(t + period, sim.y, u, sim._deriv, sim._work, self._scratch,
                                      *args, np.ascontiguousarray(w, dtype=np.float64),
                                      np.ascontiguousarray(rate, dtype=np.float64))
        self.beam.time = t + period
        return status, kk, sim.substeps

    def run_fused(self, pid: tuple, integral: np.ndarray, nsteps: int, every: int, rec: tuple
                  ) -> tuple[int, int, int, int, int]:
        """Compiled staggered loop of ``nsteps`` control steps (see :func:`run_loop_staggered`)."""
        sim = self.sim
        gw = self.beam.compiled(sim.control_period)
        out = run_loop_staggered(sim.y, sim.step, nsteps, sim.control_period, sim.substeps, sim.h,
                                 sim._deriv, sim._work, *sim.system.args(), sim._smat, pid,
                                 integral, every, rec, self.u_hold, self._scratch, self.sign, gw)
        self.beam.time = (sim.step + out[2]) * sim.control_period
        return out

    def _monolithic(self, u: np.ndarray) -> tuple[int, int, int]:
        """Vehicle and the window's modal coordinates in one RK4 state."""
        sim, k, beam = self.sim, self._k, self.beam
        t0, h = sim.time, sim.h
        lo, hi = beam.window(self.positions(t0), self.positions(t0 + sim.control_period))
        n, m = sim.model.n_dof, sim.model.n_cp
        ny = sim.y.size
        shape = beam.q[:, lo:hi].shape
        size_b = int(np.prod(shape))
        state = np.concatenate([sim.y, beam.q[:, lo:hi].ravel(), beam.qd[:, lo:hi].ravel()])
        work = sim._work
        args = sim.system.args()
        par = sim.system.par

        def f(t: float, z: np.ndarray, out_y: np.ndarray) -> np.ndarray:
            q = np.zeros_like(beam.q)
            qd = np.zeros_like(beam.q)
            q[:, lo:hi] = z[ny:ny + size_b].reshape(shape)
            qd[:, lo:hi] = z[ny + size_b:].reshape(shape)
            x = self.positions(t)
            w, rate = beam.evaluate(q, qd, x, self.speed)
            self._set_columns(w, rate, t)
            k.rhs(t, z[:ny], u, out_y, work, *args)
            fm = beam.modal_forces(self.loads(work[2]), x, lo, hi)
            qdd = beam.modal_acceleration(q[:, lo:hi], qd[:, lo:hi], fm, lo, hi)
            self._last_modal_force = fm
            return np.concatenate([out_y, qd[:, lo:hi].ravel(), qdd.ravel()])

        buf = np.empty(ny)
        for step in range(sim.substeps):
            t = t0 + step * h
            k1 = f(t, state, buf)
            if step > 0:
                status, kk = k._check(work, par, m)
                if status != k.STATUS_OK:
                    return status, kk, step
            k2 = f(t + 0.5 * h, state + 0.5 * h * k1, buf)
            k3 = f(t + 0.5 * h, state + 0.5 * h * k2, buf)
            k4 = f(t + h, state + h * k3, buf)
            state = state + h / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4)
            cur = state[2 * n:ny]
            np.clip(cur, par[:, k.P_IMIN], par[:, k.P_IMAX], out=cur)
        sim.y[:] = state[:ny]
        beam.q[:, lo:hi] = state[ny:ny + size_b].reshape(shape)
        beam.qd[:, lo:hi] = state[ny + size_b:].reshape(shape)
        t1 = t0 + sim.substeps * h
        dz = f(t1, state, sim._deriv)
        sim._deriv[:] = dz[:ny]
        beam.modal_force[...] = 0.0
        beam.modal_force[:, lo:hi] = self._last_modal_force
        beam.time = t1
        status, kk = k._check(work, par, m)
        return status, kk, sim.substeps

    # -------------------------------------------------------------- linearisation
    def coupled_rhs(self, z: np.ndarray, u: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Derivative of ``z = [y, q_beam, qd_beam]`` (all spans, at rest positions, t = 0)
        and the per-point work array; for the eigenvalue check."""
        sim, k, beam = self.sim, self._k, self.beam
        ny = sim.y.size
        nb = beam.q.size
        q = z[ny:ny + nb].reshape(beam.q.shape)
        qd = z[ny + nb:].reshape(beam.q.shape)
        x = self.positions(0.0)
        w, rate = beam.evaluate(q, qd, x, self.speed)
        par = sim.system.par.copy()
        par[:, k.P_GW], par[:, k.P_GWRATE], par[:, k.P_GWT0] = w, rate, 0.0
        args = list(sim.system.args())
        args[8] = par
        out = np.zeros(ny)
        work = np.zeros((4, sim.model.n_cp))
        k.rhs(0.0, z[:ny], u, out, work, *args)
        fm = beam.modal_forces(self.loads(work[2]), x, 0, beam.n_spans)
        qdd = beam.modal_acceleration(q, qd, fm)
        return np.concatenate([out, qd.ravel(), qdd.ravel()]), work

    def state(self) -> np.ndarray:
        """Coupled state ``[y, q_beam, qd_beam]``."""
        return np.concatenate([self.sim.y, self.beam.q.ravel(), self.beam.qd.ravel()])


def _evaluate(sim, y: np.ndarray, u: np.ndarray, t: float) -> tuple[np.ndarray, np.ndarray]:
    from .simulation import evaluate

    return evaluate(sim.system, y, u, t)
