"""Vehicle assembly: DOF counts, matrix properties, statics and energy conservation."""

from __future__ import annotations

import numpy as np
import pytest

from maglev_sim import kernel
from maglev_sim.magnets import build_coils, current_for_force
from maglev_sim.simulation import Simulation, SimulationSettings, static_equilibrium
from maglev_sim.vehicle import MU0, load_vehicle


@pytest.mark.parametrize(("name", "n_dof", "n_cp", "n_lev"), [("hs77", 77, 52, 28), ("ls20", 35, 20, 20)])
def test_counts(name: str, n_dof: int, n_cp: int, n_lev: int) -> None:
    model = load_vehicle(name)
    assert model.n_dof == n_dof
    assert model.n_cp == n_cp
    assert int(model.kind_mask("levitation").sum()) == n_lev
    assert [cp.id for cp in model.control_points] == list(range(n_cp))


@pytest.mark.parametrize("name", ["hs77", "ls20"])
def test_matrices_symmetric_semidefinite(name: str) -> None:
    model = load_vehicle(name)
    assert np.all(model.mass > 0)
    np.testing.assert_allclose(model.K, model.K.T, atol=1e-6 * np.abs(model.K).max())
    np.testing.assert_allclose(model.C, model.C.T, atol=1e-6 * np.abs(model.C).max())
    ev = np.linalg.eigvalsh(model.K)
    assert ev.min() > -1e-6 * ev.max()


def test_rigid_modes_are_free() -> None:
    """A rigid motion of the whole hs77 vehicle strains no spring (K r = 0)."""
    model = load_vehicle("hs77")
    for dof in ("z", "y"):
        r = np.zeros(model.n_dof)
        for b in model.bodies:
            i = b.dof_index(dof)
            if i is not None:
                r[i] = 1.0
        assert np.abs(model.K @ r).max() < 1e-6


@pytest.mark.parametrize("name", ["hs77", "ls20"])
@pytest.mark.parametrize("magnet_type", ["ems", "ems_pm", "ems_sc"])
def test_static_equilibrium_carries_weight(name: str, magnet_type: str) -> None:
    model = load_vehicle(name)
    coils = build_coils(model, magnet_type)
    q, i = static_equilibrium(model, coils)
    sim = Simulation(model, SimulationSettings(magnet_type=magnet_type))
    frame = sim.sample()
    np.testing.assert_allclose(frame.gap, coils.nominal_gap, atol=1e-9)
    assert abs(sim.total_levitation_force() / model.total_weight() - 1.0) < 1e-3
    assert np.abs(frame.accel).max() < 1e-6


def test_ems_nominal_current_matches_analytic() -> None:
    """i0 = 2 delta0 sqrt(F0 / (mu0 N^2 A)) from each point's own static load."""
    model = load_vehicle("hs77")
    sim = Simulation(model, SimulationSettings())
    lev = model.kind_mask("levitation")
    mag = model.magnets["levitation"]
    f0 = sim.sample().force[lev]
    analytic = 2 * mag.nominal_gap * np.sqrt(f0 / (MU0 * mag.turns**2 * mag.pole_area))
    np.testing.assert_allclose(sim.i_static[lev], analytic, rtol=1e-9)
    # mean load sits at the equal-share value, mean current near it (about 35 A)
    mean_i = current_for_force(model.total_weight() / 28, mag.nominal_gap, MU0 * mag.pole_area,
                               mag.turns, 0.0, 0.0)
    assert abs(sim.i_static[lev].mean() / mean_i - 1) < 0.02
    np.testing.assert_allclose(sim.i_static[~lev], model.magnets["guidance"].bias_current, rtol=1e-6)


@pytest.mark.parametrize("name", ["hs77", "ls20"])
def test_undamped_mechanics_conserves_energy(name: str) -> None:
    """Without damping and magnets the assembled M, K conserve energy for 10 s."""
    model = load_vehicle(name)
    sim = Simulation(model, SimulationSettings(mechanical_only=True, duration=10.0, gap_max_factor=1e6))
    rng = np.random.default_rng(3)
    n = model.n_dof
    # small amplitudes: the free rigid-body modes drift and must not reach the rail in 10 s
    y = np.concatenate([rng.normal(0, 1e-5, n), rng.normal(0, 1e-5, n), sim.i_static])
    system = sim.system
    fpre = system.fpre
    system.fpre = np.zeros(n)  # free vibration about q = 0
    try:
        energy = lambda yy: 0.5 * yy[n:2 * n] @ (model.mass * yy[n:2 * n]) + 0.5 * yy[:n] @ model.K @ yy[:n]  # noqa: E731
        e0 = energy(y)
        deriv, work = np.zeros_like(y), np.zeros((4, model.n_cp))
        u = np.zeros(model.n_cp)
        for step in range(10000):
            status, _, _ = kernel.advance(y, step * 1e-3, u, 4, 2.5e-4, deriv, work, *system.args())
            assert status == kernel.STATUS_OK
        assert abs(energy(y) / e0 - 1.0) < 1e-3
    finally:
        system.fpre = fpre
