"""A fixed pose: the rigid model."""

from dataclasses import dataclass
from typing import ClassVar

import numpy as np
from numpy.typing import NDArray

from dofscout.perception.kernels import point_errors, quat_mean_jit
from dofscout.perception.models.base import (
    Channels,
    Errors,
    JointModel,
    Reading,
    Score,
    orientation_error,
    orientation_residual,
)

__all__ = [
    "RigidModel",
    "refit_rigid",
    "rigid_errors",
    "rigid_hypotheses",
]

FloatArray = NDArray[np.float64]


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
    e_p = point_errors(position, p)
    return e_p, orientation_error(r0, quat), np.zeros_like(e_p)


def rigid_hypotheses(
    p: FloatArray, quat: FloatArray | None, rng: np.random.Generator, h: int
) -> tuple[FloatArray, FloatArray | None]:
    """Rigid poses at ``h`` drawn observations: position (h, 3), orientation (h, 4)."""
    i = rng.integers(0, p.shape[0], size=h)
    return p[i], None if quat is None else quat[i]


@dataclass(frozen=True)
class RigidModel(JointModel):
    """A fixed pose.

    Attributes:
        position: shape (3,), [m].
        orientation: shape (4,), scalar last, or ``None`` when fitted without.
    """

    position: FloatArray
    orientation: FloatArray | None = None

    name: ClassVar[str] = "rigid"
    dof: ClassVar[int] = 0
    sturm_parameters: ClassVar[int] = 6
    #: free parameters: a position (3) and, with orientations, an orientation (3).
    free_parameters: ClassVar[tuple[int, int]] = (3, 6)

    def errors(self, p: FloatArray, quat: FloatArray | None = None) -> Errors:
        """``(e_p, e_o, q)`` of poses p shape (n, 3), quat shape (n, 4); each (n,)."""
        r0 = None if self.orientation is None else self.orientation[None]
        e_p, e_o, q = rigid_errors(self.position[None], r0, p, quat)
        return e_p[0], None if e_o is None else e_o[0], q[0]

    def residuals(self, p: FloatArray, quat: FloatArray | None = None) -> Channels:
        """Residual channels (:data:`Channels`): 3 position components, world frame."""
        rel: FloatArray = p - self.position
        return rel, orientation_residual(self.orientation, quat), np.zeros(p.shape[0])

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
    ) -> "RigidModel":
        """The best of ``h`` single-pose hypotheses (see :class:`JointModel`)."""
        pos, r0 = rigid_hypotheses(p, quat, rng, h)
        e_p, e_o, _ = rigid_errors(pos, r0, p, quat)
        i = int(np.argmax(score(e_p, e_o)))
        return RigidModel(pos[i], None if r0 is None else r0[i])

    def refit(
        self, p: FloatArray, quat: FloatArray | None, w: FloatArray, max_steps: int
    ) -> "RigidModel":
        """Weighted mean pose."""
        return refit_rigid(p, quat, w)

    def selection_residuals(
        self,
        p: FloatArray,
        quat: FloatArray | None,
        orientation: FloatArray | None,
        *,
        by_twist: bool,
    ) -> Channels:
        """Residual channels about the poses' mean position and ``orientation``."""
        return RigidModel(p.mean(axis=0), orientation).residuals(p, quat)

    def selection_readings(
        self,
        p: FloatArray,
        quat: FloatArray | None,
        t: FloatArray,
        orientation: FloatArray | None,
    ) -> tuple[Reading, ...]:
        """One reading: the three position channels about the mean, nothing moving along a joint."""
        pos, ori, _ = self.selection_residuals(p, quat, orientation, by_twist=False)
        k = self.parameter_count("free", with_orientation=quat is not None)
        return (Reading(pos, ori, None, None, k, self.log_prior()),)

    def canonical(
        self,
        p: FloatArray,
        quat: FloatArray | None,
        *,
        weights: FloatArray,
        reference: int,
        hint: FloatArray | None,
    ) -> "RigidModel":
        """Itself: q is zero everywhere."""
        return self


def refit_rigid(p: FloatArray, quat: FloatArray | None, w: FloatArray) -> RigidModel:
    """Weighted mean pose; ``w`` shape (n,), inlier weights."""
    position: FloatArray = (w @ p) / w.sum()
    return RigidModel(position, None if quat is None else quat_mean_jit(quat, w))
