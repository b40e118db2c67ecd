"""Flexible guideway: the beam alone against closed forms, the coupled vehicle (seeds 003, 004)."""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest
from simtools import scenario_from

from maglev_common.validation import ConfigError
from maglev_sim.guideway import Guideway, available_guideways, build_guideway, load_guideway
from maglev_sim.guideway_sweep import load_grid, main, run_grid
from maglev_sim.runner import run
from maglev_sim.stability import check_stability


def _span(length=25.0, ei=4.22e10, mass=4775.0, modes=10, zeta=0.0, count=1):
    return build_guideway({"name": "t", "type": "spans", "spans": {"lengths": [length], "count": count},
                           "mass_per_metre": mass, "vertical": {"EI": ei}, "modes": modes,
                           "damping_ratio": zeta}, "<test>")


def _bench(mass: float, stiffness: float):
    return build_guideway({"name": "b", "type": "bench", "damping_ratio": 0.02,
                           "bench": {"mass": mass, "stiffness": stiffness, "start": -10.0, "length": 20.0}},
                          "<test>")


# ---------------------------------------------------------------- data
def test_packaged_guideways_and_girder_frequencies() -> None:
    """Every packaged file loads; the seed 001 girder has 7.47 Hz vertical, 5.16 Hz lateral (3 %)."""
    assert {"ls20_girder", "hs77_guideway", "seed004_bench"} <= set(available_guideways())
    for name in available_guideways():
        load_guideway(name)
    girder = load_guideway("ls20_girder")
    assert abs(girder.frequencies("vertical")[0] / 7.47 - 1.0) < 0.03
    assert abs(girder.frequencies("lateral")[0] / 5.16 - 1.0) < 0.03
    assert girder.lengths == (25.0,) and girder.count == 3 and girder.modes == 10


@pytest.mark.parametrize(("patch", "field"), [
    ({"vertical": {"EI": -1.0}}, "vertical.EI"),
    ({"damping_ratio": 1.5}, "damping_ratio"),
    ({"spans": {"lengths": []}}, "spans.lengths"),
    ({"stiffnes": 1.0}, "stiffnes"),
])
def test_bad_guideway_names_the_field(patch: dict, field: str) -> None:
    data = {"name": "t", "type": "spans", "spans": {"lengths": [25.0]}, "mass_per_metre": 4775.0,
            "vertical": {"EI": 4.22e10}, **patch}
    with pytest.raises(ConfigError) as err:
        build_guideway(data, "g.yaml")
    assert err.value.field == field


def test_scenario_with_unknown_guideway_names_the_field() -> None:
    with pytest.raises(ConfigError) as err:
        scenario_from({"vehicle": "ls20", "speed_kmh": 0.0, "duration": 1.0, "guideway": "nonesuch"})
    assert err.value.field == "guideway"


# ---------------------------------------------------------------- beam alone
def test_free_vibration_follows_n_squared_law() -> None:
    """Free vibration from a mixed initial state: spectral peaks at n^2 f1 (n = 1..4)."""
    spec = _span(modes=4)
    beam = Guideway(spec, [0], (0.0, 25.0))
    beam.q[0, 0] = [1e-3, 5e-4, 3e-4, 2e-4]
    dt, steps = 2e-3, 4096
    x = np.array([0.31 * 25.0])
    w = np.empty(steps)
    for i in range(steps):
        w[i] = beam.step(np.zeros(1), x, dt)[0][0]
    spec_w = np.abs(np.fft.rfft(w * np.hanning(steps)))
    freqs = np.fft.rfftfreq(steps, dt)
    f1 = (math.pi / 25.0) ** 2 * math.sqrt(4.22e10 / 4775.0) / (2 * math.pi)
    for n in range(1, 5):
        band = (freqs > 0.9 * n * n * f1) & (freqs < 1.1 * n * n * f1)
        i = np.flatnonzero(band)[np.argmax(spec_w[band])]
        a, b, c = np.log(spec_w[i - 1:i + 2])
        peak = freqs[i] + 0.5 * (a - c) / (a - 2 * b + c) * (freqs[1] - freqs[0])
        assert abs(peak / (n * n * f1) - 1.0) < 2e-3, (n, peak)


