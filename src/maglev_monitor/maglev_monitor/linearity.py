"""Magnet nonlinearity: how far the magnets' forces leave every linear law over a window.

The vehicle is linear but for its magnets: the force of an electromagnet
goes with (current / gap)^2, its inductance with 1 / gap, and its converter
clips voltage and current.  The linearised twin replaces all of that by the
tangent at the operating point, so the vehicle departs from its twin exactly
as far as its magnets depart from a linear law.  Per control point the window's
force is fitted by least squares with a plane and the second-order terms in
(standardised, centred) current and gap,

    F ~ F0 + a i + b g + c i^2 + d g^2 + e i g,

and the second-order part q = c i^2 + d g^2 + e i g is what no linearisation
explains (the law is smooth: higher orders are small where the magnet
holds); the kind's **force share** pools the points by energy,

    s = sqrt(sum_k RMS(q_k)^2 / sum_k var(F_k)),

so quiet points (a guidance magnet on a vertical-only track, whose force
varies by round-off) weigh nothing.  A kind whose dynamic force is below
``QUIET`` of its static force has no share (NaN).  Nothing here needs the
magnet's constants: the fit absorbs them, whatever the magnet type.

Where a converter limit binds (the current at the edge of its range, or the
voltage command at its limit) the loop itself is clipped: ``saturation`` is
the share of samples where any point of the kind is at a limit.

The share is reported on the DN scale: ``scale * s``.  Intra-wave frequency
modulation of depth e (the DN oracle cos(w t + e sin 2wt), DN = sqrt(2) e)
puts e / 2 of the signal into its third harmonic, a share of e / 2: so a DN
reads about 2 sqrt(2) = 2.83 times the share of the signal that is not its
linear part, and ``scale`` 2.83 puts WARNING (0.1) at a share of 3.5 % and
CRITICAL (0.2) at 7 %.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

#: dynamic force RMS below this fraction of the mean force: the kind is quiet (no share)
QUIET = 1e-7
#: DN-scale factor of a share (see the module text): 2 sqrt(2)
DN_SCALE = 2.0 * math.sqrt(2.0)
#: DN-scale factor of the saturation share: 1 % of the samples clipped reads 0.1 (WARNING), 2 % CRITICAL
SATURATION_SCALE = 10.0
#: the most the saturation term adds: a clipped window reads CRITICAL, but how often it clips is no degree
#: of nonlinearity (chosen on the corpus' training part)
SATURATION_CAP = 0.25
#: the CDN's DNs count only over windows whose magnet value reaches this (the magnets leave a linear law)
MAGNET_GATE = 0.1


@dataclass(frozen=True)
class MagnetLinearity:
    """One kind's magnet nonlinearity over a window."""

    share: float  #: force share (NaN: quiet)
    saturation: float  #: share of samples with a converter limit binding at some point of the kind
    points: int

    @property
    def valid(self) -> bool:
        return math.isfinite(self.share)

    def dn_equivalent(self, scale: float = DN_SCALE) -> float:
        return scale * self.share if self.valid else float("nan")


def force_share(gap: np.ndarray, current: np.ndarray, force: np.ndarray) -> float:
    """Pooled share of the force that second-order terms in (current, gap) add to the best plane.

    Arrays (samples, points).  Per point the force is fitted by least squares
    with the plane and the three second-order terms of the standardised,
    centred current and gap; the share is the second-order part's RMS over
    the force's.  Not the plane's residual: the gap and current come through
    their sensors (the force does not), and their white noise leaves a plane
    a residual of tens of per cent on a linear response (measured with the
    packaged sensor classes), while noise does not correlate with the force's
    curvature.  Without noise both read the same on the magnets' smooth law.
    """
    gap, current, force = (_columns(a) for a in (gap, current, force))
    f = force - force.mean(axis=0)
    variance = (f * f).sum()
    static = np.abs(force.mean(axis=0)).sum()
    n = force.shape[0]
    if n < 6 or variance <= (QUIET * static) ** 2 * n:
        return float("nan")
    curved = sum(_second_order_power(current[:, k], gap[:, k], f[:, k]) for k in range(f.shape[1]))
    return float(np.sqrt(curved / variance))


def _second_order_power(current: np.ndarray, gap: np.ndarray, f: np.ndarray) -> float:
    """Sum of squares of the fitted second-order part of f (centred) in the point's current and gap."""
    linear = []
    for signal in (current, gap):
        spread = np.std(signal)
        if spread > 1e-12 * max(abs(float(np.mean(signal))), 1e-300):  # not constant to round-off
            linear.append((signal - signal.mean()) / spread)
    if not linear:
        return 0.0
    products = [a * b for j, a in enumerate(linear) for b in linear[j:]]
    quadratic = np.column_stack([p - p.mean() for p in products])
    columns = np.column_stack([*linear, quadratic])
    norms = np.linalg.norm(columns, axis=0)
    keep = norms > 0.0
    coef = np.linalg.lstsq(columns[:, keep] / norms[keep], f, rcond=1e-10)[0]
    coef_all = np.zeros(columns.shape[1])
    coef_all[keep] = coef / norms[keep]
    part = quadratic @ coef_all[len(linear):]
    return float(part @ part)


