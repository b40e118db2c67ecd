"""Parameter sweep: DN / CDN of the in-process simulator over a grid of cases.

``ros2 run maglev_monitor sweep <grid.yaml> -o <outdir> [--workers N] [--scheduler tcp://host:8786]``

Each case is one in-process simulator run (``maglev_sim.runner.run``) over a
harmonic track irregularity, analysed by the same pure rolling
:class:`Monitor` and channel bindings as the live node.  Each DN and the CDN
is reported by three statistics over the run's full windows:

- ``first``: the first window, which starts where the vehicle enters the
  irregular section (the irregularity fades in over 0.5 s), so it holds the
  vehicle's run-in response -- free vibration of its modes on top of the
  forced response, the record the maglev CDN study analyses;
- ``mean``: the mean over the windows starting after ``settle`` s (the
  steady forced response);
- ``last``: the final window.

The run-in response depends on where in the wave the vehicle meets the
irregularity: at long wavelengths one entry phase gives a CDN ten times
another's.  ``entry_phases: N`` therefore simulates each case N times, the
harmonic's phase spread evenly over half a wave (phase and phase + pi give
mirrored responses with equal DN), and reports the mean over them, with the
CDN's smallest and largest value (``cdn_<statistic>_min`` / ``_max``, the band
in the CDN figures).

``statistics`` chooses which of them get figures (all are in the CSV).  Cases run in local worker processes
(``concurrent.futures``) or, with ``--scheduler``, on a Dask distributed
cluster.  Each finished case is cached as ``<outdir>/cache/<hash>.json``
(hash of the case's full specification, monitor configuration included), so
an interrupted sweep resumes where it stopped.  Outputs: ``results.csv`` and
PNG figures (DN of carbody / bogie / suspension magnet and CDN against
wavelength and amplitude, one line per magnet type).  Each case also reports
the ride comfort of its carbody over the whole run (:mod:`maglev_monitor.comfort`,
the worst carbody where there are several): ``comfort_vertical_rms``,
``comfort_lateral_rms``, ``comfort_total_rms`` (m/s^2, ISO 2631-1 weighted),
``comfort_band``, ``sperling_vertical`` and ``sperling_lateral``, each the
mean over the entry phases.

Grid YAML::

    base:                  # scenario fields (maglev_sim.scenario) shared by all cases
      vehicle: hs77
      speed_kmh: 600.0
      duration: 16.0
    monitor: {config: hs77, window: 8.0, hop: 1.0}   # window/hop optional
    settle: 2.0            # s, windows starting earlier are not in `mean`
    entry_phases: 8        # runs per case, phases k pi / 8 (default 1: phase 0)
    statistics: [first, mean]   # figure sets (first | mean | last)
    families:              # each a cartesian product of `vary`, with `fixed` added
      - name: wavelength
        vary: {wavelength: [10, 20, 50, 100, 200], magnet_type: [ems, ems_pm, ems_sc]}
        fixed: {amplitude: 0.001}

Case keys: ``wavelength`` (m), ``amplitude`` (m), ``direction`` (vertical |
lateral, default vertical), ``phase`` (rad, added to the entry phases), and any scenario field (``magnet_type``,
``speed_kmh``, ``gains``, ``gain_overrides``, ``duration``, ...).
"""

from __future__ import annotations

import argparse
import csv
import dataclasses
import hashlib
import itertools
import json
import math
import os
import sys
import time
from collections.abc import Iterator, Sequence
from concurrent.futures import ProcessPoolExecutor, as_completed
from dataclasses import dataclass
from pathlib import Path
from typing import Any, TextIO

import numpy as np
import yaml

from .comfort import comfort_band, record_comfort
from .config import ConfigError, MonitorConfig, load_config, with_timing
from .gap_margin import GapAlarm, gap_margin_of
from .linearity import MAGNET_KEYS, MagnetLayout
from .methods import method_problem
from .rolling import CDN_SOURCE, Monitor
from .sources import ControlPointInfo, Layout, bind_accelerations, bind_forces, read_accelerations, read_forces
from .stream import magnet_layout

