"""Weighted refits of each articulation model: the M-step of the inlier/outlier EM.

Each refit is weighted by each pose's inlier probability: in closed form for
rigid and prismatic (weighted mean, weighted principal axis) and by nonlinear
least squares for revolute (geometric circle residuals plus the part of the
orientation change that is not about the axis and the agreement of its twist
about the axis with the position's angle), which may also start from an
algebraic circle fit.
"""

import numpy as np
from numpy.typing import NDArray

from dofscout.perception.circle_lm import revolute_lm
from dofscout.perception.hypotheses import perpendicular
from dofscout.perception.models import PrismaticModel, RevoluteModel, RigidModel, wrap_angle
from dofscout.perception.rotations import (
    cross,
    quat_conjugate,
    quat_from_axis_angle,
    quat_mean,
    quat_multiply,
    quat_normalize,
    quat_twist_angle,
)

__all__ = ["algebraic_circle", "refit_prismatic", "refit_revolute", "refit_rigid"]

FloatArray = NDArray[np.float64]


def refit_rigid(p: FloatArray, quat: FloatArray | None, w: FloatArray) -> RigidModel:
    """Weighted mean pose; ``w`` shape (n,), inlier weights."""
    position: FloatArray = (w @ p) / w.sum()
    return RigidModel(position, None if quat is None else quat_mean(quat, w))


def refit_prismatic(
    p: FloatArray, quat: FloatArray | None, w: FloatArray, previous: PrismaticModel
) -> PrismaticModel:
    """Weighted principal axis of the positions.

    It minimises the weighted squared distances to the line exactly; the
    direction keeps the sign of ``previous``.
    """
    mean = (w @ p) / w.sum()
    rel = p - mean
    cov = (rel * w[:, None]).T @ rel
    vals, vecs = np.linalg.eigh(cov)
    direction: FloatArray = vecs[:, -1] if vals[-1] > 1e-20 else previous.direction
    if direction @ previous.direction < 0.0:
        direction = -direction
    orientation = None if quat is None else quat_mean(quat, w)
    return PrismaticModel(mean, direction, orientation)


_FLAT_SAGITTA = 0.01  # fraction of σp below which a circle's bend is not seen


def _weighted_spread(
    p: FloatArray, w: FloatArray, total: float
) -> tuple[FloatArray, FloatArray, FloatArray]:
    """Weighted mean (3,), positions relative to it (n, 3), weighted covariance (3, 3)."""
    mean = (w @ p) / total
    rel = p - mean
    return mean, rel, (rel * w[:, None]).T @ rel / total


def _weighted_extent(p: FloatArray, w: FloatArray) -> float:
    """Length of the inlier track along its principal direction [m].

    √12 times the weighted standard deviation along it: the length of a
    uniformly traversed stretch with the same spread.
    """
    total = float(w.sum())
    if not total > 0.0:
        return 0.0
    top = float(np.linalg.eigvalsh(_weighted_spread(p, w, total)[2])[-1])
    return float(np.sqrt(12.0 * max(top, 0.0)))


def refit_revolute(
    p: FloatArray,
    quat: FloatArray | None,
    w: FloatArray,
    previous: RevoluteModel,
    *,
    max_steps: int = 3,
) -> RevoluteModel:
    """Weighted least-squares refit of a revolute model (Levenberg–Marquardt).

    Residuals per pose (each times √w): the height above the circle's plane
    and the radial distance from the circle, over σp, and — with
    orientations — the part of the orientation change not about the axis
    (its swing rotation vector), over σo, and the disagreement of the twist
    about the axis with the position's angle, so that the sum is the scoring
    likelihood's Σ w·m to second order (derived in
    the NumPy reference with the tests). Parameters: centre (3), axis
    (2), radius (1) and, with orientations, the reference orientation (3).
    Analytic Jacobian, compiled (:func:`~dofscout.perception.circle_lm.revolute_lm`);
    at most ``max_steps`` accepted steps, fewer once a step gains less than
    1e-9 of the cost.
    """
    sp, so = previous.sigma_pos, previous.sigma_ori
    with_ori = quat is not None and previous.orientation is not None
    # A circle whose sagitta over the track, chord²/(8·r), is under 1 % of
    # the noise is a line to the data: growing it further gains nothing.
    chord = _weighted_extent(p, w)
    max_radius = chord**2 / (8.0 * _FLAT_SAGITTA * sp) if chord > 0.0 else np.inf
    center, axis, radius, r0, _ = revolute_lm(
        p,
        quat if with_ori else None,
        w,
        center=previous.center,
        axis=previous.axis,
        radius=previous.radius,
        r0=previous.orientation if with_ori else None,
        reference=previous.reference,
        sigma_pos=sp,
        sigma_ori=so,
        max_steps=max_steps,
        max_radius=max_radius,
    )
    if not (np.all(np.isfinite(center)) and np.all(np.isfinite(axis)) and np.isfinite(radius)):
        return previous
    radius = abs(radius)
    # Reference radial direction: keep the previous one (projected, as the LM
    # did), then turn the reference orientation so that position and
    # orientation agree on q: the weighted circular mean of ψ − φ, in closed
    # form, which the LM's twist row only approaches when it runs out of steps.
    u = previous.reference - (previous.reference @ axis) * axis
    nu = np.linalg.norm(u)
    u0 = u / nu if nu > 1e-9 else perpendicular(axis)
    if r0 is not None and quat is not None:
        v0 = cross(axis, u0)
        rel = p - center
        phi = np.arctan2(rel @ v0, rel @ u0)
        psi = quat_twist_angle(quat_multiply(quat, quat_conjugate(r0)), axis)
        d = wrap_angle(psi - phi)
        wd = w * (radius / sp) ** 2
        offset = float(np.arctan2(wd @ np.sin(d), wd @ np.cos(d)))
        r0 = quat_normalize(quat_multiply(quat_from_axis_angle(axis, np.asarray(offset)), r0))
    return RevoluteModel(center, axis, radius, u0, r0, sp, so)


