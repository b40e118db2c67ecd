"""Magnet force and coil models per control point.

All three variants share one magnetic-circuit form. With ``c = mu0 A``,
``N`` coil turns, a bias magnetomotive force ``M`` (ampere-turns) and an
effective air path ``g = 2 delta + g_extra``:

* force            ``F = c (N i + M)^2 / g^2``
* flux linkage     ``psi = N c (N i + M) / g``
* inductance       ``L = d psi / d i = N^2 c / g``
* gap coupling     ``d psi / d delta = -2 N c (N i + M) / g^2``

so the coil equation ``d psi/dt = u - R i`` becomes
``L di/dt = u - R i - (d psi/d delta) d delta/dt`` with the current as state
and the voltage as input.

* ``ems``     pure electromagnet: ``M = 0``, ``g_extra = 0``; this is
  ``F = mu0 N^2 A i^2 / (4 delta^2)``, ``L = mu0 N^2 A / (2 delta)``.
* ``ems_pm``  permanent magnet of thickness ``h_m``, coercivity ``H_c`` and
  relative permeability ``mu_r`` in series: ``M = H_c h_m``,
  ``g_extra = h_m / mu_r``.
* ``ems_sc``  superconducting coil with constant ampere-turns ``M = N_s I_s``,
  ``g_extra = 0``.

The bias (``h_m`` or ``I_s``) is sized so that at the nominal gap it alone
carries ``bias_fraction`` of the mean nominal load of a levitation point;
the control current then only covers the rest and can be negative.
Guidance magnets are always pure EMS around their bias current.

The ``arctan`` lateral model (levitation magnets over a rail of the same
pole width ``W``; ``dy`` = magnet offset from the rail) splits the force:
``F_y = -F (2 delta / (pi W)) atan(dy / delta)`` (restoring) and
``F_z = F (1 + 2 delta / (pi W) - (2 dy / (pi W)) atan(dy / delta))``.
The functions below are plain arithmetic so the kernel can compile them.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from maglev_common.validation import ConfigError

from .vehicle import MU0, MagnetData, VehicleModel

__all__ = [
    "MAGNET_TYPES",
    "CoilParameters",
    "build_coils",
    "current_for_force",
    "flux_gap_derivative",
    "force",
    "inductance",
    "lateral_factors",
]

MAGNET_TYPES = ("ems", "ems_pm", "ems_sc")


def force(i, delta, c, n, m, g_extra):
    """Attractive force along the gap normal, N (before any lateral split)."""
    g = 2.0 * delta + g_extra
    a = n * i + m
    return c * a * a / (g * g)


def inductance(delta, c, n, g_extra):
    """Incremental inductance d psi / d i, H."""
    return n * n * c / (2.0 * delta + g_extra)


def flux_gap_derivative(i, delta, c, n, m, g_extra):
    """d psi / d delta, V s / m."""
    g = 2.0 * delta + g_extra
    return -2.0 * n * c * (n * i + m) / (g * g)


def current_for_force(f, delta, c, n, m, g_extra):
    """Coil current giving force ``f`` at gap ``delta`` (inverse of :func:`force`)."""
    return (np.sqrt(f / c) * (2.0 * delta + g_extra) - m) / n


def lateral_factors(dy, delta, width):
    """(vertical factor, lateral factor) of the arctan model: F_z = F kz, F_y = F ky."""
    a = math.atan(dy / delta) if np.ndim(dy) == 0 else np.arctan(dy / delta)
    return (1.0 + 2.0 * delta / (math.pi * width) - 2.0 * dy / (math.pi * width) * a,
            -2.0 * delta / (math.pi * width) * a)


@dataclass(frozen=True)
class CoilParameters:
    """Per-control-point electrical data, one array entry per control point."""

    magnet_type: str
    nominal_gap: np.ndarray
    c: np.ndarray  # mu0 A
    turns: np.ndarray
    bias_mmf: np.ndarray  # M, ampere-turns
    g_extra: np.ndarray  # m
    resistance: np.ndarray
    voltage_limit: np.ndarray
    current_min: np.ndarray
    current_max: np.ndarray
    pole_width: np.ndarray  # 0 = no lateral model
    bias_current: np.ndarray  # guidance bias, 0 for levitation
    pm_thickness: float = 0.0
    sc_current: float = 0.0


def build_coils(model: VehicleModel, magnet_type: str) -> CoilParameters:
    """Per-control-point coil data for ``magnet_type`` (levitation magnets only)."""
    if magnet_type not in MAGNET_TYPES:
        raise ValueError(f"magnet type must be one of {MAGNET_TYPES}, got {magnet_type!r}")
    m = model.n_cp
    arr = {k: np.zeros(m) for k in ("delta0", "c", "n", "mmf", "gx", "r", "umax", "imin",
                                   "imax", "w", "ib")}
    n_lev = int(model.kind_mask("levitation").sum())
    extras = {"pm_thickness": 0.0, "sc_current": 0.0}
    for kind, data in model.magnets.items():
        sel = model.kind_mask(kind)
        if not sel.any():
            continue
        c = MU0 * data.pole_area
        mmf, gx = 0.0, 0.0
        if kind == "levitation":
            f0 = model.total_weight() / n_lev / _vertical_factor(data)
            i_ems = float(current_for_force(f0, data.nominal_gap, c, data.turns, 0.0, 0.0))
            mmf, gx, extras = _bias(data, magnet_type, f0, c, model.source)
            imax = data.current_limit_factor * i_ems
            imin = 0.0 if magnet_type == "ems" else -imax
            ib = 0.0
        else:
            ib = data.bias_current
            imax, imin = data.current_limit_factor * ib, 0.0
        values = dict(delta0=data.nominal_gap, c=c, n=data.turns, mmf=mmf, gx=gx,
                      r=data.resistance, umax=data.voltage_limit, imin=imin, imax=imax,
                      w=data.pole_width if data.lateral_model == "arctan" else 0.0, ib=ib)
        for key, val in values.items():
            arr[key][sel] = val
    return CoilParameters(
        magnet_type=magnet_type, nominal_gap=arr["delta0"], c=arr["c"], turns=arr["n"],
        bias_mmf=arr["mmf"], g_extra=arr["gx"], resistance=arr["r"],
        voltage_limit=arr["umax"], current_min=arr["imin"], current_max=arr["imax"],
        pole_width=arr["w"], bias_current=arr["ib"], **extras)


def _vertical_factor(data: MagnetData) -> float:
    """Vertical force factor at zero lateral offset (1 without lateral model)."""
    if data.lateral_model != "arctan":
        return 1.0
    return 1.0 + 2.0 * data.nominal_gap / (math.pi * data.pole_width)


def _bias(data: MagnetData, magnet_type: str, f0: float, c: float,
          source: str) -> tuple[float, float, dict]:
    """Bias MMF and extra air path sized to carry ``bias_fraction`` of ``f0``."""
    extras = {"pm_thickness": 0.0, "sc_current": 0.0}
    if magnet_type == "ems":
        return 0.0, 0.0, extras
    if magnet_type == "ems_pm":
        if data.pm_coercivity is None:
            raise ConfigError(source, f"magnets.{data.kind}.permanent_magnet",
                              "required for magnet type ems_pm")
        s = math.sqrt(data.pm_bias_fraction * f0 / c)
        hc, mur = data.pm_coercivity, data.pm_relative_permeability
        if hc <= s / mur:
            raise ConfigError(source, f"magnets.{data.kind}.permanent_magnet.coercivity",
                              "too low to carry the bias fraction")
        hm = 2.0 * data.nominal_gap * s / (hc - s / mur)
        extras["pm_thickness"] = hm
        return hc * hm, hm / mur, extras
    if data.sc_turns is None:
        raise ConfigError(source, f"magnets.{data.kind}.superconducting",
                          "required for magnet type ems_sc")
    mmf = 2.0 * data.nominal_gap * math.sqrt(data.sc_bias_fraction * f0 / c)
    extras["sc_current"] = mmf / data.sc_turns
    return mmf, 0.0, extras