CACHE_VERSION = 7  # bump when a change alters case results
TRACK_KEYS = ("wavelength", "amplitude", "direction", "phase")
STATISTICS = ("first", "mean", "last")
MAGNET_LABELS = {"ems": "EMS", "ems_pm": "EMS+PM", "ems_sc": "EMS+SM"}  # SM: superconducting magnet
#: Figure panels: (channel role, title); the CDN gets its own figure.
DN_PANELS = (("vertical_carbody", "carbody vertical"), ("vertical_bogie", "bogie vertical"),
             ("vertical_suspension_magnet", "suspension magnet vertical"))


class SweepError(ValueError):
    """Invalid grid file; the message names the file and field."""


@dataclass(frozen=True)
class Grid:
    """A validated sweep grid."""

    origin: str
    base: dict[str, Any]
    monitor: dict[str, Any]
    settle: float
    statistics: tuple[str, ...]  #: which statistics get figures
    cases: tuple[dict[str, Any], ...]  #: each with 'family' and its parameters
    entry_phases: int = 1  #: runs per case, the harmonic's phase spread over half a wave

    def phases(self, case: dict[str, Any]) -> list[float]:
        """The track phases (rad) a case is run at: its own phase plus k pi / entry_phases."""
        return [float(case.get("phase", 0.0)) + math.pi * k / self.entry_phases for k in range(self.entry_phases)]


# ------------------------------------------------------------ grid file
def _expect(condition: bool, origin: str, field: str, message: str) -> None:
    if not condition:
        raise SweepError(f"{origin}: {field}: {message}")


def _family_cases(family: Any, where: str, origin: str) -> list[dict[str, Any]]:
    _expect(isinstance(family, dict), origin, where, "expected a mapping")
    unknown = sorted(set(family) - {"name", "vary", "fixed"})
    _expect(not unknown, origin, where, f"unknown field(s): {', '.join(unknown)}")
    name, vary, fixed = family.get("name"), family.get("vary"), family.get("fixed", {})
    _expect(isinstance(name, str) and bool(name), origin, f"{where}.name", "expected a non-empty string")
    _expect(isinstance(vary, dict) and bool(vary), origin, f"{where}.vary", "expected a non-empty mapping")
    _expect(isinstance(fixed, dict), origin, f"{where}.fixed", "expected a mapping")
    for key, values in vary.items():
        _expect(isinstance(values, list) and bool(values), origin, f"{where}.vary.{key}", "expected a non-empty list")
    keys = list(vary)
    return [{"family": name, **fixed, **dict(zip(keys, combo, strict=True))}
            for combo in itertools.product(*(vary[k] for k in keys))]


def parse_grid(data: Any, origin: str) -> Grid:
    """Validate a parsed grid YAML; errors name the file and field."""
    _expect(isinstance(data, dict), origin, "<top>", "expected a mapping")
    unknown = sorted(set(data) - {"base", "monitor", "settle", "entry_phases", "statistics", "families"})
    _expect(not unknown, origin, "<top>", f"unknown field(s): {', '.join(unknown)}")
    base, monitor = data.get("base", {}), data.get("monitor", {})
    _expect(isinstance(base, dict), origin, "base", "expected a mapping")
    _expect(isinstance(monitor, dict) and set(monitor) <= {"config", "window", "hop", "method"}, origin, "monitor",
            "expected a mapping of config, window, hop, method")
    method = monitor.get("method", "") if isinstance(monitor, dict) else ""
    _expect(isinstance(method, str) and not (method and method_problem(method)), origin, "monitor.method",
            f"{method!r}: {method_problem(method) if isinstance(method, str) else 'expected a string'}")
    settle = data.get("settle", 2.0)
    _expect(isinstance(settle, (int, float)) and settle >= 0, origin, "settle", f"must be >= 0, got {settle!r}")
    entry_phases = data.get("entry_phases", 1)
    _expect(isinstance(entry_phases, int) and not isinstance(entry_phases, bool) and 1 <= entry_phases <= 64,
            origin, "entry_phases", f"expected an integer from 1 to 64, got {entry_phases!r}")
    statistics = data.get("statistics", ["first", "mean"])
    _expect(isinstance(statistics, list) and bool(statistics) and set(statistics) <= set(STATISTICS), origin,
            "statistics", f"expected a non-empty list of {', '.join(STATISTICS)}, got {statistics!r}")
    families = data.get("families")
    _expect(isinstance(families, list) and bool(families), origin, "families", "expected a non-empty list")
    cases = [c for i, f in enumerate(families) for c in _family_cases(f, f"families[{i}]", origin)]
    grid = Grid(origin, base, monitor, float(settle), tuple(statistics), tuple(cases), entry_phases)
    for i, case in enumerate(grid.cases):  # build every scenario now: a bad case fails before any run
        try:
            case_scenario(grid, case)
        except (ValueError, KeyError) as error:
            raise SweepError(f"{origin}: case {i} ({describe(case)}): {error}") from None
    try:
        monitor_config(grid.monitor)
    except ConfigError as error:
        raise SweepError(f"{origin}: monitor: {error}") from None
    return grid


