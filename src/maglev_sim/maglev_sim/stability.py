"""Linearised closed-loop stability check of vehicle + magnets + cascade PIDs.

The plant (bodies, magnets, coils) is linearised numerically about its
static equilibrium on a smooth track, ``dy/dt = A y + B u``; the controllers
are linear away from their limits. Two checks are made:

* continuous time: the PID law applied continuously; all eigenvalues of the
  closed loop must have negative real part;
* sampled: the plant discretised with zero-order hold over the control
  period and the controller's discrete update exactly as :class:`CascadePID`
  runs it; all eigenvalues must lie inside the unit circle. This is the one
  that matches the simulation (and catches current loops too fast for the
  sampling rate).

Over a flexible guideway the sampled check follows the run's coupling
scheme: ``monolithic`` discretises vehicle and beam together (the physics);
``staggered`` discretises them as the co-simulation steps them (the vehicle
over a period with the rail drifting at its last rate, the beam over the
same period from the forces at its start), so it predicts whether the
exchange itself is stable.

Run ``stability_check <vehicle> [--gains FILE] [--magnet-type T] [--kp X]
[--guideway NAME|FILE] [--scheme staggered|monolithic]``.
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from scipy.linalg import expm

from maglev_common.validation import ConfigError
from maglev_control.gains import GainSet, build_params, load_gains

from .simulation import Simulation, SimulationSettings
from .vehicle import load_vehicle

__all__ = ["StabilityReport", "check_stability", "closed_loop_matrices", "main"]

MARGIN = 1e-6  # eigenvalues closer than this to the boundary count as unstable


@dataclass(frozen=True)
class StabilityReport:
    """Eigenvalue summary of one vehicle / magnet type / gain set."""

    vehicle: str
    magnet_type: str
    continuous_eigenvalues: np.ndarray
    discrete_eigenvalues: np.ndarray
    control_period: float
    sampling: str = "ZOH"  #: how the sampled loop was discretised (with a guideway: its exchange scheme)

    @property
    def max_real_part(self) -> float:
        """Largest real part of the continuous closed loop, 1/s."""
        return float(self.continuous_eigenvalues.real.max())

    @property
    def spectral_radius(self) -> float:
        """Largest modulus of the sampled closed loop."""
        return float(np.abs(self.discrete_eigenvalues).max())

    @property
    def stable(self) -> bool:
        """Both the continuous and the sampled closed loop are asymptotically stable."""
        return self.max_real_part < -MARGIN and self.spectral_radius < 1.0 - MARGIN

    def least_damped(self, count: int = 5) -> list[tuple[float, float, float]]:
        """(frequency Hz, damping ratio, real part) of the least stable continuous modes."""
        ev = self.continuous_eigenvalues
        ev = ev[ev.imag >= 0.0]
        order = np.argsort(-ev.real)[:count]
        out = []
        for lam in ev[order]:
            wn = abs(lam)
            out.append((wn / (2 * np.pi), -lam.real / wn if wn > 0 else 1.0, lam.real))
        return out

    def summary(self) -> str:
        """Human-readable summary."""
        lines = [
            f"vehicle {self.vehicle}, magnet type {self.magnet_type}, "
            f"{self.continuous_eigenvalues.size} closed-loop states, control period "
            f"{self.control_period * 1e3:g} ms",
            f"continuous: max real part {self.max_real_part:+.4g} 1/s",
            f"sampled ({self.sampling}): spectral radius {self.spectral_radius:.6f}",
            "least stable modes (f Hz, damping ratio, real part 1/s):",
        ]
        lines += [f"  {f:9.3f}  {z:+.4f}  {r:+.4g}" for f, z, r in self.least_damped()]
        lines.append("STABLE" if self.stable else "UNSTABLE")
        return "\n".join(lines)


def _zero_order_hold(a: np.ndarray, b: np.ndarray, t: float) -> tuple[np.ndarray, np.ndarray]:
    """(Phi, Gamma) of ``dx/dt = A x + B u`` over ``t`` with ``u`` held."""
    size = a.shape[0]
    aug = np.zeros((size + b.shape[1], size + b.shape[1]))
    aug[:size, :size] = a * t
    aug[:size, size:] = b * t
    ex = expm(aug)
    return ex[:size, :size], ex[:size, size:]


def _free_beam_matrix(beam) -> np.ndarray:
    """d[q, qd]/dt of the unforced beam, read off ``Guideway.modal_acceleration``: one law, not two."""
    shape, nb = beam.q.shape, beam.q.size
    zero, unit = np.zeros(shape), np.eye(nb)
    matrix = np.zeros((2 * nb, 2 * nb))
    matrix[:nb, nb:] = unit
    for k in range(nb):
        matrix[nb:, k] = beam.modal_acceleration(unit[k].reshape(shape), zero, zero).ravel()
        matrix[nb:, nb + k] = beam.modal_acceleration(zero, unit[k].reshape(shape), zero).ravel()
    return matrix


def _staggered_plant(sim, a: np.ndarray, b: np.ndarray, t: float) -> tuple[np.ndarray, np.ndarray]:
    """(Phi, Gamma) of one staggered exchange step over the coupled state ``[y, q, qd]``.

    The vehicle integrates over the period with the rail's deflection drifting
    at its last rate (modal coordinates ``q + qd tau``, as the kernel extrapolates
    the answer); the beam integrates its own modes over the same period with the
    magnet forces of the period's start held.
    """
    ny = sim.y.size
    size = a.shape[0]
    nb = (size - ny) // 2
    drift = np.zeros((2 * nb, 2 * nb))
    drift[:nb, nb:] = np.eye(nb)
    vehicle = np.zeros((size, size))
    vehicle[:ny] = a[:ny]
    vehicle[ny:, ny:] = drift
    phi_vehicle, gam_vehicle = _zero_order_hold(vehicle, b, t)
    structure = _free_beam_matrix(sim.guideway.beam)
    phi_beam, gam_beam = _zero_order_hold(structure, np.eye(2 * nb), t)
    held_forcing = a[ny:].copy()  # the magnet forces' share of the beam rows, held over the period
    held_forcing[:, ny:] -= structure
    phi = np.vstack([phi_vehicle[:ny], gam_beam @ held_forcing])
    phi[ny:, ny:] += phi_beam
    gam = np.vstack([gam_vehicle[:ny], np.zeros((2 * nb, b.shape[1]))])
    return phi, gam


def closed_loop_matrices(sim, gains: GainSet) -> tuple[np.ndarray, np.ndarray]:
    """(continuous A_cl, discrete Phi_cl) over the state ``[y, integrals]``.

    The discrete loop follows the simulation's guideway scheme (see the module docstring).
    """
    a, b = sim.jacobians()
    n, m = sim.model.n_dof, sim.model.n_cp
    size = a.shape[0]
    gd = sim.model.gap_rows
    s_gap, s_rate = sim.gap_jacobians()
    s_acc = gd @ a[n:2 * n, :]
    s_cur = np.zeros((m, size))
    s_cur[:, 2 * n:2 * n + m] = np.eye(m)
    params = build_params(sim.layout, gains)
    col = lambda f: np.array([f(p) for p in params])  # noqa: E731
    kp, ki, kd, ka, kc = (col(lambda p, k=k: getattr(p.gains, k)) for k in ("kp", "ki", "kd", "ka", "kc"))
    r = col(lambda p: p.resistance)
    t = gains.control_period
    # u = (R + kc) i_ref - kc i, i_ref = kp e + kd de + ki c + ka a (deviations)
    gain_y = (r + kc)[:, None] * (kp[:, None] * s_gap + kd[:, None] * s_rate + ka[:, None] * s_acc) \
        - kc[:, None] * s_cur
    gain_c = np.diag((r + kc) * ki)
    a_cl = np.block([[a + b @ gain_y, b @ gain_c], [s_gap, np.zeros((m, m))]])
    # sampled: c+ = c + T e; u = gain_y y + gain_c c+ ; y+ = Phi y + Gamma u
    staggered = sim.guideway is not None and sim.guideway.scheme == "staggered"
    phi, gam = _staggered_plant(sim, a, b, t) if staggered else _zero_order_hold(a, b, t)
    c_next_y = t * s_gap
    u_y = gain_y + gain_c @ c_next_y
    phi_cl = np.block([[phi + gam @ u_y, gam @ gain_c], [c_next_y, np.eye(m)]])
    return a_cl, phi_cl


def check_stability(vehicle: str, gains: GainSet | str | None = None, magnet_type: str = "ems",
                    overrides: dict | None = None, guideway=None,
                    scheme: str = "monolithic") -> StabilityReport:
    """Eigenvalue check of ``vehicle`` (name or path) with ``gains`` (default: vehicle's set).

    ``guideway`` (a :class:`~maglev_sim.guideway.GuidewaySpec`, name or path) couples the
    vehicle at rest to a flexible guideway (e.g. a bench beam on springs): the
    linearisation then includes the beam's modes under the static vehicle, and
    ``scheme`` says how the sampled loop exchanges with them (``monolithic``:
    the coupled physics; ``staggered``: the co-simulation exchange the runs use
    by default).
    """

    model = load_vehicle(vehicle)
    gain_set = gains if isinstance(gains, GainSet) else load_gains(gains or model.name)
    gain_set = gain_set.for_magnet_type(magnet_type)
    if overrides:
        gain_set = gain_set.with_overrides(overrides)
    if isinstance(guideway, str):
        from .guideway import load_guideway

        guideway = load_guideway(guideway)
    sim = Simulation(model, SimulationSettings(magnet_type=magnet_type,
                                               control_period=gain_set.control_period,
                                               guideway=guideway, guideway_scheme=scheme))
    a_cl, phi_cl = closed_loop_matrices(sim, gain_set)
    return StabilityReport(vehicle=model.name, magnet_type=magnet_type,
                           continuous_eigenvalues=np.linalg.eigvals(a_cl),
                           discrete_eigenvalues=np.linalg.eigvals(phi_cl),
                           control_period=gain_set.control_period,
                           sampling="ZOH" if guideway is None else f"ZOH, {scheme} guideway exchange")


def main(argv: Sequence[str] | None = None) -> int:
    """CLI: print the eigenvalue summary; exit 0 when stable, 1 when unstable, 2 on bad input."""

    parser = argparse.ArgumentParser(prog="stability_check", description=__doc__.split("\n\n")[0])
    parser.add_argument("vehicle", help="packaged vehicle name (hs77, ls20) or vehicle YAML path")
    parser.add_argument("--gains", help="gain set name or YAML path (default: the vehicle's)")
    parser.add_argument("--magnet-type", default="ems", choices=("ems", "ems_pm", "ems_sc"))
    for key in ("kp", "ki", "kd", "ka", "kc"):
        parser.add_argument(f"--{key}", type=float, help=f"override {key} of the levitation points")
    parser.add_argument("--guideway", help="packaged guideway name or guideway YAML path (default: rigid)")
    parser.add_argument("--scheme", default="monolithic", choices=("monolithic", "staggered"),
                        help="how the sampled loop exchanges with the guideway (default: monolithic)")
    args = parser.parse_args(argv)
    overrides = {k: getattr(args, k) for k in ("kp", "ki", "kd", "ka", "kc")
                 if getattr(args, k) is not None}
    try:
        report = check_stability(args.vehicle, args.gains, args.magnet_type,
                                 {"levitation": overrides} if overrides else None,
                                 guideway=args.guideway, scheme=args.scheme)
    except ConfigError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    print(report.summary())
    return 0 if report.stable else 1


if __name__ == "__main__":
    sys.exit(main())
