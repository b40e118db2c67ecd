"""Sweep of a vehicle crossing a flexible guideway over speed and load (seed 003's trends).

``guideway_sweep <grid.yaml | packaged name> -o <outdir>``

Each case runs the vehicle in-process (staggered scheme) from rigid ground
across one observed span and records that span's largest mid-span deflection
and acceleration, the loaded body's largest vertical acceleration and the
largest levitation gap fluctuation (about the nominal gap) while it crosses.
Outputs ``results.csv`` and ``span_response.png`` (each against speed, one
line per load).

Grid YAML::

    base:                      # scenario fields shared by all cases
      vehicle: ls20
      guideway: ls20_girder
      guideway_start: 8.0      # m ahead of the vehicle's reference point
    span: 0                    # observed span (0 = the first)
    speeds_kmh: [50, 75, 100]
    body: carbody              # the body whose mass is the load
    masses: [24000, 30000, 33000]  # kg
"""

from __future__ import annotations

import argparse
import csv
import sys
from collections.abc import Sequence
from dataclasses import replace
from importlib import resources
from pathlib import Path
from typing import Any

import numpy as np

from maglev_common.validation import ConfigError, Fields, load_named_yaml, load_yaml_file, parse_yaml_text
from maglev_control.gains import make_bank

from .scenario import Scenario, parse_scenario
from .simulation import Simulation
from .vehicle import build_vehicle

__all__ = ["load_grid", "main", "run_grid", "span_crossing"]


def load_grid(ref: str) -> dict[str, Any]:
    """Read and validate a grid (packaged name in ``sweeps/`` or a path)."""
    if not ref.endswith((".yaml", ".yml")) and "/" not in ref:
        res = resources.files("maglev_sim") / "sweeps" / f"{ref}.yaml"
        if not res.is_file():
            raise ConfigError(ref, "<file>", "no such grid file or packaged grid")
        source, base_dir = f"sweeps/{ref}.yaml", Path(str(res)).parent
        data = parse_yaml_text(res.read_text(encoding="utf-8"), source)
    else:
        source, base_dir = ref, Path(ref).parent
        data = load_yaml_file(ref)
    f = Fields(data, source)
    base = dict(f.raw("base"))
    if "guideway" not in base:
        raise f.error("base.guideway", "missing required field")
    grid = {"source": source, "base_dir": base_dir, "base": base,
            "span": f.integer("span", 0, minimum=0),
            "speeds_kmh": _positive_list(f, "speeds_kmh"),
            "body": f.string("body", "carbody"),
            "masses": _positive_list(f, "masses")}
    f.finish()
    return grid


def _positive_list(f: Fields, key: str) -> list[float]:
    values = f.raw(key)
    if not isinstance(values, list) or not values:
        raise f.error(key, f"must be a non-empty list of numbers > 0, got {values!r}")
    return [Fields({"v": v}, f.source, f.where(f"{key}[{i}]")).number("v", positive=True)
            for i, v in enumerate(values)]


def _case(grid: dict[str, Any], speed_kmh: float, mass: float) -> tuple[Scenario, float]:
    """Scenario of one case and the observed mid-span position."""
    sc = parse_scenario({**grid["base"], "speed_kmh": speed_kmh, "duration": 1.0},
                        grid["source"], grid["base_dir"])
    data, source = load_named_yaml("maglev_sim", "vehicles", grid["base"]["vehicle"],
                                   grid["base_dir"], "vehicle", "vehicle")
    names = [b.get("name") for b in data["bodies"]]
    if grid["body"] not in names:
        raise ConfigError(grid["source"], "body", f"vehicle has no body {grid['body']!r}")
    data["bodies"][names.index(grid["body"])]["mass"] = mass
    sc = replace(sc, model=build_vehicle(data, source))
    spec = sc.settings.guideway
    lengths = [spec.lengths[j % len(spec.lengths)] for j in range(grid["span"] + 1)]
    x_mid = spec.start + sum(lengths[:-1]) + lengths[-1] / 2.0
    xs = sc.model.cp_array("x")
    reach = x_mid + lengths[-1] / 2.0 - float(xs.min()) + 1.0
    duration = reach / (speed_kmh / 3.6)
    return replace(sc, settings=replace(sc.settings, duration=duration)), x_mid


