"""Two-stage cascade PID law of one control point (pure Python, no numpy).

Position loop (gap PID with acceleration feedback) -> current reference::

    e     = gap - nominal_gap
    i_ref = i0 + kp e + kd de/dt + ki integral(e) + ka a

Current loop -> coil voltage::

    u = R i_ref + kc (i_ref - i)

``i_ref`` is limited to the converter's current range and ``u`` to the
voltage limit. Anti-windup is conditional integration: the error integral
is frozen while it would push an already saturated output further.
``de/dt`` is the measured gap rate (no numerical differentiation) and ``a``
the measured magnet acceleration along the gap-opening direction.

The controller's state (the integral) depends only on the values passed to
:meth:`CascadePID.update`, and the arithmetic is a fixed sequence of IEEE
double operations, so a controller in another process fed the same numbers
returns the same voltage bit for bit. :class:`PIDBank` evaluates many points
at once with the identical operation order (for the in-process runner).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, replace
from typing import Any

__all__ = ["CascadePID", "Gains", "PIDBank", "PIDParams"]


@dataclass(frozen=True)
class Gains:
    """Controller gains of one control point.

    kp A/m, ki A/(m s), kd A s/m, ka A s^2/m, kc V/A.
    """

    kp: float
    ki: float
    kd: float
    ka: float
    kc: float


@dataclass(frozen=True)
class PIDParams:
    """Gains plus the plant data a controller needs (from the layout)."""

    gains: Gains
    nominal_gap: float  # m
    nominal_current: float  # A, feed-forward i0
    resistance: float  # ohm
    voltage_limit: float  # V
    current_min: float  # A
    current_max: float  # A
    dt: float  # s, control period

    @classmethod
    def from_layout(cls, layout: Any, gains: Gains, dt: float) -> PIDParams:
        """Build from a control point layout (object with attributes or mapping)."""
        get = layout.get if isinstance(layout, Mapping) else lambda k: getattr(layout, k)
        return cls(gains=gains, nominal_gap=float(get("nominal_gap")),
                   nominal_current=float(get("nominal_current")),
                   resistance=float(get("resistance")), voltage_limit=float(get("voltage_limit")),
                   current_min=float(get("current_min")), current_max=float(get("current_max")),
                   dt=float(dt))

    def with_gains(self, **changes: float) -> PIDParams:
        """Copy with some gains replaced (run-time retuning)."""
        return replace(self, gains=replace(self.gains, **changes))


class CascadePID:
    """Cascade PID of one control point; call :meth:`update` once per control period."""

    __slots__ = ("params", "integral", "last_current_reference", "_c")

    def __init__(self, params: PIDParams) -> None:
        self.params = params
        self.integral = 0.0
        self.last_current_reference = params.nominal_current  # A, limited i_ref of the last update
        g = params.gains
        self._c = (params.nominal_gap, params.dt, params.nominal_current, g.kp, g.kd, g.ki, g.ka,
                   params.current_min, params.current_max, params.resistance, g.kc,
                   params.voltage_limit)

    def reset(self, integral: float = 0.0) -> None:
        """Clear (or set) the integrator state."""
        self.integral = float(integral)

    def set_params(self, params: PIDParams) -> None:
        """Change gains or limits, keeping the integral (bumpless for ki unchanged)."""
        integral = self.integral
        self.__init__(params)  # type: ignore[misc]
        self.integral = integral

    def update(self, gap: float, gap_rate: float, accel: float, current: float) -> float:
        """Voltage for this control period from the point's own sensor values."""
        d0, dt, i0, kp, kd, ki, ka, imin, imax, r, kc, umax = self._c
        e = gap - d0
        integ = self.integral + e * dt
        i_ref = i0 + kp * e + kd * gap_rate + ki * integ + ka * accel
        i_cmd = min(max(i_ref, imin), imax)
        self.last_current_reference = i_cmd
        u = r * i_cmd + kc * (i_cmd - current)
        u_cmd = min(max(u, -umax), umax)
        high = i_ref > imax or u > umax
        low = i_ref < imin or u < -umax
        if not ((high and e > 0.0) or (low and e < 0.0)):
            self.integral = integ
        return u_cmd


# Bank column -> how to read it from one point's parameters.
_BANK_COLUMNS = {
    "d0": lambda p: p.nominal_gap, "dt": lambda p: p.dt, "i0": lambda p: p.nominal_current,
    "kp": lambda p: p.gains.kp, "kd": lambda p: p.gains.kd, "ki": lambda p: p.gains.ki,
    "ka": lambda p: p.gains.ka, "imin": lambda p: p.current_min, "imax": lambda p: p.current_max,
    "r": lambda p: p.resistance, "kc": lambda p: p.gains.kc, "umax": lambda p: p.voltage_limit,
}


class PIDBank:
    """Many :class:`CascadePID` evaluated together in one compiled loop, same results bit for bit.

    The loop (:mod:`maglev_control.pid_kernel`) does the same correctly rounded
    IEEE operations, in the same order, as :meth:`CascadePID.update`.
    """

    def __init__(self, params: Sequence[PIDParams]) -> None:
        import numpy as np  # only the bank needs numpy

        from .pid_kernel import pid_update  # numba: only the bank needs it

        self._np, self._pid_update = np, pid_update
        # One row per column, in the order the compiled law reads them; the named columns are views.
        self.table = np.array([[get(p) for p in params] for get in _BANK_COLUMNS.values()], dtype=np.float64)
        for row, name in enumerate(_BANK_COLUMNS):
            setattr(self, name, self.table[row])
        self.integral = np.zeros(len(params))
        self.last_current_reference = self.i0.copy()  # A, limited i_ref of the last update

    def set_params(self, index: int, params: PIDParams) -> None:
        """Change one point's gains or limits, keeping its integral (run-time retuning)."""
        for name, get in _BANK_COLUMNS.items():
            getattr(self, name)[index] = get(params)

    def update(self, gap, gap_rate, accel, current):
        """Voltages of all points (numpy array) from per-point sensor arrays."""
        np = self._np
        voltage, current_reference = np.empty(len(self.integral)), np.empty(len(self.integral))
        doubles = np.ascontiguousarray
        self._pid_update(doubles(gap, np.float64), doubles(gap_rate, np.float64), doubles(accel, np.float64),
                         doubles(current, np.float64), self.table, self.integral, voltage, current_reference)
        self.last_current_reference = current_reference
        return voltage
