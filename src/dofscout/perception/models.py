"""Rigid, prismatic and revolute articulation models: projection and errors.

Each model maps a pose to its joint coordinate q and back. The batched
functions take H hypotheses at once (leading dimension H) against n poses and
return (H, n) arrays; the model classes wrap one hypothesis.

Joint coordinates are signed: a distance along the unit ``direction`` for a
prismatic joint [m], an angle about the unit ``axis`` by the right-hand rule
for a revolute one [rad], wrapped to (−π, π], zero at the model's reference
pose.
"""

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from dofscout.perception.kernels import revolute_errors_batch
from dofscout.perception.rotations import (
    cross,
    quat_conjugate,
    quat_from_axis_angle,
    quat_multiply,
    quat_twist_angle,
    rotvec_from_quat,
)

__all__ = [
    "FreeModel",
    "PrismaticModel",
    "RevoluteModel",
    "RigidModel",
    "prismatic_errors",
    "revolute_errors",
    "Channels",
    "rigid_errors",
    "wrap_angle",
]

FloatArray = NDArray[np.float64]
Errors = tuple[FloatArray, FloatArray | None, FloatArray]
#: Residual channels of one model: position residual components shape (n, c)
#: [m], orientation residual rotation vectors shape (n, 3) or ``None`` [rad],
#: and the joint coordinate q shape (n,).
Channels = tuple[FloatArray, FloatArray | None, FloatArray]


def wrap_angle(x: FloatArray) -> FloatArray:
    """Angles wrapped to (−π, π] [rad], same shape."""
    out: FloatArray = np.pi - np.mod(np.pi - x, 2.0 * np.pi)
    return out


def _orientation_error(r0: FloatArray | None, quat: FloatArray | None) -> FloatArray | None:
    if r0 is None or quat is None:
        return None
    # |w| of conj(r0)·q is the quaternions' dot product: one matrix product for
    # all (hypothesis, pose) pairs; the vector part's norm is √(1 − w²)
    d = np.minimum(np.abs(r0 @ quat.T), 1.0)
    out: FloatArray = 2.0 * np.arctan2(np.sqrt((1.0 - d) * (1.0 + d)), d)
    return out


def _perp_basis(d: FloatArray) -> FloatArray:
    """Two unit vectors ⊥ unit ``d`` and each other, shape (2, 3)."""
    helper = np.eye(3)[int(np.argmin(np.abs(d)))]
    e1 = cross(d, helper)
    e1 = e1 / np.linalg.norm(e1)
    out: FloatArray = np.stack([e1, cross(d, e1)])
    return out


def _orientation_residual(
    model_quat: FloatArray | None, quat: FloatArray | None
) -> FloatArray | None:
    """Rotation vectors of observed · model⁻¹, shape (n, 3) [rad]."""
    if model_quat is None or quat is None:
        return None
    return rotvec_from_quat(quat_multiply(quat, quat_conjugate(model_quat)))


def rigid_errors(
    position: FloatArray, r0: FloatArray | None, p: FloatArray, quat: FloatArray | None
) -> Errors:
    """Errors of rigid hypotheses.

    Args:
        position: shape (H, 3), [m].
        r0: shape (H, 4), the fixed orientation, or ``None``.
        p: shape (n, 3), observed positions [m].
        quat: shape (n, 4), observed orientations, or ``None``.

    Returns:
        ``(e_p, e_o, q)``: shape (H, n) each; ``e_o`` is ``None`` without
        orientations; q is all zeros.
    """
    e_p: FloatArray = np.linalg.norm(p[None] - position[:, None], axis=-1)
    return e_p, _orientation_error(r0, quat), np.zeros_like(e_p)


