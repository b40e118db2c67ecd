"""Calibration corpus: every monitor window of many runs beside its ground truth.

``ros2 run maglev_monitor calibrate <corpus.yaml | hs77> -o <outdir> [--workers N] [--scheduler tcp://...]``

Each case runs the vehicle and its linearised twin on the same track,
controllers and sensor seeds (:mod:`maglev_monitor.truth`), and analyses the
vehicle's run as the monitor does: the channels' DNs and the CDN of each
method named in ``methods``, and the magnets' force share and saturation
(:mod:`maglev_monitor.linearity`).  Every window becomes a row of
``windows.csv``: case, family, split, end time, nu (the nonlinearity share)
and the truth labels, each method's CDN, status and channel DNs.
:mod:`maglev_monitor.calibration_report` turns the rows into the scatter of
CDN against nu, the ROC of each threshold, the confusion tables at 0.1 and
0.2 and the targets table, for the chosen part and the held-back part.

Corpus YAML::

    monitor: {config: hs77}      # packaged name or path; window / hop optional
    duration: 16.0               # s per run (a case may set its own)
    methods: [bandlimit+surrogate+periodic, magnet]
    holdout: 3                   # every third case of each family is held back (seeded shuffle)
    seed: 0
    families:
      - name: harmonic
        base: {vehicle: hs77}    # scenario fields shared by the family
        vary: {amplitude: [0.0005, 0.008], wavelength: [10, 200], speed_kmh: [300, 600]}

Case keys besides scenario fields: ``amplitude`` + ``wavelength``
(+ ``direction``): a harmonic over the whole run; with ``section`` [t0, t1]
(s) only between those times (entered and left); ``depth`` (+ ``length``,
``at`` s): a local dip reached at ``at``; ``level`` + ``seed``: the German
spectrum; ``kp_factor``: levitation kp at that multiple of the stability
bound (found by bisection of the sampled loop's eigenvalues); ``sensors``:
``ideal`` or ``default`` (the packaged sensor models, seed = the case seed).
Finished cases are cached in ``<outdir>/cache`` by the hash of their
specification, so an interrupted calibration resumes.
"""

from __future__ import annotations

import argparse
import hashlib
import itertools
import json
import os
import random
import sys
import time
from collections.abc import Callable, Iterator, Sequence
from dataclasses import dataclass
from functools import cache
from pathlib import Path
from typing import Any, TextIO

import numpy as np

from maglev_common.validation import ConfigError, load_yaml_file

from .config import MonitorConfig
from .linearity import MAGNET_KEYS, magnet_linearity
from .sweep import (
    channel_series,
    magnet_layout_of_run,
    magnet_series,
    monitor_config,
    parallel_parser,
    run_gap_alarms,
    run_monitor,
    write_csv,
)
from .truth import ground_truth, run_pair, window_bounds

PACKAGED = Path(__file__).resolve().parent / "corpora"
TRACK_KEYS = ("amplitude", "wavelength", "direction", "section", "depth", "length", "at", "level", "seed")
CASE_KEYS = (*TRACK_KEYS, "kp_factor", "sensors")
CORPUS_VERSION = 4  #: bump when a change alters a case's rows (the cache key holds it)


@dataclass(frozen=True)
class Corpus:
    """A validated corpus: its cases (family, split and scenario mapping each) and the monitor."""

    origin: str
    monitor: dict[str, Any]
    methods: tuple[str, ...]
    cases: tuple[dict[str, Any], ...]


def _fail(origin: str, where: str, message: str) -> None:
    raise ConfigError(origin, where, message)


def load_corpus(path_or_name: str | Path) -> Corpus:
    """Read and validate a corpus YAML (a packaged name such as ``hs77`` or a path)."""
    path = Path(path_or_name)
    if not path.suffix and not path.exists():
        path = PACKAGED / f"{path_or_name}.yaml"
    if not path.is_file():
        raise ConfigError(str(path_or_name), "corpus", "not found (packaged: "
                          f"{', '.join(p.stem for p in sorted(PACKAGED.glob('*.yaml')))})")
    return parse_corpus(load_yaml_file(path), str(path))


