"""The residual system of the compiled revolute refit: cost, JᵀJ and Jᵀr, pose by pose.

Rows per pose (each times √w): the height above the circle's plane and the
radial distance from the circle, over σp, and with orientations the swing of
the orientation change (its part not about the axis), over σo, and the
agreement of its twist about the axis with the position's angle, over
σt = √(σo² + σp²/R²). ``tests/perception/perception_reference.py`` holds the
NumPy reference (the tests check they agree) and its docstrings derive the rows;
:mod:`dofscout.perception.circle_lm` takes the Levenberg–Marquardt steps.
"""

import math

import numpy as np
from numpy.typing import NDArray

from dofscout.perception.kernels import cross3_jit, dot3_jit, njit_cached, perp_jit, wrap_jit

__all__ = ["system_jit"]

FloatArray = NDArray[np.float64]


def _add_position_row(  # noqa: PLR0913, PLR0917 - the row's entries as scalars, unrolled
    jtj: FloatArray,
    jtr: FloatArray,
    r: float,
    x0: float,
    x1: float,
    x2: float,
    x3: float,
    x4: float,
    x5: float,
) -> None:
    """Add a position row (centre, tilt and radius; the rest 0) to the upper triangle.

    Each product is added on its own, in the order a loop over the row takes (the
    same sums to the bit; an entry that is 0 adds nothing): unrolled, so that the
    row stays in registers, where a loop over an array reloads it after every store
    into ``jtj``, the most of the Jacobian's time. :func:`_system` mirrors the triangle.
    """
    if x0 != 0.0:
        jtr[0] += x0 * r
        jtj[0, 0] += x0 * x0
        jtj[0, 1] += x0 * x1
        jtj[0, 2] += x0 * x2
        jtj[0, 3] += x0 * x3
        jtj[0, 4] += x0 * x4
        jtj[0, 5] += x0 * x5
    if x1 != 0.0:
        jtr[1] += x1 * r
        jtj[1, 1] += x1 * x1
        jtj[1, 2] += x1 * x2
        jtj[1, 3] += x1 * x3
        jtj[1, 4] += x1 * x4
        jtj[1, 5] += x1 * x5
    if x2 != 0.0:
        jtr[2] += x2 * r
        jtj[2, 2] += x2 * x2
        jtj[2, 3] += x2 * x3
        jtj[2, 4] += x2 * x4
        jtj[2, 5] += x2 * x5
    if x3 != 0.0:
        jtr[3] += x3 * r
        jtj[3, 3] += x3 * x3
        jtj[3, 4] += x3 * x4
        jtj[3, 5] += x3 * x5
    if x4 != 0.0:
        jtr[4] += x4 * r
        jtj[4, 4] += x4 * x4
        jtj[4, 5] += x4 * x5
    if x5 != 0.0:
        jtr[5] += x5 * r
        jtj[5, 5] += x5 * x5


_add_position_row_jit = njit_cached(_add_position_row)


