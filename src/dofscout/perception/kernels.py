"""Compiled kernels of the estimator's hot loops: the mixture EM and the revolute refit.

The NumPy functions in :mod:`dofscout.perception.likelihood` and the batched
errors in :mod:`dofscout.perception.models` stay the reference; these numba
kernels do the same sums pose by pose without (hypotheses × poses)
temporaries: the EM over the outlier ratio of every sample-consensus
hypothesis, and the Levenberg–Marquardt refit of a revolute model, which
accumulates JᵀJ (9 × 9) and Jᵀr directly instead of building the Jacobian.
Tests check both paths agree.
"""

import math
from typing import Any

import numba
import numpy as np
from numpy.typing import NDArray

__all__ = ["em_outlier_ratio", "revolute_errors_batch", "revolute_lm"]

FloatArray = NDArray[np.float64]

_jit: Any = numba.njit(cache=True, fastmath=False, nogil=True)
_GAMMA_MIN = 1e-9


def _em_rows(ratio: FloatArray, max_iter: int, tol: float) -> tuple[FloatArray, FloatArray]:
    h, n = ratio.shape
    gamma = np.empty(h)
    sumlog = np.empty(h)
    for k in range(h):
        g = 0.5
        for _ in range(max_iter):
            acc = 0.0
            for i in range(n):
                acc += g / (g + (1.0 - g) * ratio[k, i])
            new = min(max(acc / n, _GAMMA_MIN), 1.0 - _GAMMA_MIN)
            done = abs(new - g) < tol
            g = new
            if done:
                break
        s = 0.0
        for i in range(n):
            s += math.log(g + (1.0 - g) * ratio[k, i])
        gamma[k] = g
        sumlog[k] = s
    return gamma, sumlog


_em_rows_jit = _jit(_em_rows)


def em_outlier_ratio(
    ratio: FloatArray, *, max_iter: int, tol: float
) -> tuple[FloatArray, FloatArray]:
    """EM outlier ratio of each row, started at 0.5, and its log-mixture sum.

    Same iteration as :func:`~dofscout.perception.likelihood.outlier_ratio_em`,
    but each row stops on its own once γ moves less than ``tol``.

    Args:
        ratio: shape (h, n), p_in / p_out of every pose under each hypothesis.
        max_iter: most EM iterations.
        tol: stop a row when its γ moves less than this.

    Returns:
        ``(gamma, s)``, shape (h,) each: γ in [1e-9, 1 − 1e-9] and
        s = Σ_i log(γ + (1 − γ)·ratio_i), so that the mixture log-likelihood
        is n·log p_out + s.
    """
    r = np.ascontiguousarray(ratio, dtype=np.float64)
    gamma, s = _em_rows_jit(r, int(max_iter), float(tol))
    return np.asarray(gamma, dtype=np.float64), np.asarray(s, dtype=np.float64)