def load_grid(path: str | Path) -> Grid:
    """Read and validate a grid YAML file (a path or a packaged name under sweeps/)."""
    text = str(path)
    if "/" not in text and not text.endswith((".yaml", ".yml")):
        from importlib import resources

        resource = resources.files(__package__).joinpath("sweeps", f"{text}.yaml")
        origin, raw = f"sweeps/{text}.yaml", resource.read_text(encoding="utf-8") if resource.is_file() else None
        if raw is None:
            raise SweepError(f"{text}: no such grid file or packaged grid")
    else:
        origin = text
        try:
            raw = Path(text).read_text(encoding="utf-8")
        except OSError as error:
            raise SweepError(f"{origin}: cannot read: {error.strerror}") from None
    try:
        return parse_grid(yaml.safe_load(raw), origin)
    except yaml.YAMLError as error:
        raise SweepError(f"{origin}: invalid YAML: {error}") from None


# ------------------------------------------------------------ one case
def describe(case: dict[str, Any]) -> str:
    return ", ".join(f"{k}={v}" for k, v in case.items())


def scenario_mapping(grid: Grid, case: dict[str, Any], phase: float = 0.0) -> dict[str, Any]:
    """The scenario YAML mapping of one run of a case: base, case fields, the harmonic track at ``phase``."""
    fields = {k: v for k, v in case.items() if k not in TRACK_KEYS and k != "family"}
    track = {"type": "harmonic", "direction": case.get("direction", "vertical"),
             "wavelength": case["wavelength"], "amplitude": case["amplitude"], "phase": phase}
    return {**grid.base, **fields, "track": {"components": [track]}, "output": {"plots": False}}


def case_scenario(grid: Grid, case: dict[str, Any]):
    from maglev_sim.scenario import parse_scenario

    return parse_scenario(scenario_mapping(grid, case), f"{grid.origin} [{describe(case)}]")


def monitor_config(monitor: dict[str, Any]) -> MonitorConfig:
    config = load_config(monitor.get("config", "hs77"))
    if monitor.get("method"):  # e.g. the paper's plain DN for its figures
        config = dataclasses.replace(config, method=monitor["method"])
    return with_timing(config, monitor.get("window"), monitor.get("hop"), "grid monitor")


def case_key(spec: dict[str, Any]) -> str:
    """Cache key: hash of what determines the case's result (the simulated scenario and the monitor).

    The family name, grid file and ``settle`` are left out: the same case in
    two families or two grid files is one simulation, and the cache keeps
    every window so the statistics are recomputed from it.
    """
    hashed = {k: spec[k] for k in ("scenario", "monitor", "monitor_config")}
    text = json.dumps({"version": CACHE_VERSION, **hashed}, sort_keys=True, default=str)
    return hashlib.sha256(text.encode()).hexdigest()[:20]


def case_specs(grid: Grid, case: dict[str, Any]) -> list[dict[str, Any]]:
    """Self-contained descriptions of a case's runs, one per entry phase (what a worker needs, what the hash covers)."""
    config = repr(monitor_config(grid.monitor))
    return [{"case": case, "phase": phase, "scenario": scenario_mapping(grid, case, phase), "origin": grid.origin,
             "monitor": grid.monitor, "monitor_config": config, "settle": grid.settle}
            for phase in grid.phases(case)]


def _body_kinds(names: Sequence[str]) -> list[str]:
    from maglev_sim.vehicle import body_kind

    return [body_kind(n) for n in names]


