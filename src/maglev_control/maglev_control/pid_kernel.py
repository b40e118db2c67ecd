"""The cascade PID law of many control points, compiled (numba).

One loop in machine code instead of some twenty NumPy calls on arrays of a
few dozen points: a container answers a frame in microseconds. Every
operation is the correctly rounded IEEE operation of ``CascadePID.update``,
in the same order, so the results are the same bit for bit.
"""

from __future__ import annotations

import numba
import numpy as np


@numba.njit(cache=True, nogil=True)
def pid_update(gap, rate, acc, cur, pid, integral, u, i_cmd_out):
    """Voltages ``u`` and limited current references ``i_cmd_out`` of every point; ``integral`` advances.

    ``pid`` is the bank's table, one row per column (d0, dt, i0, kp, kd, ki, ka, imin, imax, r, kc, umax).
    """
    d0, dt, i0, kp, kd, ki, ka, imin, imax, r, kc, umax = pid[0], pid[1], pid[2], pid[3], pid[4], pid[5], \
        pid[6], pid[7], pid[8], pid[9], pid[10], pid[11]
    for k in range(gap.shape[0]):
        e = gap[k] - d0[k]
        integ = integral[k] + e * dt[k]
        i_ref = i0[k] + kp[k] * e + kd[k] * rate[k] + ki[k] * integ + ka[k] * acc[k]
        i_cmd = min(max(i_ref, imin[k]), imax[k])
        i_cmd_out[k] = i_cmd
        v = r[k] * i_cmd + kc[k] * (i_cmd - cur[k])
        u[k] = min(max(v, -umax[k]), umax[k])
        high = i_ref > imax[k] or v > umax[k]
        low = i_ref < imin[k] or v < -umax[k]
        if not ((high and e > 0.0) or (low and e < 0.0)):
            integral[k] = integ


def warm_up() -> None:
    """Compile (or load from numba's cache) the law for writable and for read-only sensor arrays.

    A container reads its inputs as read-only views of the received bytes: without this its
    first answer of a run would wait for the compiler.
    """
    table = np.ones((12, 1))
    writable = np.ones(1)
    readonly = np.ones(1)
    readonly.setflags(write=False)
    for sensors in (writable, readonly):
        pid_update(sensors, sensors, sensors, sensors, table, np.zeros(1), np.empty(1), np.empty(1))