def _add_orientation_row(  # noqa: PLR0913, PLR0915, PLR0917 - the row's entries as scalars, unrolled
    jtj: FloatArray,
    jtr: FloatArray,
    r: float,
    x0: float,
    x1: float,
    x2: float,
    x3: float,
    x4: float,
    x5: float,
    x6: float,
    x7: float,
    x8: float,
) -> None:
    """Add an orientation row (a swing component's, the twist's) as :func:`_add_position_row`."""
    if x0 != 0.0:
        jtr[0] += x0 * r
        jtj[0, 0] += x0 * x0
        jtj[0, 1] += x0 * x1
        jtj[0, 2] += x0 * x2
        jtj[0, 3] += x0 * x3
        jtj[0, 4] += x0 * x4
        jtj[0, 5] += x0 * x5
        jtj[0, 6] += x0 * x6
        jtj[0, 7] += x0 * x7
        jtj[0, 8] += x0 * x8
    if x1 != 0.0:
        jtr[1] += x1 * r
        jtj[1, 1] += x1 * x1
        jtj[1, 2] += x1 * x2
        jtj[1, 3] += x1 * x3
        jtj[1, 4] += x1 * x4
        jtj[1, 5] += x1 * x5
        jtj[1, 6] += x1 * x6
        jtj[1, 7] += x1 * x7
        jtj[1, 8] += x1 * x8
    if x2 != 0.0:
        jtr[2] += x2 * r
        jtj[2, 2] += x2 * x2
        jtj[2, 3] += x2 * x3
        jtj[2, 4] += x2 * x4
        jtj[2, 5] += x2 * x5
        jtj[2, 6] += x2 * x6
        jtj[2, 7] += x2 * x7
        jtj[2, 8] += x2 * x8
    if x3 != 0.0:
        jtr[3] += x3 * r
        jtj[3, 3] += x3 * x3
        jtj[3, 4] += x3 * x4
        jtj[3, 5] += x3 * x5
        jtj[3, 6] += x3 * x6
        jtj[3, 7] += x3 * x7
        jtj[3, 8] += x3 * x8
    if x4 != 0.0:
        jtr[4] += x4 * r
        jtj[4, 4] += x4 * x4
        jtj[4, 5] += x4 * x5
        jtj[4, 6] += x4 * x6
        jtj[4, 7] += x4 * x7
        jtj[4, 8] += x4 * x8
    if x5 != 0.0:
        jtr[5] += x5 * r
        jtj[5, 5] += x5 * x5
        jtj[5, 6] += x5 * x6
        jtj[5, 7] += x5 * x7
        jtj[5, 8] += x5 * x8
    if x6 != 0.0:
        jtr[6] += x6 * r
        jtj[6, 6] += x6 * x6
        jtj[6, 7] += x6 * x7
        jtj[6, 8] += x6 * x8
    if x7 != 0.0:
        jtr[7] += x7 * r
        jtj[7, 7] += x7 * x7
        jtj[7, 8] += x7 * x8
    if x8 != 0.0:
        jtr[8] += x8 * r
        jtj[8, 8] += x8 * x8


_add_orientation_row_jit = njit_cached(_add_orientation_row)


def _twist_frame(axis: FloatArray, e1: FloatArray, reference: FloatArray) -> FloatArray:
    """Rows axis, u0, v0, e1, e2, e1×u0, e2×u0, axis×e1, axis×e2, (α, u0·e1, u0·e2).

    u0 is ``reference`` projected ⊥ axis, α = reference·axis / |projection|
    (how much more u0 turns as the axis tilts); computed once per system, so
    that a pose's row costs dot products only.
    """
    out = np.zeros((10, 3))
    out[0] = axis
    out[3] = e1
    out[4] = cross3_jit(axis, e1)
    u0 = reference - dot3_jit(reference, axis) * axis
    norm = math.sqrt(dot3_jit(u0, u0))
    out[1] = u0 / norm if norm > 1e-12 else e1
    out[2] = cross3_jit(axis, out[1])
    for j in range(2):
        out[5 + j] = cross3_jit(out[3 + j], out[1])
        out[7 + j] = cross3_jit(axis, out[3 + j])
        out[9, 1 + j] = dot3_jit(out[1], out[3 + j])
    out[9, 0] = dot3_jit(reference, axis) / norm if norm > 1e-12 else 0.0
    return out


_twist_frame_jit = njit_cached(_twist_frame)