def algebraic_circle(p: FloatArray, w: FloatArray, previous: RevoluteModel) -> RevoluteModel | None:
    """A weighted algebraic circle fit (Taubin's) in the track's best plane.

    A start for the geometric refit that does not depend on the sample
    consensus: the weighted principal plane of the positions, then Taubin's
    fit of a circle in it (G. Taubin, IEEE PAMI 1991, in Chernov's Newton
    form), which stays accurate for short arcs where three drawn poses give
    wild circles. From a start far along the valley of near-flat circles the
    geometric Levenberg–Marquardt steps crawl (centre and radius move
    together), so a short, noisy door could be left at a circle worse than
    the straight line. Positions only; orientation and sigmas are taken from
    ``previous``.

    Args:
        p: shape (n, 3), positions [m].
        w: shape (n,), inlier weights.
        previous: the model the refit would otherwise start from.

    Returns:
        The circle, or ``None`` when the weights or the geometry leave none
        (fewer than three weighted poses, collinear or coincident poses).
    """
    total = float(w.sum())
    if not total > 0.0 or np.count_nonzero(w > 1e-9) < 3:
        return None
    mean, rel, cov = _weighted_spread(p, w, total)
    vals, vecs = np.linalg.eigh(cov)
    if not vals[-1] > 0.0:
        return None
    e1, e2, normal = vecs[:, 2], vecs[:, 1], vecs[:, 0]
    x, y = rel @ e1, rel @ e2
    z = x * x + y * y
    mxx, myy, mxy = (w @ (x * x)) / total, (w @ (y * y)) / total, (w @ (x * y)) / total
    mxz, myz, mzz = (w @ (x * z)) / total, (w @ (y * z)) / total, (w @ (z * z)) / total
    mz = mxx + myy
    cov_xy = mxx * myy - mxy * mxy
    a3 = 4.0 * mz
    a2 = -3.0 * mz * mz - mzz
    a1 = mzz * mz + 4.0 * cov_xy * mz - mxz * mxz - myz * myz - mz**3
    a0 = mxz * mxz * myy + myz * myz * mxx - mzz * cov_xy - 2.0 * mxz * myz * mxy + mz * mz * cov_xy
    root, value = 0.0, np.inf
    for _ in range(50):  # Newton from 0 on the characteristic polynomial
        old = value
        value = a0 + root * (a1 + root * (a2 + root * a3))
        if abs(value) > abs(old):
            root = 0.0
            break
        slope = a1 + root * (2.0 * a2 + 3.0 * root * a3)
        if slope == 0.0:
            break
        new = root - value / slope
        if not np.isfinite(new) or new < 0.0:
            root = 0.0
            break
        done = abs(new - root) <= 1e-12 * max(abs(new), 1e-300)
        root = new
        if done:
            break
    det = root * root - root * mz + cov_xy
    if not (np.isfinite(det) and abs(det) > 1e-300):
        return None
    cx = (mxz * (myy - root) - myz * mxy) / (2.0 * det)
    cy = (myz * (mxx - root) - mxz * mxy) / (2.0 * det)
    radius = float(np.sqrt(cx * cx + cy * cy + mz))
    center = mean + cx * e1 + cy * e2
    if not (np.isfinite(radius) and np.all(np.isfinite(center))):
        return None
    axis = normal if normal @ previous.axis >= 0.0 else -normal
    u = previous.reference - (previous.reference @ axis) * axis
    nu = float(np.linalg.norm(u))
    u0 = u / nu if nu > 1e-9 else perpendicular(axis)
    return RevoluteModel(
        center, axis, radius, u0, previous.orientation, previous.sigma_pos, previous.sigma_ori
    )
