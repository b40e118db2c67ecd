"""``guideway.png`` of a bag that holds the guideway node's ``/maglev/guideway/spans``.

Per span, the vertical mid-span deflection and acceleration over sim time
(seed 003 reports both for a vehicle crossing a girder: a few mm, below
1 m/s^2). Bags without the topic (a rigid guideway, or the guideway stepped
in the simulator) get no figure.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from maglev_bag import BagReader
from maglev_common import topics
from maglev_common.cdr import codec

FIGURE = "guideway.png"


def span_series(bag: Path) -> dict[int, tuple[np.ndarray, np.ndarray, np.ndarray]]:
    """span index -> (time s, mid-span deflection m, acceleration m/s^2), from the bag's spans topic."""
    from maglev_msgs.msg import GuidewaySpans

    reader = BagReader(bag)
    if topics.GUIDEWAY_SPANS not in reader.topics:
        return {}
    rows: dict[int, list[tuple[float, float, float]]] = {}
    decode = codec(GuidewaySpans).decode
    for message in reader.messages([topics.GUIDEWAY_SPANS]):
        spans = decode(message.data)
        t = spans["header.stamp.sec"] + spans["header.stamp.nanosec"] * 1e-9
        for j, w, a in zip(spans.span_index, spans.deflection, spans.acceleration, strict=True):
            rows.setdefault(int(j), []).append((t, float(w), float(a)))
    return {j: tuple(np.array(column) for column in zip(*values, strict=True)) for j, values in sorted(rows.items())}


def plot_guideway(bag: Path, outdir: Path) -> Path | None:
    """Write ``guideway.png`` into ``outdir`` if the bag has the spans topic; its path, else None."""
    series = span_series(bag)
    if not series:
        return None
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, (top, bottom) = plt.subplots(2, 1, figsize=(9, 6), sharex=True)
    for j, (t, w, a) in series.items():
        top.plot(t, w * 1e3, lw=0.9, label=f"span {j}")
        bottom.plot(t, a, lw=0.7, label=f"span {j}")
    top.set_ylabel("mid-span deflection (mm, down)")
    bottom.set_ylabel("mid-span acceleration (m/s²)")
    bottom.set_xlabel("sim time (s)")
    top.set_title("flexible guideway: the spans under the vehicle")
    top.legend(loc="best", fontsize=8)
    for ax in (top, bottom):
        ax.grid(alpha=0.3)
    fig.tight_layout()
    path = outdir / FIGURE
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path