def test_static_uniform_load_mid_span_deflection() -> None:
    """Uniform load q: w(L/2) = 5 q L^4 / (384 EI), by modal statics and by the damped step."""
    length, ei, q_load = 25.0, 4.22e10, 1.0e5
    n = 2000
    x = (np.arange(n) + 0.5) * length / n
    loads = np.full(n, q_load * length / n)
    exact = 5.0 * q_load * length ** 4 / (384.0 * ei)
    beam = Guideway(_span(zeta=0.0), np.zeros(n, dtype=int), (0.0, 25.0))
    beam.set_static(loads, x)
    assert abs(beam.response(length / 2)[0] / exact - 1.0) < 1e-3
    damped = Guideway(_span(zeta=0.7), np.zeros(n, dtype=int), (0.0, 25.0))
    for _ in range(400):
        damped.step(loads, x, 2e-3)
    assert abs(damped.response(length / 2)[0] / beam.response(length / 2)[0] - 1.0) < 1e-6


def _fryba_midspan(alpha: float, t: np.ndarray, length: float, ei: float, mass: float,
                   force: float, terms: int) -> np.ndarray:
    """Fryba's series: undamped simply supported beam, constant force entering at t = 0."""
    w1 = (math.pi / length) ** 2 * math.sqrt(ei / mass)
    big_omega = alpha * w1  # pi v / L
    w0 = 2.0 * force * length ** 3 / (math.pi ** 4 * ei)
    out = np.zeros_like(t)
    for n in range(1, terms + 1):
        out += (math.sin(n * math.pi / 2) / (n * n * (n * n - alpha * alpha))
                * (np.sin(n * big_omega * t) - alpha / n * np.sin(n * n * w1 * t)))
    return w0 * out


@pytest.mark.parametrize("alpha", [0.1, 0.25, 0.5, 0.8])
def test_moving_force_matches_fryba(alpha: float) -> None:
    """A constant force crossing one span: mid-span history and dynamic amplification per Fryba."""
    length, ei, mass, force = 25.0, 4.22e10, 4775.0, 1.0e5
    spec = _span(length, ei, mass, modes=10)
    w1 = (math.pi / length) ** 2 * math.sqrt(ei / mass)
    v = alpha * w1 * length / math.pi  # alpha = v / v_cr, v_cr = omega_1 L / pi
    beam = Guideway(spec, [0], (0.0, length))
    dt = length / v / 2000
    t = np.arange(1, 2001) * dt
    mid = np.empty(t.size)
    for i in range(t.size):
        beam.step(np.array([force]), np.array([v * (i * dt)]), dt, v)
        mid[i] = beam.response(length / 2)[0]
    series = _fryba_midspan(alpha, t, length, ei, mass, force, 10)
    static = force * length ** 3 / (48.0 * ei)
    assert np.abs(mid - series).max() < 2e-3 * static
    daf = mid.max() / static
    assert abs(daf / (series.max() / static) - 1.0) < 2e-3
    if alpha <= 0.1:
        assert daf < 1.1
    if alpha >= 0.5:
        assert daf > 1.2  # approaching the critical speed the beam overshoots


# ---------------------------------------------------------------- coupled: rigid path unchanged
def test_guideway_out_of_reach_is_bit_identical_to_rigid() -> None:
    """A guideway the vehicle never reaches goes through the coupled path and changes no bit."""
    base = {"vehicle": "ls20", "speed_kmh": 80.0, "duration": 0.5,
            "track": {"components": [{"type": "german_spectrum", "level": "high",
                                      "direction": "vertical", "seed": 3}]}}
    rigid = run(scenario_from(base))
    far = run(scenario_from({**base, "guideway": "ls20_girder", "guideway_start": 1.0e4}))
    assert far.ok and rigid.ok
    for key, value in rigid.series.items():
        assert np.array_equal(value, far.series[key]), key


def test_staggered_converges_to_monolithic() -> None:
    """ls20 rolling onto the girder: staggered and monolithic gaps agree to a small fraction of
    the flexible-minus-rigid difference."""
    base = {"vehicle": "ls20", "speed_kmh": 100.0, "duration": 0.6}
    flex = {**base, "guideway": "ls20_girder", "guideway_start": 0.0}
    rigid = run(scenario_from(base)).series["gap"]
    stag = run(scenario_from(flex)).series["gap"]
    mono = run(scenario_from({**flex, "guideway_scheme": "monolithic"})).series["gap"]
    effect = np.abs(mono - rigid).max()
    assert effect > 5e-6
    assert np.abs(stag - mono).max() < 0.05 * effect


# ---------------------------------------------------------------- seed 003 trends
def _girder_pass(carbody_mass: float, speed_kmh: float) -> tuple[float, float]:
    """Max mid-span deflection and acceleration of span 1 while ls20 crosses it."""
    grid = load_grid("ls20_girder_speed_load")
    out = run_grid({**grid, "speeds_kmh": [speed_kmh], "masses": [carbody_mass]})[0]
    return out["max_deflection_m"], out["max_acceleration_ms2"]


