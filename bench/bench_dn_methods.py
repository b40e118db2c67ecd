"""Benchmark: DN methods compared on the same cases (false alarms, oracle error, cost).

Methods (maglev_monitor.methods): plain, bandlimit (channel low-passed to its
band), floor (amplitude floor), surrogate (phase-randomised linear null
hypothesis), bandlimit+surrogate, and emd's ensemble and masked sifts.
Cases:

- false alarms: a pure cosine plus white noise (1, 3, 5 % of its RMS; 20 dB
  SNR), and every window of in-process runs on the German low spectrum
  (ls20 at 80 km/h; hs77 at 300 km/h, vertical), whose CDN is a false alarm
  whenever it reaches WARNING (the response is random, not nonlinear: the
  linearised twin will make that exact);
- oracle error: cos(w t + e sin 2 w t), e = 0.05, 0.1, 0.2, clean and at 30 dB SNR;
- cost: ms per window, and a plain Python loop of 10^6 iterations timed in
  the same run (the machine's speed at that moment: two cores shared).

- real time: wall ms per update of the packaged hs77 channels (8 s windows,
  1 s hop, an 80 m / 1 mm harmonic in both directions so that no channel is
  quiet; and German low at 300 km/h) with the plain and the packaged method,
  the latter also with the channels in 2 worker processes (the monitor
  node's default), against half a hop; the first update (workers starting)
  is not counted.

- false alarms across speeds: plain, bandlimit and the packaged method on
  hs77 German low at 100, 200, 300 km/h and German high at 100, 150,
  200 km/h (it loses levitation in-process on German high at 250 km/h with
  this seed), ls20 on German low at 40, 80, 120 km/h, and the linearised twins of hs77 (low, 300) and
  ls20 (low, 80), each with 0, 1 and 5 % white noise.

Prints a table and writes bench/results/dn_methods.json.  Takes long (the
surrogate methods analyse up to 20 copies of a window); ``--realtime`` or
``--false-alarms`` measures only that section and updates it in the file;
``--methods a,b`` recomputes only those methods' rows (the other sections
are kept from the file).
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
from maglev_monitor.dn import DnParams  # noqa: E402
from maglev_monitor.methods import DnMethod  # noqa: E402
from maglev_monitor.rolling import Monitor  # noqa: E402

METHODS = ("plain", "bandlimit", "floor", "surrogate", "bandlimit+surrogate", "bandlimit+surrogate+periodic",
           "ensemble", "mask")
FS, F0 = 200.0, 5.13
T = np.arange(0.0, 8.0, 1.0 / FS)
W = 2.0 * np.pi * F0
BAND = 4.5 * F0
PARAMS = DnParams(amplitude_floor=0.2, surrogates=9)
#: the rank test of the packaged method: 19 surrogates (p = 0.05), DNs below the warning threshold untested
RANK = {"surrogates": 19, "surrogate_quantile": 1.0, "surrogate_gate": 0.1}
#: false alarms across speeds: (vehicle, spectrum, speeds, directions); hs77 loses levitation in-process on
#: German low from 450 km/h and on German high at 250 km/h (seed 1), so it runs below those
SPEEDS = (("hs77", "low", (100.0, 200.0, 300.0), ("vertical",)), ("hs77", "high", (100.0, 150.0, 200.0), ("vertical",)),
          ("ls20", "low", (40.0, 80.0, 120.0), ("vertical", "lateral")))
NOISES = (0.0, 0.01, 0.05)  #: white sensor noise, fraction of each channel's RMS
RUNS = {"ls20 low 80 km/h": ("ls20", 80.0, ("vertical", "lateral")),
        "hs77 low 300 km/h": ("hs77", 300.0, ("vertical",))}


def noisy(x: np.ndarray, fraction: float, seed: int = 0) -> np.ndarray:
    return x + np.random.default_rng(seed).normal(0.0, fraction * np.std(x), x.size)


def plain_loop_ms() -> float:
    t0 = time.perf_counter()
    total = 0
    for i in range(1_000_000):
        total += i
    return (time.perf_counter() - t0) * 1e3


def synthetic_cases() -> dict[str, tuple[np.ndarray, float]]:
    """name -> (window, true DN)."""
    cosine = np.cos(W * T)
    cases = {f"cosine + {p:g} % noise": (noisy(cosine, p / 100.0), 0.0) for p in (1, 3, 5)}
    cases["cosine, 20 dB SNR"] = (noisy(cosine, 0.1), 0.0)
    for e in (0.05, 0.1, 0.2):
        x = np.cos(W * T + e * np.sin(2.0 * W * T))
        cases[f"oracle e={e:g}"] = (x, np.sqrt(2.0) * e)
        cases[f"oracle e={e:g}, 30 dB"] = (noisy(x, 10 ** -1.5), np.sqrt(2.0) * e)
    return cases


def method_params(method: str) -> DnParams:
    """The bench's settings, with the packaged rank test for the periodic method."""
    return dataclasses.replace(PARAMS, **RANK) if "periodic" in method else PARAMS