def layout_of_run(config: MonitorConfig, result) -> Layout:
    """An in-process run's vehicle layout as the monitor sees it (what the layout message carries)."""
    return Layout(result.scenario.model.name, 1.0 / config.source_rate_hz, tuple(
        ControlPointInfo(c["id"], c["name"], c["kind"], c["body"], c["nominal_gap"], c["current_min"],
                         c["current_max"], c["voltage_limit"]) for c in result.layout))


def run_gap_alarms(config: MonitorConfig, result) -> list[GapAlarm]:
    """The gap-margin level changes of an in-process run, as the node raises them from its messages."""
    margin = gap_margin_of(layout_of_run(config, result), config.gap_margin)
    gaps = result.series["gap"]
    stamps = np.rint(np.arange(gaps.shape[0]) * 1e9 / config.source_rate_hz).astype(np.int64)
    return margin.push(0, stamps, gaps)


def magnet_layout_of_run(config: MonitorConfig, result) -> MagnetLayout:
    """What the magnet value needs of an in-process run's layout, read as the node reads the layout message."""
    return magnet_layout(layout_of_run(config, result))


def magnet_series(config: MonitorConfig, result) -> dict[str, np.ndarray]:
    """The magnet blocks the monitor's ``magnet`` part reads, as the simulator node publishes them: measured gap
    and current, the force, and the voltage applied over the period that ended at each sample."""
    steps = int(round(result.scenario.settings.duration * config.source_rate_hz))
    series = result.series
    nominal = np.array([[c["resistance"] * c["nominal_current"] for c in result.layout]])
    applied = np.concatenate([nominal, series["voltage"][:-1]])  # row k: the command of step k - 1
    return dict(zip(MAGNET_KEYS, (series["gap"][:steps], series["current"][:steps], series["force"][:steps],
                                  applied[:steps]), strict=True))


def run_monitor(config: MonitorConfig, result) -> list:
    """The monitor's updates over an in-process run: its channels and, for the magnet part, its magnets."""
    return Monitor(config, magnets=magnet_layout_of_run(config, result)).push(
        {**channel_series(config, result), **magnet_series(config, result)})


def channel_series(config: MonitorConfig, result) -> dict[str, np.ndarray]:
    """Each configured channel's samples from a run's series (same bindings as the node)."""
    series, steps = result.series, int(round(result.scenario.settings.duration * config.source_rate_hz))
    needs_kinds = any(c.source.select == "kind" and c.source.topic == "body_accelerations" for c in config.channels)
    kinds = _body_kinds(result.bodies) if needs_kinds else [""] * len(result.bodies)
    layout = layout_of_run(config, result)
    accel = read_accelerations(bind_accelerations(config, result.bodies, kinds),
                               series["body_accel_z"][:steps], series["body_accel_y"][:steps])
    force = read_forces(bind_forces(config, layout, [c["id"] for c in result.layout]), series["force"][:steps])
    return {**accel, **force}


def carbody_comfort(config: MonitorConfig, result) -> dict[str, float]:
    """Whole-run ride comfort of the run's worst carbody (largest total weighted RMS)."""
    steps = int(round(result.scenario.settings.duration * config.source_rate_hz))
    series = result.series
    values = [record_comfort(name, series["body_accel_z"][:steps, k], series["body_accel_y"][:steps, k],
                             config.source_rate_hz)
              for k, (name, kind) in enumerate(zip(result.bodies, _body_kinds(result.bodies), strict=True))
              if kind == "carbody"]
    worst = max(values, key=lambda c: c.total_overall, default=None)
    if worst is None:
        return {}
    return {"comfort_vertical_rms": worst.vertical_overall, "comfort_lateral_rms": worst.lateral_overall,
            "comfort_total_rms": worst.total_overall, "sperling_vertical": worst.sperling_vertical,
            "sperling_lateral": worst.sperling_lateral}


def comfort_columns(runs: list[dict[str, Any]]) -> dict[str, Any]:
    """A case's comfort columns: each value's mean over the entry phases, the band of the mean total."""
    if not runs or any(not r.get("comfort") for r in runs):
        return {}
    row: dict[str, Any] = {k: float(np.mean([r["comfort"][k] for r in runs])) for k in runs[0]["comfort"]}
    row["comfort_band"] = comfort_band(row["comfort_total_rms"])
    return row


