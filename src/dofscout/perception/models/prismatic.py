"""A translation along a line: the prismatic model."""

from dataclasses import dataclass
from typing import ClassVar

import numpy as np
from numpy.typing import NDArray

from dofscout.perception.hypotheses import distinct_samples
from dofscout.perception.kernels import (
    line_clamped_errors,
    line_errors,
    principal_line,
    quat_mean_jit,
    relative_angle,
)
from dofscout.perception.models.base import (
    Channels,
    Errors,
    JointModel,
    Score,
    Support,
    orientation_error,
    orientation_residual,
    perp_basis,
)

__all__ = [
    "PrismaticModel",
    "prismatic_errors",
    "prismatic_hypotheses",
    "refit_prismatic",
]

FloatArray = NDArray[np.float64]
BoolArray = NDArray[np.bool_]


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
    e_p, q = line_errors(origin, direction, p)
    return e_p, orientation_error(r0, quat), q


def prismatic_hypotheses(
    p: FloatArray, quat: FloatArray | None, rng: np.random.Generator, h: int
) -> tuple[FloatArray, FloatArray, FloatArray | None, BoolArray]:
    """Lines through ``h`` drawn pairs of positions.

    Returns:
        ``(origin (h, 3), direction (h, 3), orientation (h, 4) or None,
        valid (h,))``; a pair of coincident positions is not valid.
    """
    ij = distinct_samples(rng, p.shape[0], h, 2)
    d = p[ij[:, 1]] - p[ij[:, 0]]
    norm = np.linalg.norm(d, axis=1)
    valid: BoolArray = norm > 1e-12
    direction = np.where(valid[:, None], d / np.maximum(norm, 1e-300)[:, None], [1.0, 0.0, 0.0])
    r0 = None if quat is None else quat[ij[:, 0]]
    return p[ij[:, 0]], direction, r0, valid


@dataclass(frozen=True)
class PrismaticModel(JointModel):
    """A translation along a line.

    Attributes:
        origin: shape (3,), the position at q = 0 [m].
        direction: shape (3,), unit; q grows along it [m].
        orientation: shape (4,), the fixed orientation, or ``None``.
    """

    origin: FloatArray
    direction: FloatArray
    orientation: FloatArray | None = None

    name: ClassVar[str] = "prismatic"
    dof: ClassVar[int] = 1
    sturm_parameters: ClassVar[int] = 8
    #: free parameters: a line — a unit direction (2) and its offset across it (2) — and, with
    #: orientations, a fixed orientation (3); the origin along the line only sets where q = 0,
    #: which the reference pose fixes.
    free_parameters: ClassVar[tuple[int, int]] = (4, 7)
    exact_refit: ClassVar[bool] = True

    def errors(self, p: FloatArray, quat: FloatArray | None = None) -> Errors:
        """``(e_p, e_o, q)`` of poses p shape (n, 3), quat shape (n, 4); each (n,)."""
        r0 = None if self.orientation is None else self.orientation[None]
        e_p, e_o, q = prismatic_errors(self.origin[None], self.direction[None], r0, p, quat)
        return e_p[0], None if e_o is None else e_o[0], q[0]

    def residuals(self, p: FloatArray, quat: FloatArray | None = None) -> Channels:
        """Residual channels (:data:`Channels`): the 2 components ⊥ the line."""
        rel = p - self.origin
        q: FloatArray = rel @ self.direction
        perp: FloatArray = rel @ perp_basis(self.direction).T
        return perp, orientation_residual(self.orientation, quat), q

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
    ) -> "PrismaticModel | None":
        """The best of ``h`` two-pose line hypotheses (see :class:`JointModel`)."""
        if p.shape[0] < 2:
            return None
        origin, direction, r0, valid = prismatic_hypotheses(p, quat, rng, h)
        # the hypotheses' distances compiled (kernels.line_errors): only their
        # scores' argmax is kept, so the chosen line is the same
        e_p = line_errors(origin, direction, p)[0]
        ll = np.where(valid, score(e_p, orientation_error(r0, quat)), -np.inf)
        i = int(np.argmax(ll))
        return PrismaticModel(origin[i], direction[i], None if r0 is None else r0[i])

    def refit(
        self, p: FloatArray, quat: FloatArray | None, w: FloatArray, max_steps: int
    ) -> "PrismaticModel":
        """Weighted principal axis (:func:`refit_prismatic`)."""
        return refit_prismatic(p, quat, w, self)

    def canonical(
        self,
        p: FloatArray,
        quat: FloatArray | None,
        *,
        weights: FloatArray,
        reference: int,
        hint: FloatArray | None,
    ) -> "PrismaticModel":
        """The origin moved to the reference pose's q, the direction signed."""
        q = self.errors(p, quat)[2]
        q_ref = float(q[reference])
        origin = self.origin + q_ref * self.direction
        q = q - q_ref
        flip = (hint @ self.direction < 0.0) if hint is not None else (weights @ q < 0.0)
        d = -self.direction if flip else self.direction
        return PrismaticModel(origin, d, self.orientation)

    @property
    def joint_axis(self) -> FloatArray:
        """The unit direction, shape (3,)."""
        return self.direction

    def clamped_errors(
        self, p: FloatArray, quat: FloatArray | None, q: FloatArray, support: Support
    ) -> tuple[FloatArray, FloatArray | None]:
        """Errors ``(e_p, e_o)`` shape (n,) at q clamped to ``support`` [m], [rad]."""
        mid, half = support
        e_p = line_clamped_errors(self.origin, self.direction, p, q, lo=mid - half, hi=mid + half)
        if quat is None or self.orientation is None:
            return e_p, None
        return e_p, relative_angle(quat, self.orientation)

    def selection_residuals(
        self,
        p: FloatArray,
        quat: FloatArray | None,
        orientation: FloatArray | None,
        *,
        by_twist: bool,
    ) -> Channels:
        """The line's residual channels with the track's mean orientation."""
        return PrismaticModel(self.origin, self.direction, orientation).residuals(p, quat)


def refit_prismatic(
    p: FloatArray, quat: FloatArray | None, w: FloatArray, previous: PrismaticModel
) -> PrismaticModel:
    """Weighted principal axis of the positions.

    It minimises the weighted squared distances to the line exactly; the
    direction keeps the sign of ``previous``.
    """
    mean, top, vec = principal_line(p, w)
    direction: FloatArray = vec if top > 1e-20 else previous.direction
    if direction @ previous.direction < 0.0:
        direction = -direction
    orientation = None if quat is None else quat_mean_jit(quat, w)
    return PrismaticModel(mean, direction, orientation)
