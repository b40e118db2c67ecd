"""PNG plots of a run's key signals (matplotlib, Agg backend, no display)."""

from __future__ import annotations

from pathlib import Path

import numpy as np


def plot_results(result, outdir: str | Path) -> list[Path]:
    """Gaps, currents, voltages, magnet forces and body accelerations; returns the files."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    outdir = Path(outdir)
    s = result.series
    t = s["time"]
    kinds = np.array([c["kind"] for c in result.layout])
    title = f"{result.scenario.name} ({result.scenario.model.name}, {result.scenario.settings.magnet_type})"
    files = []
    panels = [("gap", 1e3, "gap (mm)"), ("current", 1.0, "current (A)"),
              ("voltage", 1.0, "voltage (V)"), ("force", 1e-3, "magnet force (kN)")]
    for kind in sorted(set(kinds)):
        sel = kinds == kind
        fig, axes = plt.subplots(len(panels), 1, figsize=(10, 9), sharex=True)
        for ax, (key, scale, label) in zip(axes, panels, strict=True):
            ax.plot(t, s[key][:, sel] * scale, lw=0.6)
            ax.set_ylabel(label)
            ax.grid(True, alpha=0.3)
        axes[0].set_title(f"{title}: {kind} control points")
        axes[-1].set_xlabel("time (s)")
        fig.tight_layout()
        path = outdir / f"{kind}.png"
        fig.savefig(path, dpi=100)
        plt.close(fig)
        files.append(path)
    fig, axes = plt.subplots(2, 1, figsize=(10, 6), sharex=True)
    groups = {}
    for j, name in enumerate(result.bodies):
        groups.setdefault(name.rstrip("0123456789LR_"), []).append(j)
    for ax, key, label in ((axes[0], "body_accel_z", "vertical"), (axes[1], "body_accel_y", "lateral")):
        for idx in groups.values():
            ax.plot(t, s[key][:, idx[0]], lw=0.7, label=f"{result.bodies[idx[0]]}")
        ax.set_ylabel(f"{label} accel (m/s^2)")
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=7, loc="upper right")
    axes[0].set_title(f"{title}: body accelerations at sensor points (one body per group)")
    axes[1].set_xlabel("time (s)")
    fig.tight_layout()
    path = outdir / "accelerations.png"
    fig.savefig(path, dpi=100)
    plt.close(fig)
    files.append(path)
    return files
