"""A rotation about a fixed axis: the revolute model."""

import math
from dataclasses import dataclass
from typing import ClassVar

import numpy as np
from numpy.typing import NDArray
from scipy.special import log_ndtr

from dofscout.perception.circle_lm import revolute_lm, twist_aligned_orientation
from dofscout.perception.hypotheses import distinct_samples, perpendicular
from dofscout.perception.kernels import revolute_clamped_errors, revolute_errors_batch
from dofscout.perception.models.base import (
    Channels,
    Errors,
    JointModel,
    Score,
    Support,
    orientation_residual,
    perp_basis,
)
from dofscout.perception.rotations import (
    cross,
    norm,
    quat_axis_angle,
    quat_conjugate,
    quat_from_axis_angle,
    quat_multiply,
    quat_normalize,
    quat_twist_angle,
)
from dofscout.perception.selection import (
    RADIUS_PRIOR_LOG_SD,
    RADIUS_PRIOR_MEDIAN,
    radius_log_prior,
)

__all__ = [
    "RevoluteModel",
    "algebraic_circle",
    "refit_revolute",
    "revolute_errors",
    "revolute_hypotheses",
]

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.int64]
BoolArray = NDArray[np.bool_]
_FLAT_SAGITTA = 0.01  # fraction of σp below which a circle's bend is not seen


