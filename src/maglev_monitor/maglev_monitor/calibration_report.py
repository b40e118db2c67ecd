"""What a calibration corpus says of a monitor's alarms: targets, confusion tables, ROC, scatter.

Windows are classed by their ground truth (:mod:`maglev_monitor.truth`):
``linear`` (nu below 1 %, twin in range), ``nonlinear`` (nu at least 10 %, or
the twin out of its linear range or lost while the vehicle holds) and
``strong`` (nu at least 20 %).  A *score* is what the alarm compares with 0.1
and 0.2 (a CDN, or the magnet source).  The targets, per split:

- linear windows at or above WARNING: none;
- nonlinear windows at WARNING or above: at least 90 %;
- strong windows CRITICAL: at least 80 %;
- Spearman rank correlation of the score with nu over windows with nu >= 1 %: at least 0.7.
"""

from __future__ import annotations

import json
import math
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from .linearity import DN_SCALE, SATURATION_CAP, SATURATION_SCALE

WARNING, CRITICAL = 0.1, 0.2
LINEAR_BELOW, NONLINEAR_FROM, STRONG_FROM = 0.01, 0.10, 0.20
TARGETS = {"false_alarms": 0, "detected": 0.90, "critical": 0.80, "spearman": 0.70}
Score = Callable[[dict[str, Any]], float]


def _num(value: Any) -> float:
    try:
        v = float(value)
    except (TypeError, ValueError):
        return math.nan
    return v


def _flag(value: Any) -> bool:
    return value is True or str(value) == "True"


def truth_class(row: dict[str, Any]) -> str:
    """linear | nonlinear | strong | between (strong windows are nonlinear too)."""
    nu = _num(row["nu"])
    if math.isfinite(nu) and nu >= STRONG_FROM:
        return "strong"
    if _flag(row["twin_out_of_range"]) or _flag(row["twin_lost"]) or (math.isfinite(nu) and nu >= NONLINEAR_FROM):
        return "nonlinear"
    if math.isfinite(nu) and nu < LINEAR_BELOW:
        return "linear"
    return "between"


def status(score: float) -> int:
    """0 NORMAL, 1 WARNING, 2 CRITICAL (an invalid score reads NORMAL: it raises nothing)."""
    if not math.isfinite(score) or score <= WARNING:
        return 0
    return 1 if score <= CRITICAL else 2


def spearman(x: Sequence[float], y: Sequence[float]) -> float:
    """Spearman's rank correlation (average ranks for ties); NaN below 3 pairs."""
    x, y = np.asarray(x, dtype=float), np.asarray(y, dtype=float)
    if x.size < 3:
        return math.nan
    from scipy.stats import rankdata

    rx, ry = rankdata(x), rankdata(y)
    if np.std(rx) == 0 or np.std(ry) == 0:
        return math.nan
    return float(np.corrcoef(rx, ry)[0, 1])


def targets(rows: Sequence[dict[str, Any]], score: Score) -> dict[str, Any]:
    """The targets' figures of one score over rows."""
    classes = [truth_class(r) for r in rows]
    scores = [score(r) for r in rows]
    levels = [status(s) for s in scores]
    linear = [lv for c, lv in zip(classes, levels, strict=True) if c == "linear"]
    nonlinear = [lv for c, lv in zip(classes, levels, strict=True) if c in ("nonlinear", "strong")]
    strong = [lv for c, lv in zip(classes, levels, strict=True) if c == "strong"]
    pairs = [(_num(r["nu"]), s) for r, s in zip(rows, scores, strict=True)
             if math.isfinite(_num(r["nu"])) and _num(r["nu"]) >= LINEAR_BELOW and math.isfinite(s)]
    return {"windows": len(rows), "linear": len(linear), "nonlinear": len(nonlinear), "strong": len(strong),
            "false_alarms": sum(lv >= 1 for lv in linear),
            "detected": (sum(lv >= 1 for lv in nonlinear) / len(nonlinear)) if nonlinear else math.nan,
            "critical": (sum(lv >= 2 for lv in strong) / len(strong)) if strong else math.nan,
            "spearman": spearman([p[0] for p in pairs], [p[1] for p in pairs]), "spearman_pairs": len(pairs)}