def run_case(spec: dict[str, Any]) -> dict[str, Any]:
    """Simulate and analyse one case; a plain dict (JSON-able) for the cache."""
    from maglev_sim.runner import run
    from maglev_sim.scenario import parse_scenario

    t0 = time.perf_counter()
    scenario = parse_scenario(spec["scenario"], f"{spec['origin']} [{describe(spec['case'])}]")
    result = run(scenario)
    sim_wall = time.perf_counter() - t0
    config = monitor_config(spec["monitor"])
    out: dict[str, Any] = {"case": spec["case"], "phase": spec["phase"], "events": [str(e) for e in result.events],
                           "sim_wall_s": sim_wall, "roles": {c.name: c.role for c in config.channels},
                           "windows": []}
    if result.events:
        out["wall_s"] = time.perf_counter() - t0
        return out
    out["comfort"] = carbody_comfort(config, result)
    updates = run_monitor(config, result)
    for u in updates:
        values = {name: (r.value if r.valid else None) for name, r in u.channels.items()}
        values[CDN_SOURCE] = u.cdn.value if u.cdn.valid else None
        out["windows"].append({"end": u.time, **values})
    out["window_s"] = config.window_s
    out["wall_s"] = time.perf_counter() - t0
    return out


def case_statistics(result: dict[str, Any], settle: float) -> dict[str, dict[str, float]]:
    """Per statistic (first | mean | last) and quantity: the DN or CDN (NaN: no valid value)."""
    windows = result["windows"]
    settled = [w for w in windows if w["end"] - result.get("window_s", 0.0) >= settle - 1e-9]
    names = [k for k in (windows[0] if windows else {}) if k != "end"]
    stats: dict[str, dict[str, float]] = {s: {} for s in STATISTICS}
    for name in names:
        values = [w[name] for w in settled if w[name] is not None]
        stats["mean"][name] = float(np.mean(values)) if values else math.nan
        for key, window in (("first", windows[0]), ("last", windows[-1])):
            stats[key][name] = math.nan if window[name] is None else float(window[name])
    return stats


def column(quantity: str, statistic: str) -> str:
    """CSV column of a quantity's statistic: ``cdn_mean``, ``dn_<channel>_first``."""
    return f"cdn_{statistic}" if quantity == CDN_SOURCE else f"dn_{quantity}_{statistic}"


# ------------------------------------------------------------ running the grid
def _progress(done: int, total: int, started: float, label: str, stream: TextIO) -> None:
    elapsed = time.perf_counter() - started
    rate = done / elapsed * 60.0 if elapsed > 0 else 0.0
    stream.write(f"[{done}/{total}] {elapsed:6.1f} s, {rate:5.1f} runs/min: {label}\n")
    stream.flush()


def _executor_map(specs: list[dict[str, Any]], workers: int) -> Iterator[tuple[int, dict[str, Any]]]:
    with ProcessPoolExecutor(max_workers=workers) as pool:
        futures = {pool.submit(run_case, spec): i for i, spec in enumerate(specs)}
        for future in as_completed(futures):
            yield futures[future], future.result()


def _dask_map(specs: list[dict[str, Any]], scheduler: str) -> Iterator[tuple[int, dict[str, Any]]]:
    from distributed import Client
    from distributed import as_completed as dask_completed

    with Client(scheduler) as client:
        futures = client.map(run_case, specs, pure=False)
        index = {f.key: i for i, f in enumerate(futures)}
        for future in dask_completed(futures):
            yield index[future.key], future.result()


