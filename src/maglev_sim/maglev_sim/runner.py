"""In-process runner: closes every control loop without the network.

Each control step is exactly what the ROS network does: sample the sensors
of step ``k``, let every control point's controller compute its voltage from
its own values, hold the voltages for one control period. The default
``fused`` mode runs that sequence compiled (kernel ``run_loop`` with the
bank form of the PID law); ``stepwise`` runs it through
:meth:`Simulation.sample` / one :class:`CascadePID` per point /
:meth:`Simulation.advance`, which is the reference the distributed run is
compared with. Both produce the same numbers (see the tests).

Results: ``results.npz`` (time series), ``results.json`` (scenario, layout,
events, timing), PNG plots in the same folder.
"""

from __future__ import annotations

import json
import math
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, TextIO

import numpy as np

from maglev_control.gains import make_bank, make_controllers

from .scenario import Scenario
from .simulation import Event, Simulation

__all__ = ["SERIES", "RunResult", "run", "write_results"]

SERIES = ("time", "gap", "gap_rate", "accel", "current", "voltage", "force", "force_lateral",
          "body_accel_z", "body_accel_y")
MEASURED = ("gap", "gap_rate", "accel", "current", "body_accel_z", "body_accel_y")  # what sensors read
_CHUNK_STEPS = 250


@dataclass
class RunResult:
    """Time series (one row per recorded control step) and run facts.

    ``series`` holds what the sensors measured (what the controllers saw and the
    simulator node publishes); ``truth`` the same keys with the true values of
    the sensed quantities (``MEASURED``), the others shared. Without a
    ``sensors`` block both are the same mapping.
    """

    scenario: Scenario
    series: dict[str, np.ndarray]
    events: list[Event]
    wall_time: float
    simulated_time: float
    layout: list[dict[str, Any]]
    bodies: list[str]
    nominal_current: np.ndarray
    extra: dict[str, Any] = field(default_factory=dict)
    truth: dict[str, np.ndarray] = field(default_factory=dict)

    def __post_init__(self) -> None:
        if not self.truth:
            self.truth = self.series

    @property
    def measured(self) -> dict[str, np.ndarray]:
        """What the sensors read (the same mapping as ``series``)."""
        return self.series

    @property
    def real_time_factor(self) -> float:
        """Simulated seconds per wall-clock second."""
        return self.simulated_time / self.wall_time if self.wall_time > 0 else math.inf

    @property
    def ok(self) -> bool:
        """True when the run reached its end without an event."""
        return not self.events


class _Progress:
    """Minimal text progress bar on a stream (no dependency)."""

    def __init__(self, total: int, stream: TextIO | None, width: int = 40) -> None:
        self.total, self.stream, self.width = max(1, total), stream, width
        self.start = time.perf_counter()

    def show(self, done: int) -> None:
        if self.stream is None:
            return
        frac = min(1.0, done / self.total)
        bar = "#" * int(frac * self.width)
        elapsed = time.perf_counter() - self.start
        self.stream.write(f"\r[{bar:<{self.width}}] {frac * 100:5.1f}% {elapsed:6.1f} s")
        if done >= self.total:
            self.stream.write("\n")
        self.stream.flush()


def _allocate(n_rec: int, m: int, nb: int) -> dict[str, np.ndarray]:
    shapes = {"time": (n_rec,), "body_accel_z": (n_rec, nb), "body_accel_y": (n_rec, nb)}
    return {k: np.zeros(shapes.get(k, (n_rec, m))) for k in SERIES}


def run(scenario: Scenario, *, mode: str = "fused", progress: TextIO | None = None) -> RunResult:
    """Simulate ``scenario`` in-process and return the recorded series."""
    if mode not in ("fused", "stepwise"):
        raise ValueError(f"mode must be fused or stepwise, got {mode!r}")
    sim = Simulation(scenario.model, scenario)
    n_steps = int(round(scenario.settings.duration / sim.control_period))
    every = scenario.record_every
    n_rec = (n_steps + every - 1) // every + 1
    rec = _allocate(n_rec, sim.n_cp, len(scenario.model.bodies))
    # true values of the sensed quantities, when sensors make them differ from the readings
    true_rec = None if sim.sensors is None else {k: np.zeros_like(rec[k]) for k in MEASURED}
    bar = _Progress(n_steps, progress)
    t0 = time.perf_counter()
    if mode == "fused" and sim.sensors is None:
        count = _run_fused(sim, scenario, n_steps, every, rec, bar)
    else:
        count = _run_stepwise(sim, scenario, n_steps, every, rec, bar, true_rec, bank=mode == "fused")
    # the final state (after the last step or the event) closes the record
    if count < n_rec:
        truth = sim.sample_truth()
        _store(rec, count, sim.measure(truth), rec["voltage"][count - 1] if count else sim.nominal_voltage)
        _store_truth(true_rec, count, truth)
        count += 1
    wall = time.perf_counter() - t0
    bar.show(n_steps)
    series = {k: v[:count] for k, v in rec.items()}
    truth_series = {} if true_rec is None else {**series, **{k: v[:count] for k, v in true_rec.items()}}
    return RunResult(scenario=scenario, series=series, events=list(sim.events), wall_time=wall,
                     simulated_time=sim.time, layout=[c.to_dict() for c in sim.layout],
                     bodies=[b.name for b in scenario.model.bodies],
                     nominal_current=sim.i_static.copy(),
                     extra={"pm_thickness": sim.coils.pm_thickness, "sc_current": sim.coils.sc_current},
                     truth=truth_series)


