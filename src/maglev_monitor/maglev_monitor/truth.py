"""Ground truth for alarms: how nonlinear a window really is, measured against the linearised twin.

The twin (scenario ``model: linearised``) is the same vehicle, track,
controllers and seeds with the magnet force and coil linearised at the
operating point, so it responds linearly by construction.  Whatever the
vehicle does beyond its twin is nonlinearity.  Per window and channel the
**nonlinearity share** is

    nu = RMS(y - y_twin) / RMS(y - mean y)

with ``y`` the vehicle's true (noise-free) response.  The window's share
combines its channels with the CDN's weights (weighted mean over the CDN
components loud enough to have a DN: below a channel's noise floor both RMS
are round-off).  A window is nonlinear by definition, whatever its share,
where the twin leaves its linear range (a converter limit would bind: its
current outside the vehicle's converter range or its voltage command at the
limit) or loses levitation (or is unstable) while the vehicle holds: then the
nonlinearity is what holds the vehicle.

Windows are those of the monitor (``window_s`` long, ``hop_s`` apart, ending
at the same times), so a truth row pairs with a monitor update.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from .config import MonitorConfig

#: a twin command within this relative distance of its limit counts as at the limit
LIMIT_TOLERANCE = 1e-9


def nonlinearity_share(y: np.ndarray, y_twin: np.ndarray) -> float:
    """RMS(y - y_twin) / RMS(y - mean y); NaN for a constant y (no response to compare)."""
    y, y_twin = np.asarray(y, dtype=float), np.asarray(y_twin, dtype=float)
    if y.shape != y_twin.shape:
        raise ValueError(f"response and twin differ in shape: {y.shape} against {y_twin.shape}")
    spread = float(np.sqrt(np.mean((y - np.mean(y)) ** 2))) if y.size else 0.0
    if spread == 0.0:
        return float("nan")
    return float(np.sqrt(np.mean((y - y_twin) ** 2))) / spread


def combine_shares(shares: Mapping[str, float], weights: Mapping[str, float]) -> float:
    """Weighted mean of the finite channel shares (NaN when none is finite)."""
    pairs = [(shares[c], w) for c, w in weights.items() if c in shares and np.isfinite(shares[c]) and w > 0]
    if not pairs:
        return float("nan")
    return float(sum(s * w for s, w in pairs) / sum(w for _, w in pairs))


@dataclass(frozen=True)
class WindowTruth:
    """One monitor window's ground truth."""

    end: float  #: s, time just after the window's last sample (as ``MonitorUpdate.time``)
    nu: float  #: combined nonlinearity share (NaN: no loud component, or no twin to compare)
    channels: dict[str, float] = field(default_factory=dict)  #: share per CDN component
    twin_out_of_range: bool = False  #: a converter limit would bind on the twin in this window
    twin_lost: bool = False  #: the twin has lost levitation (or is unstable) while the vehicle holds
    gap_excursion: float = 0.0  #: largest |gap - nominal| / nominal of the vehicle in the window

    @property
    def forced_nonlinear(self) -> bool:
        """Nonlinear by definition: the twin cannot follow the vehicle linearly."""
        return self.twin_out_of_range or self.twin_lost

    def label(self, linear_below: float = 0.01) -> str:
        """'nonlinear' (forced), 'linear' (share below ``linear_below``, twin in range) or 'between'."""
        if self.forced_nonlinear:
            return "nonlinear"
        if np.isfinite(self.nu) and self.nu < linear_below:
            return "linear"
        return "between"


@dataclass(frozen=True)
class TwinPair:
    """A scenario's vehicle run and its twin's (``maglev_sim.runner.RunResult`` each)."""

    vehicle: Any
    twin: Any
    twin_stable: bool = True  #: the twin's closed loop is stable (sampled-loop eigenvalues)


def run_pair(mapping: Mapping[str, Any], name: str = "truth", check_twin: bool = True) -> TwinPair:
    """Run the scenario ``mapping`` as the nonlinear vehicle and as its linearised twin.

    Both use the true signals: sensors (if any) change what controllers and
    monitor read, not the responses the share compares (the twin gets the same
    sensor seeds, so its controllers see the same noise).
    """
    from maglev_sim.runner import run
    from maglev_sim.scenario import parse_scenario

    runs = {model: run(parse_scenario({**mapping, "model": model, "output": {"plots": False}}, f"{name} {model}"))
            for model in ("nonlinear", "linearised")}
    stable = twin_stable(str(mapping["vehicle"]), runs["linearised"].scenario) if check_twin else True
    return TwinPair(runs["nonlinear"], runs["linearised"], stable)


