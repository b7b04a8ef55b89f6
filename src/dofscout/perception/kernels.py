"""Compiled kernels of the estimator's hot loops: the mixture EM and the revolute errors.

The NumPy functions in :mod:`dofscout.perception.likelihood` and the batched
errors in :mod:`dofscout.perception.models` stay the reference; these numba
kernels do the same sums pose by pose without (hypotheses × poses)
temporaries: the EM over the outlier ratio of every sample-consensus
hypothesis and the revolute errors of every hypothesis. The small vector
helpers here are shared with the revolute refit
(:mod:`dofscout.perception.circle_system`, :mod:`dofscout.perception.circle_lm`).
Tests check both paths agree.
"""

import math
from typing import Any

import numba
import numpy as np
from numpy.typing import NDArray

__all__ = [
    "cross3_jit",
    "dot3_jit",
    "em_outlier_ratio",
    "njit_cached",
    "perp_jit",
    "qmul_jit",
    "revolute_errors_batch",
    "wrap_jit",
]

FloatArray = NDArray[np.float64]

#: The perception kernels' numba decorator: compiled once, cached on disk, GIL released.
njit_cached: Any = numba.njit(cache=True, fastmath=False, nogil=True)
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


_em_rows_jit = njit_cached(_em_rows)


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
    # same helper choice as hypotheses.perpendicular, so both paths agree
    h = np.array([1.0, 0.0, 0.0]) if abs(a[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    v = np.array([a[1] * h[2] - a[2] * h[1], a[2] * h[0] - a[0] * h[2], a[0] * h[1] - a[1] * h[0]])
    out: FloatArray = v / math.sqrt(v[0] ** 2 + v[1] ** 2 + v[2] ** 2)
    return out


perp_jit = njit_cached(_perp)


def _cross3(a: FloatArray, b: FloatArray) -> FloatArray:
    x = a[1] * b[2] - a[2] * b[1]
    y = a[2] * b[0] - a[0] * b[2]
    return np.array([x, y, a[0] * b[1] - a[1] * b[0]])


cross3_jit = njit_cached(_cross3)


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


qmul_jit = njit_cached(_qmul)


def _dot3(a: FloatArray, b: FloatArray) -> float:
    return float(a[0] * b[0] + a[1] * b[1] + a[2] * b[2])


dot3_jit = njit_cached(_dot3)


def _wrap(x: float) -> float:
    return math.pi - ((math.pi - x) % (2.0 * math.pi))


wrap_jit = njit_cached(_wrap)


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
        v = cross3_jit(a, u)
        frac = 0.0
        r0c = np.zeros(4)
        if with_ori:
            w_p = (rad / sp) ** 2
            w_o = 1.0 / so**2
            frac = w_o / (w_p + w_o)
            r0c[0], r0c[1], r0c[2], r0c[3] = -r0[k, 0], -r0[k, 1], -r0[k, 2], r0[k, 3]
        for i in range(n):
            rel = p[i] - c
            q = math.atan2(dot3_jit(rel, v), dot3_jit(rel, u))
            rr = np.zeros(4)
            if with_ori:
                rr = qmul_jit(quat[i], r0c)
                psi = 2.0 * math.atan2(rr[0] * a[0] + rr[1] * a[1] + rr[2] * a[2], rr[3])
                if psi > math.pi:
                    psi -= 2.0 * math.pi
                elif psi <= -math.pi:
                    psi += 2.0 * math.pi
                q = wrap_jit(q + frac * wrap_jit(psi - q))
            cq, sq = math.cos(q), math.sin(q)
            dx = rel[0] - rad * (cq * u[0] + sq * v[0])
            dy = rel[1] - rad * (cq * u[1] + sq * v[1])
            dz = rel[2] - rad * (cq * u[2] + sq * v[2])
            e_p[k, i] = math.sqrt(dx * dx + dy * dy + dz * dz)
            q_out[k, i] = q
            if with_ori:
                sh, ch = math.sin(0.5 * q), math.cos(0.5 * q)
                tc = np.array([-a[0] * sh, -a[1] * sh, -a[2] * sh, ch])
                x = qmul_jit(rr, tc)
                e_o[k, i] = 2.0 * math.atan2(
                    math.sqrt(x[0] * x[0] + x[1] * x[1] + x[2] * x[2]), abs(x[3])
                )
    return e_p, e_o, q_out


_rev_errors_jit = njit_cached(_rev_errors)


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
