"""Compiled fixed-step integrator of the vehicle + magnet + coil equations.

State ``y = [q, dq/dt, i]`` (DOF displacements, velocities, coil currents).
The voltages ``u`` are held constant over a call of :func:`advance` (zero-
order hold over one control period) and integrated with ``nsub`` classical
RK4 steps. Sparse matrices are CSR triples so the per-step cost scales with
the number of connections, not with the square of the DOF count.

Per-control-point parameters are the columns of ``par`` (see ``P_*``);
``ipar`` holds the track channel (0 vertical, 1 lateral) and the rail.
Contact (gap <= 0), loss of levitation (gap above ``gap_max``) and non-finite
states stop the integration with a status code instead of producing NaNs.
"""

from __future__ import annotations

import math

import numba
import numpy as np

from maglev_control.pid_kernel import pid_update

# columns of the per-control-point parameter matrix
P_DELTA0, P_SIGN, P_C, P_N, P_MMF, P_GX, P_R, P_IMIN, P_IMAX, P_UMAX, P_W, P_X0, P_GAPMAX = range(13)
P_LIN, P_I0 = 13, 14  # linearised twin: flag (> 0) and the operating current
# flexible guideway (see guideway.py): rail deflection and its rate at the point, held as a
# straight line in time from the exchange time P_GWT0; all zero on a rigid guideway
P_GW, P_GWRATE, P_GWT0 = range(15, 18)
N_PAR = 18

STATUS_OK, STATUS_CONTACT, STATUS_LOST, STATUS_NONFINITE = 0, 1, 2, 3

_jit = numba.njit(cache=True, nogil=True)


@_jit
def _hermite(f0, m0, f1, m1, t, dx):
    t2 = t * t
    t3 = t2 * t
    value = ((2.0 * t3 - 3.0 * t2 + 1.0) * f0 + (t3 - 2.0 * t2 + t) * dx * m0
             + (3.0 * t2 - 2.0 * t3) * f1 + (t3 - t2) * dx * m1)
    slope = ((6.0 * t2 - 6.0 * t) * (f0 - f1) / dx + (3.0 * t2 - 4.0 * t + 1.0) * m0
             + (3.0 * t2 - 2.0 * t) * m1)
    return value, slope


@_jit
def _track(values, slopes, x0, dx, rail, x):
    """Cubic Hermite value and slope of one track channel (clamped to the table)."""
    n = values.shape[1]
    u = (x - x0) / dx
    if u < 0.0:
        u = 0.0
    j = int(u)
    if j > n - 2:
        j = n - 2
    t = u - j
    if t > 1.0:
        t = 1.0
    return _hermite(values[rail, j], slopes[rail, j], values[rail, j + 1], slopes[rail, j + 1], t, dx)


@_jit
def _row_dot(data, ind, ptr, k, x):
    acc = 0.0
    for p in range(ptr[k], ptr[k + 1]):
        acc += data[p] * x[ind[p]]
    return acc


@_jit
def _linear_force(par, k, delta, cur):
    """Linearised twin: force about (i0, delta0); air path and MMF of the operating point.

    F = F0 + dF/di (i - i0) + dF/ddelta (delta - delta0), so the coil's inductance and
    gap coupling, computed from the returned air path and MMF, are constants.
    """
    c = par[k, P_C]
    nt = par[k, P_N]
    g0 = 2.0 * par[k, P_DELTA0] + par[k, P_GX]
    a0 = nt * par[k, P_I0] + par[k, P_MMF]
    f0 = c * a0 * a0 / (g0 * g0)
    f = f0 + 2.0 * c * nt * a0 / (g0 * g0) * (cur - par[k, P_I0]) \
        - 4.0 * f0 / g0 * (delta - par[k, P_DELTA0])
    return f, f0, g0, a0


