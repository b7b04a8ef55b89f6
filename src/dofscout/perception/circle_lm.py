"""The compiled Levenberg–Marquardt refit of a revolute model.

Each step solves the damped normal equations from JᵀJ (9 × 9) and Jᵀr,
accumulated pose by pose by :mod:`dofscout.perception.circle_system` instead
of building the Jacobian; ``tests/perception/perception_reference.py`` holds
the NumPy reference of those rows (the tests check they agree) and its
docstrings derive them.
"""

import math

import numpy as np
from numpy.typing import NDArray

from dofscout.perception.circle_system import system_jit
from dofscout.perception.kernels import cross3_jit, dot3_jit, njit_cached, perp_jit, qmul_jit

__all__ = ["revolute_lm", "twist_aligned_orientation"]

FloatArray = NDArray[np.float64]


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


_solve_spd_jit = njit_cached(_solve_spd)


def _lm(  # noqa: PLR0913, PLR0914, PLR0915, PLR0917 - a numba kernel: plain positional arguments, one loop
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
    # each trial's system goes into these, and is the next step's on success
    # (its cost is the same sum whether or not the Jacobian is taken)
    jtj_try = np.zeros((9, 9))
    jtr_try = np.zeros(9)
    a_mat = np.zeros((9, 9))
    full = np.zeros(9)
    center, axis, radius, r0 = center0.copy(), axis0.copy(), radius0, r00.copy()
    ref, wo = reference, with_ori
    cost = system_jit(p, quat, sw, center, axis, radius, r0, ref, wo, sp, so, jtj, jtr, True)
    damping = 1e-3
    steps = 0
    for it in range(max_steps):
        # the last step's trial systems need their cost only: no step follows
        jac = it < max_steps - 1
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
            e1 = perp_jit(axis)
            a_new = axis + full[3] * e1 + full[4] * cross3_jit(axis, e1)
            a_new = a_new / math.sqrt(dot3_jit(a_new, a_new))
            c_new = center + full[:3]
            if with_ori:
                # The tilt turns the plane about the centre: after a long move
                # of the centre (the twist rows flatten a drawer's circle fast)
                # it lifts the whole track by Δc·Δa, a second-order offset the
                # linear step does not see and which cut such steps short.
                # Positions only keep the plain step: there the correction
                # made one drawer in 50 a door (10 mm, benchmark seed 1).
                c_new -= dot3_jit(full[:3], a_new - axis) * a_new
            r_new = radius + full[5]
            r0_new = r0
            if with_ori:
                ang = math.sqrt(full[6] ** 2 + full[7] ** 2 + full[8] ** 2)
                if ang > 0.0:
                    sh = math.sin(0.5 * ang) / ang
                    turn = np.array([full[6] * sh, full[7] * sh, full[8] * sh, math.cos(0.5 * ang)])
                    q = qmul_jit(turn, r0)
                    q = q / math.sqrt(q[0] ** 2 + q[1] ** 2 + q[2] ** 2 + q[3] ** 2)
                    r0_new = -q if q[3] < 0.0 else q
            c_try = system_jit(
                p, quat, sw, c_new, a_new, r_new, r0_new, ref, wo, sp, so, jtj_try, jtr_try, jac
            )
            if math.isfinite(c_try) and c_try < cost:
                gain = cost - c_try
                center, axis, radius, r0, cost = c_new, a_new, r_new, r0_new, c_try
                jtj, jtj_try, jtr, jtr_try = jtj_try, jtj, jtr_try, jtr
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


_lm_jit = njit_cached(_lm)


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
    ref = perp_jit(np.asarray(axis, dtype=np.float64)) if reference is None else reference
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


def _twist_aligned(  # noqa: PLR0913, PLR0917, PLR0914 - a numba kernel takes plain positional arguments
    p: FloatArray,
    quat: FloatArray,
    w: FloatArray,
    center: FloatArray,
    axis: FloatArray,
    u0: FloatArray,
    r0: FloatArray,
    scale: float,
) -> FloatArray:
    v0 = cross3_jit(axis, u0)
    conj = np.array([-r0[0], -r0[1], -r0[2], r0[3]])
    acc_s = 0.0
    acc_c = 0.0
    for i in range(p.shape[0]):
        rx, ry, rz = p[i, 0] - center[0], p[i, 1] - center[1], p[i, 2] - center[2]
        phi = math.atan2(rx * v0[0] + ry * v0[1] + rz * v0[2], rx * u0[0] + ry * u0[1] + rz * u0[2])
        rel = qmul_jit(quat[i], conj)
        psi = 2.0 * math.atan2(rel[0] * axis[0] + rel[1] * axis[1] + rel[2] * axis[2], rel[3])
        # sin and cos of ψ − φ need no wrapping
        d = psi - phi
        acc_s += w[i] * scale * math.sin(d)
        acc_c += w[i] * scale * math.cos(d)
    offset = math.atan2(acc_s, acc_c)
    half = 0.5 * offset
    sh = math.sin(half)
    turn = np.array([axis[0] * sh, axis[1] * sh, axis[2] * sh, math.cos(half)])
    q = qmul_jit(turn, r0)
    out: FloatArray = q / math.sqrt(q[0] ** 2 + q[1] ** 2 + q[2] ** 2 + q[3] ** 2)
    return -out if out[3] < 0.0 else out


_twist_aligned_jit = njit_cached(_twist_aligned)


def twist_aligned_orientation(  # noqa: PLR0913 - the model's fields and the data
    p: FloatArray,
    quat: FloatArray,
    w: FloatArray,
    *,
    center: FloatArray,
    axis: FloatArray,
    u0: FloatArray,
    r0: FloatArray,
    scale: float = 1.0,
) -> FloatArray:
    """The reference orientation turned about the axis so that position and twist agree on q.

    The turn is the weighted circular mean of ψ − φ, ψ each orientation's
    twist about ``axis`` relative to ``r0`` and φ its position's angle from
    ``u0`` (compiled; the refit's closed form, which the LM's twist row only
    approaches when it runs out of steps).

    Args:
        p: shape (n, 3), positions [m].
        quat: shape (n, 4), orientations.
        w: shape (n,), weights.
        center: shape (3,), the circle's centre [m].
        axis: shape (3,), unit axis.
        u0: shape (3,), unit radial direction at q = 0, ⊥ axis.
        r0: shape (4,), the orientation at q = 0.
        scale: a factor of every weight (the information of a position's
            angle, radius²/σp²; zero leaves the orientation as it is).

    Returns:
        shape (4,), unit, w ≥ 0.
    """
    f = np.ascontiguousarray
    out = _twist_aligned_jit(
        f(p, dtype=np.float64), f(quat, dtype=np.float64), f(w, dtype=np.float64),
        f(center, dtype=np.float64), f(axis, dtype=np.float64), f(u0, dtype=np.float64),
        f(r0, dtype=np.float64), float(scale),
    )  # fmt: skip
    return np.asarray(out, dtype=np.float64)