def parse_corpus(data: Any, origin: str) -> Corpus:
    """A corpus from its mapping; errors name the field."""
    if not isinstance(data, dict):
        _fail(origin, "top level", "expected a mapping")
    from .methods import method_problem

    methods = tuple(data.get("methods", ("bandlimit+surrogate+periodic",)))
    for m in methods:
        if method_problem(m):
            _fail(origin, f"methods: {m}", method_problem(m))
    holdout = int(data.get("holdout", 3))
    if holdout < 2:
        _fail(origin, "holdout", "every holdout-th case is held back: at least 2")
    rng = random.Random(int(data.get("seed", 0)))
    duration = float(data.get("duration", 16.0))
    families = data.get("families")
    if not isinstance(families, list) or not families:
        _fail(origin, "families", "expected a non-empty list")
    cases = []
    for j, family in enumerate(families):
        where = f"families[{j}]"
        if not isinstance(family, dict) or "name" not in family:
            _fail(origin, where, "expected a mapping with a name")
        vary = family.get("vary", {})
        if not isinstance(vary, dict) or any(not isinstance(v, list) or not v for v in vary.values()):
            _fail(origin, f"{where}.vary", "expected a mapping of non-empty lists")
        keys = list(vary)
        combos = [dict(zip(keys, values, strict=True)) for values in itertools.product(*vary.values())]
        order = list(range(len(combos)))
        rng.shuffle(order)
        held = {order[k] for k in range(holdout - 1, len(order), holdout)}
        for k, combo in enumerate(combos):
            case = {**family.get("fixed", {}), **combo}
            base = {"duration": duration, **family.get("base", {})}
            cases.append({"family": family["name"], "split": "holdout" if k in held else "train",
                          "case": case, "scenario": scenario_of(base, case, f"{origin}: {where}")})
    return Corpus(origin, dict(data.get("monitor", {"config": "hs77"})), methods, tuple(cases))


def scenario_of(base: dict[str, Any], case: dict[str, Any], where: str) -> dict[str, Any]:
    """The scenario mapping of one case (track, gains and sensors from the case keys)."""
    mapping = {**base, **{k: v for k, v in case.items() if k not in CASE_KEYS}}
    speed = float(mapping.get("speed_kmh", 0.0)) / 3.6
    components = []
    if "amplitude" in case:
        component = {"type": "harmonic", "direction": case.get("direction", "vertical"),
                     "wavelength": float(case["wavelength"]), "amplitude": float(case["amplitude"])}
        if "section" in case:
            t0, t1 = case["section"]
            component.update(start=speed * float(t0), end=speed * float(t1))
        components.append(component)
    if "depth" in case:
        components.append({"type": "local_defect", "depth": float(case["depth"]),
                           "length": float(case.get("length", 4.0)), "position": speed * float(case.get("at", 6.0))})
    if "level" in case:
        components.append({"type": "german_spectrum", "level": case["level"], "direction": case.get(
            "direction", "vertical"), "seed": int(case.get("seed", 1)), "rails": "identical"})
    if components:
        mapping["track"] = {"components": components}
    if "kp_factor" in case:
        bound = stability_bound(mapping["vehicle"], mapping.get("magnet_type", "ems"))
        overrides = dict(mapping.get("gain_overrides", {}))
        overrides["levitation"] = {**overrides.get("levitation", {}), "kp": float(case["kp_factor"]) * bound}
        mapping["gain_overrides"] = overrides
    if case.get("sensors", "ideal") == "default":
        from maglev_sim.sensors import KINDS

        mapping["sensors"] = {"seed": int(case.get("seed", 0)), **{kind: {} for kind in KINDS}}  # every kind listed
    elif case.get("sensors", "ideal") != "ideal":
        raise ConfigError(where, "sensors", f"expected ideal or default, got {case['sensors']!r}")
    return mapping


@cache
def stability_bound(vehicle: str, magnet_type: str, tolerance: float = 1.0) -> float:
    """The levitation kp (A/m) below which the sampled closed loop is unstable (bisection)."""
    from maglev_control.gains import load_gains
    from maglev_sim.stability import check_stability

    lo, hi = 0.0, load_gains(vehicle).for_magnet_type(magnet_type).by_kind["levitation"].kp
    if not check_stability(vehicle, None, magnet_type, {"levitation": {"kp": hi}}).stable:
        raise ConfigError(vehicle, "gains", f"({magnet_type}) the default levitation kp {hi:g} is unstable")
    while hi - lo > tolerance:
        mid = 0.5 * (lo + hi)
        if check_stability(vehicle, None, magnet_type, {"levitation": {"kp": mid}}).stable:
            hi = mid
        else:
            lo = mid
    return hi


