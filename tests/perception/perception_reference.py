"""NumPy references of compiled perception kernels, for the tests only.

:func:`revolute_system` is the revolute refit's residuals and Jacobian:
:mod:`dofscout.perception.circle_system` accumulates the same rows, compiled,
without building the Jacobian; the tests check the two agree and check this
Jacobian against finite differences. :func:`revolute_errors_numpy` is the
reference of :func:`dofscout.perception.models.revolute_errors`, and
:func:`revolute_clamped_numpy` that of
:func:`dofscout.perception.kernels.revolute_clamped_errors`.
:func:`along_track_search_numpy` is that of
:func:`dofscout.perception.kernels.along_track_search` (the step-scale search,
to the bit). :func:`along_track_dense` is the reference of
:func:`dofscout.perception.kernels.along_track_kalman`: the same Gaussian
likelihood by a dense Cholesky factor of its covariance, and
:func:`correlated_grid_dense` that of
:func:`dofscout.perception.kernels.correlated_grid`, by the dense AR(1)
correlation matrix. :func:`support_range_numpy` is the reference of
:func:`dofscout.perception.kernels.support_range`, :func:`traversed_support_numpy`
that of :func:`dofscout.perception.support.traversed_support` (to the bit), and
:func:`twist_aligned_numpy` that of
:func:`dofscout.perception.circle_lm.twist_aligned_orientation`. The
docstrings here derive the rows.
"""

import numpy as np
from numpy.typing import NDArray
from scipy.linalg import solve_triangular

from dofscout.perception.hypotheses import perpendicular
from dofscout.perception.kernels import along_track_kalman_batch
from dofscout.perception.models import wrap_angle
from dofscout.perception.rotations import (
    cross,
    norm,
    quat_angle,
    quat_conjugate,
    quat_from_axis_angle,
    quat_multiply,
    quat_normalize,
    quat_twist_angle,
)

__all__ = [
    "along_track_dense",
    "along_track_search_numpy",
    "correlated_grid_dense",
    "revolute_clamped_numpy",
    "revolute_errors_numpy",
    "revolute_system",
    "support_range_numpy",
    "traversed_support_numpy",
    "twist_aligned_numpy",
    "twist_rows",
]

FloatArray = NDArray[np.float64]
Errors = tuple[FloatArray, FloatArray | None, FloatArray]


def revolute_system(
    p: FloatArray,
    quat: FloatArray | None,
    sw: FloatArray,
    *,
    center: FloatArray,
    axis: FloatArray,
    radius: float,
    r0: FloatArray | None,
    reference: FloatArray | None = None,
    sp: float,
    so: float,
    with_jac: bool = True,
) -> tuple[FloatArray, FloatArray | None]:
    """Weighted residuals, shape (m,), and their Jacobian, shape (m, 9).

    Parameters, in order: centre shift (3), axis tilt along the tangent basis
    of :func:`perpendicular` (2), radius (1), reference-orientation rotation
    vector (3, zero columns without orientations). Rows: n heights, n radial
    distances and, with orientations, 3·n swing components (pose-major) and
    n twist consistencies (:func:`twist_rows`, against ``reference``).
    """
    n = p.shape[0]
    e1 = perpendicular(axis)
    e2 = cross(axis, e1)
    v = p - center
    h = v @ axis
    vp = v - h[:, None] * axis
    rho = np.sqrt(np.sum(vp**2, axis=1))
    with_ori = quat is not None and r0 is not None
    res = [h / sp * sw, (rho - radius) / sp * sw]
    if quat is not None and r0 is not None:
        rel = quat_multiply(quat, quat_conjugate(r0))
        vq, wq = rel[:, :3], rel[:, 3]
        along = vq @ axis
        vpq = vq - along[:, None] * axis
        # 2·v⊥ ≈ the swing rotation vector [rad]
        res.append((2.0 * vpq / so * sw[:, None]).reshape(-1))
        r_t, j_t = twist_rows(p, quat, sw, center, axis, radius, r0, reference, sp, so)
        res.append(r_t)
    out_r: FloatArray = np.concatenate(res)
    if not with_jac:
        return out_r, None
    u = np.where((rho > 1e-12)[:, None], vp / np.maximum(rho, 1e-300)[:, None], e1)
    jh = np.zeros((n, 9))
    jh[:, :3] = -axis
    jh[:, 3] = v @ e1
    jh[:, 4] = v @ e2
    jd = np.zeros((n, 9))
    jd[:, :3] = -u
    jd[:, 3] = -h * (u @ e1)
    jd[:, 4] = -h * (u @ e2)
    jd[:, 5] = -1.0
    jac = [jh / sp * sw[:, None], jd / sp * sw[:, None]]
    if with_ori:
        jo = np.zeros((n, 3, 9))
        jo[:, :, 3] = -((vq @ e1)[:, None] * axis + along[:, None] * e1)
        jo[:, :, 4] = -((vq @ e2)[:, None] * axis + along[:, None] * e2)
        # d(vq)/dδ = -(wq I + [vq]x) / 2, then the part ⊥ axis
        skew = np.zeros((n, 3, 3))
        skew[:, 0, 1], skew[:, 0, 2] = -vq[:, 2], vq[:, 1]
        skew[:, 1, 0], skew[:, 1, 2] = vq[:, 2], -vq[:, 0]
        skew[:, 2, 0], skew[:, 2, 1] = -vq[:, 1], vq[:, 0]
        dv = -0.5 * (wq[:, None, None] * np.eye(3) + skew)
        jo[:, :, 6:] = dv - axis[None, :, None] * np.einsum("k,nkj->nj", axis, dv)[:, None, :]
        jac.append((2.0 * jo / so * sw[:, None, None]).reshape(-1, 9))
        jac.append(j_t)
    out_j: FloatArray = np.concatenate(jac)
    return out_r, out_j