def _perp(a: FloatArray) -> FloatArray:
    # same helper choice as estimators.perpendicular, so both paths agree
    h = np.array([1.0, 0.0, 0.0]) if abs(a[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    v = np.array([a[1] * h[2] - a[2] * h[1], a[2] * h[0] - a[0] * h[2], a[0] * h[1] - a[1] * h[0]])
    out: FloatArray = v / math.sqrt(v[0] ** 2 + v[1] ** 2 + v[2] ** 2)
    return out


_perp_jit = _jit(_perp)


def _cross3(a: FloatArray, b: FloatArray) -> FloatArray:
    x = a[1] * b[2] - a[2] * b[1]
    y = a[2] * b[0] - a[0] * b[2]
    return np.array([x, y, a[0] * b[1] - a[1] * b[0]])


_cross3_jit = _jit(_cross3)


def _qmul(a: FloatArray, b: FloatArray) -> FloatArray:
    """Hamilton product a·b, scalar last, not sign-normalised (as the NumPy path)."""
    ax, ay, az, aw = a[0], a[1], a[2], a[3]
    bx, by, bz, bw = b[0], b[1], b[2], b[3]
    return np.array(
        [
            aw * bx + ax * bw + ay * bz - az * by,
            aw * by - ax * bz + ay * bw + az * bx,
            aw * bz + ax * by - ay * bx + az * bw,
            aw * bw - ax * bx - ay * by - az * bz,
        ]
    )


_qmul_jit = _jit(_qmul)


def _dot3(a: FloatArray, b: FloatArray) -> float:
    return float(a[0] * b[0] + a[1] * b[1] + a[2] * b[2])


_dot3_jit = _jit(_dot3)


def _add_row(jtj: FloatArray, jtr: FloatArray, row: FloatArray, r: float, m: int) -> None:
    for a in range(m):
        ra = row[a]
        if ra != 0.0:
            jtr[a] += ra * r
            for b in range(m):
                jtj[a, b] += ra * row[b]


_add_row_jit = _jit(_add_row)


def _system(  # noqa: PLR0913, PLR0917, PLR0914, PLR0915 - a numba kernel takes plain positional arguments
    p: FloatArray,
    quat: FloatArray,
    sw: FloatArray,
    center: FloatArray,
    axis: FloatArray,
    radius: float,
    r0: FloatArray,
    with_ori: bool,
    sp: float,
    so: float,
    jtj: FloatArray,
    jtr: FloatArray,
    with_jac: bool,
) -> float:
    """Cost Σ r² and, with ``with_jac``, JᵀJ and Jᵀr accumulated in place.

    Parameters: centre shift (3), axis tilt (2), radius (1), reference
    rotation vector (3); residuals as ``estimators._revolute_system``.
    """
    m = 9 if with_ori else 6
    e1 = _perp_jit(axis)
    e2 = _cross3_jit(axis, e1)
    r0c = np.array([-r0[0], -r0[1], -r0[2], r0[3]])
    cost = 0.0
    if with_jac:
        jtj[:, :] = 0.0
        jtr[:] = 0.0
    row = np.zeros(9)
    dv = np.zeros((3, 3))
    for i in range(p.shape[0]):
        s = sw[i]
        v = p[i] - center
        h = _dot3_jit(v, axis)
        vp = v - h * axis
        rho = math.sqrt(_dot3_jit(vp, vp))
        r_h = h / sp * s
        r_d = (rho - radius) / sp * s
        cost += r_h * r_h + r_d * r_d
        if with_jac:
            u = vp / rho if rho > 1e-12 else e1
            c = s / sp
            row[:] = 0.0
            for k in range(3):
                row[k] = -axis[k] * c
            row[3] = _dot3_jit(v, e1) * c
            row[4] = _dot3_jit(v, e2) * c
            _add_row_jit(jtj, jtr, row, r_h, m)
            row[:] = 0.0
            for k in range(3):
                row[k] = -u[k] * c
            row[3] = -h * _dot3_jit(u, e1) * c
            row[4] = -h * _dot3_jit(u, e2) * c
            row[5] = -c
            _add_row_jit(jtj, jtr, row, r_d, m)
        if with_ori:
            rel = _qmul_jit(quat[i], r0c)
            vq = rel[:3]
            wq = rel[3]
            along = _dot3_jit(vq, axis)
            vpq = vq - along * axis
            c = 2.0 * s / so
            for k in range(3):
                cost += (vpq[k] * c) ** 2
            if with_jac:
                vqe1 = _dot3_jit(vq, e1)
                vqe2 = _dot3_jit(vq, e2)
                # d(vq)/dδ = -(wq I + [vq]x) / 2, then the part ⊥ axis
                dv[0, 0], dv[0, 1], dv[0, 2] = -0.5 * wq, 0.5 * vq[2], -0.5 * vq[1]
                dv[1, 0], dv[1, 1], dv[1, 2] = -0.5 * vq[2], -0.5 * wq, 0.5 * vq[0]
                dv[2, 0], dv[2, 1], dv[2, 2] = 0.5 * vq[1], -0.5 * vq[0], -0.5 * wq
                for k in range(3):
                    row[:] = 0.0
                    row[3] = -(vqe1 * axis[k] + along * e1[k]) * c
                    row[4] = -(vqe2 * axis[k] + along * e2[k]) * c
                    for j in range(3):
                        adv = axis[0] * dv[0, j] + axis[1] * dv[1, j] + axis[2] * dv[2, j]
                        row[6 + j] = (dv[k, j] - axis[k] * adv) * c
                    _add_row_jit(jtj, jtr, row, vpq[k] * c, m)
    return cost


_system_jit = _jit(_system)


def _solve_spd(a: FloatArray, b: FloatArray, m: int, out: FloatArray) -> bool:
    """Solve a[:m, :m] x = b[:m] by Cholesky into ``out``; False if not positive definite."""
    low = np.zeros((m, m))
    for i in range(m):
        for j in range(i + 1):
            s = a[i, j]
            for k in range(j):
                s -= low[i, k] * low[j, k]
            if i == j:
                if not s > 0.0:
                    return False
                low[i, i] = math.sqrt(s)
            else:
                low[i, j] = s / low[j, j]
    y = np.zeros(m)
    for i in range(m):
        s = b[i]
        for k in range(i):
            s -= low[i, k] * y[k]
        y[i] = s / low[i, i]
    for i in range(m - 1, -1, -1):
        s = y[i]
        for k in range(i + 1, m):
            s -= low[k, i] * out[k]
        out[i] = s / low[i, i]
    return True


_solve_spd_jit = _jit(_solve_spd)


def _lm(  # noqa: PLR0913, PLR0917, PLR0914 - a numba kernel takes plain positional arguments
    p: FloatArray,
    quat: FloatArray,
    sw: FloatArray,
    center0: FloatArray,
    axis0: FloatArray,
    radius0: float,
    r00: FloatArray,
    with_ori: bool,
    sp: float,
    so: float,
    max_steps: int,
    rtol: float,
    atol: float,
    max_radius: float,
) -> tuple[FloatArray, FloatArray, float, FloatArray, float, int]:
    m = 9 if with_ori else 6
    jtj = np.zeros((9, 9))
    jtr = np.zeros(9)
    dummy_a = np.zeros((9, 9))
    dummy_b = np.zeros(9)
    a_mat = np.zeros((9, 9))
    full = np.zeros(9)
    center, axis, radius, r0 = center0.copy(), axis0.copy(), radius0, r00.copy()
    cost = _system_jit(p, quat, sw, center, axis, radius, r0, with_ori, sp, so, jtj, jtr, True)
    damping = 1e-3
    steps = 0
    for _ in range(max_steps):
        improved = False
        gain = 0.0
        for _ in range(8):
            for i in range(m):
                for j in range(m):
                    a_mat[i, j] = jtj[i, j]
                a_mat[i, i] += damping * (jtj[i, i] + 1e-12)
            full[:] = 0.0
            if not _solve_spd_jit(a_mat, -jtr, m, full):
                damping *= 10.0
                continue
            c_new = center + full[:3]
            e1 = _perp_jit(axis)
            a_new = axis + full[3] * e1 + full[4] * _cross3_jit(axis, e1)
            a_new = a_new / math.sqrt(_dot3_jit(a_new, a_new))
            r_new = radius + full[5]
            r0_new = r0
            if with_ori:
                ang = math.sqrt(full[6] ** 2 + full[7] ** 2 + full[8] ** 2)
                if ang > 0.0:
                    sh = math.sin(0.5 * ang) / ang
                    turn = np.array([full[6] * sh, full[7] * sh, full[8] * sh, math.cos(0.5 * ang)])
                    q = _qmul_jit(turn, r0)
                    q = q / math.sqrt(q[0] ** 2 + q[1] ** 2 + q[2] ** 2 + q[3] ** 2)
                    r0_new = -q if q[3] < 0.0 else q
            c_try = _system_jit(
                p, quat, sw, c_new, a_new, r_new, r0_new, with_ori, sp, so, dummy_a, dummy_b, False
            )
            if math.isfinite(c_try) and c_try < cost:
                gain = cost - c_try
                center, axis, radius, r0 = c_new, a_new, r_new, r0_new
                cost = _system_jit(
                    p, quat, sw, center, axis, radius, r0, with_ori, sp, so, jtj, jtr, True
                )
                damping = max(damping / 10.0, 1e-9)
                improved = True
                steps += 1
                break
            damping *= 10.0
        if not improved or gain <= max(rtol * cost, atol):
            break
        if abs(radius) > max_radius and abs(radius) > abs(radius0):
            break  # a growing circle already flatter than the noise: it is a line
    return center, axis, radius, r0, cost, steps


_lm_jit = _jit(_lm)


def revolute_lm(  # noqa: PLR0913 - the model's fields, the data and two settings
    p: FloatArray,
    quat: FloatArray | None,
    w: FloatArray,
    *,
    center: FloatArray,
    axis: FloatArray,
    radius: float,
    r0: FloatArray | None,
    sigma_pos: float,
    sigma_ori: float,
    max_steps: int,
    rtol: float = 1e-9,
    atol: float = 2e-3,
    max_radius: float = math.inf,
) -> tuple[FloatArray, FloatArray, float, FloatArray | None, float]:
    """Weighted Levenberg–Marquardt refit of a circle (and reference orientation).

    Args:
        p: shape (n, 3), positions [m].
        quat: shape (n, 4), orientations, or ``None``.
        w: shape (n,), inlier weights in [0, 1].
        center: shape (3,), start centre [m].
        axis: shape (3,), start unit axis.
        radius: start radius [m].
        r0: shape (4,), start reference orientation, or ``None`` (positions
            only).
        sigma_pos: position noise [m].
        sigma_ori: orientation noise [rad].
        max_steps: most accepted steps.
        rtol: stop once a step lowers the cost by less than this fraction.
        atol: ... or by less than this; the cost is Σ w·r² with r in units of
            the noise, so the default 2e-3 is 1e-3 nats of likelihood, far
            below any difference a model comparison sees.
        max_radius: stop once a step has grown the radius beyond this [m]:
            along the valley of ever flatter circles through a straight
            track the steps crawl, and beyond the radius at which the circle
            departs from its chord by less than the noise nothing is gained.

    Returns:
        ``(center, axis, radius, r0, cost)``; ``radius`` may be negative
        (the caller takes its absolute value), ``cost`` is Σ w·r².
    """
    with_ori = quat is not None and r0 is not None
    q_arr = np.ascontiguousarray(quat if with_ori else np.zeros((p.shape[0], 4)), dtype=np.float64)
    r0_arr = np.asarray(r0 if r0 is not None else np.array([0.0, 0.0, 0.0, 1.0]), dtype=np.float64)
    c, a, r, q0, cost, _ = _lm_jit(
        np.ascontiguousarray(p, dtype=np.float64),
        q_arr,
        np.sqrt(np.asarray(w, dtype=np.float64)),
        np.asarray(center, dtype=np.float64),
        np.asarray(axis, dtype=np.float64),
        float(radius),
        r0_arr,
        with_ori,
        float(sigma_pos),
        float(sigma_ori),
        int(max_steps),
        float(rtol),
        float(atol),
        float(max_radius),
    )
    out_r0 = np.asarray(q0, dtype=np.float64) if with_ori else None
    center_out = np.asarray(c, dtype=np.float64)
    return center_out, np.asarray(a, dtype=np.float64), float(r), out_r0, float(cost)


def _wrap(x: float) -> float:
    return math.pi - ((math.pi - x) % (2.0 * math.pi))


_wrap_jit = _jit(_wrap)


def _rev_errors(  # noqa: PLR0913, PLR0917, PLR0914 - a numba kernel takes plain positional arguments
    center: FloatArray,
    axis: FloatArray,
    u0: FloatArray,
    radius: FloatArray,
    r0: FloatArray,
    p: FloatArray,
    quat: FloatArray,
    with_ori: bool,
    sp: float,
    so: float,
) -> tuple[FloatArray, FloatArray, FloatArray]:
    h_count, n = center.shape[0], p.shape[0]
    e_p = np.empty((h_count, n))
    e_o = np.zeros((h_count, n))
    q_out = np.empty((h_count, n))
    for k in range(h_count):
        a, u, c, rad = axis[k], u0[k], center[k], radius[k]
        v = _cross3_jit(a, u)
        frac = 0.0
        r0c = np.zeros(4)
        if with_ori:
            w_p = (rad / sp) ** 2
            w_o = 1.0 / so**2
            frac = w_o / (w_p + w_o)
            r0c[0], r0c[1], r0c[2], r0c[3] = -r0[k, 0], -r0[k, 1], -r0[k, 2], r0[k, 3]
        for i in range(n):
            rel = p[i] - c
            q = math.atan2(_dot3_jit(rel, v), _dot3_jit(rel, u))
            rr = np.zeros(4)
            if with_ori:
                rr = _qmul_jit(quat[i], r0c)
                psi = 2.0 * math.atan2(rr[0] * a[0] + rr[1] * a[1] + rr[2] * a[2], rr[3])
                if psi > math.pi:
                    psi -= 2.0 * math.pi
                elif psi <= -math.pi:
                    psi += 2.0 * math.pi
                q = _wrap_jit(q + frac * _wrap_jit(psi - q))
            cq, sq = math.cos(q), math.sin(q)
            dx = rel[0] - rad * (cq * u[0] + sq * v[0])
            dy = rel[1] - rad * (cq * u[1] + sq * v[1])
            dz = rel[2] - rad * (cq * u[2] + sq * v[2])
            e_p[k, i] = math.sqrt(dx * dx + dy * dy + dz * dz)
            q_out[k, i] = q
            if with_ori:
                sh, ch = math.sin(0.5 * q), math.cos(0.5 * q)
                tc = np.array([-a[0] * sh, -a[1] * sh, -a[2] * sh, ch])
                x = _qmul_jit(rr, tc)
                e_o[k, i] = 2.0 * math.atan2(
                    math.sqrt(x[0] * x[0] + x[1] * x[1] + x[2] * x[2]), abs(x[3])
                )
    return e_p, e_o, q_out


_rev_errors_jit = _jit(_rev_errors)


def revolute_errors_batch(  # noqa: PLR0913, PLR0917 - the batched model fields and the data
    center: FloatArray,
    axis: FloatArray,
    u0: FloatArray,
    radius: FloatArray,
    r0: FloatArray | None,
    p: FloatArray,
    quat: FloatArray | None,
    *,
    sigma_pos: float,
    sigma_ori: float,
) -> tuple[FloatArray, FloatArray | None, FloatArray]:
    """Compiled :func:`~dofscout.perception.models.revolute_errors`, same arguments and results."""
    with_ori = r0 is not None and quat is not None
    n = p.shape[0]
    e_p, e_o, q = _rev_errors_jit(
        np.ascontiguousarray(center, dtype=np.float64),
        np.ascontiguousarray(axis, dtype=np.float64),
        np.ascontiguousarray(u0, dtype=np.float64),
        np.ascontiguousarray(radius, dtype=np.float64),
        np.ascontiguousarray(r0 if with_ori else np.zeros((center.shape[0], 4)), dtype=np.float64),
        np.ascontiguousarray(p, dtype=np.float64),
        np.ascontiguousarray(quat if with_ori else np.zeros((n, 4)), dtype=np.float64),
        with_ori,
        float(sigma_pos),
        float(sigma_ori),
    )
    e_o_out = np.asarray(e_o, dtype=np.float64) if with_ori else None
    return np.asarray(e_p, dtype=np.float64), e_o_out, np.asarray(q, dtype=np.float64)