def revolute_errors(  # noqa: PLR0917 - mirrors the model's fields, in order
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
    """Errors of revolute hypotheses at the most likely angle of each pose (compiled).

    The model pose at angle q is position c + radius·(cos q·u0 + sin q·v0),
    v0 = axis × u0, and orientation Rot(axis, q)·r0. The angle of a pose
    combines the angle of its position about the axis and the twist of its
    orientation about it, weighted by their information (radius²/σp² and
    1/σo²): the linearised maximum-likelihood angle, so a part spinning about
    its own centre (radius 0) is still measured by its orientation. A NumPy
    reference lives with the tests.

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
    return revolute_errors_batch(
        center, axis, u0, radius, r0, p, quat, sigma_pos=sigma_pos, sigma_ori=sigma_ori
    )


# Radius of the flat circle over its chord: its sagitta is chord / 800, a line
# to any data, and its angles stay far from round-off.
_FLAT_RADIUS = 100.0


def _flat_circle(p: FloatArray) -> tuple[FloatArray, FloatArray, IntArray, BoolArray]:
    """One nearly straight circle through the track's two extreme positions.

    The revolute family contains circles as flat as one likes, so its best fit
    can never be worse than the straight line's; without this hypothesis two
    positions (or exactly collinear ones) leave no circle at all, and BIC
    would give a door probability 0 that the data cannot justify. Its
    complexity charge still makes the line preferred when nothing bends.

    Returns:
        ``(center (1, 3), axis (1, 3), first (1,), valid (1,))``.
    """
    mean = p.mean(axis=0)
    rel = p - mean
    direction = np.linalg.eigh(rel.T @ rel)[1][:, -1]
    along = rel @ direction
    i, j = int(np.argmin(along)), int(np.argmax(along))
    chord = p[j] - p[i]
    length = float(np.linalg.norm(chord))
    ok = length > 1e-9 * (1.0 + float(np.max(np.abs(p))))
    u = chord / length if ok else np.array([1.0, 0.0, 0.0])
    normal = perpendicular(u)
    radius = _FLAT_RADIUS * length
    offset = np.sqrt(max(radius**2 - 0.25 * length**2, 0.0))
    center = 0.5 * (p[i] + p[j]) + offset * normal
    return center[None], cross(u, normal)[None], np.array([i]), np.array([ok])


def revolute_hypotheses(
    p: FloatArray, quat: FloatArray | None, rng: np.random.Generator, h: int
) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray, FloatArray | None, BoolArray]:
    """Revolute hypotheses from drawn minimal sets.

    Circles through triples of positions and, with orientations, axes of
    relative rotations between pairs (half of the draws each), plus one
    nearly straight circle through the two extreme positions
    (:func:`_flat_circle`).

    Returns:
        ``(center (h, 3), axis (h, 3), u0 (h, 3), radius (h,), orientation
        (h, 4) or None, valid (h,))``; q = 0 at the first pose of each set.
    """
    n = p.shape[0]
    centers, axes, firsts, valids = [], [], [], []
    h_pairs = h // 2 if quat is not None and n >= 2 else 0
    if n >= 3 and h - h_pairs > 0:
        ijk = distinct_samples(rng, n, h - h_pairs, 3)
        a = p[ijk[:, 0]] - p[ijk[:, 2]]
        b = p[ijk[:, 1]] - p[ijk[:, 2]]
        axb = cross(a, b)
        s2 = (axb**2).sum(axis=1)
        a2, b2 = (a**2).sum(axis=1), (b**2).sum(axis=1)
        ok = s2 > 1e-12 * a2 * b2 + 1e-300
        num = cross(a2[:, None] * b - b2[:, None] * a, axb)
        centers.append(p[ijk[:, 2]] + num / (2.0 * np.maximum(s2, 1e-300))[:, None])
        axes.append(np.where(ok[:, None], axb / np.sqrt(np.maximum(s2, 1e-300))[:, None], 0.0))
        firsts.append(ijk[:, 0])
        valids.append(ok)
    if h_pairs > 0 and quat is not None:
        ij = distinct_samples(rng, n, h_pairs, 2)
        axis, angle = quat_axis_angle(quat_multiply(quat[ij[:, 1]], quat_conjugate(quat[ij[:, 0]])))
        ok = angle > 1e-6
        d = p[ij[:, 1]] - p[ij[:, 0]]
        d_perp = d - (d * axis).sum(axis=1, keepdims=True) * axis
        cot_half = 1.0 / np.tan(0.5 * np.maximum(angle, 1e-6))
        mid = 0.5 * (p[ij[:, 0]] + p[ij[:, 1]])
        centers.append(mid + 0.5 * cot_half[:, None] * cross(axis, d_perp))
        axes.append(axis)
        firsts.append(ij[:, 0])
        valids.append(ok)
    if n >= 2:
        flat_center, flat_axis, flat_first, flat_ok = _flat_circle(p)
        centers.append(flat_center)
        axes.append(flat_axis)
        firsts.append(flat_first)
        valids.append(flat_ok)
    if not centers:
        z = np.zeros((0, 3))
        return z, z, z, np.zeros(0), None if quat is None else np.zeros((0, 4)), np.zeros(0, bool)
    center = np.concatenate(centers)
    first = np.concatenate(firsts)
    valid: BoolArray = np.concatenate(valids)
    axis = np.concatenate(axes)
    axis = np.where(valid[:, None], axis, [0.0, 0.0, 1.0])
    rel = p[first] - center
    radial = rel - (rel * axis).sum(axis=1, keepdims=True) * axis
    radius = norm(radial)
    u0 = np.where(
        (radius > 1e-12)[:, None], radial / np.maximum(radius, 1e-300)[:, None], perpendicular(axis)
    )
    valid &= np.isfinite(center).all(axis=1) & np.isfinite(radius)
    center = np.where(valid[:, None], center, p[first])
    return center, axis, u0, radius, None if quat is None else quat[first], valid


@dataclass(frozen=True)
class RevoluteModel(JointModel):
    """A rotation about a fixed axis.

    Attributes:
        center: shape (3,), centre of the circle the body origin moves on [m].
        axis: shape (3,), unit; q grows by the right-hand rule about it.
        radius: distance of the body origin from the axis [m].
        reference: shape (3,), unit radial direction of the body at q = 0.
        orientation: shape (4,), orientation at q = 0, or ``None``.
        sigma_pos: position noise used to weigh position against
            orientation when projecting [m].
        sigma_ori: orientation noise, ditto [rad].
    """

    center: FloatArray
    axis: FloatArray
    radius: float
    reference: FloatArray
    orientation: FloatArray | None = None
    sigma_pos: float = 0.005
    sigma_ori: float = 0.05

    name: ClassVar[str] = "revolute"
    dof: ClassVar[int] = 1
    sturm_parameters: ClassVar[int] = 9
    #: free parameters: the axis line (4), the circle's height along it (1) and radius (1)
    #: and, with orientations, the part's orientation at q = 0 (3); the radial direction at q
    #: = 0 only sets where q = 0. The notes' 9 counts the gauge and, without orientations, the
    #: unobserved orientation: a circle there would cost only one parameter more than a line
    #: although it has two more to bend with.
    free_parameters: ClassVar[tuple[int, int]] = (6, 9)
    periodic: ClassVar[bool] = True

    def errors(self, p: FloatArray, quat: FloatArray | None = None) -> Errors:
        """``(e_p, e_o, q)`` of poses p shape (n, 3), quat shape (n, 4); each (n,)."""
        r0 = None if self.orientation is None else self.orientation[None]
        e_p, e_o, q = revolute_errors(
            self.center[None],
            self.axis[None],
            self.reference[None],
            np.array([self.radius]),
            r0,
            p,
            quat,
            sigma_pos=self.sigma_pos,
            sigma_ori=self.sigma_ori,
        )
        return e_p[0], None if e_o is None else e_o[0], q[0]

    def residuals(
        self, p: FloatArray, quat: FloatArray | None = None, *, by_twist: bool = False
    ) -> Channels:
        """Residual channels (:data:`Channels`): the latent angle absorbs one dimension a pose.

        By default the angle is the position's about the axis, which absorbs
        the tangential error: the channels are the axial and radial position
        error and the whole orientation error. With ``by_twist`` (and
        orientations) it is the orientation's twist about the axis: the
        channels are the whole position error (axial, radial, tangential)
        and the orientation error ⊥ the axis — the better reading for a
        part turning about its own centre.
        """
        v0 = cross(self.axis, self.reference)
        rel = p - self.center
        q = np.arctan2(rel @ v0, rel @ self.reference)
        twist_read = by_twist and quat is not None and self.orientation is not None
        if twist_read:
            assert quat is not None and self.orientation is not None  # noqa: S101 - twist_read
            rot_rel = quat_multiply(quat, quat_conjugate(self.orientation))
            q = quat_twist_angle(rot_rel, np.broadcast_to(self.axis, (p.shape[0], 3)))
        radial = np.cos(q)[:, None] * self.reference + np.sin(q)[:, None] * v0
        res = rel - self.radius * radial
        cols = [res @ self.axis, (res * radial).sum(axis=1)]
        if twist_read:
            cols.append((res * cross(self.axis, radial)).sum(axis=1))
        comps: FloatArray = np.stack(cols, axis=1)
        model_quat = None
        if self.orientation is not None:
            twist = quat_from_axis_angle(np.broadcast_to(self.axis, (q.size, 3)), q)
            model_quat = quat_multiply(twist, self.orientation)
        ori = orientation_residual(model_quat, quat)
        if twist_read and ori is not None:
            ori = ori @ perp_basis(self.axis).T
        return comps, ori, q

    @classmethod
    def best_hypothesis(
        cls,
        p: FloatArray,
        quat: FloatArray | None,
        *,
        rng: np.random.Generator,
        h: int,
        score: Score,
        sigma_pos: float,
        sigma_ori: float,
    ) -> "RevoluteModel | None":
        """The best of ``h`` circle hypotheses from minimal sets (see :class:`JointModel`)."""
        center, axis, u0, radius, r0, valid = revolute_hypotheses(p, quat, rng, h)
        if not valid.any():
            return None
        e_p, e_o, _ = revolute_errors(
            center, axis, u0, radius, r0, p, quat, sigma_pos=sigma_pos, sigma_ori=sigma_ori
        )
        ll = np.where(valid, score(e_p, e_o), -np.inf)
        i = int(np.argmax(ll))
        return RevoluteModel(
            center[i], axis[i], float(radius[i]), u0[i], None if r0 is None else r0[i],
            sigma_pos, sigma_ori,
        )  # fmt: skip

    def refit(
        self, p: FloatArray, quat: FloatArray | None, w: FloatArray, max_steps: int
    ) -> "RevoluteModel":
        """Levenberg–Marquardt refit (:func:`refit_revolute`)."""
        return refit_revolute(p, quat, w, self, max_steps=max_steps)

    def canonical(
        self,
        p: FloatArray,
        quat: FloatArray | None,
        *,
        weights: FloatArray,
        reference: int,
        hint: FloatArray | None,
    ) -> "RevoluteModel":
        """The reference direction and orientation turned to the reference pose, the axis signed."""
        q_ref = float(self.errors(p, quat)[2][reference])
        a = self.axis
        u0 = np.cos(q_ref) * self.reference + np.sin(q_ref) * cross(a, self.reference)
        r0 = self.orientation
        if r0 is not None:
            r0 = quat_normalize(quat_multiply(quat_from_axis_angle(a, np.asarray(q_ref)), r0))
        shifted = RevoluteModel(self.center, a, self.radius, u0, r0, self.sigma_pos, self.sigma_ori)
        q = shifted.errors(p, quat)[2]
        flip = (hint @ a < 0.0) if hint is not None else (weights @ q < 0.0)
        if not flip:
            return shifted
        return RevoluteModel(self.center, -a, self.radius, u0, r0, self.sigma_pos, self.sigma_ori)

    @property
    def joint_axis(self) -> FloatArray:
        """The unit axis, shape (3,)."""
        return self.axis

    def restarts(self, p: FloatArray, w: FloatArray) -> tuple["RevoluteModel", ...]:
        """The algebraic circle (:func:`algebraic_circle`), where the weights give one."""
        alt = algebraic_circle(p, w, self)
        return () if alt is None else (alt,)

    def q_sigma(self, *, sigma_pos: float, sigma_ori: float, with_ori: bool) -> float:
        """Noise of one angle [rad].

        The angle is measured by the position (information radius²/σp²)
        and, with orientations, by the twist (1/σo²).
        """
        info = (self.radius / sigma_pos) ** 2 + (1.0 / sigma_ori**2 if with_ori else 0.0)
        return float(1.0 / math.sqrt(info)) if info > 0.0 else float(np.pi)

    def clamped_errors(
        self, p: FloatArray, quat: FloatArray | None, q: FloatArray, support: Support
    ) -> tuple[FloatArray, FloatArray | None]:
        """Errors ``(e_p, e_o)`` shape (n,) at q clamped to ``support`` [m], [rad] (compiled)."""
        return revolute_clamped_errors(
            self.center, self.axis, self.reference, self.radius, self.orientation, p, quat, q,
            support,
        )  # fmt: skip

    def readings(self, with_ori: bool) -> tuple[bool, ...]:
        """By position and, with orientations, by twist."""
        return (False, True) if with_ori else (False,)

    def selection_residuals(
        self,
        p: FloatArray,
        quat: FloatArray | None,
        orientation: FloatArray | None,
        *,
        by_twist: bool,
    ) -> Channels:
        """:meth:`residuals` read by position or twist."""
        return self.residuals(p, quat, by_twist=by_twist)

    def reading_log_jacobian(self, p: FloatArray, *, by_twist: bool) -> float:
        """Σ log(R / ρᵢ) by position (ρᵢ a pose's distance from the axis), else 0.

        Read by position, a pose's offset ⊥ the axis is taken to polar
        coordinates about it: the radial error ρ − R and the angle φ, which
        the reading scores in metres along the arc as R·φ. The tangential
        position error is ρ·δφ, so the density of the positions is that of
        the channels times R/ρ a pose: about 1 for a door whose poses lie on
        its circle, but a circle of a few millimetres through a track that
        strays by centimetres would read the tangential error shrunk by
        ρ/R (a free body's slide read as a 4 mm door gained 580 nats so).
        By twist the channels are the position's components in the
        circle's frame: 0.
        """
        if by_twist or not self.radius > 0.0:
            return 0.0
        rel = p - self.center
        perp = rel - np.outer(rel @ self.axis, self.axis)
        rho = np.maximum(np.sqrt(np.sum(perp * perp, axis=1)), 1e-12)
        return float(np.sum(np.log(self.radius / rho)))

    def twin_angle(self, channels: Channels, *, by_twist: bool) -> FloatArray | None:
        """With orientations, the twist's angle minus the position's (read by twist, the reverse).

        A pose measures its angle twice, by its position (φ, noise σp/R) and
        by its twist (ψ, noise σo). Either reading keeps their difference
        d = ψ − φ as a residual (the twist's, or the tangential position's),
        so its coordinate along the joint must be the part of the two that d
        is independent of: the information-weighted mean
        c = φ + w·d, w = σo⁻²/(R²σp⁻² + σo⁻²), whose noise is
        1/√(R²/σp² + 1/σo²) (the change from (φ, ψ) to (c, d) has Jacobian 1).
        The reading's own angle shares its noise with d, and the two scored
        as independent count that noise twice: the door pays
        ½·log(1 + σp²/(R²·σo²)) nats a pose that a drawer, whose orientation
        does not depend on where it is, does not (0.17 nats at R = 0.2 m,
        σp = 2.5 mm, σo = 0.02 rad: a 12° door of 196 poses read as a
        drawer). c is also the argument of the warp: a warp of the reading's
        own noisy angle regresses d on that angle's noise, which d shares
        (a fixed part's revolute reading gained 35 nats so, and fixed parts
        were read as doors). The selection weighs the two
        (:class:`~dofscout.perception.models.Reading`).
        """
        pos, ori, _ = channels
        if ori is None or self.orientation is None or not self.radius > 0.0:
            return None
        if by_twist:  # the tangential position error is R·(φ − ψ)
            out: FloatArray = pos[:, 2] / self.radius
            return out
        twist: FloatArray = ori @ self.axis  # the twist error about the axis, ψ − φ
        return twist

    flat_limit: ClassVar[str | None] = "prismatic"

    @classmethod
    def flat_log_mass(cls, extent: float, bend: float, turn: float | None) -> float:
        """Log prior mass of radii that neither bow nor turn the track resolvably.

        A circle through a track of length L bows it by L²/(8·r) and turns
        the part by L/r: radii over L²/(8·bend) and L/turn are a straight
        line to the data. The mass is that of the radius prior
        (:func:`~dofscout.perception.selection.radius_log_prior`).
        """
        if not (extent > 0.0 and bend > 0.0):
            return 0.0
        z = np.log(_flat_radius(extent, bend, turn) / RADIUS_PRIOR_MEDIAN) / RADIUS_PRIOR_LOG_SD
        return float(log_ndtr(-z))

    def resolved_from_flat(self, extent: float, bend: float, turn: float | None) -> bool:
        """Whether the radius is under the flattest one the data resolve (:meth:`flat_log_mass`)."""
        if not (extent > 0.0 and bend > 0.0):
            return False
        return bool(self.radius < _flat_radius(extent, bend, turn))

    @property
    def track_scale(self) -> float:
        """The radius [m per rad]."""
        return self.radius

    def log_prior(self) -> float:
        """The radius prior (:func:`~dofscout.perception.selection.radius_log_prior`)."""
        return float(radius_log_prior(self.radius))


def _flat_radius(extent: float, bend: float, turn: float | None) -> float:
    """The smallest radius whose circle neither bows nor turns a track resolvably [m]."""
    r_min = extent**2 / (8.0 * bend)
    if turn is not None and turn > 0.0:
        r_min = max(r_min, extent / turn)
    return float(r_min)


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
    if not (np.isfinite(center).all() and np.isfinite(axis).all() and np.isfinite(radius)):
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
        r0 = twist_aligned_orientation(
            p, quat, w, center=center, axis=axis, u0=u0, r0=r0, scale=(radius / sp) ** 2
        )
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