def prismatic_errors(
    origin: FloatArray,
    direction: FloatArray,
    r0: FloatArray | None,
    p: FloatArray,
    quat: FloatArray | None,
) -> Errors:
    """Errors of prismatic hypotheses; q = (p − origin)·direction.

    Args:
        origin: shape (H, 3), the pose at q = 0 [m].
        direction: shape (H, 3), unit.
        r0: shape (H, 4), the fixed orientation, or ``None``.
        p: shape (n, 3), [m].
        quat: shape (n, 4), or ``None``.

    Returns:
        ``(e_p, e_o, q)``, shape (H, n) each.
    """
    rel = p[None] - origin[:, None]
    q: FloatArray = np.einsum("hnk,hk->hn", rel, direction)
    perp = rel - q[..., None] * direction[:, None]
    e_p: FloatArray = np.linalg.norm(perp, axis=-1)
    return e_p, _orientation_error(r0, quat), q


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


@dataclass(frozen=True)
class RigidModel:
    """A fixed pose.

    Attributes:
        position: shape (3,), [m].
        orientation: shape (4,), scalar last, or ``None`` when fitted without.
    """

    position: FloatArray
    orientation: FloatArray | None = None

    def errors(self, p: FloatArray, quat: FloatArray | None = None) -> Errors:
        """``(e_p, e_o, q)`` of poses p shape (n, 3), quat shape (n, 4); each (n,)."""
        r0 = None if self.orientation is None else self.orientation[None]
        e_p, e_o, q = rigid_errors(self.position[None], r0, p, quat)
        return e_p[0], None if e_o is None else e_o[0], q[0]

    def residuals(self, p: FloatArray, quat: FloatArray | None = None) -> Channels:
        """Residual channels (:data:`Channels`): 3 position components, world frame."""
        rel: FloatArray = p - self.position
        return rel, _orientation_residual(self.orientation, quat), np.zeros(p.shape[0])


@dataclass(frozen=True)
class PrismaticModel:
    """A translation along a line.

    Attributes:
        origin: shape (3,), the position at q = 0 [m].
        direction: shape (3,), unit; q grows along it [m].
        orientation: shape (4,), the fixed orientation, or ``None``.
    """

    origin: FloatArray
    direction: FloatArray
    orientation: FloatArray | None = None

    def errors(self, p: FloatArray, quat: FloatArray | None = None) -> Errors:
        """``(e_p, e_o, q)`` of poses p shape (n, 3), quat shape (n, 4); each (n,)."""
        r0 = None if self.orientation is None else self.orientation[None]
        e_p, e_o, q = prismatic_errors(self.origin[None], self.direction[None], r0, p, quat)
        return e_p[0], None if e_o is None else e_o[0], q[0]

    def residuals(self, p: FloatArray, quat: FloatArray | None = None) -> Channels:
        """Residual channels (:data:`Channels`): the 2 components ⊥ the line."""
        rel = p - self.origin
        q: FloatArray = rel @ self.direction
        perp: FloatArray = rel @ _perp_basis(self.direction).T
        return perp, _orientation_residual(self.orientation, quat), q


@dataclass(frozen=True)
class RevoluteModel:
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
        cols = [res @ self.axis, np.sum(res * radial, axis=1)]
        if twist_read:
            cols.append(np.sum(res * cross(self.axis, radial), axis=1))
        comps: FloatArray = np.stack(cols, axis=1)
        model_quat = None
        if self.orientation is not None:
            twist = quat_from_axis_angle(np.broadcast_to(self.axis, (q.size, 3)), q)
            model_quat = quat_multiply(twist, self.orientation)
        ori = _orientation_residual(model_quat, quat)
        if twist_read and ori is not None:
            ori = ori @ _perp_basis(self.axis).T
        return comps, ori, q


@dataclass(frozen=True)
class FreeModel:
    """A body moving along a smooth path that no one-DOF joint explains.

    It has no axis and no joint coordinate: :meth:`errors` returns the
    distance from the track's mean position and NaN for q.

    Attributes:
        position: shape (3,), mean position of the track [m].
        degree: Legendre degree in time of the fitted path.
    """

    position: FloatArray
    degree: int

    def errors(self, p: FloatArray, quat: FloatArray | None = None) -> Errors:
        """``(e_p, None, q)`` of poses p shape (n, 3); q is NaN, each (n,)."""
        e_p: FloatArray = np.linalg.norm(p - self.position, axis=1)
        return e_p, None, np.full(p.shape[0], np.nan)