def meets(figures: dict[str, Any]) -> bool:
    """Whether every target holds (a class without windows cannot fail its target)."""
    return (figures["false_alarms"] <= TARGETS["false_alarms"]
            and not figures["detected"] < TARGETS["detected"]
            and not figures["critical"] < TARGETS["critical"]
            and not figures["spearman"] < TARGETS["spearman"])


def confusion(rows: Sequence[dict[str, Any]], score: Score) -> dict[str, list[int]]:
    """Per truth class: windows read NORMAL, WARNING, CRITICAL."""
    table = {c: [0, 0, 0] for c in ("linear", "between", "nonlinear", "strong")}
    for r in rows:
        table[truth_class(r)][status(score(r))] += 1
    return table


def roc(rows: Sequence[dict[str, Any]], score: Score, thresholds: Sequence[float]) -> list[tuple[float, float, float]]:
    """(threshold, false-positive rate on linear windows, true-positive rate on nonlinear ones)."""
    classes = [truth_class(r) for r in rows]
    scores = np.array([score(r) for r in rows], dtype=float)
    scores = np.where(np.isfinite(scores), scores, -np.inf)
    neg = np.array([c == "linear" for c in classes])
    pos = np.array([c in ("nonlinear", "strong") for c in classes])
    out = []
    for t in thresholds:
        fpr = float(np.mean(scores[neg] > t)) if neg.any() else math.nan
        tpr = float(np.mean(scores[pos] > t)) if pos.any() else math.nan
        out.append((float(t), fpr, tpr))
    return out


def magnet_value(row: dict[str, Any], scale: float = DN_SCALE, saturation_scale: float = SATURATION_SCALE) -> float:
    """The magnet source over a window as the monitor forms it: per kind, the force share plus the saturation
    on the DN scale; the largest kind."""
    values = []
    for kind in ("levitation", "guidance"):
        share, saturation = _num(row.get(f"{kind}_share")), _num(row.get(f"{kind}_saturation"))
        if math.isfinite(share):
            clipped = saturation_scale * (saturation if math.isfinite(saturation) else 0.0)
            values.append(scale * share + min(clipped, SATURATION_CAP))
    return max(values, default=math.nan)


def alarm_scores(methods: Sequence[str]) -> dict[str, Score]:
    """The scores a corpus compares: each method's CDN and the magnet value alone."""
    scores: dict[str, Score] = {f"CDN {m}": (lambda r, m=m: _num(r.get(f"cdn[{m}]"))) for m in methods}
    scores["magnet value alone"] = magnet_value
    return scores


def by_split(rows: Sequence[dict[str, Any]]) -> dict[str, list[dict[str, Any]]]:
    return {s: [r for r in rows if r["split"] == s] for s in ("train", "holdout")}


def format_targets(name: str, figures: dict[str, dict[str, Any]]) -> str:
    """One line per split: the targets' figures and whether they all hold."""
    lines = []
    for split, f in figures.items():
        lines.append(f"{name:34s} {split:8s} windows {f['windows']:5d}  false alarms {f['false_alarms']:3d}/"
                     f"{f['linear']:<5d} detected {f['detected']:6.1%} of {f['nonlinear']:<4d} critical "
                     f"{f['critical']:6.1%} of {f['strong']:<4d} Spearman {f['spearman']:5.2f} "
                     f"({f['spearman_pairs']})  {'meets' if meets(f) else 'misses'} the targets")
    return "\n".join(lines)