def run_grid(grid: Grid, outdir: Path, workers: int | None = None, scheduler: str | None = None,
             stream: TextIO | None = None) -> list[list[dict[str, Any]]]:
    """Run (or load from cache) every distinct run; per case in grid order, its runs' results (progress on stream)."""
    stream = stream or sys.stderr
    cache = outdir / "cache"
    cache.mkdir(parents=True, exist_ok=True)
    per_case = [[(case_key(spec), spec) for spec in case_specs(grid, c)] for c in grid.cases]
    specs = dict(run for runs in per_case for run in runs)
    results = {k: json.loads((cache / f"{k}.json").read_text()) for k in specs if (cache / f"{k}.json").is_file()}
    todo = [k for k in specs if k not in results]
    where = f"Dask scheduler {scheduler}" if scheduler else f"{workers or os.cpu_count()} local worker processes"
    run_note = f"{len(specs)} distinct runs" + (f", {grid.entry_phases} entry phases each" * (grid.entry_phases > 1))
    stream.write(f"{len(grid.cases)} cases ({run_note}): {len(results)} cached, {len(todo)} to run on {where}\n")
    started = time.perf_counter()
    pending = [specs[k] for k in todo]
    mapped = _dask_map(pending, scheduler) if scheduler else _executor_map(pending, workers)
    for done, (j, result) in enumerate(mapped, start=1):
        key = todo[j]
        temporary = cache / f"{key}.partial"
        temporary.write_text(json.dumps(result))
        temporary.replace(cache / f"{key}.json")  # atomic: an interrupted write never looks cached
        results[key] = result
        _progress(done, len(todo), started, f"{describe(specs[key]['case'])}, phase={specs[key]['phase']:.3f}", stream)
    return [[results[k] for k, _ in runs] for runs in per_case]


# ------------------------------------------------------------ outputs
CSV_FIXED = ("family", "magnet_type", "wavelength", "amplitude", "direction", "speed_kmh")


def phase_statistics(runs: list[dict[str, Any]], settle: float) -> dict[str, float]:
    """CSV columns of a case from its runs: each statistic's mean over the entry phases, and the CDN's range.

    A run that ended in an event (contact, lost levitation) has no windows; the
    case then reports the event and no DN, rather than a mean over the runs that
    happened to survive.
    """
    if not runs or any(not r["windows"] for r in runs):
        return {}
    per_run = [case_statistics(r, settle) for r in runs]
    row: dict[str, float] = {}
    for statistic in STATISTICS:
        for name in per_run[0][statistic]:
            values = np.array([s[statistic][name] for s in per_run])
            row[column(name, statistic)] = float(np.mean(values)) if np.all(np.isfinite(values)) else math.nan
            if name == CDN_SOURCE and len(runs) > 1:
                row[f"{column(name, statistic)}_min"] = float(np.min(values))
                row[f"{column(name, statistic)}_max"] = float(np.max(values))
    return row


def table(grid: Grid, results: list[list[dict[str, Any]]]) -> list[dict[str, Any]]:
    """One row per case: parameters, each statistic of each DN and the CDN averaged over the entry phases."""
    rows = []
    for case, runs in zip(grid.cases, results, strict=True):
        row: dict[str, Any] = {k: case.get(k, grid.base.get(k, "")) for k in CSV_FIXED}
        row["direction"] = case.get("direction", "vertical")
        row.update({k: json.dumps(v) if isinstance(v, dict) else v for k, v in case.items() if k not in row})
        row.update(phase_statistics(runs, grid.settle))
        row.update(comfort_columns(runs))
        events = [f"phase {r.get('phase', 0.0):.3f}: {e}" if len(runs) > 1 else e for r in runs for e in r["events"]]
        row.update(runs=len(runs), windows=min(len(r["windows"]) for r in runs), event="; ".join(events),
                   wall_s=sum(r["wall_s"] for r in runs))
        rows.append(row)
    return rows


def write_csv(rows: list[dict[str, Any]], path: Path) -> None:
    columns = list(dict.fromkeys(k for row in rows for k in row))
    with path.open("w", newline="") as handle:
        writer = csv.DictWriter(handle, columns, restval="")
        writer.writeheader()
        writer.writerows(rows)


def _roles(results: list[list[dict[str, Any]]]) -> dict[str, str]:
    """Channel role -> channel name (from any finished run)."""
    roles = next((r["roles"] for runs in results for r in runs if r.get("roles")), {})
    return {role: name for name, role in roles.items()}