def _columns(a: np.ndarray) -> np.ndarray:
    """Samples x points (a single point's 1-D series becomes one column)."""
    a = np.asarray(a, dtype=float)
    return a.reshape(-1, 1) if a.ndim == 1 else a


def saturation_share(current: np.ndarray, voltage: np.ndarray | None, current_min: np.ndarray,
                     current_max: np.ndarray, voltage_limit: np.ndarray, tolerance: float = 1e-6) -> float:
    """Share of samples (rows) where some point's current is at its range's edge or its voltage at the limit."""
    current = _columns(current)
    lo, hi = np.asarray(current_min, dtype=float), np.asarray(current_max, dtype=float)
    span = np.where(np.isfinite(hi - lo), np.maximum(hi - lo, 1e-12), 1.0)
    at = (current <= lo + tolerance * span) | (current >= hi - tolerance * span)
    if voltage is not None:
        at |= np.abs(np.asarray(voltage, dtype=float)) >= voltage_limit * (1.0 - tolerance)
    return float(np.mean(np.any(at, axis=1))) if at.size else 0.0


def magnet_linearity(gap: np.ndarray, current: np.ndarray, force: np.ndarray, voltage: np.ndarray | None,
                     current_min: np.ndarray, current_max: np.ndarray,
                     voltage_limit: np.ndarray) -> MagnetLinearity:
    """A kind's force share and saturation over a window (arrays: samples x points of the kind)."""
    return MagnetLinearity(force_share(gap, current, force),
                           saturation_share(current, voltage, current_min, current_max, voltage_limit),
                           int(_columns(force).shape[1]))


#: the alarm source and channel name of the magnet value
MAGNET_SOURCE = "magnet_linearity"
#: the sample keys of the magnet blocks a monitor is pushed (each samples x control points); the voltage is
#: the one applied over the period that ended at the sample
MAGNET_KEYS = ("magnet_gap", "magnet_current", "magnet_force", "magnet_voltage")


@dataclass(frozen=True)
class MagnetConfig:
    """How the magnet value is formed and used (the ``magnets`` block of a monitor configuration)."""

    scale: float = DN_SCALE  #: DN scale of the force share
    saturation_scale: float = SATURATION_SCALE  #: DN scale of the share of samples at a converter limit
    saturation_cap: float = SATURATION_CAP  #: the most the saturation adds
    gate: float = MAGNET_GATE  #: the channels' DNs count only over windows whose magnet value reaches this
    alarm_window_s: float = 0.5  #: the alarm source's trailing window (s)
    alarm_step_s: float = 0.05  #: ... evaluated this often (s of samples)
    alarm_hold_s: float = 1.0  #: a level is left once the value has stayed below it this long


@dataclass(frozen=True)
class MagnetLayout:
    """What the magnet value needs of the layout: each point's kind and converter limits."""

    kinds: tuple[str, ...]
    current_min: np.ndarray
    current_max: np.ndarray
    voltage_limit: np.ndarray

    @property
    def points(self) -> int:
        return len(self.kinds)

    def columns(self) -> dict[str, np.ndarray]:
        """Point indices per kind, in first-seen order."""
        out: dict[str, list[int]] = {}
        for k, kind in enumerate(self.kinds):
            out.setdefault(kind, []).append(k)
        return {kind: np.array(ix) for kind, ix in out.items()}


def magnet_value(layout: MagnetLayout, config: MagnetConfig, gap: np.ndarray, current: np.ndarray,
                 force: np.ndarray, voltage: np.ndarray | None = None) -> tuple[float, str]:
    """(value on the DN scale, explanation) over a window of every point's gap, current, force and voltage.

    Per kind: ``scale`` times the force share plus ``saturation_scale`` times
    the share of samples at a converter limit, at most ``saturation_cap``
    (both nonlinearities the twin lacks); the value is the largest over the
    kinds (NaN when every kind is quiet or a sample is missing).  Without
    voltages (NaN: older bags) only the current limits count.
    """
    if not (np.all(np.isfinite(gap)) and np.all(np.isfinite(current)) and np.all(np.isfinite(force))):
        return math.nan, "magnet data missing in the window"
    if voltage is not None and not np.all(np.isfinite(voltage)):
        voltage = None
    best, parts = math.nan, []
    for kind, ix in layout.columns().items():
        m = magnet_linearity(gap[:, ix], current[:, ix], force[:, ix], None if voltage is None else voltage[:, ix],
                             layout.current_min[ix], layout.current_max[ix], layout.voltage_limit[ix])
        if not m.valid:
            continue
        value = config.scale * m.share + min(config.saturation_scale * m.saturation, config.saturation_cap)
        parts.append(f"{kind}: force share {m.share:.2%}, at a converter limit {m.saturation:.1%}")
        best = value if not math.isfinite(best) else max(best, value)
    return best, "; ".join(parts) or "magnets quiet"