def twin_stable(vehicle: str, scenario: Any) -> bool:
    """Whether the twin's sampled closed loop is stable (rigid guideway; a flexible one: assumed)."""
    from maglev_sim.stability import check_stability

    settings = scenario.settings
    if getattr(settings, "guideway", None) is not None:
        return True
    report = check_stability(vehicle, scenario.gains, settings.magnet_type)
    return bool(report.stable)


def _out_of_range(twin: Any, lo: int, hi: int) -> bool:
    """Whether a converter limit of the vehicle would bind on the twin between samples lo and hi."""
    layout = twin.layout
    cur = twin.truth["current"][lo:hi]
    volt = twin.series["voltage"][lo:hi]
    if cur.size == 0:
        return False
    cmin = np.array([c["current_min"] for c in layout])
    cmax = np.array([c["current_max"] for c in layout])
    umax = np.array([c["voltage_limit"] for c in layout])
    return bool(np.any(cur < cmin) or np.any(cur > cmax)
                or np.any(np.abs(volt) >= umax * (1.0 - LIMIT_TOLERANCE)))


def window_bounds(n: int, window: int, hop: int) -> list[tuple[int, int]]:
    """(first, end) sample of every full monitor window in n samples (ends at hop multiples)."""
    return [(end - window, end) for end in range(hop, n + 1, hop) if end >= window]


def ground_truth(config: MonitorConfig, pair: TwinPair) -> list[WindowTruth]:
    """Per monitor window of the vehicle's run: the nonlinearity share and the forced labels."""
    from .sweep import channel_series

    truth_view = _TrueView(pair.vehicle)
    twin_view = _TrueView(pair.twin)
    y = channel_series(config, truth_view)
    y_twin = channel_series(config, twin_view)
    weights = {c.channel: c.weight for c in config.cdn.components}
    floors = {c.name: c.noise_floor for c in config.channels}
    n = next(iter(y.values())).size if y else 0
    n_twin = next(iter(y_twin.values())).size if y_twin else 0
    twin_lost_at = n_twin if pair.twin.events else None
    gaps = pair.vehicle.truth["gap"]
    nominal = np.array([c["nominal_gap"] for c in pair.vehicle.layout])
    rate = config.source_rate_hz
    rows = []
    for lo, hi in window_bounds(n, config.window_samples, config.hop_samples):
        lost = (not pair.twin_stable) or (twin_lost_at is not None and hi > twin_lost_at)
        shares: dict[str, float] = {}
        if hi <= n_twin:
            for name in weights:
                if name in y and np.std(y[name][lo:hi]) >= floors.get(name, 0.0):
                    shares[name] = nonlinearity_share(y[name][lo:hi], y_twin[name][lo:hi])
        excursion = float(np.max(np.abs(gaps[lo:hi] / nominal - 1.0))) if hi <= gaps.shape[0] else 1.0
        rows.append(WindowTruth(end=hi / rate, nu=combine_shares(shares, weights), channels=shares,
                                twin_out_of_range=_out_of_range(pair.twin, lo, min(hi, n_twin)),
                                twin_lost=lost, gap_excursion=excursion))
    return rows


class _TrueView:
    """A run result whose ``series`` are its true values (what the share compares)."""

    def __init__(self, result: Any) -> None:
        self.scenario, self.layout, self.bodies = result.scenario, result.layout, result.bodies
        self.series = result.truth


def share_of_quadratic(amplitude: float, coefficient: float) -> float:
    """Analytic share of y = x + a x^2 against its linear part x, for x = A cos(w t) over whole periods.

    y - x = a A^2 cos^2 = (a A^2 / 2)(1 + cos 2wt): mean square (a A^2 / 2)^2 * 3/2;
    y - mean y = A cos wt + (a A^2 / 2) cos 2wt: mean square A^2 / 2 + (a A^2)^2 / 8.
    """
    a2 = coefficient * amplitude ** 2
    return float(np.sqrt(1.5 * (a2 / 2.0) ** 2 / (amplitude ** 2 / 2.0 + a2 ** 2 / 8.0)))


def shares_by_window(y: np.ndarray, y_twin: np.ndarray, bounds: Sequence[tuple[int, int]]) -> list[float]:
    """The share of each window (lo, hi) of two equally long signals."""
    return [nonlinearity_share(y[lo:hi], y_twin[lo:hi]) for lo, hi in bounds]
