"""A body on a smooth path that no one-DOF joint explains: the free model.

The model is a line (the track's principal line) and a smooth path about it:
the position across the line and, with orientations, the rotation vector of
the orientation away from a fixed one are Legendre polynomials of degree
:attr:`FreeModel.degree` (P1 … P_degree) in where the body is along the line,
mapped onto [−1, 1] over the stretch the track covers. It is fitted like any
joint model — lines through drawn pairs of poses, then EM whose M-step is
the weighted principal line and a weighted least-squares path — and scored
by the correlated selection about the track's principal line with the same
noise and drift as the joints, its path there a function of the distance
travelled along the track's smooth path in time (:meth:`FreeModel.path_length`),
unpenalised in the likelihood and charged ½·log n a coefficient. The
coordinate along the line is only where the body is on its path, not a
joint's configuration
(:attr:`~dofscout.perception.models.JointModel.joint_coordinate` is
``False``): a free fit reports no q and projects none.
"""

from dataclasses import dataclass
from functools import cache
from typing import TYPE_CHECKING, ClassVar

import numpy as np
from numpy.typing import NDArray

from dofscout.perception.kernels import free_errors, rotvec_relative
from dofscout.perception.models.base import (
    Channels,
    Errors,
    JointModel,
    Reading,
    Score,
    Support,
    perp_basis,
)
from dofscout.perception.models.prismatic import (
    PrismaticModel,
    prismatic_errors,
    prismatic_hypotheses,
    refit_prismatic,
)
from dofscout.perception.selection import legendre, unit_interval

if TYPE_CHECKING:
    from dofscout.perception.config import FitConfig

__all__ = ["FreeModel"]

FloatArray = NDArray[np.float64]


