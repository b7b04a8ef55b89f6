"""The compiled Levenberg–Marquardt refit of a revolute model.

It accumulates JᵀJ (9 × 9) and Jᵀr pose by pose instead of building the
Jacobian; ``dofscout.perception.refits._revolute_system`` is its NumPy
reference (the tests check they agree), and its docstrings derive the
residuals.
"""

import math

import numpy as np
from numpy.typing import NDArray

from dofscout.perception.kernels import (
    _cross3_jit,
    _dot3_jit,
    _jit,
    _perp_jit,
    _qmul_jit,
    _wrap_jit,
)

__all__ = ["revolute_lm"]

FloatArray = NDArray[np.float64]


def _add_row(jtj: FloatArray, jtr: FloatArray, row: FloatArray, r: float, m: int) -> None:
    # the upper triangle only: _system mirrors it once all rows are in
    for a in range(m):
        ra = row[a]
        if ra != 0.0:
            jtr[a] += ra * r
            for b in range(a, m):
                jtj[a, b] += ra * row[b]


_add_row_jit = _jit(_add_row)


def _twist_frame(axis: FloatArray, e1: FloatArray, reference: FloatArray) -> FloatArray:
    """Rows axis, u0, v0, e1, e2, e1×u0, e2×u0, axis×e1, axis×e2, (α, u0·e1, u0·e2).

    u0 is ``reference`` projected ⊥ axis, α = reference·axis / |projection|
    (how much more u0 turns as the axis tilts); computed once per system, so
    that a pose's row costs dot products only.
    """
    out = np.zeros((10, 3))
    out[0] = axis
    out[3] = e1
    out[4] = _cross3_jit(axis, e1)
    u0 = reference - _dot3_jit(reference, axis) * axis
    norm = math.sqrt(_dot3_jit(u0, u0))
    out[1] = u0 / norm if norm > 1e-12 else e1
    out[2] = _cross3_jit(axis, out[1])
    for j in range(2):
        out[5 + j] = _cross3_jit(out[3 + j], out[1])
        out[7 + j] = _cross3_jit(axis, out[3 + j])
        out[9, 1 + j] = _dot3_jit(out[1], out[3 + j])
    out[9, 0] = _dot3_jit(reference, axis) / norm if norm > 1e-12 else 0.0
    return out


_twist_frame_jit = _jit(_twist_frame)


def _twist_row(
    v: FloatArray, rel: FloatArray, f: FloatArray, row: FloatArray, with_jac: bool
) -> float:
    """wrap(ψ − φ) of one pose and, with ``with_jac``, its gradient (less the radius) into ``row``.

    ``v`` is the position from the centre, ``rel`` the orientation change from
    r0, ``f`` the :func:`_twist_frame`; the scale 1/σt is the caller's. As
    ``refits._twist_rows``.
    """
    h, x, y = _dot3_jit(v, f[0]), _dot3_jit(v, f[1]), _dot3_jit(v, f[2])
    wq = rel[3]
    along = rel[0] * f[0, 0] + rel[1] * f[0, 1] + rel[2] * f[0, 2]
    d = _wrap_jit(2.0 * math.atan2(along, wq) - math.atan2(y, x))
    if not with_jac:
        return float(d)
    rho2 = max(x * x + y * y, 1e-300)
    t2 = max(wq * wq + along * along, 1e-300)
    alpha = f[9, 0]
    for k in range(3):
        row[k] = (x * f[2, k] - y * f[1, k]) / rho2
    for j in range(2):
        ue = f[9, 1 + j]
        dx = -ue * h - alpha * (_dot3_jit(v, f[3 + j]) - ue * x)
        dy = _dot3_jit(v, f[5 + j]) - alpha * (_dot3_jit(v, f[7 + j]) - ue * y)
        dpsi = 2.0 * wq * (rel[0] * f[3 + j, 0] + rel[1] * f[3 + j, 1] + rel[2] * f[3 + j, 2])
        row[3 + j] = dpsi / t2 - (x * dy - y * dx) / rho2
    row[5] = 0.0
    a = f[0]
    avq = (
        a[1] * rel[2] - a[2] * rel[1],
        a[2] * rel[0] - a[0] * rel[2],
        a[0] * rel[1] - a[1] * rel[0],
    )
    for k in range(3):
        row[6 + k] = -(wq * (wq * a[k] + avq[k]) + along * rel[k]) / t2
    return float(d)


_twist_row_jit = _jit(_twist_row)


