"""Compiled kernels of the estimator's hot loops: EM, revolute errors, the selection's likelihoods.

The NumPy functions in :mod:`dofscout.perception.likelihood` and the batched
errors in :mod:`dofscout.perception.models` stay the reference; these numba
kernels do the same sums pose by pose without (hypotheses × poses)
temporaries: the EM over the outlier ratio of every sample-consensus
hypothesis and the revolute errors of every hypothesis. The small vector
helpers here are shared with the revolute refit
(:mod:`dofscout.perception.circle_system`, :mod:`dofscout.perception.circle_lm`).
The correlated-noise likelihood of
:func:`~dofscout.perception.selection.correlated_loglik` is evaluated over
its (ρ, σ) grid here, and the along-track likelihood of
:func:`~dofscout.perception.selection.along_track_loglik` is a Kalman filter
(O(n) a grid point); its dense-covariance NumPy reference lives with the
tests. Tests check both paths agree.
"""

import math
from typing import Any

import numba
import numpy as np
from numpy.typing import NDArray

__all__ = [
    "along_track_kalman",
    "along_track_kalman_batch",
    "correlated_grid",
    "cross3_jit",
    "dot3_jit",
    "em_errors",
    "em_outlier_ratio",
    "free_errors",
    "legendre_basis",
    "line_clamped_errors",
    "line_errors",
    "mixture",
    "njit_cached",
    "orientation_errors",
    "passing_poses",
    "perp_jit",
    "perp_pair",
    "point_errors",
    "principal_line",
    "qmul_jit",
    "quat_mean_jit",
    "relative_angle",
    "revolute_clamped_errors",
    "revolute_errors_batch",
    "rotvec_relative",
    "smallest_k",
    "support_range",
    "wrap_jit",
]

FloatArray = NDArray[np.float64]

#: The perception kernels' numba decorator: compiled once, cached on disk, GIL released.
njit_cached: Any = numba.njit(cache=True, fastmath=False, nogil=True)
_GAMMA_MIN = 1e-9


def _em_one(ratio: FloatArray, max_iter: int, tol: float) -> tuple[float, float]:
    """One row's EM outlier ratio γ (from 0.5) and Σ_i log(γ + (1 − γ)·ratio_i)."""
    n = ratio.shape[0]
    g = 0.5
    for _ in range(max_iter):
        acc = 0.0
        for i in range(n):
            acc += g / (g + (1.0 - g) * ratio[i])
        new = min(max(acc / n, _GAMMA_MIN), 1.0 - _GAMMA_MIN)
        done = abs(new - g) < tol
        g = new
        if done:
            break
    s = 0.0
    for i in range(n):
        s += math.log(g + (1.0 - g) * ratio[i])
    return g, s


_em_one_jit = njit_cached(_em_one)


def _em_rows(ratio: FloatArray, max_iter: int, tol: float) -> tuple[FloatArray, FloatArray]:
    h = ratio.shape[0]
    gamma = np.empty(h)
    sumlog = np.empty(h)
    for k in range(h):
        gamma[k], sumlog[k] = _em_one_jit(ratio[k], max_iter, tol)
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


def _em_errors(  # noqa: PLR0913, PLR0917 - a numba kernel takes plain positional arguments
    e_p: FloatArray,
    e_o: FloatArray,
    with_ori: bool,
    sp: float,
    so: float,
    threshold: float,
    penalty: float,
    max_iter: int,
    tol: float,
) -> tuple[FloatArray, FloatArray]:
    h, n = e_p.shape
    ratio = np.empty(n)
    gamma = np.empty(h)
    sumlog = np.empty(h)
    for k in range(h):
        for i in range(n):
            m2 = (e_p[k, i] / sp) ** 2
            if with_ori:
                m2 = m2 + (e_o[k, i] / so) ** 2
            ratio[i] = math.exp(min(0.5 * (threshold - m2) + penalty, 700.0))
        gamma[k], sumlog[k] = _em_one_jit(ratio, max_iter, tol)
    return gamma, sumlog


_em_errors_jit = njit_cached(_em_errors)


def em_errors(  # noqa: PLR0913 - the scorer's settings
    e_p: FloatArray,
    e_o: FloatArray | None,
    *,
    sigma_pos: float,
    sigma_ori: float,
    threshold: float,
    penalty: float,
    max_iter: int,
    tol: float,
) -> tuple[FloatArray, FloatArray]:
    """:func:`em_outlier_ratio` of the density ratios of pose errors, in one pass.

    Each row's ratio p_in / p_out is
    :func:`~dofscout.perception.likelihood.density_ratio` of
    :func:`~dofscout.perception.likelihood.mahalanobis2` of its errors,
    computed in a row buffer instead of (hypotheses × poses) temporaries.

    Args:
        e_p: shape (h, n), position errors [m].
        e_o: shape (h, n), orientation errors [rad], or ``None``.
        sigma_pos: position noise [m].
        sigma_ori: orientation noise [rad].
        threshold: χ² value of the outlier density.
        penalty: λ [nats].
        max_iter: most EM iterations.
        tol: stop a row when its γ moves less than this.

    Returns:
        ``(gamma, s)`` as :func:`em_outlier_ratio`.
    """
    ep = np.ascontiguousarray(e_p, dtype=np.float64)
    with_ori = e_o is not None
    eo = np.ascontiguousarray(e_o if e_o is not None else np.zeros((0, 0)), dtype=np.float64)
    gamma, s = _em_errors_jit(
        ep, eo, with_ori, float(sigma_pos), float(sigma_ori), float(threshold), float(penalty),
        int(max_iter), float(tol),
    )  # fmt: skip
    return np.asarray(gamma, dtype=np.float64), np.asarray(s, dtype=np.float64)


def _mixture(  # noqa: PLR0913, PLR0917 - a numba kernel takes plain positional arguments
    e_p: FloatArray,
    e_o: FloatArray,
    with_ori: bool,
    sp: float,
    so: float,
    threshold: float,
    penalty: float,
    factor: float,
    max_iter: int,
    tol: float,
) -> tuple[FloatArray, float, float]:
    n = e_p.shape[0]
    ratio = np.empty(n)
    for i in range(n):
        m2 = (e_p[i] / sp) ** 2
        if with_ori:
            m2 = m2 + (e_o[i] / so) ** 2
        ratio[i] = math.exp(min(0.5 * (threshold - m2) + penalty, 700.0)) * factor
    gamma, sumlog = _em_one_jit(ratio, max_iter, tol)
    return ratio, gamma, sumlog


_mixture_jit = njit_cached(_mixture)


def mixture(  # noqa: PLR0913 - the scorer's settings
    e_p: FloatArray,
    e_o: FloatArray | None,
    *,
    sigma_pos: float,
    sigma_ori: float,
    threshold: float,
    penalty: float,
    factor: float,
    max_iter: int,
    tol: float,
) -> tuple[FloatArray, float, float]:
    """One model's density ratios, times ``factor``, and their EM, in one pass.

    The ratios are :func:`~dofscout.perception.likelihood.density_ratio` of
    :func:`~dofscout.perception.likelihood.mahalanobis2` of the errors, as
    :func:`em_errors` computes them, then multiplied by ``factor``.

    Args:
        e_p: shape (n,), position errors [m].
        e_o: shape (n,), orientation errors [rad], or ``None``.
        sigma_pos: position noise [m].
        sigma_ori: orientation noise [rad].
        threshold: χ² value of the outlier density.
        penalty: λ [nats].
        factor: multiplies every ratio (a latent-q Occam factor).
        max_iter: most EM iterations.
        tol: stop when γ moves less than this.

    Returns:
        ``(ratio (n,), γ, s)``, s = Σ_i log(γ + (1 − γ)·ratio_i).
    """
    with_ori = e_o is not None
    ratio, gamma, s = _mixture_jit(
        np.ascontiguousarray(e_p, dtype=np.float64),
        np.ascontiguousarray(e_o if e_o is not None else np.zeros(0), dtype=np.float64),
        with_ori, float(sigma_pos), float(sigma_ori), float(threshold), float(penalty),
        float(factor), int(max_iter), float(tol),
    )  # fmt: skip
    return np.asarray(ratio, dtype=np.float64), float(gamma), float(s)


def _support_range(sel: FloatArray, sigma_q: float, options: FloatArray) -> tuple[float, float]:
    """First and last q of the groups a track traversed (its support), from two q or more.

    ``options`` holds (gap over σ_q, gap over the median spacing, least
    group size, least group fraction).
    """
    d = np.sort(sel)
    n = d.shape[0]
    gaps = np.empty(n - 1)
    for i in range(n - 1):
        gaps[i] = d[i + 1] - d[i]
    srt = np.sort(gaps)
    mid = srt.shape[0] // 2
    med = srt[mid] if srt.shape[0] % 2 else 0.5 * (srt[mid - 1] + srt[mid])
    tau = max(options[0] * sigma_q, options[1] * med)
    least = max(options[2], options[3] * n)
    starts = np.empty(n, dtype=np.int64)
    ends = np.empty(n, dtype=np.int64)
    groups = 0
    start = 0
    for i in range(n):
        if i == n - 1 or gaps[i] > tau:  # a group ends at i
            starts[groups], ends[groups] = start, i
            groups += 1
            start = i + 1
    biggest = 0
    first, last = -1, -1
    for g in range(groups):
        size = ends[g] - starts[g] + 1
        biggest = max(biggest, size)
        if size >= least:
            if first < 0:
                first = starts[g]
            last = ends[g]
    if first < 0:  # none is big enough: from the first biggest to the last
        for g in range(groups):
            if ends[g] - starts[g] + 1 == biggest:
                if first < 0:
                    first = starts[g]
                last = ends[g]
    return d[first], d[last]