def twist_rows(  # noqa: PLR0913, PLR0917, PLR0914 - the system's arguments, passed on
    p: FloatArray,
    quat: FloatArray,
    sw: FloatArray,
    center: FloatArray,
    axis: FloatArray,
    radius: float,
    r0: FloatArray,
    reference: FloatArray | None,
    sp: float,
    so: float,
) -> tuple[FloatArray, FloatArray]:
    """Twist-consistency residuals √w·wrap(ψ − φ)/σt, shape (n,), and Jacobian (n, 9).

    φ is the position's angle about the axis from the reference radial
    direction u0 (``reference`` projected ⊥ axis), ψ the orientation's twist
    about the axis from r0. The likelihood scores each pose at the fused
    angle q = φ + f·(ψ − φ), f = σp²/(σp² + R²σo²), charging R²(φ − q)²/σp²
    and (ψ − q)²/σo² on top of the height, radial and swing errors; profiled
    over q these two are (ψ − φ)²/σt² with σt² = σo² + σp²/R² (to second
    order in the errors). Without this row the twist of r0 about the axis is
    not identified and the refit's objective is not the one it is scored on.
    """
    e1 = perpendicular(axis)
    e2 = cross(axis, e1)
    ref = e1 if reference is None else reference
    w_ref = ref - (ref @ axis) * axis
    norm = float(np.linalg.norm(w_ref))
    u0, alpha = (w_ref / norm, float(ref @ axis) / norm) if norm > 1e-12 else (e1, 0.0)
    v0 = cross(axis, u0)
    v = p - center
    h, x, y = v @ axis, v @ u0, v @ v0
    rho2 = np.maximum(x * x + y * y, 1e-300)
    rel = quat_multiply(quat, quat_conjugate(r0))
    vq, wq = rel[:, :3], rel[:, 3]
    along = vq @ axis
    d = wrap_angle(2.0 * np.arctan2(along, wq) - np.arctan2(y, x))
    s2 = so**2 * radius**2 + sp**2
    g = abs(radius) / np.sqrt(s2)  # 1/σt, finite at R = 0 where φ means nothing
    jac = np.zeros((p.shape[0], 9))
    # dφ: a centre shift turns the position about the axis, a tilt turns u0 and v0
    jac[:, :3] = (x[:, None] * v0 - y[:, None] * u0) / rho2[:, None]
    for col, e in ((3, e1), (4, e2)):
        ue = u0 @ e
        dx = -ue * h - alpha * (v @ e - ue * x)
        dy = v @ cross(e, u0) - alpha * (v @ cross(axis, e) - ue * y)
        dpsi = 2.0 * wq * (vq @ e) / np.maximum(wq**2 + along**2, 1e-300)
        jac[:, col] = dpsi - (x * dy - y * dx) / rho2
    # dψ/dδ: turning r0 by δ turns rel by −δ (its twist by −δ·axis)
    jac[:, 6:] = -(wq[:, None] * (wq[:, None] * axis + cross(axis, vq)) + along[:, None] * vq)
    jac[:, 6:] /= np.maximum(wq**2 + along**2, 1e-300)[:, None]
    jac *= (g * sw)[:, None]
    jac[:, 5] = (1.0 if radius >= 0.0 else -1.0) * sp**2 / s2**1.5 * d * sw
    out: FloatArray = g * d * sw
    return out, jac