def _system(  # noqa: PLR0912, PLR0913, PLR0914, PLR0915, PLR0917 - a numba kernel, one pass
    p: FloatArray,
    quat: FloatArray,
    sw: FloatArray,
    center: FloatArray,
    axis: FloatArray,
    radius: float,
    r0: FloatArray,
    reference: FloatArray,
    with_ori: bool,
    sp: float,
    so: float,
    jtj: FloatArray,
    jtr: FloatArray,
    with_jac: bool,
) -> float:
    """Cost Σ r² and, with ``with_jac``, JᵀJ and Jᵀr accumulated in place.

    Parameters: centre shift (3), axis tilt (2), radius (1), reference
    rotation vector (3); residuals as ``refits._revolute_system``, the twist
    consistency against the radial direction ``reference`` ⊥ axis.
    """
    m = 9 if with_ori else 6
    e1 = _perp_jit(axis)
    frame = _twist_frame_jit(axis, e1, reference)
    e2 = frame[4]
    s2 = so * so * radius * radius + sp * sp
    g = abs(radius) / math.sqrt(s2)  # 1/σt
    dg = (1.0 if radius >= 0.0 else -1.0) * sp * sp / s2**1.5
    cost = 0.0
    if with_jac:
        jtj[:, :] = 0.0
        jtr[:] = 0.0
    row = np.zeros(9)
    dv = np.zeros((3, 3))
    # per-pose vectors in scratch arrays: numba allocates every new small array
    v, vp, u, vpq, rel = np.zeros(3), np.zeros(3), np.zeros(3), np.zeros(3), np.zeros(4)
    for i in range(p.shape[0]):
        s = sw[i]
        for k in range(3):
            v[k] = p[i, k] - center[k]
        h = _dot3_jit(v, axis)
        for k in range(3):
            vp[k] = v[k] - h * axis[k]
        rho = math.sqrt(_dot3_jit(vp, vp))
        r_h = h / sp * s
        r_d = (rho - radius) / sp * s
        cost += r_h * r_h + r_d * r_d
        if with_jac:
            for k in range(3):
                u[k] = vp[k] / rho if rho > 1e-12 else e1[k]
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
            qx, qy, qz, qw = quat[i, 0], quat[i, 1], quat[i, 2], quat[i, 3]
            bx, by, bz, bw = -r0[0], -r0[1], -r0[2], r0[3]  # conj(r0)
            rel[0] = qw * bx + qx * bw + qy * bz - qz * by  # quat·conj(r0), as _qmul
            rel[1] = qw * by - qx * bz + qy * bw + qz * bx
            rel[2] = qw * bz + qx * by - qy * bx + qz * bw
            rel[3] = qw * bw - qx * bx - qy * by - qz * bz
            vq = rel[:3]
            wq = rel[3]
            along = _dot3_jit(vq, axis)
            for k in range(3):
                vpq[k] = vq[k] - along * axis[k]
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
            d = _twist_row_jit(v, rel, frame, row, with_jac)
            r_t = g * d * s
            cost += r_t * r_t
            if with_jac:
                for k in range(9):
                    row[k] *= g * s
                row[5] = dg * d * s
                _add_row_jit(jtj, jtr, row, r_t, m)
    if with_jac:
        for a in range(m):
            for b in range(a):
                jtj[a, b] = jtj[b, a]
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
    reference: FloatArray,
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
    ref, wo = reference, with_ori
    cost = _system_jit(p, quat, sw, center, axis, radius, r0, ref, wo, sp, so, jtj, jtr, True)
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
            e1 = _perp_jit(axis)
            a_new = axis + full[3] * e1 + full[4] * _cross3_jit(axis, e1)
            a_new = a_new / math.sqrt(_dot3_jit(a_new, a_new))
            c_new = center + full[:3]
            if with_ori:
                # The tilt turns the plane about the centre: after a long move
                # of the centre (the twist rows flatten a drawer's circle fast)
                # it lifts the whole track by Δc·Δa, a second-order offset the
                # linear step does not see and which cut such steps short.
                # Positions only keep the plain step: there the correction
                # made one drawer in 50 a door (10 mm, benchmark seed 1).
                c_new -= _dot3_jit(full[:3], a_new - axis) * a_new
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
                p, quat, sw, c_new, a_new, r_new, r0_new, ref, wo, sp, so, dummy_a, dummy_b, False
            )
            if math.isfinite(c_try) and c_try < cost:
                gain = cost - c_try
                center, axis, radius, r0 = c_new, a_new, r_new, r0_new
                cost = _system_jit(
                    p, quat, sw, center, axis, radius, r0, ref, wo, sp, so, jtj, jtr, True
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
    reference: FloatArray | None = None,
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
        reference: shape (3,), the radial direction at q = 0 (held fixed,
            projected ⊥ the axis as it tilts), from which the twist
            consistency measures each position's angle; ``None``: the
            tangent basis's first vector. Not used without orientations.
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
    ref = _perp_jit(np.asarray(axis, dtype=np.float64)) if reference is None else reference
    c, a, r, q0, cost, _ = _lm_jit(
        np.ascontiguousarray(p, dtype=np.float64),
        q_arr,
        np.sqrt(np.asarray(w, dtype=np.float64)),
        np.asarray(center, dtype=np.float64),
        np.asarray(axis, dtype=np.float64),
        float(radius),
        r0_arr,
        np.asarray(ref, dtype=np.float64),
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
