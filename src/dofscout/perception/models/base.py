"""The protocol every joint model implements, and the helpers they share.

A joint model is a frozen dataclass of one hypothesis' parameters. Its class
draws hypotheses from minimal sample sets; an instance maps poses to their
errors, residual channels and joint coordinate q, refits itself to weighted
poses and puts itself in its canonical frame (q zero at the reference pose,
sign fixed). The estimator (:mod:`dofscout.perception.fitting`,
:mod:`dofscout.perception.articulation`) runs sample consensus, EM and
selection once over the registered models
(:data:`dofscout.perception.models.JOINT_MODELS`) through this protocol only.
"""

from abc import ABC, abstractmethod
from collections.abc import Callable
from dataclasses import dataclass
from typing import TYPE_CHECKING, ClassVar, Self

import numpy as np
from numpy.typing import NDArray

from dofscout.perception.kernels import orientation_errors, perp_pair, rotvec_relative

if TYPE_CHECKING:
    from dofscout.perception.config import FitConfig

__all__ = [
    "Channels",
    "Errors",
    "JointModel",
    "Reading",
    "Score",
    "orientation_error",
    "orientation_residual",
    "perp_basis",
    "wrap_angle",
]

FloatArray = NDArray[np.float64]
Errors = tuple[FloatArray, FloatArray | None, FloatArray]
#: Residual channels of one model: position residual components shape (n, c)
#: [m], orientation residual rotation vectors shape (n, 3) or ``None`` [rad],
#: and the joint coordinate q shape (n,).
Channels = tuple[FloatArray, FloatArray | None, FloatArray]
#: Sample-consensus score of error arrays ``(e_p, e_o)`` shape (H, n): the
#: log-likelihood of each hypothesis, shape (H,).
Score = Callable[[FloatArray, FloatArray | None], FloatArray]
#: (centre, half-width) of a traversed range of q [m or rad].
Support = tuple[float, float]


@dataclass(frozen=True)
class Reading:
    """One way the correlated selection reads a model's residuals.

    (:mod:`~dofscout.perception.selection` describes the likelihood.)

    Attributes:
        pos: shape (n, c), the position residual channels [m].
        ori: shape (n, co), the orientation residual channels [rad], or ``None``.
        q: shape (n,), where the body is along the joint, the argument of
            the warp's drift basis [m or rad]; ``None`` for a body that does
            not move (its drift is in time only).
        along: shape (n,), the coordinate along the joint in the units of
            the dimension it absorbs [m, or rad for ``twist``], whose motion
            the along-track likelihood scores; ``None`` without one.
        k: free parameters the selection charges ½·log n each.
        prior: log prior of the model's geometry over plausible mechanisms [nats].
        extent: length of the track [m]: a smooth warp bends a short track less.
        twist: ``along`` is the orientation's twist (its noise is σ_ori).
        fixed: shape (n, kf), a basis of unpenalised coefficients of every
            channel (a free path), or ``None``.
        twin: shape (n,), where the angle is measured twice (a revolute
            joint by position and by twist), the other measurement minus
            ``q`` [rad]; the selection then weighs the two into the
            coordinate along the joint (see :meth:`JointModel.twin_angle`);
            ``None`` without.
        combined: the radius [m] that turns ``twin``'s angle into metres
            along the arc, with ``twin``.
        log_jacobian: log of the Jacobian from the poses' positions to the
            reading's channels and coordinate [nats]
            (:meth:`JointModel.reading_log_jacobian`).
    """

    pos: FloatArray
    ori: FloatArray | None
    q: FloatArray | None
    along: FloatArray | None
    k: int
    prior: float = 0.0
    extent: float = 0.0
    twist: bool = False
    fixed: FloatArray | None = None
    twin: FloatArray | None = None
    combined: float = 0.0
    log_jacobian: float = 0.0


def wrap_angle(x: FloatArray) -> FloatArray:
    """Angles wrapped to (−π, π] [rad], same shape."""
    out: FloatArray = np.pi - np.mod(np.pi - x, 2.0 * np.pi)
    return out


def orientation_error(r0: FloatArray | None, quat: FloatArray | None) -> FloatArray | None:
    """Angles between orientations r0 shape (H, 4) and poses' shape (n, 4): (H, n) [rad].

    ``None`` without orientations on either side.
    """
    if r0 is None or quat is None:
        return None
    # |w| of conj(r0)·q is the quaternions' dot product d, the vector part's
    # norm √(1 − d²): one compiled pass over the (hypothesis, pose) pairs
    return orientation_errors(r0, quat)