_support_range_jit = njit_cached(_support_range)


def support_range(sel: FloatArray, sigma_q: float, options: FloatArray) -> tuple[float, float]:
    """Compiled core of :func:`~dofscout.perception.support.traversed_support` (at least 2 q).

    Args:
        sel: shape (m,), the inliers' q (relative to their circular mean for an angle).
        sigma_q: noise of one q.
        options: (gap over σ_q, gap over the median spacing, least group
            size, least group fraction).

    Returns:
        The lowest and highest q of the groups that make up the track.
    """
    lo, hi = _support_range_jit(
        np.ascontiguousarray(sel, dtype=np.float64), float(sigma_q), options
    )
    return float(lo), float(hi)


def _block_sum(a: FloatArray, lo: int, n: int) -> float:
    """NumPy's sum of ``a[lo:lo + n]``, n ≤ 128.

    Under eight values a plain sum, else eight running sums combined
    pairwise, then the rest.
    """
    if n < 8:
        res = 0.0
        for i in range(n):
            res += a[lo + i]
        return res
    r = np.empty(8)
    for j in range(8):
        r[j] = a[lo + j]
    i = 8
    while i < n - (n % 8):
        for j in range(8):
            r[j] += a[lo + i + j]
        i += 8
    res = ((r[0] + r[1]) + (r[2] + r[3])) + ((r[4] + r[5]) + (r[6] + r[7]))
    while i < n:
        res += a[lo + i]
        i += 1
    return float(res)


_block_sum_jit = njit_cached(_block_sum)


def _pairwise_sum(a: FloatArray, lo: int, n: int) -> float:
    """``numpy.sum`` of ``a[lo:lo + n]``, bit for bit: NumPy's pairwise summation.

    Blocks of up to 128 summed as :func:`_block_sum`; a longer stretch is two
    halves (the first a multiple of eight) summed so and added. The halving
    runs on an explicit stack (a recursive kernel crashed when loaded from
    numba's cache).
    """
    los = np.empty(64, dtype=np.int64)
    ns = np.empty(64, dtype=np.int64)
    stage = np.zeros(64, dtype=np.int64)
    vals = np.empty(64)
    top, nv = 0, 0
    los[0], ns[0] = lo, n
    while top >= 0:
        start, size = los[top], ns[top]
        if size <= 128:
            vals[nv] = _block_sum_jit(a, start, size)
            nv += 1
            top -= 1
            continue
        half = size // 2
        half -= half % 8
        if stage[top] < 2:  # push the first half, then the second
            first = stage[top] == 0
            stage[top] += 1
            top += 1
            los[top] = start if first else start + half
            ns[top] = half if first else size - half
            stage[top] = 0
        else:  # both halves summed: add them
            vals[nv - 2] += vals[nv - 1]
            nv -= 1
            top -= 1
    return float(vals[0])


_pairwise_sum_jit = njit_cached(_pairwise_sum)


def _traversed(  # noqa: PLR0913, PLR0917 - a numba kernel takes plain positional arguments
    q: FloatArray,
    inlier: NDArray[np.bool_],
    sigma_q: float,
    periodic: bool,
    smooth: NDArray[np.bool_],
    use_smooth: bool,
    options: FloatArray,
    margin: float,
) -> tuple[bool, float, float]:
    """The traversed support's (found, centre, half-width) in one pass (``traversed_support``)."""
    n = q.shape[0]
    sel = np.empty(n)
    m = 0
    for i in range(n):
        if inlier[i] and math.isfinite(q[i]):
            sel[m] = q[i]
            m += 1
    if m < 2 or not math.isfinite(sigma_q):
        return False, 0.0, 0.0
    sel = sel[:m]
    ref = 0.0
    if periodic:
        # numpy.mean's values (its pairwise sum), so that the support is the same to the bit
        s_mean = _pairwise_sum_jit(np.sin(sel), 0, m) / m
        ref = math.atan2(s_mean, _pairwise_sum_jit(np.cos(sel), 0, m) / m)
        sel = np.pi - np.mod(np.pi - (sel - ref), 2.0 * np.pi)
    first, last = _support_range_jit(sel, sigma_q, options)
    if use_smooth:
        for i in range(n):
            if smooth[i] and math.isfinite(q[i]):
                c = q[i]
                if periodic:
                    c = np.pi - np.mod(np.pi - (c - ref), 2.0 * np.pi)
                first, last = min(first, c), max(last, c)
    lo = first - margin * sigma_q
    hi = last + margin * sigma_q
    half = 0.5 * (hi - lo)
    if periodic and half >= np.pi:
        return False, 0.0, 0.0
    return True, ref + 0.5 * (lo + hi), half


_traversed_jit = njit_cached(_traversed)


def traversed(  # noqa: PLR0913 - the support's inputs
    q: FloatArray,
    inlier: NDArray[np.bool_],
    sigma_q: float,
    *,
    periodic: bool,
    smooth: NDArray[np.bool_] | None,
    options: FloatArray,
    margin: float,
) -> tuple[float, float] | None:
    """Compiled :func:`~dofscout.perception.support.traversed_support`.

    Returns:
        (centre, half-width), or ``None``.
    """
    found, mid, half = _traversed_jit(
        np.ascontiguousarray(q, dtype=np.float64), np.ascontiguousarray(inlier, dtype=np.bool_),
        float(sigma_q), bool(periodic),
        inlier if smooth is None else np.ascontiguousarray(smooth, dtype=np.bool_),
        smooth is not None, options, float(margin),
    )  # fmt: skip
    return (float(mid), float(half)) if found else None


def _beyond_support(q: FloatArray, mid: float, inner: float, periodic: bool) -> NDArray[np.intp]:
    """Indices of finite q farther than ``inner`` from ``mid`` (wrapped for an angle)."""
    tol = inner + 1e-9 * (abs(inner) + 1.0)  # the outermost pose: inside
    out = np.empty(q.shape[0], dtype=np.intp)
    m = 0
    for i in range(q.shape[0]):
        off = q[i] - mid
        if periodic:
            off = np.pi - np.mod(np.pi - off, 2.0 * np.pi)
        if abs(off) > tol and math.isfinite(q[i]):
            out[m] = i
            m += 1
    return out[:m]


_beyond_support_jit = njit_cached(_beyond_support)


def beyond_support(q: FloatArray, mid: float, inner: float, *, periodic: bool) -> NDArray[np.intp]:
    """Indices of the poses whose q lies beyond ``inner`` of a support centre ``mid`` (compiled)."""
    out: NDArray[np.intp] = _beyond_support_jit(
        np.ascontiguousarray(q, dtype=np.float64), float(mid), float(inner), bool(periodic)
    )
    return out


def _passing(  # noqa: PLR0913, PLR0917 - a numba kernel takes plain positional arguments
    idx: NDArray[np.intp],
    q: FloatArray,
    periodic: bool,
    e_p: FloatArray,
    e_o: FloatArray,
    with_ori: bool,
    sp: float,
    so: float,
    limit: float,
) -> NDArray[np.bool_]:
    n = q.shape[0]
    out = np.zeros(idx.shape[0], dtype=np.bool_)
    if n < 3:
        return out
    for j in range(idx.shape[0]):
        i = idx[j]
        a = min(max(i - 1, 0), n - 3)  # the three consecutive poses around it
        d1 = q[a + 1] - q[a]
        d2 = q[a + 2] - q[a + 1]
        if periodic:
            d1 = np.pi - np.mod(np.pi - d1, 2.0 * np.pi)
            d2 = np.pi - np.mod(np.pi - d2, 2.0 * np.pi)
        m2 = (e_p[i] / sp) ** 2
        if with_ori:
            m2 = m2 + (e_o[i] / so) ** 2
        out[j] = d1 * d2 >= 0.0 and m2 < limit
    return out


_passing_jit = njit_cached(_passing)


def passing_poses(  # noqa: PLR0913 - the poses' coordinates, errors and the test's scales
    idx: NDArray[np.intp],
    q: FloatArray,
    e_p: FloatArray,
    e_o: FloatArray | None,
    *,
    periodic: bool,
    sigma_pos: float,
    sigma_ori: float,
    limit: float,
) -> NDArray[np.bool_]:
    """Which poses ``idx`` lie on a model's curve, q between their neighbours' in time (compiled).

    On the curve: m² = (e_p/σp)² (+ (e_o/σo)²) under ``limit``. Between: q
    of the pose's three consecutive poses (the ends: the first or last
    three) steps the same way twice (wrapped for an angle); with fewer than
    three poses, none.

    Args:
        idx: shape (k,), pose indices.
        q: shape (n,), the poses' joint coordinate [m or rad].
        e_p: shape (n,), position errors [m].
        e_o: shape (n,), orientation errors [rad], or ``None``.
        periodic: q is an angle.
        sigma_pos: position noise [m].
        sigma_ori: orientation noise [rad].
        limit: the largest m² on the curve (exclusive).

    Returns:
        shape (k,).
    """
    f = np.ascontiguousarray
    out: NDArray[np.bool_] = _passing_jit(
        f(idx, dtype=np.intp), f(q, dtype=np.float64), bool(periodic), f(e_p, dtype=np.float64),
        f(e_o if e_o is not None else np.zeros(0), dtype=np.float64), e_o is not None,
        float(sigma_pos), float(sigma_ori), float(limit),
    )  # fmt: skip
    return out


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
    a = math.pi - x
    if 0.0 <= a < 2.0 * math.pi:  # a % 2π is a itself: the same value without fmod
        return math.pi - a
    return math.pi - (a % (2.0 * math.pi))


wrap_jit = njit_cached(_wrap)