def case_key(spec: dict[str, Any]) -> str:
    """Hash of everything that decides a case's rows."""
    return hashlib.sha256(json.dumps(spec, sort_keys=True, default=str).encode()).hexdigest()[:16]


def magnet_rows(config: MonitorConfig, result: Any, bounds: list[tuple[int, int]]) -> list[dict[str, float]]:
    """Per window: each kind's force share and saturation from what the monitor receives."""
    layout, blocks = magnet_layout_of_run(config, result), magnet_series(config, result)
    gap, current, force, voltage = (blocks[k] for k in MAGNET_KEYS)
    rows = []
    for lo, hi in bounds:
        row: dict[str, float] = {}
        for kind, ix in layout.columns().items():
            m = magnet_linearity(gap[lo:hi, ix], current[lo:hi, ix], force[lo:hi, ix], voltage[lo:hi, ix],
                                 layout.current_min[ix], layout.current_max[ix], layout.voltage_limit[ix])
            row[f"{kind}_share"], row[f"{kind}_saturation"] = m.share, m.saturation
        rows.append(row)
    return rows


def lead_times(config: MonitorConfig, result: Any) -> dict[str, float | None]:
    """For a run that lost its vehicle: how long before the loss the magnet alarm and the gap margin
    first raised WARNING and CRITICAL, as the live monitor raises them (None: never)."""
    from .magnet_alarm import MagnetAlarm
    if not result.events:
        return {}
    loss = result.events[0].time
    layout = magnet_layout_of_run(config, result)
    blocks = magnet_series(config, result)
    n = blocks["magnet_gap"].shape[0]
    stamps = np.rint(np.arange(n) * 1e9 / config.source_rate_hz).astype(np.int64)
    alarm = MagnetAlarm(layout, [c["name"] for c in result.layout], config.magnets, config.alarm,
                        1.0 / config.source_rate_hz)
    raised = {"magnet": alarm.push(0, stamps, *blocks.values()), "gap": run_gap_alarms(config, result)}
    out: dict[str, float | None] = {"loss_s": loss}
    for source, alarms in raised.items():
        for level, name in ((1, "warning"), (2, "critical")):
            times = [a.stamp_ns * 1e-9 for a in alarms if a.event.level >= level > a.event.previous]
            out[f"lead_{source}_{name}"] = (loss - min(times)) if times else None
    return out


def run_case(spec: dict[str, Any]) -> dict[str, Any]:
    """One case: the twin pair, the truth and every method's monitor windows (a JSON-able dict)."""
    from .rolling import CDN_SOURCE
    t0 = time.perf_counter()
    config = monitor_config(spec["monitor"])
    pair = run_pair(spec["scenario"], spec["family"])
    truth = ground_truth(config, pair)
    measured = channel_series(config, pair.vehicle)
    n = next(iter(measured.values())).size
    bounds = window_bounds(n, config.window_samples, config.hop_samples)
    magnets = magnet_rows(config, pair.vehicle, bounds)
    loss = pair.vehicle.events[0].time if pair.vehicle.events else None
    rows = [{"end": t.end, "nu": t.nu, "twin_out_of_range": t.twin_out_of_range, "twin_lost": t.twin_lost,
             "label": t.label(), "gap_excursion": t.gap_excursion, "time_to_loss": (loss - t.end) if loss else None,
             **{f"nu_{c}": v for c, v in t.channels.items()}, **m} for t, m in zip(truth, magnets, strict=True)]
    for method in spec["methods"]:
        updates = run_monitor(_with_method(config, method), pair.vehicle)
        for row, u in zip(rows, updates, strict=False):
            row[f"cdn[{method}]"] = u.cdn.value if u.cdn.valid else None
            for name, r in u.channels.items():
                row[f"dn[{method}]_{name}"] = r.value if r.valid else None
                row[f"raw[{method}]_{name}"] = r.raw if r.valid else None
            row[f"level[{method}]"] = int(u.levels[CDN_SOURCE])
    return {"family": spec["family"], "split": spec["split"], "case": spec["case"], "rows": rows,
            "vehicle_events": [str(e) for e in pair.vehicle.events],
            "twin_events": [str(e) for e in pair.twin.events], "twin_stable": pair.twin_stable,
            "lead": lead_times(config, pair.vehicle),
            "wall_s": time.perf_counter() - t0}


