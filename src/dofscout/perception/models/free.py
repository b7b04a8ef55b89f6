"""A body on a smooth path that no one-DOF joint explains: the free model."""

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from dofscout.perception.models.base import Channels, Errors
from dofscout.perception.models.prismatic import PrismaticModel
from dofscout.perception.selection import legendre, unit_interval

__all__ = ["MONOTONE_ADVANCE", "FreeModel"]

FloatArray = NDArray[np.float64]
#: A smooth path runs one way along a line when its net advance along it is
#: at least this share of its travel along it.
MONOTONE_ADVANCE = 0.9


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

    @staticmethod
    def line_residuals(
        p: FloatArray, quat: FloatArray | None, orientation: FloatArray | None
    ) -> Channels:
        """Residual channels about the track's principal line through its mean position.

        The free path is scored about this line, not the EM's line, which a
        free path may leave mostly as outliers; q is the position along it [m].

        Args:
            p: shape (n, 3), [m].
            quat: shape (n, 4), or ``None``.
            orientation: the track's mean orientation shape (4,), or ``None``.
        """
        centre = p.mean(axis=0)
        axis = np.linalg.svd(p - centre, full_matrices=False)[2][0]
        return PrismaticModel(centre, axis, orientation).residuals(p, quat)

    @staticmethod
    def path_length(p: FloatArray, t: FloatArray, degree: int = 6) -> FloatArray:
        """Distance travelled along the track's smooth path in time, shape (n,) [m].

        The path is a Legendre polynomial of ``degree`` in time through the
        positions p shape (n, 3) at times t shape (n,) (least squares); the
        result is its arc length from the first pose, non-decreasing, so a
        path that swerves across its principal line is still a function of it.
        """
        n = p.shape[0]
        basis = np.column_stack([np.ones(n), legendre(unit_interval(t), min(degree, n - 1))])
        coef, *_ = np.linalg.lstsq(basis, p, rcond=None)
        step = np.linalg.norm(np.diff(basis @ coef, axis=0), axis=1)
        out: FloatArray = np.concatenate([[0.0], np.cumsum(step)])
        return out

    @staticmethod
    def path_coordinate(p: FloatArray, t: FloatArray, q: FloatArray, degree: int = 6) -> FloatArray:
        """The coordinate the free path is a function of, shape (n,) [m].

        ``q`` (the position along the track's principal line, shape (n,))
        where the track's smooth path in time (as in :meth:`path_length`)
        runs one way along the line — its net advance at least
        :data:`MONOTONE_ADVANCE` of its travel along it — else the
        distance travelled (:meth:`path_length`).
        """
        n = p.shape[0]
        basis = np.column_stack([np.ones(n), legendre(unit_interval(t), min(degree, n - 1))])
        coef, *_ = np.linalg.lstsq(basis, p, rcond=None)
        smooth = basis @ coef
        centred = p - p.mean(axis=0)
        along = (smooth - p.mean(axis=0)) @ np.linalg.svd(centred, full_matrices=False)[2][0]
        travel = float(np.sum(np.abs(np.diff(along))))
        if abs(float(along[-1] - along[0])) >= MONOTONE_ADVANCE * travel:
            return q
        return FreeModel.path_length(p, t, degree)

    @staticmethod
    def parameter_count(degree: int, *, with_orientation: bool) -> int:
        """Free parameters of a path of Legendre ``degree`` about the line.

        The line's own, the speed and step scale of q along it, and per degree
        the two position (and three orientation) coefficients of the path.
        """
        line = PrismaticModel.parameter_count("free", with_orientation=with_orientation)
        return line + 2 + (2 + (3 if with_orientation else 0)) * degree