def _wrap_once(x: float) -> float:
    """An angle within 3π of (−π, π] wrapped into it by one turn (:func:`_wrap`'s, without fmod)."""
    if x > math.pi:
        return x - 2.0 * math.pi
    if x <= -math.pi:
        return x + 2.0 * math.pi
    return x


_wrap_once_jit = njit_cached(_wrap_once)


def _half_angle(q: float, cq: float, sq: float) -> tuple[float, float]:
    """sin(q/2), cos(q/2) from q in (−π, π] and its cosine and sine, by the half-angle formulas.

    cos(q/2) ≥ 0 there; sin(q/2) = sin q / (2·cos(q/2)) where that is well
    conditioned (|q| < 2π/3), else ±√((1 − cos q)/2).
    """
    ch = math.sqrt(max(0.5 * (1.0 + cq), 0.0))
    if ch > 0.5:
        return 0.5 * sq / ch, ch
    sh = math.sqrt(max(0.5 * (1.0 - cq), 0.0))
    return (-sh if q < 0.0 else sh), ch


_half_angle_jit = njit_cached(_half_angle)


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
        a0, a1, a2 = axis[k, 0], axis[k, 1], axis[k, 2]
        u_0, u_1, u_2 = u0[k, 0], u0[k, 1], u0[k, 2]
        # v = axis × u0
        v_0 = a1 * u_2 - a2 * u_1
        v_1 = a2 * u_0 - a0 * u_2
        v_2 = a0 * u_1 - a1 * u_0
        rad = radius[k]
        frac = 0.0
        bx = by = bz = bw = 0.0
        if with_ori:
            w_p = (rad / sp) ** 2
            w_o = 1.0 / so**2
            frac = w_o / (w_p + w_o)
            bx, by, bz, bw = -r0[k, 0], -r0[k, 1], -r0[k, 2], r0[k, 3]  # conj(r0)
        for i in range(n):
            rx = p[i, 0] - center[k, 0]
            ry = p[i, 1] - center[k, 1]
            rz = p[i, 2] - center[k, 2]
            q = math.atan2(rx * v_0 + ry * v_1 + rz * v_2, rx * u_0 + ry * u_1 + rz * u_2)
            mx = my = mz = mw = 0.0
            if with_ori:
                # rr = quat[i] · conj(r0), Hamilton product, scalar last
                ax, ay, az, aw = quat[i, 0], quat[i, 1], quat[i, 2], quat[i, 3]
                mx = aw * bx + ax * bw + ay * bz - az * by
                my = aw * by - ax * bz + ay * bw + az * bx
                mz = aw * bz + ax * by - ay * bx + az * bw
                mw = aw * bw - ax * bx - ay * by - az * bz
                psi = 2.0 * math.atan2(mx * a0 + my * a1 + mz * a2, mw)
                q = _wrap_once_jit(q + frac * _wrap_once_jit(psi - q))
            cq, sq = math.cos(q), math.sin(q)
            dx = rx - rad * (cq * u_0 + sq * v_0)
            dy = ry - rad * (cq * u_1 + sq * v_1)
            dz = rz - rad * (cq * u_2 + sq * v_2)
            e_p[k, i] = math.sqrt(dx * dx + dy * dy + dz * dz)
            q_out[k, i] = q
            if with_ori:
                # x = rr · conj(twist(q)), twist = (axis·sin(q/2), cos(q/2))
                sh, ch = _half_angle_jit(q, cq, sq)
                cx, cy, cz, cw = -a0 * sh, -a1 * sh, -a2 * sh, ch
                xx = mw * cx + mx * cw + my * cz - mz * cy
                xy = mw * cy - mx * cz + my * cw + mz * cx
                xz = mw * cz + mx * cy - my * cx + mz * cw
                xw = mw * cw - mx * cx - my * cy - mz * cz
                e_o[k, i] = 2.0 * math.atan2(math.sqrt(xx * xx + xy * xy + xz * xz), abs(xw))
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


def _rev_clamped(  # noqa: PLR0913, PLR0917, PLR0914 - a numba kernel takes plain positional arguments
    center: FloatArray,
    axis: FloatArray,
    u0: FloatArray,
    radius: float,
    r0: FloatArray,
    p: FloatArray,
    quat: FloatArray,
    q: FloatArray,
    mid: float,
    half: float,
    with_ori: bool,
) -> tuple[FloatArray, FloatArray]:
    n = p.shape[0]
    e_p = np.empty(n)
    e_o = np.empty(n if with_ori else 0)
    a0, a1, a2 = axis[0], axis[1], axis[2]
    v = cross3_jit(axis, u0)
    bx, by, bz, bw = -r0[0], -r0[1], -r0[2], r0[3]  # conj(r0)
    for i in range(n):
        qc = mid + min(max(wrap_jit(q[i] - mid), -half), half)
        cq, sq = math.cos(qc), math.sin(qc)
        dx = p[i, 0] - (center[0] + radius * (cq * u0[0] + sq * v[0]))
        dy = p[i, 1] - (center[1] + radius * (cq * u0[1] + sq * v[1]))
        dz = p[i, 2] - (center[2] + radius * (cq * u0[2] + sq * v[2]))
        e_p[i] = math.sqrt(dx * dx + dy * dy + dz * dz)
        if with_ori:
            # rel = quat[i] · conj(r0), then rel · conj(twist(qc))
            ax, ay, az, aw = quat[i, 0], quat[i, 1], quat[i, 2], quat[i, 3]
            mx = aw * bx + ax * bw + ay * bz - az * by
            my = aw * by - ax * bz + ay * bw + az * bx
            mz = aw * bz + ax * by - ay * bx + az * bw
            mw = aw * bw - ax * bx - ay * by - az * bz
            sh, ch = math.sin(0.5 * qc), math.cos(0.5 * qc)
            cx, cy, cz, cw = -(a0 * sh), -(a1 * sh), -(a2 * sh), ch
            xx = mw * cx + mx * cw + my * cz - mz * cy
            xy = mw * cy - mx * cz + my * cw + mz * cx
            xz = mw * cz + mx * cy - my * cx + mz * cw
            xw = mw * cw - mx * cx - my * cy - mz * cz
            e_o[i] = 2.0 * math.atan2(math.sqrt(xx * xx + xy * xy + xz * xz), abs(xw))
    return e_p, e_o


_rev_clamped_jit = njit_cached(_rev_clamped)


def revolute_clamped_errors(  # noqa: PLR0913, PLR0917 - the model's fields, the data and the support
    center: FloatArray,
    axis: FloatArray,
    u0: FloatArray,
    radius: float,
    r0: FloatArray | None,
    p: FloatArray,
    quat: FloatArray | None,
    q: FloatArray,
    support: tuple[float, float],
) -> tuple[FloatArray, FloatArray | None]:
    """Errors of one revolute model at each pose's angle q clamped to ``support`` (compiled).

    The model pose at angle q is position c + radius·(cos q·u0 + sin q·v0),
    v0 = axis × u0, and orientation Rot(axis, q)·r0; q is clamped to
    (centre − half, centre + half) of ``support`` after wrapping it about
    the centre.

    Returns:
        ``(e_p, e_o)`` shape (n,) each [m], [rad]; ``e_o`` is ``None``
        without orientations on either side.
    """
    with_ori = r0 is not None and quat is not None
    f = np.ascontiguousarray
    e_p, e_o = _rev_clamped_jit(
        f(center, dtype=np.float64),
        f(axis, dtype=np.float64),
        f(u0, dtype=np.float64),
        float(radius),
        f(r0 if with_ori else np.array([0.0, 0.0, 0.0, 1.0]), dtype=np.float64),
        f(p, dtype=np.float64),
        f(quat if with_ori else np.zeros((0, 4)), dtype=np.float64),
        f(q, dtype=np.float64),
        float(support[0]),
        float(support[1]),
        with_ori,
    )
    return e_p, e_o if with_ori else None


def _rotvec_rel(quat: FloatArray, r0: FloatArray) -> FloatArray:
    n = quat.shape[0]
    each = r0.shape[0] == n
    out = np.empty((n, 3))
    for i in range(n):
        j = i if each else 0
        bx, by, bz, bw = -r0[j, 0], -r0[j, 1], -r0[j, 2], r0[j, 3]  # conj(r0)
        ax, ay, az, aw = quat[i, 0], quat[i, 1], quat[i, 2], quat[i, 3]
        x = aw * bx + ax * bw + ay * bz - az * by
        y = aw * by - ax * bz + ay * bw + az * bx
        z = aw * bz + ax * by - ay * bx + az * bw
        w = aw * bw - ax * bx - ay * by - az * bz
        if w < 0.0:
            x, y, z, w = -x, -y, -z, -w
        sv = math.sqrt(x * x + y * y + z * z)
        scale = 2.0 * math.atan2(sv, w) / max(sv, 1e-300) if sv > 1e-12 else 2.0
        out[i, 0] = x * scale
        out[i, 1] = y * scale
        out[i, 2] = z * scale
    return out


_rotvec_rel_jit = njit_cached(_rotvec_rel)


def rotvec_relative(quat: FloatArray, r0: FloatArray) -> FloatArray:
    """Rotation vectors of quat · r0⁻¹, shape (n, 3) [rad] (compiled).

    ``rotations.rotvec_from_quat(quat_multiply(quat, quat_conjugate(r0)))``
    in one pass: ``quat`` shape (n, 4), ``r0`` shape (4,) or (n, 4), unit,
    scalar last.
    """
    f = np.ascontiguousarray
    r = f(np.reshape(r0, (-1, 4)), dtype=np.float64)
    out = _rotvec_rel_jit(f(quat, dtype=np.float64), r)
    return np.asarray(out, dtype=np.float64)