def plot(grid: Grid, rows: list[dict[str, Any]], results: list[list[dict[str, Any]]], outdir: Path) -> list[Path]:
    """Per statistic: DN panels and CDN against each varied track parameter, one line per magnet type.

    With several entry phases the CDN figure shades each line's range over them.
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    roles = _roles(results)
    written = []
    for statistic, x in itertools.product(grid.statistics, ("wavelength", "amplitude")):
        family = [r for r in rows if _varies(grid, r["family"], x)]
        if not family:
            continue
        panels = [(column(roles[role], statistic), title) for role, title in DN_PANELS if role in roles]
        fig, axes = plt.subplots(1, len(panels), figsize=(4.2 * len(panels), 3.6), squeeze=False)
        for ax, (name, title) in zip(axes[0], panels, strict=True):
            _lines(ax, family, x, name, f"DN, {title} ({statistic})")
        written.append(_save(fig, outdir / f"dn_vs_{x}_{statistic}.png"))
        fig, ax = plt.subplots(figsize=(5.0, 3.6))
        title = f"CDN ({statistic} window{'s' * (statistic == 'mean')}"
        title += f", mean of {grid.entry_phases} entry phases)" if grid.entry_phases > 1 else ")"
        _lines(ax, family, x, column(CDN_SOURCE, statistic), title, band=grid.entry_phases > 1)
        for level, style in ((0.1, ":"), (0.2, "--")):
            ax.axhline(level, color="grey", linestyle=style, linewidth=0.8)
        written.append(_save(fig, outdir / f"cdn_vs_{x}_{statistic}.png"))
    return written


def _varies(grid: Grid, family: str, key: str) -> bool:
    values = {c.get(key) for c in grid.cases if c["family"] == family}
    return len(values) > 1


def _lines(ax, rows: list[dict[str, Any]], x: str, column: str, title: str, band: bool = False) -> None:
    """One line per magnet type; ``band`` shades the ``<column>_min`` .. ``_max`` range."""
    scale, unit = (1e3, "mm") if x == "amplitude" else (1.0, "m")
    styles = itertools.cycle(("o-", "s--", "^:"))  # distinct, so coinciding lines (EMS, EMS+SM) both show
    for magnet_type, style in zip(dict.fromkeys(r["magnet_type"] for r in rows), styles, strict=False):
        part = sorted((r for r in rows if r["magnet_type"] == magnet_type), key=lambda r: r[x])
        xs = [r[x] * scale for r in part]
        (line,) = ax.plot(xs, [r.get(column, math.nan) for r in part], style,
                          label=MAGNET_LABELS.get(magnet_type, magnet_type), markersize=3)
        if band:
            ax.fill_between(xs, [r.get(f"{column}_min", math.nan) for r in part],
                            [r.get(f"{column}_max", math.nan) for r in part], color=line.get_color(), alpha=0.12)
    ax.set_xlabel(f"{x} ({unit})")
    ax.set_title(title)
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8)


def _save(fig, path: Path) -> Path:
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    import matplotlib.pyplot as plt

    plt.close(fig)
    return path


# ------------------------------------------------------------ command line
def parallel_parser(command: str, description: str, subject: str, subject_help: str) -> argparse.ArgumentParser:
    """The command line of a command that runs cases on local workers or a Dask cluster (sweep, calibrate)."""
    parser = argparse.ArgumentParser(prog=f"ros2 run maglev_monitor {command}", description=description)
    parser.add_argument(subject, help=subject_help)
    parser.add_argument("-o", "--output", required=True, type=Path, help="output folder (CSV, PNG, cache/)")
    parser.add_argument("--workers", type=int, default=None, help="local worker processes (default: CPU count)")
    parser.add_argument("--scheduler", default=None, help="Dask scheduler address (tcp://host:port)")
    return parser


def build_parser() -> argparse.ArgumentParser:
    return parallel_parser("sweep", __doc__.split("\n\n")[0], "grid",
                           "grid YAML path or packaged grid name (e.g. hs77_harmonic)")


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of ``ros2 run maglev_monitor sweep``."""
    args = build_parser().parse_args(argv)
    try:
        grid = load_grid(args.grid)
    except SweepError as error:
        print(f"error: {error}", file=sys.stderr)
        return 2
    args.output.mkdir(parents=True, exist_ok=True)
    started = time.perf_counter()
    results = run_grid(grid, args.output, args.workers, args.scheduler)
    rows = table(grid, results)
    write_csv(rows, args.output / "results.csv")
    figures = plot(grid, rows, results, args.output)
    wall = time.perf_counter() - started
    print(f"{len(rows)} cases in {wall:.1f} s -> {args.output / 'results.csv'}; figures: "
          + ", ".join(p.name for p in figures))
    return 0


if __name__ == "__main__":
    sys.exit(main())
