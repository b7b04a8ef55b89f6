"""A body on a smooth path that no one-DOF joint explains: the free model."""

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from dofscout.perception.models.base import Errors

__all__ = ["FreeModel"]

FloatArray = NDArray[np.float64]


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

    @property
    def joint_axis(self) -> None:
        """``None``: a free body has no joint axis."""
        return None
