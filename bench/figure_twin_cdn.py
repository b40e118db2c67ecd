"""Figure: rolling CDN of the nonlinear model against its linearised twin on the same random track.

The twin (scenario ``model: linearised``: magnet force and coil linearised at
the operating point, same layout, controllers and track) responds linearly by
construction, so any alarm the monitor raises on it is a false alarm.  Both
models run over the same German low spectrum realisation (same seed), 30 s,
and the monitor analyses each with its packaged configuration (8 s windows,
1 s hop) under two DN methods: ``plain`` and the packaged one.  Panels:

- hs77 at 300 km/h, vertical irregularity (seed 2: with seed 1 the nonlinear
  model loses levitation in-process at 23.7 s, the twin does not);
- ls20 at 80 km/h, vertical (seed 1) and lateral (seed 2) irregularity.

If plain reads the nonlinear model and its twin alike, its alarms come from
the linear random response, not from nonlinearity.  Prints a table (windows,
largest CDN, windows at or above WARNING per model and method; largest
|CDN nonlinear - CDN twin| per method), writes bench/results/twin_cdn.json
and docs/figures/cdn_twin_random_track.png.  Takes a few minutes (the
packaged method rank-tests random windows against surrogates); progress on
stderr.  ``python bench/figure_twin_cdn.py [--panels hs77,ls20]`` (the file and
figure then hold only those panels).
"""

from __future__ import annotations

import os

for _var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS", "NUMBA_NUM_THREADS"):
    os.environ.setdefault(_var, "1")

import dataclasses  # noqa: E402
import json  # noqa: E402
import platform  # noqa: E402
import sys  # noqa: E402
import time  # noqa: E402
from pathlib import Path  # noqa: E402

import numpy as np  # noqa: E402

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "src" / "maglev_monitor"))
from maglev_monitor.config import load_config  # noqa: E402
from maglev_monitor.dn import NOT_SIGNIFICANT  # noqa: E402
from maglev_monitor.rolling import CDN_SOURCE, Monitor  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
RESULTS = ROOT / "bench" / "results" / "twin_cdn.json"
FIGURE = ROOT / "docs" / "figures" / "cdn_twin_random_track.png"
LEVEL = "low"  #: German spectrum
DURATION = 30.0  #: s
MODELS = ("nonlinear", "linearised")
#: panel -> (vehicle, speed km/h, ((direction, seed), ...))
PANELS = {"hs77": ("hs77", 300.0, (("vertical", 2),)),
          "ls20": ("ls20", 80.0, (("vertical", 1), ("lateral", 2)))}


def progress(message: str) -> None:
    print(f"[{time.strftime('%H:%M:%S')}] {message}", file=sys.stderr, flush=True)


def channels(vehicle: str, speed: float, track: tuple[tuple[str, int], ...], model: str) -> dict[str, np.ndarray]:
    """The packaged monitor channels of one in-process run over the German spectrum."""
    from maglev_monitor.sweep import channel_series
    from maglev_sim.runner import run
    from maglev_sim.scenario import parse_scenario

    components = [{"type": "german_spectrum", "level": LEVEL, "direction": d, "seed": s, "rails": "identical"}
                  for d, s in track]
    result = run(parse_scenario({"vehicle": vehicle, "speed_kmh": speed, "duration": DURATION, "model": model,
                                 "track": {"components": components}, "output": {"plots": False}}, "twin_cdn"))
    if result.events:  # a lost levitation ends the run: no like-for-like comparison
        raise RuntimeError(f"{vehicle} {model} {speed:g} km/h: {result.events[0]}")
    return channel_series(load_config(vehicle), result)


def cdn_trace(vehicle: str, method: str, series: dict[str, np.ndarray], label: str) -> dict[str, object]:
    """Rolling CDN of the packaged monitor configuration with ``method``, and its summary."""
    config = dataclasses.replace(load_config(vehicle), method=method)
    monitor, updates = Monitor(config), []
    hop, n = config.hop_samples, next(iter(series.values())).size
    for lo in range(0, n, hop):  # a hop at a time, as the node receives it
        for u in monitor.push({k: v[lo:lo + hop] for k, v in series.items()}):
            updates.append(u)
            progress(f"{label}, {method}: window {len(updates)} ending at {u.time:.0f} s, CDN {u.cdn.value:.3f}")
    cdns = [u.cdn.value if u.cdn.valid else None for u in updates]
    valid = [c for c in cdns if c is not None]
    raised = [e for u in updates for e in u.events if e.level > e.previous]
    dns = [r for u in updates for r in u.channels.values()]
    tested = [r for r in dns if r.status == NOT_SIGNIFICANT or (r.valid and "surrogate level" in r.reason)]
    return {"time_s": [u.time for u in updates], "cdn": cdns, "windows": len(updates),
            "valid_windows": len(valid), "max_cdn": max(valid, default=float("nan")),
            "warning_windows": sum(c >= config.alarm.warning for c in valid),
            "critical_windows": sum(c >= config.alarm.critical for c in valid),
            "cdn_alarms_raised": sum(e.source == CDN_SOURCE for e in raised),
            "channel_alarms_raised": sum(e.source != CDN_SOURCE for e in raised),
            # the rank test (packaged method): channel windows tested, and passed (DN above all surrogates)
            "rank_tested": len(tested), "rank_passed": sum(r.status != NOT_SIGNIFICANT for r in tested),
            "ms_per_update": 1e3 * float(np.mean([u.compute_s for u in updates]))}