@_jit
def rhs(t, y, u, out, work, n, m, minv, fpre, kmat, cmat, gmat, jmat, par, ipar, speed,
        track, magnets_on):
    """Time derivative of ``y`` into ``out``; per-point gap, gap rate, normal and
    lateral force into ``work[0..3]`` (shape (4, m))."""
    tx0, tdx, tv, tvs, tl, tls, fade = track
    # smooth fade-in of the irregularities over the first ``fade`` seconds, so a
    # run starts from the nominal gaps even on a rough track
    wt, dwt = 1.0, 0.0
    if fade > 0.0 and t < fade:
        sf = t / fade
        wt = sf * sf * (3.0 - 2.0 * sf)
        dwt = 6.0 * sf * (1.0 - sf) / fade
    q = y[:n]
    v = y[n:2 * n]
    gen = out[n:2 * n]  # generalized forces, divided by mass at the end
    for r in range(n):
        gen[r] = fpre[r]
    kd, ki, kp = kmat
    cd, ci, cp = cmat
    for r in range(n):
        acc = 0.0
        for p in range(kp[r], kp[r + 1]):
            acc += kd[p] * q[ki[p]]
        for p in range(cp[r], cp[r + 1]):
            acc += cd[p] * v[ci[p]]
        gen[r] -= acc
        out[r] = v[r]
    gd, gi, gp = gmat
    jd, ji, jp = jmat
    for k in range(m):
        x = par[k, P_X0] + speed * t
        channel = ipar[k, 0]
        rail = ipar[k, 1]
        if channel == 0:
            h, hs = _track(tv, tvs, tx0, tdx, rail, x)
        else:
            h, hs = _track(tl, tls, tx0, tdx, rail, x)
        s = par[k, P_SIGN]
        delta = par[k, P_DELTA0] + _row_dot(gd, gi, gp, k, q) - s * wt * h
        ddelta = _row_dot(gd, gi, gp, k, v) - s * (wt * speed * hs + dwt * h)
        gw_rate = par[k, P_GWRATE]
        if gw_rate != 0.0 or par[k, P_GW] != 0.0:
            delta -= s * (par[k, P_GW] + gw_rate * (t - par[k, P_GWT0]))
            ddelta -= s * gw_rate
        cur = y[2 * n + k]
        c = par[k, P_C]
        nt = par[k, P_N]
        g = 2.0 * delta + par[k, P_GX]
        a = nt * cur + par[k, P_MMF]
        f = c * a * a / (g * g)
        linear = par[k, P_LIN] > 0.0
        if linear:
            f, f0, g, a = _linear_force(par, k, delta, cur)
        fn = f
        fy = 0.0
        w = par[k, P_W]
        if w > 0.0:
            yl, _ = _track(tl, tls, tx0, tdx, rail, x)
            dy = _row_dot(jd, ji, jp, k, q) - wt * yl
            if linear:  # first-order terms of the arctan split at dy = 0, delta = delta0
                fy = -f0 * 2.0 * dy / (math.pi * w)
                fn = f * (1.0 + 2.0 * par[k, P_DELTA0] / (math.pi * w)) \
                    + f0 * 2.0 * (delta - par[k, P_DELTA0]) / (math.pi * w)
            else:
                at = math.atan(dy / delta)
                fy = -f * (2.0 * delta / (math.pi * w)) * at
                fn = f * (1.0 + 2.0 * delta / (math.pi * w) - 2.0 * dy / (math.pi * w) * at)
        work[0, k] = delta
        work[1, k] = ddelta
        work[2, k] = fn
        work[3, k] = fy
        if magnets_on:
            # force along the gap normal closes the gap: generalized force -G^T fn
            for p in range(gp[k], gp[k + 1]):
                gen[gi[p]] -= gd[p] * fn
            if w > 0.0:
                for p in range(jp[k], jp[k + 1]):
                    gen[ji[p]] += jd[p] * fy
        # coil: L di/dt = u - R i - (d psi/d delta) d delta/dt
        umax = par[k, P_UMAX]
        uk = min(max(u[k], -umax), umax)
        ind = nt * nt * c / g
        dpsi = -2.0 * nt * c * a / (g * g)
        di = (uk - par[k, P_R] * cur - dpsi * ddelta) / ind
        if (cur <= par[k, P_IMIN] and di < 0.0) or (cur >= par[k, P_IMAX] and di > 0.0):
            di = 0.0  # converter limits: the current cannot be driven past them
        out[2 * n + k] = di
    for r in range(n):
        gen[r] *= minv[r]


@_jit
def _check(work, par, m):
    """Status after a step: contact, lost levitation or fine; index of the point."""
    for k in range(m):
        d = work[0, k]
        if not math.isfinite(d):
            return STATUS_NONFINITE, k
        if d <= 0.0:
            return STATUS_CONTACT, k
        if d >= par[k, P_GAPMAX]:
            return STATUS_LOST, k
    return STATUS_OK, -1