def _with_method(config: MonitorConfig, method: str) -> MonitorConfig:
    import dataclasses

    return dataclasses.replace(config, method=method)


def map_cases(fn: Callable[[dict[str, Any]], dict[str, Any]], specs: list[dict[str, Any]], workers: int | None,
              scheduler: str | None) -> Iterator[tuple[int, dict[str, Any]]]:
    """(index, result) of fn over specs as they finish: local processes, or a Dask cluster."""
    if scheduler:
        from distributed import Client
        from distributed import as_completed as dask_completed

        with Client(scheduler) as client:
            futures = client.map(fn, specs, pure=False)
            index = {f.key: i for i, f in enumerate(futures)}
            for future in dask_completed(futures):
                yield index[future.key], future.result()
        return
    from concurrent.futures import ProcessPoolExecutor, as_completed

    with ProcessPoolExecutor(max_workers=workers or os.cpu_count()) as pool:
        futures = {pool.submit(fn, spec): i for i, spec in enumerate(specs)}
        for future in as_completed(futures):
            yield futures[future], future.result()


def run_corpus(corpus: Corpus, outdir: Path, workers: int | None = None, scheduler: str | None = None,
               stream: TextIO | None = None) -> list[dict[str, Any]]:
    """Every case's result, from the cache where it is there (progress on ``stream``)."""
    stream = stream or sys.stderr
    cache = outdir / "cache"
    cache.mkdir(parents=True, exist_ok=True)
    specs = [{**c, "monitor": corpus.monitor, "methods": list(corpus.methods), "version": CORPUS_VERSION}
             for c in corpus.cases]
    keys = [case_key(s) for s in specs]
    results: dict[int, dict[str, Any]] = {}
    for j, key in enumerate(keys):
        if (cache / f"{key}.json").is_file():
            results[j] = json.loads((cache / f"{key}.json").read_text())
    todo = [j for j in range(len(specs)) if j not in results]
    where = f"Dask scheduler {scheduler}" if scheduler else f"{workers or os.cpu_count()} local worker processes"
    stream.write(f"{len(specs)} cases: {len(results)} cached, {len(todo)} to run on {where}\n")
    started = time.perf_counter()
    for done, (i, result) in enumerate(map_cases(run_case, [specs[j] for j in todo], workers, scheduler), start=1):
        j = todo[i]
        temporary = cache / f"{keys[j]}.partial"
        temporary.write_text(json.dumps(result, default=float))
        temporary.replace(cache / f"{keys[j]}.json")
        results[j] = result
        elapsed = time.perf_counter() - started
        stream.write(f"[{done}/{len(todo)}] {elapsed:6.1f} s: {specs[j]['family']} {specs[j]['case']} "
                     f"({len(result['rows'])} windows, {result['wall_s']:.1f} s)\n")
        stream.flush()
    return [results[j] for j in range(len(specs))]


def window_table(results: Sequence[dict[str, Any]]) -> list[dict[str, Any]]:
    """One flat row per window of every case."""
    rows = []
    for k, r in enumerate(results):
        case = ";".join(f"{a}={b}" for a, b in r["case"].items())
        for w in r["rows"]:
            rows.append({"case_id": k, "family": r["family"], "split": r["split"], "case": case,
                         "twin_stable": r["twin_stable"], "vehicle_lost": bool(r["vehicle_events"]), **w})
    return rows


def build_parser() -> argparse.ArgumentParser:
    return parallel_parser("calibrate", __doc__.split("\n\n")[0], "corpus",
                           "corpus YAML path or packaged corpus name (e.g. hs77)")


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of ``ros2 run maglev_monitor calibrate``."""
    args = build_parser().parse_args(argv)
    try:
        corpus = load_corpus(args.corpus)
    except ConfigError as error:
        print(f"error: {error}", file=sys.stderr)
        return 2
    args.output.mkdir(parents=True, exist_ok=True)
    started = time.perf_counter()
    results = run_corpus(corpus, args.output, args.workers, args.scheduler)
    rows = window_table(results)
    write_csv(rows, args.output / "windows.csv")
    from .calibration_report import report

    summary = report(rows, corpus.methods, args.output, results=results)
    print(summary)
    print(f"{len(results)} cases, {len(rows)} windows in {time.perf_counter() - started:.1f} s -> "
          f"{args.output / 'windows.csv'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