def vehicle_series(vehicle: str, speed: float, directions: tuple[str, ...], level: str = "low",
                   model: str = "nonlinear") -> dict[str, np.ndarray]:
    from maglev_monitor.sweep import channel_series
    from maglev_sim.runner import run
    from maglev_sim.scenario import parse_scenario

    track = [{"type": "german_spectrum", "level": level, "direction": d, "seed": 1 + i,
              "rails": "identical"} for i, d in enumerate(directions)]
    scenario = parse_scenario({"vehicle": vehicle, "speed_kmh": speed, "duration": 12.0, "model": model,
                               "track": {"components": track}, "output": {"plots": False}}, "bench")
    result = run(scenario)
    if result.events:
        raise RuntimeError(f"{vehicle} {level} {speed} km/h: {result.events[0]}")
    return channel_series(load_config(vehicle), result)


def false_alarms(methods: tuple[str, ...] = ("plain", "bandlimit", "bandlimit+surrogate+periodic")
                 ) -> dict[str, object]:
    """Windows and largest CDN per method on the German spectra at three speeds and the linearised twin.

    Packaged channels and settings (4 s hop, two 8 s windows per 12 s run), white noise of NOISES.
    """
    cases = [(v, lvl, s, d, "nonlinear") for v, lvl, speeds, d in SPEEDS for s in speeds]
    cases += [("hs77", "low", 300.0, ("vertical",), "linearised"), ("ls20", "low", 80.0, ("vertical", "lateral"),
                                                                       "linearised")]
    out: dict[str, object] = {}
    for vehicle, level, speed, directions, model in cases:
        name = f"{vehicle} {'twin, ' if model == 'linearised' else ''}German {level} {speed:g} km/h"
        try:
            series = vehicle_series(vehicle, speed, directions, level, model)
        except RuntimeError as error:  # levitation lost: no monitor figures
            out[name] = {"event": str(error)}
            print(error, flush=True)
            continue
        row: dict[str, object] = {}
        for method in methods:
            config = dataclasses.replace(load_config(vehicle), hop_s=4.0, method=method)
            for noise in NOISES:
                rng = np.random.default_rng(11)
                noisy_series = {k: v + rng.normal(0.0, noise * np.std(v), v.size) for k, v in series.items()}
                updates = Monitor(config).push(noisy_series)
                cdns = [u.cdn.value for u in updates if u.cdn.valid]
                row[f"{method}, noise {noise:g}"] = {
                    "windows": len(updates), "max_cdn": max(cdns, default=float("nan")),
                    "warning_windows": sum(c > config.alarm.warning for c in cdns),
                    "ms_per_update": 1e3 * float(np.mean([u.compute_s for u in updates]))}
        out[name] = row
        print(name, "  ".join(f"{k}: {v['max_cdn']:.3f} ({v['warning_windows']}/{v['windows']})"
                              for k, v in row.items()), flush=True)
    return out


def vehicle_row(method: str, vehicle: str, series: dict[str, np.ndarray]) -> dict[str, float]:
    config = load_config(vehicle)
    channels = tuple(dataclasses.replace(c, band_hz=min(40.0, 0.3 * c.rate_hz)) for c in config.channels)
    extra = RANK if "periodic" in method else {"surrogates": PARAMS.surrogates}
    config = dataclasses.replace(config, channels=channels, method=method, hop_s=2.0, dn=dataclasses.replace(
        config.dn, amplitude_floor=PARAMS.amplitude_floor, **extra))
    updates = Monitor(config).push(series)
    cdns = [u.cdn.value for u in updates if u.cdn.valid]
    return {"windows": len(updates), "max_cdn": max(cdns, default=float("nan")),
            "warning_windows": sum(c > config.alarm.warning for c in cdns),
            "ms_per_update": 1e3 * float(np.mean([u.compute_s for u in updates]))}