def _line_errors(
    origin: FloatArray, direction: FloatArray, p: FloatArray
) -> tuple[FloatArray, FloatArray]:
    h_count, n = origin.shape[0], p.shape[0]
    e_p = np.empty((h_count, n))
    q = np.empty((h_count, n))
    for k in range(h_count):
        d0, d1, d2 = direction[k, 0], direction[k, 1], direction[k, 2]
        for i in range(n):
            rx = p[i, 0] - origin[k, 0]
            ry = p[i, 1] - origin[k, 1]
            rz = p[i, 2] - origin[k, 2]
            qi = rx * d0 + ry * d1 + rz * d2
            ex, ey, ez = rx - qi * d0, ry - qi * d1, rz - qi * d2
            e_p[k, i] = math.sqrt(ex * ex + ey * ey + ez * ez)
            q[k, i] = qi
    return e_p, q


_line_errors_jit = njit_cached(_line_errors)


def line_errors(
    origin: FloatArray, direction: FloatArray, p: FloatArray
) -> tuple[FloatArray, FloatArray]:
    """Distance of positions from lines and their coordinate along them (compiled).

    Args:
        origin: shape (H, 3), a point of each line (q = 0) [m].
        direction: shape (H, 3), unit.
        p: shape (n, 3), [m].

    Returns:
        ``(e_p, q)``, shape (H, n) each [m].
    """
    f = np.ascontiguousarray
    e_p, q = _line_errors_jit(
        f(origin, dtype=np.float64), f(direction, dtype=np.float64), f(p, dtype=np.float64)
    )
    return np.asarray(e_p, dtype=np.float64), np.asarray(q, dtype=np.float64)


def _line_clamped(  # noqa: PLR0913, PLR0917 - a numba kernel takes plain positional arguments
    origin: FloatArray, direction: FloatArray, p: FloatArray, q: FloatArray, lo: float, hi: float
) -> FloatArray:
    n = p.shape[0]
    out = np.empty(n)
    for i in range(n):
        # np.minimum(np.maximum(q, lo), hi), NaN as NumPy's
        v = q[i]
        v = v if (v >= lo or math.isnan(v)) else lo
        v = v if (v <= hi or math.isnan(v)) else hi
        dx = p[i, 0] - (origin[0] + v * direction[0])
        dy = p[i, 1] - (origin[1] + v * direction[1])
        dz = p[i, 2] - (origin[2] + v * direction[2])
        out[i] = math.sqrt(dx * dx + dy * dy + dz * dz)
    return out


_line_clamped_jit = njit_cached(_line_clamped)


def line_clamped_errors(
    origin: FloatArray, direction: FloatArray, p: FloatArray, q: FloatArray, *, lo: float, hi: float
) -> FloatArray:
    """Distance of positions from a line's points at q clamped to [lo, hi] (compiled).

    Args:
        origin: shape (3,), the line's point at q = 0 [m].
        direction: shape (3,), unit.
        p: shape (n, 3), [m].
        q: shape (n,), each position's coordinate along the line [m].
        lo: the lowest q.
        hi: the highest q.

    Returns:
        shape (n,) [m]: |p − (origin + clip(q, lo, hi)·direction)|, the same
        numbers as NumPy's.
    """
    f = np.ascontiguousarray
    out: FloatArray = _line_clamped_jit(
        f(origin, dtype=np.float64), f(direction, dtype=np.float64), f(p, dtype=np.float64),
        f(q, dtype=np.float64), float(lo), float(hi),
    )  # fmt: skip
    return out


def _along_kalman(  # noqa: PLR0912, PLR0913, PLR0914, PLR0915, PLR0917 - one compiled filter
    a: FloatArray,
    tau: FloatArray,
    ramp: FloatArray,
    sigma: float,
    rho: float,
    s_grid: FloatArray,
    drift2: float,
    n_fixed: int,
    smooth: bool,
) -> FloatArray:
    n = a.shape[0]
    m = 1 + n_fixed
    tmax = max(tau[n - 1], 1.0)
    s2 = sigma * sigma
    h = 1e-9 * s2  # the dense covariance's round-off guard, as measurement noise
    out = np.empty(s_grid.shape[0])
    ph = np.zeros(4)
    # the states that move: the speed (1) only in a smooth motion; without,
    # its row and column stay zero and are skipped (the same sums)
    act = np.array([0, 1, 2, 3]) if smooth else np.array([0, 2, 3])
    na = act.shape[0]
    for g in range(s_grid.shape[0]):
        w2 = s_grid[g] * s_grid[g]
        # state (q, v, e, d): the motion's random part and its speed's (both 0
        # at the first sample), the AR(1) noise and the drift's coefficient;
        # one mean column per response
        x = np.zeros((4, m))
        pm = np.zeros((4, 4))
        pm[2, 2] = s2
        pm[3, 3] = drift2
        z = np.empty((n, m))
        logdet = 0.0
        for i in range(n):
            if i > 0:
                dtau = tau[i] - tau[i - 1]
                phi = min(rho if dtau == 1.0 else rho**dtau, 1.0) if rho > 0.0 else 0.0
                # predict: x ← F x, P ← F P Fᵀ + Q with F = I but for
                # F[0, 1] = Δτ (the speed moves q, smooth motion only) and
                # F[2, 2] = φ (the noise's correlation)
                lag = dtau if smooth else 0.0
                for c in range(m):
                    x[0, c] += lag * x[1, c]
                    x[2, c] *= phi
                for kk in range(na):
                    k = act[kk]
                    pm[0, k] += lag * pm[1, k]
                    pm[2, k] *= phi
                for kk in range(na):
                    k = act[kk]
                    pm[k, 0] += lag * pm[k, 1]
                    pm[k, 2] *= phi
                if smooth:  # integrated random walk: a smooth motion
                    pm[0, 0] += w2 * dtau**3 / 3.0
                    pm[0, 1] += w2 * dtau**2 / 2.0
                    pm[1, 0] += w2 * dtau**2 / 2.0
                    pm[1, 1] += w2 * dtau
                else:  # random walk
                    pm[0, 0] += w2 * dtau
                pm[2, 2] += s2 * (1.0 - phi * phi)
            r = ramp[i]
            for jj in range(na):
                j = act[jj]
                ph[j] = pm[j, 0] + pm[j, 2] + r * pm[j, 3]
            f = ph[0] + ph[2] + r * ph[3] + h
            sf = math.sqrt(f)
            logdet += math.log(f)
            for c in range(m):
                if c == 0:
                    y = a[i]
                elif c == 1:
                    y = 1.0
                else:
                    y = tau[i] / tmax
                v = y - (x[0, c] + x[2, c] + r * x[3, c])
                z[i, c] = v / sf
                for jj in range(na):
                    j = act[jj]
                    x[j, c] += ph[j] * v / f
            for jj in range(na):
                j = act[jj]
                for kk in range(na):
                    k = act[kk]
                    pm[j, k] -= ph[j] * ph[k] / f
        # generalised least squares for the start (and speed), profiled out:
        # the residual sum of squares of z_a on the whitened fixed columns
        g11 = g12 = g22 = b1 = b2 = yy = 0.0
        for i in range(n):
            yy += z[i, 0] * z[i, 0]
            g11 += z[i, 1] * z[i, 1]
            b1 += z[i, 1] * z[i, 0]
            if m > 2:
                g12 += z[i, 1] * z[i, 2]
                g22 += z[i, 2] * z[i, 2]
                b2 += z[i, 2] * z[i, 0]
        if m > 2:
            det = g11 * g22 - g12 * g12
            rss = yy - (g22 * b1 * b1 - 2.0 * g12 * b1 * b2 + g11 * b2 * b2) / det
        else:
            rss = yy - b1 * b1 / g11
        out[g] = -0.5 * (n * math.log(2.0 * math.pi) + logdet + rss)
    return out


_along_kalman_jit = njit_cached(_along_kalman)