def panel(name: str) -> dict[str, object]:
    """Both models, both methods, for one panel; with the largest model difference per method."""
    vehicle, speed, track = PANELS[name]
    methods = ("plain", load_config(vehicle).method)
    runs: dict[str, dict[str, object]] = {}
    for model in MODELS:
        progress(f"{vehicle} {model} {speed:g} km/h: simulating {DURATION:g} s")
        series = channels(vehicle, speed, track, model)
        runs[model] = {m: cdn_trace(vehicle, m, series, f"{vehicle} {model}") for m in methods}
    difference = {m: float(np.nanmax(np.abs(np.subtract(
        np.array(runs["nonlinear"][m]["cdn"], dtype=float), np.array(runs["linearised"][m]["cdn"], dtype=float)))))
                  for m in methods}
    return {"vehicle": vehicle, "speed_kmh": speed, "spectrum": f"German {LEVEL}",
            "track": [{"direction": d, "seed": s} for d, s in track], "duration_s": DURATION,
            "runs": runs, "max_abs_difference": difference}


def print_table(panels: dict[str, dict]) -> None:
    print(f"{'run':30s} {'method':30s} {'windows':>7s} {'max CDN':>8s} {'>= WARNING':>10s} {'CDN alarms':>10s} "
          f"{'channel alarms':>14s} {'rank passed':>11s} {'ms/update':>9s}")
    for p in panels.values():
        for model, methods in p["runs"].items():
            for method, r in methods.items():
                run = f"{p['vehicle']} {model} {p['speed_kmh']:g} km/h"
                ranks = f"{r['rank_passed']}/{r['rank_tested']}" if r["rank_tested"] else "-"
                print(f"{run:30s} {method:30s} {r['windows']:7d} {r['max_cdn']:8.3f} {r['warning_windows']:10d} "
                      f"{r['cdn_alarms_raised']:10d} {r['channel_alarms_raised']:14d} {ranks:>11s} "
                      f"{r['ms_per_update']:9.0f}")
        for method, d in p["max_abs_difference"].items():
            print(f"{p['vehicle']}: largest |CDN nonlinear - CDN twin|, {method}: {d:.3f}")


def plot(panels: dict[str, dict], path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    config = load_config(next(iter(panels.values()))["vehicle"])
    fig, axes = plt.subplots(len(panels), 1, figsize=(9, 3.6 * len(panels)), squeeze=False)
    styles = {"nonlinear": {"ls": "-", "marker": "o"}, "linearised": {"ls": ":", "marker": "x"}}
    for ax, p in zip(axes[:, 0], panels.values(), strict=True):
        for model, methods in p["runs"].items():
            for (method, r), colour in zip(methods.items(), ("tab:red", "tab:blue"), strict=True):
                label = f"{'twin' if model == 'linearised' else 'nonlinear'}, {method}"
                ax.plot(r["time_s"], np.array(r["cdn"], dtype=float), color=colour, ms=4, lw=1.2, label=label,
                        **styles[model])
        for level, value in (("WARNING", config.alarm.warning), ("CRITICAL", config.alarm.critical)):
            ax.axhline(value, color="0.35", ls="--", lw=1.0)
            ax.annotate(f"{level} {value:g}", (1.0, value), xycoords=("axes fraction", "data"),
                        xytext=(-4, 3), textcoords="offset points", ha="right", fontsize=8, color="0.25")
        directions = " + ".join(t["direction"] for t in p["track"])
        ax.set_title(f"{p['vehicle']} at {p['speed_kmh']:g} km/h, {p['spectrum']} spectrum ({directions}): "
                     "nonlinear model vs linearised twin", fontsize=10)
        ax.set_ylabel("rolling CDN")
        ax.set_ylim(-0.01, 0.42)
        ax.grid(alpha=0.3)
        ax.legend(loc="upper center", ncol=2, fontsize=8)
    axes[-1, 0].set_xlabel(f"time at window end (s); {config.window_s:g} s windows, {config.hop_s:g} s hop")
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110)
    plt.close(fig)


def main() -> int:
    args = sys.argv[1:]
    names = args[args.index("--panels") + 1].split(",") if "--panels" in args else list(PANELS)
    panels = {name: panel(name) for name in names}
    print_table(panels)
    config = load_config(next(iter(panels.values()))["vehicle"])
    results = {"benchmark": "twin_cdn",
               "machine": f"{platform.machine()}, {os.cpu_count()} cores, {platform.python_implementation()} "
                          f"{platform.python_version()}",
               "date": time.strftime("%Y-%m-%d"), "window_s": config.window_s, "hop_s": config.hop_s,
               "warning": config.alarm.warning, "critical": config.alarm.critical, "panels": panels}
    RESULTS.parent.mkdir(parents=True, exist_ok=True)
    RESULTS.write_text(json.dumps(results, indent=1, default=float) + "\n")
    plot(panels, FIGURE)
    print(f"wrote {RESULTS.relative_to(ROOT)} and {FIGURE.relative_to(ROOT)}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