def span_crossing(sc: Scenario, x_mid: float, body: str = "carbody") -> dict[str, float]:
    """Largest deflection and |acceleration| at ``x_mid``, the largest vertical |acceleration|
    of ``body`` and the largest levitation gap fluctuation while ``sc`` runs (every step)."""
    sim = Simulation(sc.model, sc)
    bank = make_bank(sim.layout, sc.gains)
    body_index = [b.name for b in sc.model.bodies].index(body)
    levitation = sc.model.kind_mask("levitation")
    nominal = sim.coils.nominal_gap[levitation]
    w_max = a_max = body_max = gap_max = 0.0
    for _ in range(int(round(sc.settings.duration / sim.control_period))):
        frame = sim.sample()
        events = sim.advance(bank.update(frame.gap, frame.gap_rate, frame.accel, frame.current))
        if events:
            raise RuntimeError(f"case ended early: {events[0]}")
        w, _, a = sim.guideway.beam.response(x_mid)
        w_max, a_max = max(w_max, w), max(a_max, abs(a))
        body_max = max(body_max, abs(float(frame.body_accel_z[body_index])))
        gap_max = max(gap_max, float(np.abs(frame.gap[levitation] - nominal).max()))
    return {"max_deflection_m": w_max, "max_acceleration_ms2": a_max,
            "max_body_acceleration_ms2": body_max, "max_gap_fluctuation_m": gap_max}


def run_grid(grid: dict[str, Any]) -> list[dict[str, float]]:
    """Every (mass, speed) case of ``grid``."""
    rows = []
    for mass in grid["masses"]:
        for speed in grid["speeds_kmh"]:
            sc, x_mid = _case(grid, speed, mass)
            rows.append({"mass_kg": mass, "speed_kmh": speed, **span_crossing(sc, x_mid, grid["body"])})
    return rows


def _plot(rows: list[dict[str, float]], path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    panels = [("max_deflection_m", 1e3, "max mid-span deflection (mm)"),
              ("max_acceleration_ms2", 1.0, "max mid-span acceleration (m/s^2)"),
              ("max_body_acceleration_ms2", 1.0, "max carbody vertical acceleration (m/s^2)"),
              ("max_gap_fluctuation_m", 1e3, "max levitation gap fluctuation (mm)")]
    fig, axes = plt.subplots(2, 2, figsize=(10, 7.5))
    for ax, (key, scale, label) in zip(axes.flat, panels, strict=True):
        for mass in sorted({r["mass_kg"] for r in rows}):
            sel = [r for r in rows if r["mass_kg"] == mass]
            ax.plot([r["speed_kmh"] for r in sel], [r[key] * scale for r in sel], "o-", label=f"{mass / 1e3:g} t")
        ax.set(xlabel="speed (km/h)", ylabel=label)
        ax.grid(True, alpha=0.3)
    axes.flat[0].legend(title="load")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def main(argv: Sequence[str] | None = None) -> int:
    """CLI: run the grid, write results.csv and span_response.png."""
    p = argparse.ArgumentParser(prog="guideway_sweep", description=__doc__.split("\n\n")[0])
    p.add_argument("grid", help="packaged grid name (ls20_girder_speed_load) or YAML path")
    p.add_argument("-o", "--outdir", required=True)
    args = p.parse_args(argv)
    try:
        grid = load_grid(args.grid)
        rows = run_grid(grid)
    except ConfigError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    out = Path(args.outdir)
    out.mkdir(parents=True, exist_ok=True)
    with open(out / "results.csv", "w", newline="", encoding="utf-8") as fh:
        writer = csv.DictWriter(fh, fieldnames=list(rows[0]))
        writer.writeheader()
        writer.writerows(rows)
    _plot(rows, out / "span_response.png")
    for r in rows:
        print(f"{r['mass_kg'] / 1e3:5.1f} t {r['speed_kmh']:6.1f} km/h: "
              f"span {r['max_deflection_m'] * 1e3:.3f} mm, {r['max_acceleration_ms2']:.3f} m/s^2; body "
              f"{r['max_body_acceleration_ms2']:.3f} m/s^2; gap {r['max_gap_fluctuation_m'] * 1e3:.3f} mm")
    print(f"wrote {out / 'results.csv'} and {out / 'span_response.png'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