def _along_walk_wide(  # noqa: PLR0912, PLR0913, PLR0914, PLR0915, PLR0917 - one compiled filter
    a: FloatArray,
    tau: FloatArray,
    ramp: FloatArray,
    sigmas: FloatArray,
    rhos: FloatArray,
    s_grids: FloatArray,
    drift2: float,
    n_fixed: int,
) -> FloatArray:
    """:func:`_along_kalman` for a random walk (not smooth) at several noises (compiled).

    The filter runs over (q, e) only; the drift's coefficient, a constant
    with prior variance drift2, is a column whitened with the others and
    integrated out afterwards (Sherman–Morrison: C = C₀ + drift2·r·rᵀ), and
    the start (and speed) profiled out under the same metric: the same
    likelihood as the four-state filter. Every (noise, step scale) filter
    runs side by side, the innermost loops over them (vectorised): ten
    noises of six step scales over 130 poses took 211 µs one noise at a
    time and take 90 µs so (a third of the four-state filter's work per
    step besides).
    """
    n = a.shape[0]
    nc, ns = s_grids.shape
    nw = nc * ns
    use_d = drift2 > 0.0
    m = 1 + n_fixed + (1 if use_d else 0)  # columns: a, 1, (τ/τ_max), (ramp)
    tmax = max(tau[n - 1], 1.0)
    cols = np.empty((n, m))
    for i in range(n):
        cols[i, 0] = a[i]
        cols[i, 1] = 1.0
        if n_fixed > 1:
            cols[i, 2] = tau[i] / tmax
        if use_d:
            cols[i, m - 1] = ramp[i]
    # per filter: its noise's variance, guard, step variance and correlations
    s2 = np.empty(nw)
    h = np.empty(nw)
    w2 = np.empty(nw)
    phis = np.empty((n, nw))
    keeps = np.empty((n, nw))
    for c in range(nc):
        sc2 = sigmas[c] * sigmas[c]
        rho = rhos[c]
        for k in range(ns):
            j = c * ns + k
            s2[j] = sc2
            h[j] = 1e-9 * sc2
            w2[j] = s_grids[c, k] * s_grids[c, k]
        for i in range(1, n):
            dtau = tau[i] - tau[i - 1]
            phi = min(rho if dtau == 1.0 else rho**dtau, 1.0) if rho > 0.0 else 0.0
            keep = sc2 * (1.0 - phi * phi)
            for k in range(ns):
                phis[i, c * ns + k] = phi
                keeps[i, c * ns + k] = keep
    p00 = np.zeros(nw)
    p01 = np.zeros(nw)
    p11 = s2.copy()
    ph0 = np.empty(nw)
    ph1 = np.empty(nw)
    k0 = np.empty(nw)
    k1 = np.empty(nw)
    inv = np.empty(nw)
    prod = np.ones(nw)  # the innovation variances multiplied in runs of eight, then logged
    logdet = np.zeros(nw)
    x0 = np.zeros((m, nw))
    x1 = np.zeros((m, nw))
    vc = np.empty((m, nw))
    g = np.zeros((m, m, nw))
    for i in range(n):
        if i > 0:
            dtau = tau[i] - tau[i - 1]
            for j in range(nw):
                phi = phis[i, j]
                p01[j] *= phi
                p11[j] = p11[j] * phi * phi + keeps[i, j]
                p00[j] += w2[j] * dtau
            for c in range(m):
                for j in range(nw):
                    x1[c, j] *= phis[i, j]
        for j in range(nw):
            ph0[j] = p00[j] + p01[j]
            ph1[j] = p01[j] + p11[j]
            f = ph0[j] + ph1[j] + h[j]
            prod[j] *= f
            inv[j] = 1.0 / f
            k0[j] = ph0[j] / f
            k1[j] = ph1[j] / f
        if i % 8 == 7:
            for j in range(nw):
                logdet[j] += math.log(prod[j])
                prod[j] = 1.0
        for c in range(m):
            y = cols[i, c]
            for j in range(nw):
                v = y - (x0[c, j] + x1[c, j])
                vc[c, j] = v
                x0[c, j] += k0[j] * v
                x1[c, j] += k1[j] * v
        for c in range(m):
            for d in range(c, m):
                for j in range(nw):
                    g[c, d, j] += vc[c, j] * inv[j] * vc[d, j]
        for j in range(nw):
            p00[j] -= ph0[j] * k0[j]
            p01[j] -= ph0[j] * k1[j]
            p11[j] -= ph1[j] * k1[j]
    out = np.empty((nc, ns))
    gk = np.empty((m, m))
    for j in range(nw):
        ld = logdet[j] + math.log(prod[j])
        for c in range(m):
            for d in range(c, m):
                gk[c, d] = g[c, d, j]
                gk[d, c] = g[c, d, j]
        if use_d:  # the drift integrated out: metric I − κ·z_r·z_rᵀ
            r = m - 1
            kappa = drift2 / (1.0 + drift2 * gk[r, r])
            ld += math.log(1.0 + drift2 * gk[r, r])
            for c in range(r):
                for d in range(r):
                    gk[c, d] -= kappa * gk[c, r] * gk[r, d]
        # the start (and speed) profiled out: the residual sum of squares of
        # the coordinate's column on the fixed columns under that metric
        yy, g11, b1 = gk[0, 0], gk[1, 1], gk[0, 1]
        if n_fixed > 1:
            g12, g22, b2 = gk[1, 2], gk[2, 2], gk[0, 2]
            det = g11 * g22 - g12 * g12
            rss = yy - (g22 * b1 * b1 - 2.0 * g12 * b1 * b2 + g11 * b2 * b2) / det
        else:
            rss = yy - b1 * b1 / g11
        out[j // ns, j % ns] = -0.5 * (n * math.log(2.0 * math.pi) + ld + rss)
    return out


_along_walk_wide_jit = njit_cached(_along_walk_wide)


def _along_kalman_batch(  # noqa: PLR0913, PLR0917 - a numba kernel takes plain positional arguments
    a: FloatArray,
    tau: FloatArray,
    ramp: FloatArray,
    sigmas: FloatArray,
    rhos: FloatArray,
    s_grids: FloatArray,
    drift2: float,
    n_fixed: int,
    smooth: bool,
) -> FloatArray:
    if not smooth:
        wide: FloatArray = _along_walk_wide_jit(
            a, tau, ramp, sigmas, rhos, s_grids, drift2, n_fixed
        )
        return wide
    out = np.empty(s_grids.shape)
    for c in range(sigmas.shape[0]):
        out[c] = _along_kalman_jit(
            a, tau, ramp, sigmas[c], rhos[c], s_grids[c], drift2, n_fixed, smooth
        )
    return out


_along_kalman_batch_jit = njit_cached(_along_kalman_batch)


def _argmax_row(v: FloatArray) -> int:
    """``numpy.argmax`` of ``v``: the first NaN, else the first maximum."""
    i = 0
    for k in range(v.shape[0]):
        if math.isnan(v[k]):
            return k
        if v[k] > v[i]:
            i = k
    return i


_argmax_row_jit = njit_cached(_argmax_row)


def _along_search(  # noqa: PLR0912, PLR0913, PLR0914, PLR0917 - one compiled search
    a: FloatArray,
    tau: FloatArray,
    ramp: FloatArray,
    sigmas: FloatArray,
    rhos: FloatArray,
    scale: FloatArray,
    geom: FloatArray,
    log_geom: FloatArray,
    drift2: float,
    n_fixed: int,
    smooth: bool,
    pattern_steps: int,
) -> tuple[FloatArray, FloatArray]:
    """The along-track likelihood at each noise's best step scale (``along_track_search``)."""
    nc, ns = sigmas.shape[0], geom.shape[0]
    grid = np.empty((nc, ns))
    for c in range(nc):
        for k in range(ns):
            grid[c, k] = geom[k] * scale[c]
    ll = _along_kalman_batch_jit(a, tau, ramp, sigmas, rhos, grid, drift2, n_fixed, smooth)
    best_ll = np.empty(nc)
    best_x = np.empty(nc)
    for c in range(nc):
        i = _argmax_row_jit(ll[c])
        best_ll[c], best_x[c] = ll[c, i], log_geom[i]
    lo, hi = log_geom[0], log_geom[ns - 1]
    step = 0.5 * (log_geom[1] - log_geom[0])
    x = np.empty((nc, 3))
    y = np.empty((nc, 3))
    trial = np.empty((nc, 2))
    s_trial = np.empty((nc, 2))
    for _ in range(pattern_steps):
        for c in range(nc):
            for k in range(2):
                v = best_x[c] + (-step if k == 0 else step)
                trial[c, k] = min(max(v, lo), hi)
                s_trial[c, k] = np.exp(trial[c, k]) * scale[c]
        tll = _along_kalman_batch_jit(a, tau, ramp, sigmas, rhos, s_trial, drift2, n_fixed, smooth)
        for c in range(nc):
            x[c, 0], x[c, 1], x[c, 2] = trial[c, 0], best_x[c], trial[c, 1]
            y[c, 0], y[c, 1], y[c, 2] = tll[c, 0], best_ll[c], tll[c, 1]
            j = _argmax_row_jit(y[c])
            best_ll[c], best_x[c] = y[c, j], x[c, j]
        step *= 0.5
    if pattern_steps > 0:
        xv = np.empty(nc)
        s_v = np.empty((nc, 1))
        for c in range(nc):
            x0, x1, x2 = x[c, 0], x[c, 1], x[c, 2]
            y0, y1, y2 = y[c, 0], y[c, 1], y[c, 2]
            d0, d2 = x1 - x0, x1 - x2
            num = d0 * d0 * (y1 - y2) - d2 * d2 * (y1 - y0)
            den = d0 * (y1 - y2) - d2 * (y1 - y0)
            toward = 0.5 * (x0 + x1) if y0 > y2 else 0.5 * (x1 + x2)
            v = toward
            if den < 0.0:
                cand = x1 - 0.5 * num / den
                if math.isfinite(cand) and x0 < cand < x2 and abs(cand - x1) > 1e-9:
                    v = cand
            xv[c] = v
            s_v[c, 0] = np.exp(v) * scale[c]
        yv = _along_kalman_batch_jit(a, tau, ramp, sigmas, rhos, s_v, drift2, n_fixed, smooth)
        for c in range(nc):
            if yv[c, 0] > best_ll[c]:
                best_ll[c], best_x[c] = yv[c, 0], xv[c]
    s_best = np.empty(nc)
    for c in range(nc):
        s_best[c] = np.exp(best_x[c]) * scale[c]
    return best_ll, s_best


_along_search_jit = njit_cached(_along_search)


def along_track_search(  # noqa: PLR0913 - the likelihood's inputs
    a: FloatArray,
    tau: FloatArray,
    ramp: FloatArray,
    *,
    sigmas: FloatArray,
    rhos: FloatArray,
    scale: FloatArray,
    geom: FloatArray,
    log_geom: FloatArray,
    drift_scale: float,
    n_fixed: int,
    smooth: bool,
    pattern_steps: int,
) -> tuple[FloatArray, FloatArray]:
    """:func:`along_track_kalman_batch` at each noise's best step scale, searched (compiled).

    The step scales tried are ``geom · scale[c]`` (``log_geom`` its log),
    then a pattern search in log s about the best of them, halving its step
    ``pattern_steps`` times from half the grid's spacing (kept inside the
    grid), then one parabolic step through the last three points (where
    they are not concave, the best point's midpoint towards its better
    neighbour), kept where it is better.

    Returns:
        ``(loglik, s)``, shape (C,) each.
    """
    ll, s = _along_search_jit(
        np.ascontiguousarray(a, dtype=np.float64),
        np.ascontiguousarray(tau, dtype=np.float64),
        np.ascontiguousarray(ramp, dtype=np.float64),
        np.ascontiguousarray(sigmas, dtype=np.float64),
        np.ascontiguousarray(rhos, dtype=np.float64),
        np.ascontiguousarray(scale, dtype=np.float64),
        np.ascontiguousarray(geom, dtype=np.float64),
        np.ascontiguousarray(log_geom, dtype=np.float64),
        float(drift_scale) ** 2,
        int(n_fixed),
        bool(smooth),
        int(pattern_steps),
    )
    return np.asarray(ll, dtype=np.float64), np.asarray(s, dtype=np.float64)


def along_track_kalman(  # noqa: PLR0913 - the likelihood's inputs
    a: FloatArray,
    tau: FloatArray,
    ramp: FloatArray,
    *,
    sigma: float,
    rho: float,
    s_grid: FloatArray,
    drift_scale: float,
    n_fixed: int,
    smooth: bool = False,
) -> FloatArray:
    """Log-likelihood of ``a`` = walk + AR(1) noise + drift·ramp at each step scale (compiled).

    The covariance is σ²·ρ^|τᵢ−τⱼ| + s²·W(τᵢ, τⱼ) + drift_scale²·ramp·rampᵀ
    (+ 1e-9·σ² on the diagonal), W the random walk's min(τᵢ, τⱼ) or, with
    ``smooth``, the integrated random walk's (a motion whose speed is the
    random walk) min²·(3·max − min)/6; the first ``n_fixed`` of
    (1, τ/τ_max) are profiled out by generalised least squares.

    Args:
        a: shape (n,), the coordinate along the joint.
        tau: shape (n,), times in median steps from the first sample, non-decreasing.
        ramp: shape (n,), the drift's shape.
        sigma: noise standard deviation [units of a].
        rho: noise lag-1 correlation per step, in [0, 1).
        s_grid: shape (S,), step scales of the walk [units of a per √step].
        drift_scale: prior standard deviation of the drift coefficient.
        n_fixed: 1 (start only) or 2 (start and speed).
        smooth: the motion is an integrated random walk, not a random walk.

    Returns:
        shape (S,), log-likelihood at each step scale [nats].
    """
    out = _along_kalman_jit(
        np.ascontiguousarray(a, dtype=np.float64),
        np.ascontiguousarray(tau, dtype=np.float64),
        np.ascontiguousarray(ramp, dtype=np.float64),
        float(sigma),
        float(rho),
        np.ascontiguousarray(s_grid, dtype=np.float64),
        float(drift_scale) ** 2,
        int(n_fixed),
        bool(smooth),
    )
    return np.asarray(out, dtype=np.float64)


def along_track_kalman_batch(  # noqa: PLR0913 - the likelihood's inputs
    a: FloatArray,
    tau: FloatArray,
    ramp: FloatArray,
    *,
    sigmas: FloatArray,
    rhos: FloatArray,
    s_grids: FloatArray,
    drift_scale: float,
    n_fixed: int,
    smooth: bool = False,
) -> FloatArray:
    """:func:`along_track_kalman` at each of several noises (σ, ρ) in one call (compiled).

    Args:
        a: shape (n,), the coordinate along the joint.
        tau: shape (n,), times in median steps from the first sample, non-decreasing.
        ramp: shape (n,), the drift's shape.
        sigmas: shape (C,), the noises' standard deviations.
        rhos: shape (C,), their lag-1 correlations.
        s_grids: shape (C, S), each noise's step scales.
        drift_scale: prior standard deviation of the drift coefficient.
        n_fixed: 1 (start only) or 2 (start and speed).
        smooth: the motion is an integrated random walk, not a random walk.

    Returns:
        shape (C, S) [nats], as :func:`along_track_kalman` gives each row.
    """
    out = _along_kalman_batch_jit(
        np.ascontiguousarray(a, dtype=np.float64),
        np.ascontiguousarray(tau, dtype=np.float64),
        np.ascontiguousarray(ramp, dtype=np.float64),
        np.ascontiguousarray(sigmas, dtype=np.float64),
        np.ascontiguousarray(rhos, dtype=np.float64),
        np.ascontiguousarray(s_grids, dtype=np.float64),
        float(drift_scale) ** 2,
        int(n_fixed),
        bool(smooth),
    )
    return np.asarray(out, dtype=np.float64)


def _ar_filter(
    expo: FloatArray, rho: float, phi_max: float, phi: FloatArray, scale: FloatArray
) -> float:
    """Each step's AR(1) coefficient into ``phi`` and innovation scale into ``scale``.

    Returns:
        The log-Jacobian of the whitening, −Σ log scale.
    """
    log_jac = 0.0
    last_f, last_scale, last_log = -1.0, 1.0, 0.0
    for i in range(expo.shape[0]):
        e = expo[i]
        f = min(rho if e == 1.0 else rho**e, phi_max)  # x**1 is x
        if f != last_f:  # evenly spaced steps: one square root and log a ρ
            last_f, last_scale = f, math.sqrt(1.0 - f * f)
            last_log = math.log(last_scale)
        phi[i] = f
        scale[i] = last_scale
        log_jac -= last_log
    return log_jac


_ar_filter_jit = njit_cached(_ar_filter)


def _whitened_columns(  # noqa: PLR0913, PLR0917 - a numba kernel takes plain positional arguments
    fixed: FloatArray,
    drift: FloatArray,
    r: FloatArray,
    phi: FloatArray,
    scale: FloatArray,
    z: FloatArray,
) -> None:
    """Columns [fixed | drift | r] whitened by the AR(1) filter, into ``z``."""
    n = z.shape[0]
    kf, k = fixed.shape[1], drift.shape[1]
    for j in range(z.shape[1]):
        src = fixed if j < kf else drift if j < kf + k else r
        col = j if j < kf else j - kf if j < kf + k else j - kf - k
        z[0, j] = src[0, col]
        for i in range(1, n):
            z[i, j] = (src[i, col] - phi[i - 1] * src[i - 1, col]) / scale[i - 1]


_whitened_columns_jit = njit_cached(_whitened_columns)


def _project_out_fixed(z: FloatArray, kf: int) -> None:
    """Orthonormalise ``z``'s first ``kf`` columns, then take their span out of the rest, in place.

    Gram–Schmidt with a second pass ("twice is enough"), column after column;
    a column that the earlier ones already span (norm under 1e-12 of its
    own) is zeroed and spans nothing.
    """
    n, width = z.shape
    for j in range(width):
        start = 0.0
        if j < kf:
            for i in range(n):
                start += z[i, j] * z[i, j]
        for _ in range(2):
            for m in range(min(j, kf)):
                dot = 0.0
                for i in range(n):
                    dot += z[i, m] * z[i, j]
                for i in range(n):
                    z[i, j] -= dot * z[i, m]
        if j < kf:
            left = 0.0
            for i in range(n):
                left += z[i, j] * z[i, j]
            inv = 1.0 / math.sqrt(left) if left > 1e-24 * start and left > 0.0 else 0.0
            for i in range(n):
                z[i, j] *= inv


_project_out_fixed_jit = njit_cached(_project_out_fixed)


def _jacobi_rotate(m: FloatArray, vec: FloatArray, p: int, q: int) -> None:
    """One Jacobi rotation zeroing m[p, q] of symmetric ``m``, accumulated into ``vec``."""
    k = m.shape[0]
    theta = (m[q, q] - m[p, p]) / (2.0 * m[p, q])
    t = 1.0 / (abs(theta) + math.sqrt(theta * theta + 1.0))
    if theta < 0.0:
        t = -t
    cs = 1.0 / math.sqrt(t * t + 1.0)
    sn = t * cs
    for i in range(k):
        mip, miq = m[i, p], m[i, q]
        m[i, p] = cs * mip - sn * miq
        m[i, q] = sn * mip + cs * miq
    for i in range(k):
        mpi, mqi = m[p, i], m[q, i]
        m[p, i] = cs * mpi - sn * mqi
        m[q, i] = sn * mpi + cs * mqi
    for i in range(k):
        vip, viq = vec[i, p], vec[i, q]
        vec[i, p] = cs * vip - sn * viq
        vec[i, q] = sn * vip + cs * viq


_jacobi_rotate_jit = njit_cached(_jacobi_rotate)


def _sym_eig(a: FloatArray, lam: FloatArray, vec: FloatArray) -> None:
    """Eigenvalues into ``lam`` and eigenvectors (columns) into ``vec`` of a small symmetric ``a``.

    Cyclic Jacobi rotations (Golub & Van Loan, Alg. 8.5.3) on a copy, until
    the off-diagonal's square is below 1e-30 of the diagonal's: for the
    few-column Gram matrices of the selection, LAPACK's call costs more than
    the rotations. Not sorted.
    """
    k = a.shape[0]
    m = a.copy()
    for i in range(k):
        for j in range(k):
            vec[i, j] = 1.0 if i == j else 0.0
    for _ in range(60):
        off = 0.0
        diag = 0.0
        for i in range(k):
            diag += m[i, i] * m[i, i]
            for j in range(i + 1, k):
                off += m[i, j] * m[i, j]
        if not off > 1e-30 * diag:
            break
        for p in range(k - 1):
            for q in range(p + 1, k):
                if m[p, q] != 0.0:
                    _jacobi_rotate_jit(m, vec, p, q)
    for i in range(k):
        lam[i] = m[i, i]


_sym_eig_jit = njit_cached(_sym_eig)


def _drift_spectrum(z: FloatArray, kf: int, k: int, lam: FloatArray, b2: FloatArray) -> float:
    """The whitened drift's spectrum and the residuals' projections on it.

    ``z`` holds [fixed | drift (k) | residual channels] whitened, the fixed
    span already taken out. Into ``lam`` the eigenvalues of DᵀD (D the
    drift columns, floored at 0), into ``b2`` the squared projections of
    Dᵀr on each eigenvector summed over the channels.

    Returns:
        Σ rᵀr over the channels.
    """
    n = z.shape[0]
    c = z.shape[1] - kf - k
    yy = 0.0
    for m in range(c):
        acc = 0.0
        for i in range(n):
            acc += z[i, kf + k + m] * z[i, kf + k + m]
        yy += acc
    if k == 0:
        return yy
    xtx = np.empty((k, k))
    xty = np.empty((k, c))
    for a in range(k):
        for b in range(a, k + c):
            acc = 0.0
            for i in range(n):
                acc += z[i, kf + a] * z[i, kf + b]
            if b < k:
                xtx[a, b] = acc
                xtx[b, a] = acc
            else:
                xty[a, b - k] = acc
    w = np.empty(k)
    vec = np.empty((k, k))
    _sym_eig_jit(xtx, w, vec)
    for j in range(k):
        lam[j] = max(w[j], 0.0)
        s = 0.0
        for m in range(c):
            proj = 0.0
            for a in range(k):
                proj += vec[a, j] * xty[a, m]
            s += proj * proj
        b2[j] = s
    return yy


_drift_spectrum_jit = njit_cached(_drift_spectrum)


def _correlated_grid(  # noqa: PLR0913, PLR0917, PLR0914 - a numba kernel takes plain positional arguments
    r: FloatArray,
    expo: FloatArray,
    drift: FloatArray,
    tau: float,
    fixed: FloatArray,
    s2_grid: FloatArray,
    rho_grid: FloatArray,
    phi_max: float,
) -> FloatArray:
    n, c = r.shape
    k = drift.shape[1]
    kf = fixed.shape[1]
    t2 = tau * tau
    ns = s2_grid.shape[0]
    log_s2 = np.empty(ns)
    for js in range(ns):
        log_s2[js] = math.log(s2_grid[js])
    out = np.empty((rho_grid.shape[0], ns))
    phi = np.empty(n - 1)
    scale = np.empty(n - 1)
    z = np.empty((n, kf + k + c))
    lam = np.zeros(k)
    b2 = np.zeros(k)
    const = c * n * math.log(2.0 * math.pi)
    for ir in range(rho_grid.shape[0]):
        log_jac = _ar_filter_jit(expo, rho_grid[ir], phi_max, phi, scale)
        _whitened_columns_jit(fixed, drift, r, phi, scale, z)
        if kf > 0:
            _project_out_fixed_jit(z, kf)
        yy = _drift_spectrum_jit(z, kf, k, lam, b2)
        for js in range(ns):
            s2 = s2_grid[js]
            # log det(s2·I + t2·D Dᵀ) = (n − k)·log s2 + log Π_j (s2 + t2·λ_j), and the
            # quadratic form by the matrix inversion lemma in D's eigenbasis
            prod = 1.0
            fit = 0.0
            for j in range(k):
                prod *= s2 + t2 * lam[j]
                fit += b2[j] / (s2 / t2 + lam[j])
            logdet = (n - k) * log_s2[js] + math.log(prod)
            quad = (yy - fit) / s2
            out[ir, js] = -0.5 * (const + c * logdet + quad) + c * log_jac
    return out


_correlated_grid_jit = njit_cached(_correlated_grid)


def correlated_grid(  # noqa: PLR0913 - the likelihood's inputs
    r: FloatArray,
    expo: FloatArray,
    *,
    drift: FloatArray | None,
    tau: float,
    fixed: FloatArray | None,
    s2_grid: FloatArray,
    rho_grid: FloatArray,
    phi_max: float,
) -> FloatArray:
    """Log-likelihood of residual channels over a (ρ, σ²) grid (compiled).

    Each column of ``r`` is B·c + F·β + e with e AR(1) (lag-1 correlation
    min(ρ^expo, phi_max) between successive rows, variance σ²), c ~ N(0, τ²)
    integrated out and β profiled out.

    Args:
        r: shape (n, c), residuals.
        expo: shape (n − 1,), each step in median steps.
        drift: shape (n, k), the drift basis B, or ``None``.
        tau: prior standard deviation of each drift coefficient (> 0 where B is given).
        fixed: shape (n, kf), the unpenalised basis F, or ``None``.
        s2_grid: shape (S,), the σ² values.
        rho_grid: shape (R,), the ρ values, in [0, 1).
        phi_max: the highest correlation between successive rows.

    Returns:
        shape (R, S) [nats].
    """
    n = r.shape[0]
    b = np.zeros((n, 0)) if drift is None or tau <= 0.0 else drift
    f = np.zeros((n, 0)) if fixed is None else fixed
    out = _correlated_grid_jit(
        np.ascontiguousarray(r, dtype=np.float64),
        np.ascontiguousarray(expo, dtype=np.float64),
        np.ascontiguousarray(b, dtype=np.float64),
        float(tau),
        np.ascontiguousarray(f, dtype=np.float64),
        np.ascontiguousarray(s2_grid, dtype=np.float64),
        np.ascontiguousarray(rho_grid, dtype=np.float64),
        float(phi_max),
    )
    return np.asarray(out, dtype=np.float64)


def _free_errors(  # noqa: PLR0913, PLR0917, PLR0914 - a numba kernel takes plain positional arguments
    p: FloatArray,
    quat: FloatArray,
    origin: FloatArray,
    direction: FloatArray,
    across: FloatArray,
    span: FloatArray,
    path: FloatArray,
    r0: FloatArray,
    turn: FloatArray,
    lo_c: float,
    hi_c: float,
) -> tuple[FloatArray, FloatArray, FloatArray]:
    n = p.shape[0]
    d = path.shape[0]
    with_ori = quat.shape[0] == n and r0.shape[0] == 4 and turn.shape[0] == d
    e_p = np.empty(n)
    e_o = np.empty(n if with_ori else 0)
    q = np.empty(n)
    lo, hi = span[0], span[1]
    width = hi - lo
    leg = np.empty(d)
    conj = np.array([-r0[0], -r0[1], -r0[2], r0[3]]) if with_ori else np.zeros(4)
    for i in range(n):
        rx, ry, rz = p[i, 0] - origin[0], p[i, 1] - origin[1], p[i, 2] - origin[2]
        qi = rx * direction[0] + ry * direction[1] + rz * direction[2]
        q[i] = qi
        qc = min(max(qi, lo_c), hi_c)
        s = 0.0
        if width > 1e-12:
            s = min(max((2.0 * qc - (lo + hi)) / width, -1.0), 1.0)
        p_prev, pk = 1.0, s
        for k in range(d):
            leg[k] = pk
            p_prev, pk = pk, ((2 * k + 3) * s * pk - (k + 1) * p_prev) / (k + 2)
        o0 = rx * across[0, 0] + ry * across[0, 1] + rz * across[0, 2]
        o1 = rx * across[1, 0] + ry * across[1, 1] + rz * across[1, 2]
        for k in range(d):
            o0 -= leg[k] * path[k, 0]
            o1 -= leg[k] * path[k, 1]
        gap = qi - qc
        e_p[i] = math.sqrt(o0 * o0 + o1 * o1 + gap * gap)
        if with_ori:
            rel = qmul_jit(quat[i], conj)
            if rel[3] < 0.0:
                rel = -rel
            sv = math.sqrt(rel[0] * rel[0] + rel[1] * rel[1] + rel[2] * rel[2])
            scale = 2.0 * math.atan2(sv, rel[3]) / sv if sv > 1e-12 else 2.0
            acc = 0.0
            for j in range(3):
                v = rel[j] * scale
                for k in range(d):
                    v -= leg[k] * turn[k, j]
                acc += v * v
            e_o[i] = math.sqrt(acc)
    return e_p, e_o, q


_free_errors_jit = njit_cached(_free_errors)


def free_errors(  # noqa: PLR0913 - the model's fields and the data
    p: FloatArray,
    quat: FloatArray | None,
    *,
    origin: FloatArray,
    direction: FloatArray,
    across: FloatArray,
    span: FloatArray,
    path: FloatArray,
    orientation: FloatArray | None,
    turn: FloatArray | None,
    clamp: tuple[float, float] = (-math.inf, math.inf),
) -> tuple[FloatArray, FloatArray | None, FloatArray]:
    """Errors of a free path (:class:`~dofscout.perception.models.FreeModel`), compiled.

    The path is evaluated at the position along the line clamped to
    ``clamp`` (held at its ends beyond its span), the distance beyond the
    clamp added to the position error.

    Returns:
        ``(e_p, e_o, q)`` shape (n,) each; ``e_o`` is ``None`` without
        orientations on either side.
    """
    with_ori = quat is not None and orientation is not None and turn is not None
    f = np.ascontiguousarray
    e_p, e_o, q = _free_errors_jit(
        f(p, dtype=np.float64),
        f(quat if with_ori else np.zeros((0, 4)), dtype=np.float64),
        f(origin, dtype=np.float64),
        f(direction, dtype=np.float64),
        f(across, dtype=np.float64),
        f(span, dtype=np.float64),
        f(path, dtype=np.float64),
        f(orientation if with_ori else np.zeros(0), dtype=np.float64),
        f(turn if with_ori else np.zeros((0, 3)), dtype=np.float64),
        float(clamp[0]),
        float(clamp[1]),
    )
    return e_p, e_o if with_ori else None, q


def _ori_errors(r0: FloatArray, quat: FloatArray) -> FloatArray:
    h_count, n = r0.shape[0], quat.shape[0]
    out = np.empty((h_count, n))
    for k in range(h_count):
        a0, a1, a2, a3 = r0[k, 0], r0[k, 1], r0[k, 2], r0[k, 3]
        for i in range(n):
            d = abs(a0 * quat[i, 0] + a1 * quat[i, 1] + a2 * quat[i, 2] + a3 * quat[i, 3])
            d = min(d, 1.0)
            out[k, i] = 2.0 * math.atan2(math.sqrt((1.0 - d) * (1.0 + d)), d)
    return out


_ori_errors_jit = njit_cached(_ori_errors)


def orientation_errors(r0: FloatArray, quat: FloatArray) -> FloatArray:
    """Angles between orientations r0 shape (H, 4) and quat shape (n, 4): (H, n) [rad] (compiled).

    ``2·atan2(√(1 − d²), d)`` with d = min(|r0·q|, 1), the quaternions' dot
    product (:func:`~dofscout.perception.models.base.orientation_error`).
    """
    f = np.ascontiguousarray
    out = _ori_errors_jit(f(r0, dtype=np.float64), f(quat, dtype=np.float64))
    return np.asarray(out, dtype=np.float64)


def _rel_angle(quat: FloatArray, r: FloatArray) -> FloatArray:
    n = quat.shape[0]
    out = np.empty(n)
    ax, ay, az, aw = -r[0], -r[1], -r[2], r[3]  # conj(r)
    for i in range(n):
        bx, by, bz, bw = quat[i, 0], quat[i, 1], quat[i, 2], quat[i, 3]
        x = aw * bx + ax * bw + ay * bz - az * by
        y = aw * by - ax * bz + ay * bw + az * bx
        z = aw * bz + ax * by - ay * bx + az * bw
        w = aw * bw - ax * bx - ay * by - az * bz
        out[i] = 2.0 * math.atan2(math.sqrt(x * x + y * y + z * z), abs(w))
    return out


_rel_angle_jit = njit_cached(_rel_angle)


def relative_angle(quat: FloatArray, r: FloatArray) -> FloatArray:
    """Rotation angles of conj(r)·quat, shape (n,) in [0, π] [rad] (compiled).

    ``rotations.quat_angle(quat_multiply(quat_conjugate(r), quat))`` in one
    pass: ``quat`` shape (n, 4), ``r`` shape (4,), unit, scalar last.
    """
    f = np.ascontiguousarray
    out = _rel_angle_jit(f(quat, dtype=np.float64), f(r, dtype=np.float64))
    return np.asarray(out, dtype=np.float64)


def _point_errors(position: FloatArray, p: FloatArray) -> FloatArray:
    h_count, n = position.shape[0], p.shape[0]
    out = np.empty((h_count, n))
    for k in range(h_count):
        c0, c1, c2 = position[k, 0], position[k, 1], position[k, 2]
        for i in range(n):
            x, y, z = p[i, 0] - c0, p[i, 1] - c1, p[i, 2] - c2
            out[k, i] = math.sqrt(x * x + y * y + z * z)
    return out


_point_errors_jit = njit_cached(_point_errors)


def point_errors(position: FloatArray, p: FloatArray) -> FloatArray:
    """Distances of positions p shape (n, 3) from points shape (H, 3): (H, n) [m] (compiled)."""
    f = np.ascontiguousarray
    out = _point_errors_jit(f(position, dtype=np.float64), f(p, dtype=np.float64))
    return np.asarray(out, dtype=np.float64)


def _legendre(s: FloatArray, degree: int) -> FloatArray:
    n = s.shape[0]
    out = np.empty((n, degree))
    for i in range(n):
        si = s[i]
        p_prev, p = 1.0, si
        for k in range(1, degree + 1):
            out[i, k - 1] = p
            p_prev, p = p, ((2 * k + 1) * si * p - k * p_prev) / (k + 1)
    return out


_legendre_jit = njit_cached(_legendre)


def legendre_basis(s: FloatArray, degree: int) -> FloatArray:
    """Legendre polynomials P1..P_degree at s in [−1, 1], shape (n, degree) (compiled).

    The three-term recurrence of :func:`~dofscout.perception.selection.legendre`
    pose by pose.
    """
    out = _legendre_jit(np.ascontiguousarray(s, dtype=np.float64).reshape(-1), int(degree))
    return np.asarray(out, dtype=np.float64)


def _perp_basis(d: FloatArray) -> FloatArray:
    j = 0
    if abs(d[1]) < abs(d[j]):
        j = 1
    if abs(d[2]) < abs(d[j]):
        j = 2
    h = np.zeros(3)
    h[j] = 1.0
    e1 = np.array([d[1] * h[2] - d[2] * h[1], d[2] * h[0] - d[0] * h[2], d[0] * h[1] - d[1] * h[0]])
    e1 = e1 / math.sqrt(e1[0] * e1[0] + e1[1] * e1[1] + e1[2] * e1[2])
    out = np.empty((2, 3))
    out[0] = e1
    out[1, 0] = d[1] * e1[2] - d[2] * e1[1]
    out[1, 1] = d[2] * e1[0] - d[0] * e1[2]
    out[1, 2] = d[0] * e1[1] - d[1] * e1[0]
    return out


_perp_basis_jit = njit_cached(_perp_basis)


def perp_pair(d: FloatArray) -> FloatArray:
    """Two unit vectors ⊥ unit ``d`` shape (3,) and each other, shape (2, 3) (compiled).

    The helper axis is the one of ``d``'s smallest component (the first of
    ties), as :func:`~dofscout.perception.models.base.perp_basis`.
    """
    out = _perp_basis_jit(np.ascontiguousarray(d, dtype=np.float64))
    return np.asarray(out, dtype=np.float64)


def _quat_mean(q: FloatArray, w: FloatArray) -> FloatArray:
    m = np.zeros((4, 4))
    for i in range(q.shape[0]):
        for a in range(4):
            wa = q[i, a] * w[i]
            for b in range(4):
                m[a, b] += wa * q[i, b]
    _, vecs = np.linalg.eigh(m)
    v = vecs[:, 3].copy()
    s = math.sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2] + v[3] * v[3])
    v = v / s
    if v[3] < 0.0:
        v = -v
    return v