@dataclass(frozen=True)
class FreeModel(JointModel):
    """A body moving along a smooth path that no one-DOF joint explains.

    It has no axis and no joint coordinate.

    Attributes:
        origin: shape (3,), a point on the line [m].
        direction: shape (3,), unit direction of the line.
        across: shape (2, 3), unit directions ⊥ the line and each other.
        span: shape (2,), the lowest and highest position along the line
            [m] the path is defined over (held at its ends beyond them).
        path: shape (degree, 2), Legendre coefficients of the position
            across the line [m].
        orientation: shape (4,), the fixed orientation the path turns away
            from, or ``None`` without orientations.
        turn: shape (degree, 3), Legendre coefficients of the rotation
            vector away from ``orientation`` [rad], or ``None``.
    """

    origin: FloatArray
    direction: FloatArray
    across: FloatArray
    span: FloatArray
    path: FloatArray
    orientation: FloatArray | None = None
    turn: FloatArray | None = None

    name: ClassVar[str] = "free"
    dof: ClassVar[int] = 1
    joint_coordinate: ClassVar[bool] = False
    #: Legendre degree of the path (:meth:`configured` from ``FitConfig.free_degree``)
    degree: ClassVar[int] = 5
    #: free parameters: the line's (4, and a fixed orientation 3 with orientations) and per
    #: degree the two position (and three orientation) coefficients of the path
    free_parameters: ClassVar[tuple[int, int]] = (
        PrismaticModel.free_parameters[0] + 2 * degree,
        PrismaticModel.free_parameters[1] + 5 * degree,
    )
    #: the notes have no free model: its free parameters from positions
    sturm_parameters: ClassVar[int] = free_parameters[0]

    @classmethod
    def configured(cls, config: "FitConfig") -> "type[JointModel] | None":
        """The model of degree ``config.free_degree``; ``None`` (left out) at degree 0."""
        if config.free_degree == 0:
            return None
        return cls if config.free_degree == cls.degree else _of_degree(config.free_degree)

    def _s(self, q: FloatArray) -> FloatArray:
        return _unit(q, self.span)

    def _offsets(
        self, p: FloatArray, quat: FloatArray | None, q: FloatArray
    ) -> tuple[FloatArray, FloatArray | None]:
        """Position across the line (n, 2) and rotation vector (n, 3) off the path at q."""
        basis = legendre(self._s(q), self.degree)
        off: FloatArray = (p - self.origin) @ self.across.T - basis @ self.path
        if quat is None or self.orientation is None or self.turn is None:
            return off, None
        rv = rotvec_relative(quat, self.orientation)
        return off, rv - basis @ self.turn

    def errors(self, p: FloatArray, quat: FloatArray | None = None) -> Errors:
        """``(e_p, e_o, q)`` of poses p shape (n, 3), quat shape (n, 4); each (n,).

        q is the position along the line [m], the path's argument (compiled,
        :func:`~dofscout.perception.kernels.free_errors`; :meth:`residuals`
        is the NumPy reading of the same path).
        """
        return self._compiled(p, quat)

    def _compiled(
        self, p: FloatArray, quat: FloatArray | None, clamp: tuple[float, float] | None = None
    ) -> Errors:
        return free_errors(
            p, quat, origin=self.origin, direction=self.direction, across=self.across,
            span=self.span, path=self.path, orientation=self.orientation, turn=self.turn,
            clamp=(-np.inf, np.inf) if clamp is None else clamp,
        )  # fmt: skip

    def residuals(self, p: FloatArray, quat: FloatArray | None = None) -> Channels:
        """Residual channels (:data:`Channels`): the 2 components across the path."""
        q: FloatArray = (p - self.origin) @ self.direction
        off, rot = self._offsets(p, quat, q)
        return off, rot, q

    def clamped_errors(
        self, p: FloatArray, quat: FloatArray | None, q: FloatArray, support: Support
    ) -> tuple[FloatArray, FloatArray | None]:
        """Errors ``(e_p, e_o)`` shape (n,) with the path's stretch clamped to ``support``."""
        mid, half = support
        e_p, e_o, _ = self._compiled(p, quat, (mid - half, mid + half))
        return e_p, e_o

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
    ) -> "FreeModel | None":
        """The best of ``h // 4`` straight paths through drawn pairs of poses.

        (See :class:`JointModel`.) A straight start that EM then bends needs
        only one pair free of outliers: at 10 % outliers all of 25 pairs hold
        one with probability 0.19²⁵. All ``h`` pairs are drawn, so that the
        caller's generator ends where every model leaves it (callers that
        share it with other work see the same stream); a quarter is scored.
        ``None`` with too few poses to fit the path's coefficients against
        the noise (at most 3·degree + 6).
        """
        if p.shape[0] <= 3 * cls.degree + 6:
            return None
        drawn = prismatic_hypotheses(p, quat, rng, h)
        m = max(h // 4, 1)
        origin, direction, valid = drawn[0][:m], drawn[1][:m], drawn[3][:m]
        r0 = None if drawn[2] is None else drawn[2][:m]
        e_p, e_o, q = prismatic_errors(origin, direction, r0, p, quat)
        ll = np.where(valid, score(e_p, e_o), -np.inf)
        i = int(np.argmax(ll))
        d = direction[i]
        span = np.array([float(q[i].min()), float(q[i].max())])
        flat = np.zeros((cls.degree, 2))
        turn = None if r0 is None else np.zeros((cls.degree, 3))
        return cls(origin[i], d, perp_basis(d), span, flat, None if r0 is None else r0[i], turn)

    def refit(
        self, p: FloatArray, quat: FloatArray | None, w: FloatArray, max_steps: int
    ) -> "FreeModel":
        """The weighted principal line, then the weighted least-squares path about it."""
        prev = PrismaticModel(self.origin, self.direction, self.orientation)
        line = refit_prismatic(p, quat, w, prev)
        d = line.direction
        q = (p - line.origin) @ d
        inl = w > 0.5
        sel = q[inl] if np.count_nonzero(inl) >= 2 else q
        span = np.array([float(sel.min()), float(sel.max())])
        across = perp_basis(d)
        basis = legendre(_unit(q, span), self.degree)
        wb = basis * w[:, None]
        gram = wb.T @ basis + 1e-12 * np.eye(self.degree)
        rhs = (p - line.origin) @ across.T
        with_ori = quat is not None and line.orientation is not None
        if with_ori:
            assert quat is not None and line.orientation is not None  # noqa: S101 - with_ori
            rv = rotvec_relative(quat, line.orientation)
            rhs = np.column_stack([rhs, rv])
        coef = np.asarray(np.linalg.solve(gram, wb.T @ rhs), dtype=np.float64)
        turn = coef[:, 2:] if with_ori else None
        return type(self)(line.origin, d, across, span, coef[:, :2], line.orientation, turn)

    def canonical(
        self,
        p: FloatArray,
        quat: FloatArray | None,
        *,
        weights: FloatArray,
        reference: int,
        hint: FloatArray | None,
    ) -> "FreeModel":
        """The origin moved to the reference pose's place along the line, the direction signed.

        Flipping the direction maps s to −s, so the path's coefficient of
        P_k changes sign with k odd.
        """
        q = (p - self.origin) @ self.direction
        q_ref = float(q[reference])
        origin = self.origin + q_ref * self.direction
        span = self.span - q_ref
        q = q - q_ref
        flip = (hint @ self.direction < 0.0) if hint is not None else (weights @ q < 0.0)
        if not flip:
            return type(self)(
                origin, self.direction, self.across, span, self.path, self.orientation, self.turn
            )
        sign: FloatArray = np.where(np.arange(1, self.degree + 1) % 2 == 1, -1.0, 1.0)[:, None]
        turn = None if self.turn is None else self.turn * sign
        return type(self)(
            origin, -self.direction, self.across, -span[::-1], self.path * sign,
            self.orientation, turn,
        )  # fmt: skip

    @property
    def joint_axis(self) -> None:
        """``None``: a free body has no joint axis."""
        return None

    def selection_readings(
        self,
        p: FloatArray,
        quat: FloatArray | None,
        t: FloatArray,
        orientation: FloatArray | None,
    ) -> tuple[Reading, ...]:
        """The path about the scored poses' principal line (:meth:`line_residuals`).

        Its coefficients (Legendre in the distance travelled along the
        track's smooth path in time, :meth:`path_length`) are the reading's
        unpenalised basis; none with at most 3·degree + 6 poses. The path is
        a function of the smooth path's arc length, not of the measured
        position along the line: with the measured position as its argument,
        the noise along the line enters the path through its slope (a free
        body that turns 5 rad/m reads 2.5 mm of noise along the line as
        12 mrad of turn), and where the path swerves across the line as
        wide as it runs along it, the position along the line is no
        coordinate of it at all.
        """
        if p.shape[0] <= 3 * self.degree + 6:
            return ()
        pos, ori, q = self.line_residuals(p, quat, orientation)
        k = self.parameter_count("free", with_orientation=quat is not None) + 2 * self.dof
        path = legendre(unit_interval(self.path_length(p, t)), self.degree)
        return (Reading(pos, ori, q, q, k, 0.0, float(q.max() - q.min()), fixed=path),)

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


def _unit(q: FloatArray, span: FloatArray) -> FloatArray:
    """Positions q along the line mapped onto [−1, 1] over ``span``, held there beyond it."""
    lo, hi = float(span[0]), float(span[1])
    if not hi - lo > 1e-12:
        return np.zeros_like(q)
    out: FloatArray = np.minimum(np.maximum((2.0 * q - (lo + hi)) / (hi - lo), -1.0), 1.0)
    return out


@cache
def _of_degree(degree: int) -> type[FreeModel]:
    """The free model with a path of another Legendre degree."""
    line = PrismaticModel.free_parameters
    attrs = {
        "degree": degree,
        "sturm_parameters": line[0] + 2 * degree,
        "free_parameters": (line[0] + 2 * degree, line[1] + 5 * degree),
        "__doc__": f"The free model of degree {degree}.",
    }
    return dataclass(frozen=True)(type(f"FreeModel{degree}", (FreeModel,), attrs))