def revolute_errors_numpy(  # noqa: PLR0917 - mirrors the model's fields, in order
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
) -> Errors:
    """Errors of revolute hypotheses at the most likely angle of each pose.

    The model pose at angle q is position c + radius·(cos q·u0 + sin q·v0),
    v0 = axis × u0, and orientation Rot(axis, q)·r0. The angle of a pose
    combines the angle of its position about the axis and the twist of its
    orientation about it, weighted by their information (radius²/σp² and
    1/σo²): the linearised maximum-likelihood angle, so a part spinning about
    its own centre (radius 0) is still measured by its orientation.

    Args:
        center: shape (H, 3), circle centre [m].
        axis: shape (H, 3), unit rotation axis.
        u0: shape (H, 3), unit radial direction at q = 0, ⊥ axis.
        radius: shape (H,), [m].
        r0: shape (H, 4), orientation at q = 0, or ``None``.
        p: shape (n, 3), [m].
        quat: shape (n, 4), or ``None``.
        sigma_pos: position noise [m].
        sigma_ori: orientation noise [rad].

    Returns:
        ``(e_p, e_o, q)``, shape (H, n) each; q in (−π, π].
    """
    v0 = cross(axis, u0)
    rel = p[None] - center[:, None]
    phi = np.arctan2(
        np.einsum("hnk,hk->hn", rel, v0), np.einsum("hnk,hk->hn", rel, u0)
    )  # position angle
    q: FloatArray = phi
    rot_rel = None
    if r0 is not None and quat is not None:
        rot_rel = quat_multiply(quat[None, :, :], quat_conjugate(r0[:, None, :]))
        psi = quat_twist_angle(rot_rel, axis[:, None, :])
        w_p = (radius / sigma_pos) ** 2
        w_o = 1.0 / sigma_ori**2
        frac = (w_o / (w_p + w_o))[:, None]
        q = wrap_angle(phi + frac * wrap_angle(psi - phi))
    cq, sq = np.cos(q)[..., None], np.sin(q)[..., None]
    p_hat = center[:, None] + radius[:, None, None] * (cq * u0[:, None] + sq * v0[:, None])
    e_p: FloatArray = np.linalg.norm(p[None] - p_hat, axis=-1)
    e_o: FloatArray | None = None
    if rot_rel is not None:
        twist = quat_from_axis_angle(np.broadcast_to(axis[:, None, :], q.shape + (3,)), q)
        # error of Rot(axis, q)·r0 against the observation = angle of rel·twist⁻¹
        e_o = quat_angle(quat_multiply(rot_rel, quat_conjugate(twist)))
    return e_p, e_o, q