def perp_basis(d: FloatArray) -> FloatArray:
    """Two unit vectors ⊥ unit ``d`` and each other, shape (2, 3).

    d × e_j for the axis e_j of d's smallest component, normalised, then d
    × that (compiled).
    """
    return perp_pair(d)


def orientation_residual(
    model_quat: FloatArray | None, quat: FloatArray | None
) -> FloatArray | None:
    """Rotation vectors of observed · model⁻¹, shape (n, 3) [rad] (compiled)."""
    if model_quat is None or quat is None:
        return None
    return rotvec_relative(quat, model_quat)


class JointModel(ABC):
    """One joint model: its parameters (the dataclass fields) and what the estimator asks of it.

    Class attributes:
        name: the type's key in results ("rigid", "prismatic", "revolute").
        dof: degrees of freedom of the joint (0 or 1).
        periodic: q is an angle, wrapped to (−π, π].
        sturm_parameters: the reference notes' parameter count.
        free_parameters: the free parameters (positions only, with orientations).
        joint_coordinate: q is the configuration of a joint, reported and
            projected; a free body's q is only where it is along its path.
    """

    name: ClassVar[str]
    dof: ClassVar[int]
    periodic: ClassVar[bool] = False
    #: the reference notes' parameter count k (Sturm et al.)
    sturm_parameters: ClassVar[int]
    #: free parameters from positions only and with orientations
    free_parameters: ClassVar[tuple[int, int]]
    #: q is a joint's configuration (False: a path parameter, not reported)
    joint_coordinate: ClassVar[bool] = True
    #: :meth:`refit` is the exact weighted least-squares geometry of the poses
    #: (a line's principal axis), not a local step from this model
    exact_refit: ClassVar[bool] = False

    @classmethod
    def configured(cls, config: "FitConfig") -> "type[JointModel] | None":
        """The model as the settings ask for it, or ``None`` when they leave it out."""
        return cls

    @classmethod
    def parameter_count(cls, scheme: str, *, with_orientation: bool) -> int:
        """Parameter count k of the model under a complexity scheme.

        ``scheme`` is one of
        :data:`~dofscout.perception.likelihood.COMPLEXITY_SCHEMES`: "sturm"
        is :attr:`sturm_parameters`; "free" and "bic" are
        :attr:`free_parameters`; "laplace" those and, for a moving model, the
        two ends of the traversed range that the latent prior of
        :func:`~dofscout.perception.likelihood.latent_occam_factor` is fitted
        to.
        """
        if scheme == "sturm":
            return cls.sturm_parameters
        extra = 2 * cls.dof if scheme == "laplace" else 0
        return cls.free_parameters[int(with_orientation)] + extra

    @classmethod
    @abstractmethod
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
    ) -> Self | None:
        """The best of ``h`` hypotheses from minimal sample sets of p shape (n, 3), quat (n, 4).

        Returns:
            The highest-scoring hypothesis, or ``None`` when the poses admit
            none (too few, degenerate).
        """

    @abstractmethod
    def errors(self, p: FloatArray, quat: FloatArray | None = None) -> Errors:
        """``(e_p, e_o, q)`` of poses p shape (n, 3), quat shape (n, 4); each (n,)."""

    @abstractmethod
    def residuals(self, p: FloatArray, quat: FloatArray | None = None) -> Channels:
        """Residual channels (:data:`Channels`) of poses p shape (n, 3), quat (n, 4)."""

    @abstractmethod
    def refit(self, p: FloatArray, quat: FloatArray | None, w: FloatArray, max_steps: int) -> Self:
        """The weighted least-squares model from this one; ``w`` shape (n,), inlier weights."""

    @abstractmethod
    def canonical(
        self,
        p: FloatArray,
        quat: FloatArray | None,
        *,
        weights: FloatArray,
        reference: int,
        hint: FloatArray | None,
    ) -> Self:
        """The same model with q zero at pose ``reference`` and its sign fixed.

        The sign follows ``hint`` (a direction, shape (3,)) when given, else
        makes the weighted mean q non-negative.
        """

    @property
    def joint_axis(self) -> FloatArray | None:
        """Unit direction or axis of the joint, shape (3,); ``None`` without one."""
        return None

    def restarts(self, p: FloatArray, w: FloatArray) -> tuple[Self, ...]:
        """Further starts for the positions-only refit besides this model (none by default)."""
        return ()

    def q_sigma(self, *, sigma_pos: float, sigma_ori: float, with_ori: bool) -> float:
        """Standard deviation of one pose's q from the noise [m or rad]."""
        return sigma_pos

    def clamped_errors(
        self, p: FloatArray, quat: FloatArray | None, q: FloatArray, support: Support
    ) -> tuple[FloatArray, FloatArray | None]:
        """Errors ``(e_p, e_o)`` shape (n,) of poses at q clamped to ``support`` [m], [rad]."""
        raise NotImplementedError(f"a {self.name} model has no joint coordinate to clamp")

    def readings(self, with_ori: bool) -> tuple[bool, ...]:
        """The ways the correlated selection reads q: by position (False), by twist (True)."""
        return (False,)

    def selection_residuals(
        self,
        p: FloatArray,
        quat: FloatArray | None,
        orientation: FloatArray | None,
        *,
        by_twist: bool,
    ) -> Channels:
        """Residual channels for the correlated selection.

        Args:
            p: shape (n, 3), [m].
            quat: shape (n, 4), or ``None``.
            orientation: the track's mean orientation shape (4,), for models
                whose orientation is fixed, or ``None``.
            by_twist: read q from the orientation's twist (see :meth:`readings`).
        """
        return self.residuals(p, quat)

    def selection_readings(
        self,
        p: FloatArray,
        quat: FloatArray | None,
        t: FloatArray,
        orientation: FloatArray | None,
    ) -> tuple[Reading, ...]:
        """The readings of the poses the correlated selection scores, one per :meth:`readings`.

        A moving model's coordinate along its joint is ``q`` times
        :attr:`track_scale` (an angle times the radius, or the twist itself);
        it charges its free parameters and the speed and step scale of its
        motion (two per DOF).

        Args:
            p: shape (n, 3), [m].
            quat: shape (n, 4), or ``None``.
            t: shape (n,), sample times.
            orientation: the track's mean orientation shape (4,), or ``None``.
        """
        with_ori = quat is not None
        k = self.parameter_count("free", with_orientation=with_ori) + 2 * self.dof
        out = []
        for by_twist in self.readings(with_ori):
            channels = self.selection_residuals(p, quat, orientation, by_twist=by_twist)
            pos, ori, q = channels
            arm = self.track_scale
            along = q if by_twist else q * arm
            extent = float(q.max() - q.min()) * arm
            twin = self.twin_angle(channels, by_twist=by_twist)
            jac = self.reading_log_jacobian(p, by_twist=by_twist)
            out.append(
                Reading(
                    pos, ori, q, along, k, self.log_prior(), extent, by_twist, None, twin, arm, jac
                )
            )
        return tuple(out)

    def reading_log_jacobian(self, p: FloatArray, *, by_twist: bool) -> float:
        """Log-Jacobian of the map from positions p shape (n, 3) to a reading's channels [nats].

        0 where the channels are the position's components in a frame (a
        rotation); a reading that measures a coordinate otherwise (an angle
        about an axis, in metres along the arc) says what that map does to
        the density of the positions.
        """
        return 0.0

    def twin_angle(self, channels: Channels, *, by_twist: bool) -> FloatArray | None:
        """The reading's other measurement of q minus its own, shape (n,), or ``None``.

        Args:
            channels: the reading's :meth:`selection_residuals`.
            by_twist: the reading's (see :meth:`readings`).
        """
        return None

    #: the simpler joint type this family holds as its flat limit, or ``None``
    flat_limit: ClassVar[str | None] = None

    @classmethod
    def flat_log_mass(cls, extent: float, bend: float, turn: float | None) -> float:
        """Log prior mass of the members the data cannot tell from :attr:`flat_limit`.

        Args:
            extent: length of the track [m].
            bend: the smallest bow of the track the data resolve [m].
            turn: the smallest turn of the orientation they resolve [rad], or
                ``None`` without orientations.
        """
        return -np.inf

    def resolved_from_flat(self, extent: float, bend: float, turn: float | None) -> bool:
        """Whether this member lies outside the region :meth:`flat_log_mass` weighs.

        Then its own score and the flat region's are disjoint parts of the
        family's evidence and add; else they overlap and the larger counts.
        Arguments as for :meth:`flat_log_mass`.
        """
        return False

    @property
    def track_scale(self) -> float:
        """Length of the track per unit of q [m per m or m per rad]."""
        return 1.0

    def log_prior(self) -> float:
        """Log prior density of the model's geometry over plausible mechanisms (0 by default)."""
        return 0.0