def realtime(hops: int = 8) -> dict[str, object]:
    """Wall ms per update of the packaged hs77 channels, plain and packaged method, with the plain-loop floor."""
    from maglev_monitor.sweep import channel_series
    from maglev_sim.runner import run
    from maglev_sim.scenario import parse_scenario

    config = load_config("hs77")
    track = [{"type": "harmonic", "direction": d, "wavelength": 80.0, "amplitude": 0.001}
             for d in ("vertical", "lateral")]
    result = run(parse_scenario({"vehicle": "hs77", "speed_kmh": 600.0, "duration": config.window_s + hops,
                                 "track": {"components": track}, "output": {"plots": False}}, "bench"))
    series = channel_series(config, result)
    out: dict[str, object] = {"plain_loop_ms_before": plain_loop_ms(), "hops": hops,
                              "half_hop_ms": 500.0 * config.hop_s, "channels": len(config.channels)}
    random = vehicle_series("hs77", 300.0, ("vertical",))
    for track, data in (("", series), (", German low 300 km/h", random)):
        for method, workers in (("plain", 1), (config.method, 1), (config.method, 2)):
            monitor = Monitor(dataclasses.replace(config, method=method), workers=workers)
            monitor.push({k: v[:config.window_samples] for k, v in data.items()})  # workers started and warm
            walls = [u.compute_s for u in monitor.push({k: v[config.window_samples:] for k, v in data.items()})]
            monitor.close()
            label = method + (f", {workers} workers" if workers > 1 else "") + track
            out[label] = {"wall_ms_median": 1e3 * float(np.median(walls)), "wall_ms_max": 1e3 * float(np.max(walls)),
                          "updates": len(walls), "wall_ms": [round(1e3 * w) for w in walls]}
    out["plain_loop_ms_after"] = plain_loop_ms()
    print(json.dumps(out, indent=1))
    return out


def main() -> int:
    path = Path(__file__).resolve().parent / "results" / "dn_methods.json"
    args = sys.argv[1:]
    if args and args[0] in ("--realtime", "--false-alarms"):
        data = json.loads(path.read_text()) if path.exists() else {"benchmark": "dn_methods"}
        if args[0] == "--realtime":
            data["realtime"] = realtime()
        else:
            data["false_alarms"] = false_alarms()
        path.write_text(json.dumps(data, indent=2, default=float) + "\n")
        return 0
    only = args[args.index("--methods") + 1].split(",") if "--methods" in args else list(METHODS)
    floor_before = plain_loop_ms()
    cases = synthetic_cases()
    series = {name: vehicle_series(*spec) for name, spec in RUNS.items()}
    previous = json.loads(path.read_text()) if path.exists() else {}
    old = previous.get("methods", {})
    rows = {}
    for method in METHODS:
        if method not in only:
            if method in old:
                rows[method] = old[method]
            continue
        m = DnMethod(method)
        row: dict[str, object] = {"cases": {}, "vehicles": {}}
        times = []
        for name, (x, truth) in cases.items():
            t0 = time.perf_counter()
            value = m(x, FS, method_params(method), BAND).value
            times.append(time.perf_counter() - t0)
            row["cases"][name] = {"dn": value, "rel_error": (value / truth - 1.0) if truth else None}
        row["ms_per_window"] = 1e3 * float(np.median(times))
        for name, data in series.items():
            row["vehicles"][name] = vehicle_row(method, RUNS[name][0], data)
        rows[method] = row
        print(f"{method:22s} {row['ms_per_window']:7.1f} ms/window  " + "  ".join(
            f"{k}: {v['dn']:.3f}" for k, v in row["cases"].items()) + "  " + "  ".join(
            f"{k}: max CDN {v['max_cdn']:.3f} ({v['warning_windows']}/{v['windows']} >= WARNING)"
            for k, v in row["vehicles"].items()), flush=True)
    floor_after = plain_loop_ms()
    print(f"plain loop of 10^6 iterations: {floor_before:.1f} ms before, {floor_after:.1f} ms after")
    out = {"benchmark": "dn_methods", "python": platform.python_version(), "machine": platform.machine(),
           "cpus": os.cpu_count(), "plain_loop_ms": [floor_before, floor_after], "band_hz": BAND,
           "params": dataclasses.asdict(PARAMS), "rank_test": RANK, "methods": rows}
    partial = len(only) < len(METHODS)  # the other sections are carried over
    out["realtime"] = previous.get("realtime") if partial else realtime()
    out["false_alarms"] = previous.get("false_alarms") if partial else false_alarms()
    if partial and path.exists():  # a section measured meanwhile by another run is kept
        out["false_alarms"] = json.loads(path.read_text()).get("false_alarms", out["false_alarms"])
    path.write_text(json.dumps(out, indent=2, default=float) + "\n")
    print(f"wrote {path}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