_quat_mean_jit = njit_cached(_quat_mean)


def quat_mean_jit(q: FloatArray, weights: FloatArray) -> FloatArray:
    """Weighted chordal mean of unit quaternions shape (n, 4), shape (4,) (compiled).

    :func:`~dofscout.perception.rotations.quat_mean`: the top eigenvector of
    Σ w q qᵀ, unit, with w ≥ 0.
    """
    f = np.ascontiguousarray
    out = _quat_mean_jit(f(q, dtype=np.float64), f(weights, dtype=np.float64))
    return np.asarray(out, dtype=np.float64)


def _principal_line(p: FloatArray, w: FloatArray) -> tuple[FloatArray, float, FloatArray]:
    n = p.shape[0]
    mean = np.zeros(3)
    ws = 0.0
    for i in range(n):
        ws += w[i]
        for a in range(3):
            mean[a] += w[i] * p[i, a]
    mean = mean / ws
    cov = np.zeros((3, 3))
    for i in range(n):
        r0, r1, r2 = p[i, 0] - mean[0], p[i, 1] - mean[1], p[i, 2] - mean[2]
        wi = w[i]
        cov[0, 0] += wi * r0 * r0
        cov[0, 1] += wi * r0 * r1
        cov[0, 2] += wi * r0 * r2
        cov[1, 1] += wi * r1 * r1
        cov[1, 2] += wi * r1 * r2
        cov[2, 2] += wi * r2 * r2
    cov[1, 0], cov[2, 0], cov[2, 1] = cov[0, 1], cov[0, 2], cov[1, 2]
    vals, vecs = np.linalg.eigh(cov)
    return mean, vals[2], vecs[:, 2].copy()