def _twist_row(
    v: FloatArray, rel: FloatArray, f: FloatArray, row: FloatArray, with_jac: bool
) -> float:
    """wrap(ψ − φ) of one pose and, with ``with_jac``, its gradient (less the radius) into ``row``.

    ``v`` is the position from the centre, ``rel`` the orientation change from
    r0, ``f`` the :func:`_twist_frame`; the scale 1/σt is the caller's. As
    ``perception_reference.twist_rows`` (tests).
    """
    h, x, y = dot3_jit(v, f[0]), dot3_jit(v, f[1]), dot3_jit(v, f[2])
    wq = rel[3]
    along = rel[0] * f[0, 0] + rel[1] * f[0, 1] + rel[2] * f[0, 2]
    d = wrap_jit(2.0 * math.atan2(along, wq) - math.atan2(y, x))
    if not with_jac:
        return float(d)
    rho2 = max(x * x + y * y, 1e-300)
    t2 = max(wq * wq + along * along, 1e-300)
    alpha = f[9, 0]
    for k in range(3):
        row[k] = (x * f[2, k] - y * f[1, k]) / rho2
    for j in range(2):
        ue = f[9, 1 + j]
        dx = -ue * h - alpha * (dot3_jit(v, f[3 + j]) - ue * x)
        dy = dot3_jit(v, f[5 + j]) - alpha * (dot3_jit(v, f[7 + j]) - ue * y)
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


_twist_row_jit = njit_cached(_twist_row)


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
    rotation vector (3); residuals as ``perception_reference.revolute_system`` (tests), the twist
    consistency against the radial direction ``reference`` ⊥ axis.
    """
    m = 9 if with_ori else 6
    e1 = perp_jit(axis)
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
        h = dot3_jit(v, axis)
        for k in range(3):
            vp[k] = v[k] - h * axis[k]
        rho = math.sqrt(dot3_jit(vp, vp))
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
            row[3] = dot3_jit(v, e1) * c
            row[4] = dot3_jit(v, e2) * c
            _add_position_row_jit(jtj, jtr, r_h, row[0], row[1], row[2], row[3], row[4], row[5])
            row[:] = 0.0
            for k in range(3):
                row[k] = -u[k] * c
            row[3] = -h * dot3_jit(u, e1) * c
            row[4] = -h * dot3_jit(u, e2) * c
            row[5] = -c
            _add_position_row_jit(jtj, jtr, r_d, row[0], row[1], row[2], row[3], row[4], row[5])
        if with_ori:
            qx, qy, qz, qw = quat[i, 0], quat[i, 1], quat[i, 2], quat[i, 3]
            bx, by, bz, bw = -r0[0], -r0[1], -r0[2], r0[3]  # conj(r0)
            rel[0] = qw * bx + qx * bw + qy * bz - qz * by  # quat·conj(r0), as _qmul
            rel[1] = qw * by - qx * bz + qy * bw + qz * bx
            rel[2] = qw * bz + qx * by - qy * bx + qz * bw
            rel[3] = qw * bw - qx * bx - qy * by - qz * bz
            vq = rel[:3]
            wq = rel[3]
            along = dot3_jit(vq, axis)
            for k in range(3):
                vpq[k] = vq[k] - along * axis[k]
            c = 2.0 * s / so
            for k in range(3):
                cost += (vpq[k] * c) ** 2
            if with_jac:
                vqe1 = dot3_jit(vq, e1)
                vqe2 = dot3_jit(vq, e2)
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
                    _add_orientation_row_jit(
                        jtj, jtr, vpq[k] * c, row[0], row[1], row[2], row[3], row[4], row[5],
                        row[6], row[7], row[8],
                    )  # fmt: skip
            d = _twist_row_jit(v, rel, frame, row, with_jac)
            r_t = g * d * s
            cost += r_t * r_t
            if with_jac:
                for k in range(9):
                    row[k] *= g * s
                row[5] = dg * d * s
                _add_orientation_row_jit(
                    jtj, jtr, r_t, row[0], row[1], row[2], row[3], row[4], row[5], row[6],
                    row[7], row[8],
                )  # fmt: skip
    if with_jac:
        for a in range(m):
            for b in range(a):
                jtj[a, b] = jtj[b, a]
    return cost


system_jit = njit_cached(_system)