@_jit
def advance(y, t0, u, nsub, h, deriv, work, n, m, minv, fpre, kmat, cmat, gmat, jmat, par,
            ipar, speed, track, magnets_on):
    """Integrate ``nsub`` RK4 steps of size ``h`` from ``t0`` with voltages ``u`` held.

    ``y`` is updated in place; on return ``deriv``/``work`` hold the derivative
    and the per-point gap/force values of the final state (the next sensor
    frame). Returns (status, control point index, steps done); the check runs
    on the state after every step.
    """
    size = y.shape[0]
    k1 = np.empty(size)
    k2 = np.empty(size)
    k3 = np.empty(size)
    k4 = np.empty(size)
    tmp = np.empty(size)
    for step in range(nsub):
        t = t0 + step * h
        rhs(t, y, u, k1, work, n, m, minv, fpre, kmat, cmat, gmat, jmat, par, ipar, speed,
            track, magnets_on)
        if step > 0:
            status, k = _check(work, par, m)
            if status != STATUS_OK:
                return status, k, step
        for r in range(size):
            tmp[r] = y[r] + 0.5 * h * k1[r]
        rhs(t + 0.5 * h, tmp, u, k2, work, n, m, minv, fpre, kmat, cmat, gmat, jmat, par, ipar,
            speed, track, magnets_on)
        for r in range(size):
            tmp[r] = y[r] + 0.5 * h * k2[r]
        rhs(t + 0.5 * h, tmp, u, k3, work, n, m, minv, fpre, kmat, cmat, gmat, jmat, par, ipar,
            speed, track, magnets_on)
        for r in range(size):
            tmp[r] = y[r] + h * k3[r]
        rhs(t + h, tmp, u, k4, work, n, m, minv, fpre, kmat, cmat, gmat, jmat, par, ipar,
            speed, track, magnets_on)
        for r in range(size):
            y[r] += h / 6.0 * (k1[r] + 2.0 * k2[r] + 2.0 * k3[r] + k4[r])
        for k in range(m):
            c = y[2 * n + k]
            y[2 * n + k] = min(max(c, par[k, P_IMIN]), par[k, P_IMAX])
    rhs(t0 + nsub * h, y, u, deriv, work, n, m, minv, fpre, kmat, cmat, gmat, jmat, par, ipar,
        speed, track, magnets_on)
    status, k = _check(work, par, m)
    return status, k, nsub


def csr(matrix: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Dense matrix -> CSR (data, column indices, row pointers) without scipy."""
    rows, cols = np.nonzero(matrix)
    data = matrix[rows, cols].astype(np.float64)
    ptr = np.zeros(matrix.shape[0] + 1, dtype=np.int64)
    np.add.at(ptr, rows + 1, 1)
    return data, cols.astype(np.int64), np.cumsum(ptr)


@_jit
def frame_values(y, deriv, work, n, m, gmat, smat, accel, body):
    """Per-point acceleration ``G qdd`` and body sensor accelerations ``S qdd``.

    One summation order for every caller, so stepwise and fused runs agree bit for bit.
    """
    qdd = deriv[n:2 * n]
    gd, gi, gp = gmat
    for k in range(m):
        accel[k] = _row_dot(gd, gi, gp, k, qdd)
    sd, si, sp = smat
    for r in range(body.shape[0]):
        body[r] = _row_dot(sd, si, sp, r, qdd)


@_jit
def run_loop(y, step0, nsteps, period, nsub, h, deriv, work, n, m, minv, fpre, kmat, cmat, gmat,
             jmat, par, ipar, speed, track, magnets_on, smat, pid, integral, every, rec):
    """``nsteps`` control steps of sample -> controllers -> advance, all compiled.

    Frames of steps ``step0 + j`` with ``(step0 + j) % every == 0`` are written to
    ``rec`` = (time, gap, gap_rate, accel, current, voltage, force, force_lateral,
    body_z, body_y). Returns (status, point, steps done, substeps of the failing
    step, frames recorded).
    """
    r_t, r_gap, r_rate, r_acc, r_cur, r_u, r_f, r_fy, r_bz, r_by = rec
    accel = np.empty(m)
    body = np.empty(smat[2].shape[0] - 1)
    cur = np.empty(m)
    u = np.empty(m)
    i_cmd = np.empty(m)
    nrec = 0
    nb = body.shape[0] // 2
    for j in range(nsteps):
        step = step0 + j
        frame_values(y, deriv, work, n, m, gmat, smat, accel, body)
        for k in range(m):
            cur[k] = y[2 * n + k]
        pid_update(work[0], work[1], accel, cur, pid, integral, u, i_cmd)
        if step % every == 0 and nrec < r_t.shape[0]:
            r_t[nrec] = step * period
            for k in range(m):
                r_gap[nrec, k] = work[0, k]
                r_rate[nrec, k] = work[1, k]
                r_acc[nrec, k] = accel[k]
                r_cur[nrec, k] = cur[k]
                r_u[nrec, k] = u[k]
                r_f[nrec, k] = work[2, k]
                r_fy[nrec, k] = work[3, k]
            for b in range(nb):
                r_by[nrec, b] = body[2 * b]
                r_bz[nrec, b] = body[2 * b + 1]
            nrec += 1
        status, k, done = advance(y, step * period, u, nsub, h, deriv, work, n, m, minv, fpre,
                                  kmat, cmat, gmat, jmat, par, ipar, speed, track, magnets_on)
        if status != STATUS_OK:
            return status, k, j + 1, done, nrec
    return STATUS_OK, -1, nsteps, nsub, nrec
