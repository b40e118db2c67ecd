"""Comprehensive Degree of Nonlinearity (CDN) from component DNs.

The CDN condenses the DNs of the vehicle's key components (vertical and
lateral vibration of carbody, bogie and magnets, optionally the magnet
forces) into one figure for the whole vehicle.  The published definition
does not fix the combination, so the components, their weights and the rule
are configuration: a weighted mean (default, equal weights), a weighted RMS
(emphasises the worst components), or the maximum (most conservative).

Components whose DN is invalid are left out and the weights renormalised;
the result says which were missing, and is itself invalid when fewer than
the configured minimum remain.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass

import numpy as np

from .dn import DnResult


@dataclass(frozen=True)
class CdnComponent:
    """One CDN input: a channel name and its weight."""

    channel: str
    weight: float = 1.0


@dataclass(frozen=True)
class CdnResult:
    """CDN value, or invalid with the reason; lists the components used."""

    value: float
    valid: bool
    reason: str = ""
    used: tuple[str, ...] = ()
    missing: tuple[str, ...] = ()


def _weighted_mean(v: np.ndarray, w: np.ndarray) -> float:
    return float(np.sum(w * v) / np.sum(w))


def _rms(v: np.ndarray, w: np.ndarray) -> float:
    return float(np.sqrt(np.sum(w * v * v) / np.sum(w)))


def _max(v: np.ndarray, w: np.ndarray) -> float:
    return float(np.max(v[w > 0]))


RULES: dict[str, Callable[[np.ndarray, np.ndarray], float]] = {
    "weighted_mean": _weighted_mean,
    "rms": _rms,
    "max": _max,
}


def combine(
    dns: Mapping[str, DnResult],
    components: Sequence[CdnComponent],
    rule: str = "weighted_mean",
    min_components: int = 1,
) -> CdnResult:
    """Combine valid component DNs by ``rule`` ('weighted_mean' | 'rms' | 'max')."""
    if rule not in RULES:
        raise ValueError(f"unknown CDN rule {rule!r}; expected one of {sorted(RULES)}")
    used = [c for c in components if c.channel in dns and dns[c.channel].valid]
    missing = tuple(c.channel for c in components if c not in used)
    names = tuple(c.channel for c in used)
    if len(used) < max(min_components, 1) or sum(c.weight for c in used) <= 0.0:
        reason = f"{len(used)} valid components < {max(min_components, 1)}"
        if missing:
            reason += "; missing: " + ", ".join(missing)
        return CdnResult(float("nan"), False, reason, names, missing)
    values = np.array([dns[c.channel].value for c in used])
    weights = np.array([c.weight for c in used])
    reason = ("missing: " + ", ".join(missing)) if missing else ""
    return CdnResult(RULES[rule](values, weights), True, reason, names, missing)