_principal_line_jit = njit_cached(_principal_line)


def principal_line(p: FloatArray, w: FloatArray) -> tuple[FloatArray, float, FloatArray]:
    """Weighted mean of positions p shape (n, 3), the largest eigenvalue and its unit eigenvector.

    Of the weighted scatter Σ w (p − mean)(p − mean)ᵀ (compiled); ``w``
    shape (n,), non-negative, not all zero.
    """
    f = np.ascontiguousarray
    mean, top, vec = _principal_line_jit(f(p, dtype=np.float64), f(w, dtype=np.float64))
    return np.asarray(mean, dtype=np.float64), float(top), np.asarray(vec, dtype=np.float64)


def _smallest_k(r: FloatArray, k: int) -> NDArray[np.int64]:
    h_count, n = r.shape[0], r.shape[1]
    out = np.empty((h_count, k), dtype=np.int64)
    val = np.empty(k)
    for row in range(h_count):
        # one pass, the k smallest so far kept sorted; strict < keeps the
        # earlier index first among equal values
        m = 0
        for j in range(n):
            v = r[row, j]
            if m == k and not v < val[k - 1]:
                continue
            pos = m if m < k else k - 1
            while pos > 0 and v < val[pos - 1]:
                val[pos] = val[pos - 1]
                out[row, pos] = out[row, pos - 1]
                pos -= 1
            val[pos] = v
            out[row, pos] = j
            m = min(m + 1, k)
    return out


_smallest_k_jit = njit_cached(_smallest_k)


def smallest_k(r: FloatArray, k: int) -> NDArray[np.int64]:
    """Column indices of each row's ``k`` smallest values, ascending, shape (H, k) (compiled).

    ``numpy.argsort(r, axis=1, kind="stable")[:, :k]`` (ties by index) for
    ``r`` shape (H, n), k ≤ n, in O(k·n) a row.
    """
    out = _smallest_k_jit(np.ascontiguousarray(r, dtype=np.float64), int(k))
    return np.asarray(out, dtype=np.int64)
