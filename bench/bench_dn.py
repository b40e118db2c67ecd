"""Benchmark: CPU time of one rolling-monitor update (all default channels).

Feeds the packaged default configuration (eight channels, 8 s windows at a
1 kHz source rate, each decimated to its own rate) with synthetic
intra-wave-modulated vibration plus noise, and times each hop's update in
process CPU time, pinned to one thread.  Target: < 250 ms per update.
Writes bench/results/dn.json next to this script.
"""

from __future__ import annotations

import os

for _var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS", "NUMBA_NUM_THREADS"):
    os.environ.setdefault(_var, "1")

import json  # noqa: E402
import platform  # noqa: E402
import sys  # noqa: E402
import time  # noqa: E402
from pathlib import Path  # noqa: E402

import numpy as np  # noqa: E402

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "src" / "maglev_monitor"))
from maglev_monitor.config import load_config  # noqa: E402
from maglev_monitor.rolling import Monitor  # noqa: E402

TARGET_MS = 250.0
HOPS = 20


def synthetic(config, seconds: float, seed: int = 0) -> dict[str, np.ndarray]:
    """Per channel: two modulated modes inside the channel's band plus noise."""
    rng = np.random.default_rng(seed)
    t = np.arange(round(seconds * config.source_rate_hz)) / config.source_rate_hz
    out = {}
    for ch in config.channels:
        f1, f2 = 0.9 + rng.uniform(0, 0.3), ch.rate_hz / 12.0 * rng.uniform(0.6, 1.0)
        x = np.cos(2 * np.pi * f1 * t + 0.1 * np.sin(4 * np.pi * f1 * t))
        x += 0.5 * np.cos(2 * np.pi * f2 * t + 0.05 * np.sin(4 * np.pi * f2 * t))
        out[ch.name] = x + 0.05 * rng.standard_normal(t.size)
    return out


def main() -> None:
    config = load_config()
    monitor = Monitor(config)
    data = synthetic(config, config.window_s + HOPS * config.hop_s)
    n0, hop = config.window_samples, config.hop_samples
    monitor.push({k: v[:n0] for k, v in data.items()})  # fill + warm-up (JIT)
    cpu_ms, wall_ms = [], []
    for k in range(HOPS):
        block = {name: v[n0 + k * hop:n0 + (k + 1) * hop] for name, v in data.items()}
        c0, w0 = time.process_time(), time.perf_counter()
        updates = monitor.push(block)
        cpu_ms.append((time.process_time() - c0) * 1e3)
        wall_ms.append((time.perf_counter() - w0) * 1e3)
        assert len(updates) == 1
    result = {
        "benchmark": "dn_monitor_update",
        "channels": len(config.channels),
        "window_s": config.window_s,
        "source_rate_hz": config.source_rate_hz,
        "channel_rates_hz": {c.name: c.rate_hz for c in config.channels},
        "updates": HOPS,
        "cpu_ms_per_update_median": float(np.median(cpu_ms)),
        "cpu_ms_per_update_max": float(np.max(cpu_ms)),
        "wall_ms_per_update_median": float(np.median(wall_ms)),
        "target_ms": TARGET_MS,
        "pass": bool(np.median(cpu_ms) < TARGET_MS),
        "python": platform.python_version(),
        "machine": platform.machine(),
    }
    out_dir = Path(__file__).resolve().parent / "results"
    out_dir.mkdir(parents=True, exist_ok=True)
    (out_dir / "dn.json").write_text(json.dumps(result, indent=2) + "\n")
    print(f"monitor update: {result['cpu_ms_per_update_median']:.1f} ms CPU median "
          f"(max {result['cpu_ms_per_update_max']:.1f}, wall "
          f"{result['wall_ms_per_update_median']:.1f}) for {result['channels']} channels; "
          f"target < {TARGET_MS:.0f} ms: {'PASS' if result['pass'] else 'FAIL'}")


if __name__ == "__main__":
    main()
