"""The traversed range of a 1-DOF model, and pose errors against it.

A prismatic or revolute model is a whole line or circle, but an articulated
part only ever traversed the stretch of it that the track covers. Scoring a
pose by its distance to the whole line or circle lets a model claim an
outlier that happens to lie on the far side of its circle as an inlier: a
3-D circle has two more free parameters than a line, so for a short drawer
one of the circles compatible with the track can nearly always be bent
through any one outlier, and each claimed outlier is worth χ²/2 + λ ≈ 14
nats — more than any BIC complexity difference. Scoring against the
traversed stretch instead (the model's configuration clamped to the support
of its inlier poses) removes that freedom: inside the support nothing
changes, a pose beyond it is as far from the model as it is from the
stretch's end.

The support is the range of the inlier poses' q after removing isolated
groups of at most a few poses, separated from the rest by a gap much wider
than both the noise and the typical spacing of the track.
"""

import numpy as np
from numpy.typing import NDArray

from dofscout.perception.models import PrismaticModel, RevoluteModel, wrap_angle
from dofscout.perception.rotations import (
    cross,
    quat_angle,
    quat_conjugate,
    quat_from_axis_angle,
    quat_multiply,
)

__all__ = ["Support", "clamped_errors", "q_noise", "traversed_support"]

FloatArray = NDArray[np.float64]
BoolArray = NDArray[np.bool_]
#: (centre, half-width) of the traversed range of q [m or rad].
Support = tuple[float, float]

_GAP_NOISE = 6.0  # a gap wider than 6 σ_q is not noise between neighbours
_GAP_SPACING = 10.0  # ... nor 10 typical spacings of the track
_MIN_GROUP = 3  # groups of fewer poses beyond such a gap are not the track
_MIN_GROUP_FRACTION = 0.05  # ... nor groups holding under 5 % of the inliers
_MARGIN = 3.0  # the support reaches 3 σ_q past its outermost pose


def q_noise(
    model: PrismaticModel | RevoluteModel, *, sigma_pos: float, sigma_ori: float, with_ori: bool
) -> float:
    """Standard deviation of one pose's q from the noise [m or rad].

    A revolute angle is measured by the position (information radius²/σp²)
    and, with orientations, by the twist (1/σo²).
    """
    if isinstance(model, PrismaticModel):
        return sigma_pos
    info = (model.radius / sigma_pos) ** 2 + (1.0 / sigma_ori**2 if with_ori else 0.0)
    return float(1.0 / np.sqrt(info)) if info > 0.0 else float(np.pi)


def traversed_support(
    q: FloatArray, inlier: BoolArray, sigma_q: float, *, periodic: bool
) -> Support | None:
    """Range of q the track traversed, as (centre, half-width).

    Args:
        q: shape (n,), each pose's configuration [m or rad].
        inlier: shape (n,), the poses to take the range from.
        sigma_q: noise of one q [m or rad].
        periodic: q is an angle (revolute); the range is found relative to the
            inliers' circular mean.

    Returns:
        ``None`` (no clamping) with fewer than two inliers, or when the
        range covers the whole circle.
    """
    sel = q[inlier & np.isfinite(q)]
    if sel.size < 2 or not np.isfinite(sigma_q):
        return None
    ref = float(np.arctan2(np.mean(np.sin(sel)), np.mean(np.cos(sel)))) if periodic else 0.0
    d = np.sort(wrap_angle(sel - ref) if periodic else sel)
    gaps = np.diff(d)
    tau = max(_GAP_NOISE * sigma_q, _GAP_SPACING * float(np.median(gaps)))
    cuts = np.flatnonzero(gaps > tau)
    starts = np.r_[0, cuts + 1]
    ends = np.r_[cuts, d.size - 1]
    size = ends - starts + 1
    keep = size >= max(_MIN_GROUP, _MIN_GROUP_FRACTION * d.size)
    if not np.any(keep):
        keep = size == size.max()
    lo = float(d[starts[keep][0]]) - _MARGIN * sigma_q
    hi = float(d[ends[keep][-1]]) + _MARGIN * sigma_q
    half = 0.5 * (hi - lo)
    if periodic and half >= np.pi:
        return None
    return ref + 0.5 * (lo + hi), half


def clamped_errors(
    model: PrismaticModel | RevoluteModel,
    p: FloatArray,
    quat: FloatArray | None,
    q: FloatArray,
    support: Support,
) -> tuple[FloatArray, FloatArray | None]:
    """Errors of poses against the model at q clamped to the support.

    Args:
        model: the fitted model.
        p: shape (n, 3), positions [m].
        quat: shape (n, 4), orientations, or ``None``.
        q: shape (n,), the poses' configuration under ``model`` (from its
            ``errors``) [m or rad].
        support: from :func:`traversed_support`.

    Returns:
        ``(e_p, e_o)``: shape (n,) each, [m] and [rad]; ``e_o`` is ``None``
        without orientations.
    """
    mid, half = support
    if isinstance(model, PrismaticModel):
        qc = np.clip(q, mid - half, mid + half)
        e_p: FloatArray = np.linalg.norm(p - (model.origin + qc[:, None] * model.direction), axis=1)
        if quat is None or model.orientation is None:
            return e_p, None
        e_o: FloatArray = quat_angle(quat_multiply(quat_conjugate(model.orientation), quat))
        return e_p, e_o
    qc = mid + np.clip(wrap_angle(q - mid), -half, half)
    a, u0 = model.axis, model.reference
    v0 = cross(a, u0)
    p_hat = model.center + model.radius * (np.cos(qc)[:, None] * u0 + np.sin(qc)[:, None] * v0)
    e_p = np.linalg.norm(p - p_hat, axis=1)
    if quat is None or model.orientation is None:
        return e_p, None
    rel = quat_multiply(quat, quat_conjugate(model.orientation))
    twist = quat_from_axis_angle(np.broadcast_to(a, qc.shape + (3,)), qc)
    return e_p, quat_angle(quat_multiply(rel, quat_conjugate(twist)))