@pytest.mark.slow
def test_seed003_trends_on_the_girder() -> None:
    """Mid-span deflection of a few mm, growing with load, nearly flat with speed; bridge
    acceleration below 1 m/s^2."""
    w50, a50 = _girder_pass(25000.0, 50.0)
    w100, a100 = _girder_pass(25000.0, 100.0)
    w_light, _ = _girder_pass(24000.0, 100.0)
    w_heavy, a_heavy = _girder_pass(33000.0, 100.0)
    for w in (w50, w100, w_light, w_heavy):
        assert 0.5e-3 < w < 10e-3
    assert abs(w100 / w50 - 1.0) < 0.1
    assert w_heavy > 1.1 * w_light
    assert max(a50, a100, a_heavy) < 1.0


# ---------------------------------------------------------------- seed 004 bench
@pytest.mark.parametrize("stiffness", [4.0e6, 2.0e7])
def test_bench_static_levitation_converges(stiffness: float) -> None:
    """On a 5 t beam at 4 and 20 MN/m: predicted stable in both schemes, and the gaps settle from a 0.3 mm drop."""
    spec = _bench(5000.0, stiffness)
    assert all(check_stability("ls20", guideway=spec, scheme=s).stable for s in ("monolithic", "staggered"))
    sc = scenario_from({"vehicle": "ls20", "speed_kmh": 0.0, "duration": 2.0, "initial_drop": 3e-4})
    sc = replace(sc, settings=replace(sc.settings, guideway=spec))
    res = run(sc)
    assert res.ok, res.events
    dev = np.abs(res.series["gap"] - 0.008).max(axis=1)
    assert dev[-1] < 0.03 * dev[0]


def _bench_run(spec, scheme: str, duration: float = 0.3):
    """Static levitation over ``spec`` from a 1 nm drop: (result, largest gap deviation per step)."""
    sc = scenario_from({"vehicle": "ls20", "speed_kmh": 0.0, "duration": duration, "initial_drop": 1e-9})
    res = run(replace(sc, settings=replace(sc.settings, guideway=spec, guideway_scheme=scheme)))
    gap = res.series["gap"]
    return res, np.abs(gap - gap[0]).max(axis=1)


def test_light_stiff_bench_does_not_converge_in_the_exchange_and_the_check_predicts_it() -> None:
    """A 1 t beam on 100 MN/m (the light, stiff bench of seed 004).

    The staggered exchange (the default: the beam stepped from the forces at the period's start, as a
    co-simulation does) is unstable: its sampled loop has a spectral radius of about 1.37, and a 1 nm
    drop grows by that factor per step until levitation is lost, within a tenth of a second.  Vehicle and
    beam integrated together are stable at 100 MN/m; only at 300 MN/m (an 87 Hz beam under a 1 kHz
    controller) does the coupled physics itself turn unstable, and slowly.
    """
    spec = _bench(1000.0, 1.0e8)
    staggered = check_stability("ls20", guideway=spec, scheme="staggered")
    assert not staggered.stable and 1.2 < staggered.spectral_radius < 1.6, staggered.summary()
    res, dev = _bench_run(spec, "staggered")
    assert not res.ok and res.events[0].kind in ("contact", "levitation_lost") and res.events[0].time < 0.2
    growth = (dev[40] / dev[20]) ** (1.0 / 20)  # per step, once the unstable mode dominates
    assert growth == pytest.approx(staggered.spectral_radius, rel=0.05)

    assert check_stability("ls20", guideway=spec, scheme="monolithic").stable
    res, dev = _bench_run(spec, "monolithic")
    assert res.ok and dev.max() < 1e-8, res.events
    stiffer = _bench(1000.0, 3.0e8)
    coupled = check_stability("ls20", guideway=stiffer, scheme="monolithic")
    assert not coupled.stable and 1.0 < coupled.spectral_radius < 1.05
    res, dev = _bench_run(stiffer, "monolithic")
    assert dev[-1] > 2.0 * dev[40]  # a growing oscillation