def plot(rows: Sequence[dict[str, Any]], scores: dict[str, Score], outdir: Path) -> list[Path]:
    """scatter of each score against nu (log) per split; ROC of each score; PNGs in outdir."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    paths = []
    fig, axes = plt.subplots(len(scores), 2, figsize=(11, 3.6 * len(scores)), squeeze=False)
    colours = {"linear": "tab:blue", "between": "0.6", "nonlinear": "tab:orange", "strong": "tab:red"}
    for row_axes, (name, score) in zip(axes, scores.items(), strict=True):
        for ax, (split, part) in zip(row_axes, by_split(rows).items(), strict=True):
            for cls, colour in colours.items():
                pts = [(max(_num(r["nu"]), 1e-6), score(r)) for r in part if truth_class(r) == cls]
                pts = [p for p in pts if math.isfinite(p[0]) and math.isfinite(p[1])]
                if pts:
                    ax.scatter(*zip(*pts, strict=True), s=7, alpha=0.6, color=colour, label=f"{cls} ({len(pts)})")
            for level in (WARNING, CRITICAL):
                ax.axhline(level, color="0.3", ls="--", lw=0.8)
            for nu in (LINEAR_BELOW, NONLINEAR_FROM, STRONG_FROM):
                ax.axvline(nu, color="0.7", ls=":", lw=0.8)
            ax.set_xscale("log")
            ax.set_xlim(1e-6, 2.0)
            ax.set_title(f"{name}: {split} part", fontsize=9)
            ax.set_xlabel("nu against the twin (forced-nonlinear windows by colour)")
            ax.set_ylabel("score")
            ax.legend(fontsize=7, loc="upper left")
    fig.tight_layout()
    paths.append(outdir / "calibration_scatter.png")
    fig.savefig(paths[-1], dpi=100)
    plt.close(fig)
    fig, axes = plt.subplots(1, 2, figsize=(10, 4.2), squeeze=False)
    thresholds = np.concatenate([np.linspace(0.0, 0.5, 101), [1.0, 2.0, 5.0]])
    for ax, (split, part) in zip(axes[0], by_split(rows).items(), strict=True):
        for name, score in scores.items():
            curve = roc(part, score, thresholds)
            ax.plot([c[1] for c in curve], [c[2] for c in curve], label=name, lw=1.2)
            for t, marker in ((WARNING, "o"), (CRITICAL, "s")):
                _, fpr, tpr = roc(part, score, [t])[0]
                ax.plot([fpr], [tpr], marker=marker, color=ax.lines[-1].get_color(), ms=5)
        ax.set_xlabel("false-positive rate (linear windows)")
        ax.set_ylabel("true-positive rate (nonlinear windows)")
        ax.set_title(f"ROC over the threshold, {split} part (o: 0.1, s: 0.2)", fontsize=9)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7, loc="lower right")
    fig.tight_layout()
    paths.append(outdir / "calibration_roc.png")
    fig.savefig(paths[-1], dpi=100)
    plt.close(fig)
    return paths


LEAD_KEYS = ("lead_magnet_warning", "lead_magnet_critical", "lead_gap_warning", "lead_gap_critical")


def lead_summary(results: Sequence[dict[str, Any]]) -> dict[str, Any]:
    """Over the cases whose vehicle lost levitation: how long before the loss each source first raised each level.

    The DN cannot see these (many end before a first window fills); the magnet
    alarm and the gap margin are the sources that must.
    """
    losses = [{"family": r["family"], "case": r["case"], **r["lead"]} for r in results if r.get("lead")]
    out: dict[str, Any] = {"cases": len(losses), "losses": losses}
    for key in LEAD_KEYS:
        leads = [c[key] for c in losses if c.get(key) is not None]
        out[key] = {"raised": len(leads), "median_s": float(np.median(leads)) if leads else None,
                    "min_s": min(leads) if leads else None}
    return out


def format_leads(summary: dict[str, Any]) -> str:
    parts = []
    for key in LEAD_KEYS:
        f = summary[key]
        when = f"median {f['median_s']:.3f} s, least {f['min_s']:.3f} s before" if f["raised"] else "never"
        parts.append(f"{key[5:].replace('_', ' ')} raised in {f['raised']}/{summary['cases']} ({when})")
    return f"{summary['cases']} cases lost levitation: " + "; ".join(parts)


def report(rows: Sequence[dict[str, Any]], methods: Sequence[str], outdir: Path,
           scores: dict[str, Score] | None = None, results: Sequence[dict[str, Any]] = ()) -> str:
    """The targets table, confusion tables (JSON), lead times and figures of each score; returns text."""
    scores = scores or alarm_scores(methods)
    figures = {name: {split: targets(part, score) for split, part in by_split(rows).items()}
               for name, score in scores.items()}
    tables = {name: {split: confusion(part, score) for split, part in by_split(rows).items()}
              for name, score in scores.items()}
    leads = lead_summary(results)
    (outdir / "calibration.json").write_text(json.dumps(
        {"windows": len(rows), "cases": len(results) or len({r["case_id"] for r in rows}),
         "cases_with_windows": len({r["case_id"] for r in rows}), "targets": figures,
         "confusion": tables, "lead_before_loss": leads}, indent=1, default=float) + "\n")
    plot(rows, scores, outdir)
    return "\n".join([*(format_targets(name, f) for name, f in figures.items()), format_leads(leads)])