def _run_fused(sim: Simulation, scenario: Scenario, n_steps: int, every: int,
               rec: dict[str, np.ndarray], bar: _Progress) -> int:
    bank = make_bank(sim.layout, scenario.gains)
    count = 0
    while sim.step < n_steps and not sim.finished:
        chunk = min(_CHUNK_STEPS, n_steps - sim.step)
        views = tuple(rec[k][count:] for k in SERIES)
        _, got = sim.run_with_bank(bank, chunk, every, views)
        count += got
        bar.show(sim.step)
    return count


def _run_stepwise(sim: Simulation, scenario: Scenario, n_steps: int, every: int,
                  rec: dict[str, np.ndarray], bar: _Progress,
                  true_rec: dict[str, np.ndarray] | None = None, bank: bool = False) -> int:
    """sample -> controllers -> advance per step; ``bank``: the numpy bank instead of one
    controller per point (same numbers), the fused mode's path when sensors are on."""
    if bank:
        pid_bank = make_bank(sim.layout, scenario.gains)
    else:
        controllers = make_controllers(sim.layout, scenario.gains)
    count = 0
    voltages = np.zeros(sim.n_cp)
    while sim.step < n_steps and not sim.finished:
        truth = sim.sample_truth()
        frame = sim.measure(truth)
        if bank:
            voltages = pid_bank.update(frame.gap, frame.gap_rate, frame.accel, frame.current)
        else:
            for k, ctl in enumerate(controllers):
                voltages[k] = ctl.update(float(frame.gap[k]), float(frame.gap_rate[k]),
                                         float(frame.accel[k]), float(frame.current[k]))
        if frame.step % every == 0:
            _store(rec, count, frame, voltages)
            _store_truth(true_rec, count, truth)
            count += 1
        sim.advance(voltages)
        if sim.step % _CHUNK_STEPS == 0:
            bar.show(sim.step)
    return count


def _store(rec: dict[str, np.ndarray], row: int, frame, voltages: np.ndarray) -> None:
    rec["time"][row] = frame.time
    for key in ("gap", "gap_rate", "accel", "current", "force", "force_lateral", "body_accel_z",
                "body_accel_y"):
        rec[key][row] = getattr(frame, key)
    rec["voltage"][row] = voltages


def _store_truth(true_rec: dict[str, np.ndarray] | None, row: int, truth) -> None:
    if true_rec is not None:
        for key in MEASURED:
            true_rec[key][row] = getattr(truth, key)


def write_results(result: RunResult, outdir: str | Path, plots: bool = True) -> list[Path]:
    """Write ``results.npz``, ``results.json`` and (optionally) PNG plots; return the paths."""
    outdir = Path(outdir)
    outdir.mkdir(parents=True, exist_ok=True)
    npz = outdir / "results.npz"
    truth = {} if result.truth is result.series else {
        f"true_{k}": result.truth[k] for k in MEASURED}
    np.savez_compressed(npz, **result.series, **truth)
    sc = result.scenario
    meta = {
        "format": "maglev_sim results 1",
        "scenario": sc.name,
        "scenario_file": sc.source,
        "description": sc.description,
        "vehicle": sc.model.name,
        "magnet_type": sc.settings.magnet_type,
        "speed_kmh": sc.settings.speed * 3.6,
        "duration": sc.settings.duration,
        "control_period": sc.settings.control_period,
        "physics_substeps": sc.settings.substeps,
        "gains": {k: vars(g) for k, g in sc.gains.by_kind.items()},
        "series": {k: list(v.shape) for k, v in result.series.items()},
        "units": {"time": "s", "gap": "m", "gap_rate": "m/s", "accel": "m/s^2 (gap-opening)",
                  "current": "A", "voltage": "V", "force": "N (along gap normal)",
                  "force_lateral": "N (+ left)", "body_accel_z": "m/s^2 (+ down)",
                  "body_accel_y": "m/s^2 (+ left)"},
        "control_points": result.layout,
        "bodies": result.bodies,
        "events": [e.to_dict() for e in result.events],
        "completed": result.ok,
        "simulated_time": result.simulated_time,
        "wall_time": result.wall_time,
        "real_time_factor": result.real_time_factor,
        **result.extra,
    }
    if sc.settings.sensors is not None:
        meta["sensors"] = sc.settings.sensors.to_dict()
        meta["true_series"] = [f"true_{k}" for k in MEASURED]
    if sc.settings.linearised:
        meta["model"] = "linearised"

    side = outdir / "results.json"
    side.write_text(json.dumps(meta, indent=2) + "\n", encoding="utf-8")
    paths = [npz, side]
    if plots:
        from .plots import plot_results

        paths += plot_results(result, outdir)
    return paths


def main_stream() -> TextIO:
    """Where progress goes by default."""
    return sys.stderr