def test_staggered_fused_equals_stepwise() -> None:
    """Over a flexible guideway the compiled loop and the per-point controller loop (the one
    the ROS network mirrors) still agree bit for bit."""
    sc = scenario_from({"vehicle": "hs77", "speed_kmh": 600.0, "duration": 0.3,
                        "guideway": "hs77_guideway",
                        "track": {"components": [{"type": "harmonic", "direction": "lateral",
                                                  "wavelength": 40.0, "amplitude": 0.002}]}})
    fused, stepwise = run(sc, mode="fused"), run(sc, mode="stepwise")
    assert fused.ok and stepwise.ok
    for key, value in fused.series.items():
        assert np.array_equal(value, stepwise.series[key]), key
    rigid = run(scenario_from({"vehicle": "hs77", "speed_kmh": 600.0, "duration": 0.3,
                               "track": sc.settings.track and {"components": [
                                   {"type": "harmonic", "direction": "lateral", "wavelength": 40.0,
                                    "amplitude": 0.002}]}}))
    guid = np.array([c["kind"] == "guidance" for c in fused.layout])
    # the guidance magnets load the lateral bending: their gaps feel the guideway
    assert np.abs(fused.series["gap"][:, guid] - rigid.series["gap"][:, guid]).max() > 1e-7


def test_guideway_sweep_cli_writes_csv_and_figure(tmp_path) -> None:
    """A small grid through the CLI: one row per case, heavier load deflects more; a figure."""
    grid = tmp_path / "grid.yaml"
    grid.write_text("base: {vehicle: ls20, guideway: ls20_girder, guideway_start: 8.0}\n"
                    "speeds_kmh: [100.0]\nmasses: [20000.0, 35000.0]\n", encoding="utf-8")
    assert main([str(grid), "-o", str(tmp_path / "out")]) == 0
    rows = (tmp_path / "out" / "results.csv").read_text().splitlines()
    assert len(rows) == 3
    light, heavy = (float(r.split(",")[2]) for r in rows[1:])
    assert heavy > light > 0.0
    assert (tmp_path / "out" / "span_response.png").stat().st_size > 1000
    bad = tmp_path / "bad.yaml"
    bad.write_text("base: {vehicle: ls20}\nspeeds_kmh: [100.0]\nmasses: [1.0]\n", encoding="utf-8")
    assert main([str(bad), "-o", str(tmp_path / "bad")]) == 2


def test_guideway_stepped_apart_equals_the_staggered_run_bit_for_bit() -> None:
    """What a guideway node does: its own Guideway (built from the same scenario) steps from
    the simulation's request, and the simulation applies the answer; no bit differs from the
    staggered run that steps its own guideway."""
    from maglev_control.gains import make_bank
    from maglev_sim.simulation import Simulation

    sc = scenario_from({"vehicle": "ls20", "speed_kmh": 100.0, "duration": 0.3,
                        "guideway": "ls20_girder", "guideway_start": 0.0})
    inside, vehicle, node = (Simulation(sc.model, sc) for _ in range(3))
    banks = [make_bank(inside.layout, sc.gains) for _ in range(2)]
    beam = node.guideway.beam  # the node's guideway, at rest under the static loads as the simulator's
    for _ in range(300):
        voltages = []
        for sim, bank in zip((inside, vehicle), banks, strict=True):
            f = sim.sample()
            voltages.append(bank.update(f.gap, f.gap_rate, f.accel, f.current))
        assert np.array_equal(*voltages)
        loads, positions = vehicle.guideway_request()
        answer = beam.step(loads, positions, vehicle.control_period, vehicle.settings.speed)
        assert not inside.advance(voltages[0]) and not vehicle.advance(voltages[1], answer)
        assert np.array_equal(inside.y, vehicle.y)
    assert np.abs(inside.guideway.beam.q).max() > 0.0
    assert np.array_equal(inside.guideway.beam.q, beam.q)
    starts, w_mid, acc_mid = beam.midspan(0, beam.n_spans)
    assert starts[0] == 0.0 and w_mid[0] > 0.0 and np.isfinite(acc_mid).all()
    with pytest.raises(ValueError, match="rigid"):
        Simulation(sc.model, scenario_from({"vehicle": "ls20", "speed_kmh": 0.0, "duration": 0.1})).advance(
            voltages[0], answer)


def test_reset_after_a_run_over_the_guideway_is_the_fresh_initial_state() -> None:
    """The rail's last answer is cleared before the initial state is evaluated (a guideway node
    serving a second run resets the same way)."""
    from maglev_sim.simulation import Simulation

    sc = scenario_from({"vehicle": "ls20", "speed_kmh": 100.0, "duration": 0.1,
                        "guideway": "ls20_girder", "guideway_start": -10.0})
    used, fresh = Simulation(sc.model, sc), Simulation(sc.model, sc)
    for _ in range(50):
        assert not used.advance(used.nominal_voltage * 1.01)
    used.reset()
    assert np.array_equal(used.y, fresh.y) and np.array_equal(used._work, fresh._work)
    assert np.array_equal(used.guideway.beam.q, fresh.guideway.beam.q)
    assert np.array_equal(used.system.par, fresh.system.par)