def along_track_dense(  # noqa: PLR0913 - the kernel's arguments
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
    """Log-likelihood at each step scale from the dense covariance, shape (S,)."""
    n = a.size
    lag = np.abs(tau[:, None] - tau[None, :])
    noise = sigma**2 * np.minimum(rho**lag, 1.0) if rho > 0 else sigma**2 * np.eye(n)
    noise = noise + 1e-9 * sigma**2 * np.eye(n) + drift_scale**2 * np.outer(ramp, ramp)
    lo, hi = np.minimum(tau[:, None], tau[None, :]), np.maximum(tau[:, None], tau[None, :])
    brown = lo * lo * (3.0 * hi - lo) / 6.0 if smooth else lo
    cov = noise[None] + (s_grid**2)[:, None, None] * brown[None]  # (S, n, n)
    chol = np.linalg.cholesky(cov)
    fixed = np.column_stack([np.ones(n), tau / max(tau[-1], 1.0)])[:, :n_fixed]
    rhs = np.concatenate([a[:, None], fixed], axis=1)  # (n, 1 + kf)
    z = np.stack([solve_triangular(c, rhs, lower=True) for c in chol])  # L⁻¹ [a, F]
    zy, zf = z[:, :, 0], z[:, :, 1:]
    beta = np.linalg.solve(np.swapaxes(zf, 1, 2) @ zf, np.swapaxes(zf, 1, 2) @ zy[..., None])
    res = zy - (zf @ beta)[..., 0]
    logdet = 2.0 * np.log(np.diagonal(chol, axis1=1, axis2=2)).sum(axis=1)
    out: FloatArray = -0.5 * (n * np.log(2.0 * np.pi) + logdet + np.sum(res * res, axis=1))
    return out


def along_track_search_numpy(  # noqa: PLR0913 - the kernel's arguments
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
    """The step-scale search by array operations over the compiled filter's batches."""

    def evaluate(s_grid: FloatArray) -> FloatArray:
        return along_track_kalman_batch(
            a, tau, ramp, sigmas=sigmas, rhos=rhos, s_grids=s_grid, drift_scale=drift_scale,
            n_fixed=n_fixed, smooth=smooth,
        )  # fmt: skip

    ll = evaluate(geom[None, :] * scale[:, None])
    rows = np.arange(sigmas.size)
    i = np.argmax(ll, axis=1)
    best_ll, best_x = ll[rows, i], log_geom[i]
    step = 0.5 * float(log_geom[1] - log_geom[0])
    x = y = np.zeros((sigmas.size, 3))
    for _ in range(pattern_steps):
        trial = np.clip(best_x[:, None] + np.array([-step, step]), log_geom[0], log_geom[-1])
        tll = evaluate(np.exp(trial) * scale[:, None])
        x = np.stack([trial[:, 0], best_x, trial[:, 1]], axis=1)
        y = np.stack([tll[:, 0], best_ll, tll[:, 1]], axis=1)
        j = np.argmax(y, axis=1)
        best_ll, best_x = y[rows, j], x[rows, j]
        step *= 0.5
    if pattern_steps:
        x0, x1, x2 = x[:, 0], x[:, 1], x[:, 2]
        y0, y1, y2 = y[:, 0], y[:, 1], y[:, 2]
        num = (x1 - x0) ** 2 * (y1 - y2) - (x1 - x2) ** 2 * (y1 - y0)
        den = (x1 - x0) * (y1 - y2) - (x1 - x2) * (y1 - y0)
        with np.errstate(divide="ignore", invalid="ignore"):
            xv = x1 - 0.5 * num / den
        toward = np.where(y0 > y2, 0.5 * (x0 + x1), 0.5 * (x1 + x2))
        ok = np.isfinite(xv) & (den < 0.0) & (xv > x0) & (xv < x2) & (np.abs(xv - x1) > 1e-9)
        xv = np.where(ok, xv, toward)
        yv = evaluate((np.exp(xv) * scale)[:, None])[:, 0]
        better = yv > best_ll
        best_ll, best_x = np.where(better, yv, best_ll), np.where(better, xv, best_x)
    return best_ll, np.exp(best_x) * scale


def revolute_clamped_numpy(  # noqa: PLR0913, PLR0917 - mirrors the kernel's arguments, in order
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
    """Errors of one revolute model at each q clamped to ``support`` (centre, half-width)."""
    mid, half = support
    qc = mid + np.clip(wrap_angle(q - mid), -half, half)
    v0 = cross(axis, u0)
    p_hat = center + radius * (np.cos(qc)[:, None] * u0 + np.sin(qc)[:, None] * v0)
    e_p = norm(p - p_hat)
    if quat is None or r0 is None:
        return e_p, None
    rel = quat_multiply(quat, quat_conjugate(r0))
    twist = quat_from_axis_angle(np.broadcast_to(axis, qc.shape + (3,)), qc)
    return e_p, quat_angle(quat_multiply(rel, quat_conjugate(twist)))


def correlated_grid_dense(  # noqa: PLR0913 - the kernel's arguments
    r: FloatArray,
    t: FloatArray,
    *,
    drift: FloatArray | None,
    tau: float,
    fixed: FloatArray | None,
    s2_grid: FloatArray,
    rho_grid: FloatArray,
) -> FloatArray:
    """Log-likelihood of residual channels over a (ρ, σ²) grid from dense matrices, shape (R, S).

    Each column of ``r`` is F·β + B·c + e, e with covariance σ²·R_ρ (R_ρ =
    ρ^(|Δt| / median step)), c ~ N(0, τ²) integrated out, β profiled out:
    with any whitening W of R_ρ (W·R_ρ·Wᵀ = I; here the inverse Cholesky
    factor) and P the projection off W·F, the channel's ỹ = P·W·r is
    N(0, σ²·I + τ²·X̃·X̃ᵀ) with X̃ = P·W·B, plus the Jacobian −½·log det R_ρ.
    Any two whitenings differ by a rotation, which changes none of it.
    """
    n, c = r.shape
    step = float(np.median(np.diff(t)))
    lag = np.abs(t[:, None] - t[None, :]) / step
    b = np.zeros((n, 0)) if drift is None or tau <= 0.0 else drift
    f = np.zeros((n, 0)) if fixed is None else fixed
    out = np.empty((rho_grid.size, s2_grid.size))
    for i, rho in enumerate(rho_grid):
        corr = rho**lag if rho > 0.0 else np.eye(n)
        low = np.linalg.cholesky(corr)
        whiten = solve_triangular(low, np.eye(n), lower=True)
        proj = np.eye(n)
        if f.shape[1]:
            q = np.linalg.qr(whiten @ f)[0]
            proj -= q @ q.T
        y, x = proj @ whiten @ r, proj @ whiten @ b
        log_jac = -np.sum(np.log(np.diag(low)))
        for j, s2 in enumerate(s2_grid):
            cov = s2 * np.eye(n) + tau**2 * x @ x.T
            _, logdet = np.linalg.slogdet(cov)
            quad = np.sum(y * np.linalg.solve(cov, y))
            out[i, j] = -0.5 * (c * (n * np.log(2.0 * np.pi) + logdet) + quad) + c * log_jac
    return out


def support_range_numpy(
    sel: FloatArray, sigma_q: float, options: FloatArray
) -> tuple[float, float]:
    """First and last q of the groups a track traversed, by array operations.

    The groups are runs of the sorted q split at gaps wider than both
    ``options[0]``·σ_q and ``options[1]`` median gaps; those of at least
    max(``options[2]``, ``options[3]``·m) poses make up the track, or,
    when none does, the biggest ones.
    """
    d = np.sort(sel)
    gaps = np.diff(d)
    tau = max(options[0] * sigma_q, options[1] * float(np.median(gaps)))
    cuts = np.flatnonzero(gaps > tau)
    if not cuts.size:
        return float(d[0]), float(d[-1])
    starts = np.concatenate(([0], cuts + 1))
    ends = np.concatenate((cuts, [d.size - 1]))
    size = ends - starts + 1
    keep = size >= max(options[2], options[3] * d.size)
    if not np.any(keep):
        keep = size == size.max()
    return float(d[starts[keep][0]]), float(d[ends[keep][-1]])


def traversed_support_numpy(  # noqa: PLR0913 - the support's arguments
    q: FloatArray,
    inlier: NDArray[np.bool_],
    sigma_q: float,
    *,
    periodic: bool,
    smooth: NDArray[np.bool_] | None = None,
    options: FloatArray,
    margin: float,
) -> tuple[float, float] | None:
    """The traversed support (centre, half-width) by array operations, or ``None``.

    The inliers' q (about their circular mean for an angle, by ``numpy.mean``),
    their groups' range (:func:`support_range_numpy`) widened over the
    ``smooth`` poses, and ``margin``·σ_q past both ends.
    """
    sel = q[inlier & np.isfinite(q)]
    if sel.size < 2 or not np.isfinite(sigma_q):
        return None
    ref = float(np.arctan2(np.mean(np.sin(sel)), np.mean(np.cos(sel)))) if periodic else 0.0
    first, last = support_range_numpy(wrap_angle(sel - ref) if periodic else sel, sigma_q, options)
    if smooth is not None:
        cover = q[smooth & np.isfinite(q)]
        if cover.size:
            cover = wrap_angle(cover - ref) if periodic else cover
            first, last = min(first, float(np.min(cover))), max(last, float(np.max(cover)))
    lo = first - margin * sigma_q
    hi = last + margin * sigma_q
    half = 0.5 * (hi - lo)
    if periodic and half >= np.pi:
        return None
    return ref + 0.5 * (lo + hi), half


def twist_aligned_numpy(  # noqa: PLR0913 - the kernel's arguments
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
    """``r0`` turned about ``axis`` by the weighted circular mean of twist − position angle."""
    v0 = cross(axis, u0)
    rel = p - center
    phi = np.arctan2(rel @ v0, rel @ u0)
    psi = quat_twist_angle(quat_multiply(quat, quat_conjugate(r0)), axis)
    d = wrap_angle(psi - phi)
    wd = w * scale
    offset = float(np.arctan2(wd @ np.sin(d), wd @ np.cos(d)))
    out: FloatArray = quat_normalize(
        quat_multiply(quat_from_axis_angle(axis, np.asarray(offset)), r0)
    )
    return out
