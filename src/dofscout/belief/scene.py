"""The belief over every object of a scene, stored as arrays (struct of arrays).

Per object i: O ∈ {static, movable} and J ∈ {revolute, prismatic} (or
{revolute, prismatic, free} when the configuration has a ``free`` prior)
given movable, each a categorical with pseudo-counts; θ_revolute and
θ_prismatic, each a Gaussian over (lower, upper, friction). J's nil value is
implied: P(J = nil) = P(O = static), P(J = k) = P(movable)·P(k | movable);
θ is nil under static and under free. This is the
one mutable object of the core; :meth:`SceneBelief.update` is its only
mutation, and :meth:`SceneBelief.copy` gives an independent belief.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace

import numpy as np
from numpy.typing import NDArray

from dofscout.belief.entropy import ENTROPY_MEASURES, EntropyMeasure, entropy_terms
from dofscout.belief.gaussian import conjugate_update
from dofscout.belief.kernels import entropy_kernel
from dofscout.errors import ConfigError
from dofscout.observation import ACTION_KINDS, JOINT_TYPES, MOTION_TYPES, Observation

__all__ = ["BeliefConfig", "SceneBelief"]

FloatArray = NDArray[np.float64]


def _default_theta_mean() -> tuple[float, float, float]:
    return (-1.0, 2.0, 0.0)


def _default_theta_sd() -> tuple[float, float, float]:
    return (1.09, 1.09, 1.09)


@dataclass(frozen=True)
class BeliefConfig:
    """Priors and entropy settings (defaults: the original code's values).

    Attributes:
        object_counts: prior pseudo-counts of (static, movable).
        joint_counts: prior pseudo-counts of (revolute, prismatic).
        free_count: prior pseudo-count of a free body (moves, but no one-DOF
            joint explains it); ``None`` leaves the type out, as the paper
            does.
        theta_mean: prior mean of (lower, upper, friction), both joint types.
        theta_sd: prior sd of (lower, upper, friction), both joint types.
        sigma_nil: sd of the narrow Gaussian that stands in for nil (paper Ĥ).
        delta: quantization resolution of (lower, upper, friction) (chain H).
        measure: the entropy measure, ``"paper"`` or ``"chain"``.
    """

    object_counts: tuple[float, float] = (1.0, 1.0)
    joint_counts: tuple[float, float] = (1.0, 1.0)
    free_count: float | None = None
    theta_mean: tuple[float, float, float] = field(default_factory=_default_theta_mean)
    theta_sd: tuple[float, float, float] = field(default_factory=_default_theta_sd)
    sigma_nil: float = 0.05
    delta: tuple[float, float, float] = (0.01, 0.01, 0.01)
    measure: EntropyMeasure = "paper"

    def __post_init__(self) -> None:
        if self.measure not in ENTROPY_MEASURES:
            raise ConfigError(
                f"unknown entropy measure {self.measure!r}; allowed: {', '.join(ENTROPY_MEASURES)}"
            )
        if min(self.object_counts) <= 0 or min(self.joint_counts) <= 0:
            raise ConfigError("prior pseudo-counts must be > 0")
        if self.free_count is not None and not self.free_count > 0:
            raise ConfigError(f"free_count must be > 0 or None, got {self.free_count}")
        if min(self.theta_sd) <= 0 or self.sigma_nil <= 0 or min(self.delta) <= 0:
            raise ConfigError("theta_sd, sigma_nil and delta must be > 0")

    @property
    def joint_prior(self) -> tuple[float, ...]:
        """The prior pseudo-counts over the motion types: ``joint_counts``, then ``free_count``."""
        return (*self.joint_counts, *(() if self.free_count is None else (self.free_count,)))


class SceneBelief:
    """Belief over n objects; arrays indexed by object.

    Attributes:
        names: the objects' names, in index order.
        config: the priors and entropy settings.
        object_counts: shape (n, 2), pseudo-counts of (static, movable).
        joint_counts: shape (n, K), pseudo-counts of (revolute, prismatic)
            and, with a ``free`` prior, free (K = 3).
        theta_mean: shape (n, 2, 3), mean of (lower, upper, friction) per joint.
        theta_cov: shape (n, 2, 3, 3), its covariance.
        theta_restitution: shape (n, 2), the restitution at the limits the
            last θ posterior of each joint was learned with (1 elastic, and
            where none was).
        joint_q: shape (n,), the last observed joint coordinate (NaN: unknown).
        no_motion_counts: shape (n,), the static counts added by no-motions
            (a later ``retract_no_motion`` takes them back).
        motion_counts: shape (n,), the motions observed (a prior's movable
            counts, such as a handle's, are not among them).
        action_outcomes: shape (n, len(ACTION_KINDS), 2), per kind of action
            the counts of (moved, did not move).
    """

    def __init__(self, names: list[str] | tuple[str, ...], config: BeliefConfig | None = None):
        if len(names) == 0:
            raise ConfigError("a scene belief needs at least one object")
        self.names: tuple[str, ...] = tuple(names)
        self.config = config if config is not None else BeliefConfig()
        n, c = len(self.names), self.config
        self.object_counts: FloatArray = np.tile(np.asarray(c.object_counts, float), (n, 1))
        self.joint_counts: FloatArray = np.tile(np.asarray(c.joint_prior, float), (n, 1))
        self.theta_mean: FloatArray = np.tile(np.asarray(c.theta_mean, float), (n, 2, 1))
        self.theta_cov: FloatArray = np.tile(
            np.diag(np.asarray(c.theta_sd, float) ** 2), (n, 2, 1, 1)
        )
        self.theta_restitution: FloatArray = np.ones((n, 2))
        self.joint_q: FloatArray = np.full(n, np.nan)
        self.no_motion_counts: FloatArray = np.zeros(n)
        self.motion_counts: FloatArray = np.zeros(n)
        self.action_outcomes: FloatArray = np.zeros((n, len(ACTION_KINDS), 2))

    def __len__(self) -> int:
        return len(self.names)

    def copy(self) -> SceneBelief:
        """An independent copy (arrays copied)."""
        other = SceneBelief.__new__(SceneBelief)
        other.names, other.config = self.names, self.config
        other.object_counts = self.object_counts.copy()
        other.joint_counts = self.joint_counts.copy()
        other.theta_mean = self.theta_mean.copy()
        other.theta_cov = self.theta_cov.copy()
        other.theta_restitution = self.theta_restitution.copy()
        other.joint_q = self.joint_q.copy()
        other.no_motion_counts = self.no_motion_counts.copy()
        other.motion_counts = self.motion_counts.copy()
        other.action_outcomes = self.action_outcomes.copy()
        return other

    def rows(self, objects: NDArray[np.intp]) -> SceneBelief:
        """An independent belief over the objects ``objects`` (repeats allowed), rows copied.

        Row j of the result is object ``objects[j]``'s belief (named after
        it), so that hypothetical updates of many candidate actions cost
        their own rows, not a copy of the whole scene each.
        """
        idx = np.asarray(objects, dtype=np.intp)
        other = SceneBelief.__new__(SceneBelief)
        other.names, other.config = tuple(self.names[i] for i in idx.tolist()), self.config
        other.object_counts = self.object_counts[idx]
        other.joint_counts = self.joint_counts[idx]
        other.theta_mean = self.theta_mean[idx]
        other.theta_cov = self.theta_cov[idx]
        other.theta_restitution = self.theta_restitution[idx]
        other.joint_q = self.joint_q[idx]
        other.no_motion_counts = self.no_motion_counts[idx]
        other.motion_counts = self.motion_counts[idx]
        other.action_outcomes = self.action_outcomes[idx]
        return other

    # -- marginals ---------------------------------------------------------
    def p_static(self) -> FloatArray:
        """Shape (n,), P(O = static)."""
        p: FloatArray = self.object_counts[:, 0] / self.object_counts.sum(axis=1)
        return p

    @property
    def motion_types(self) -> tuple[str, ...]:
        """The types of motion of J given movable (:data:`MOTION_TYPES`, or its joints only)."""
        return MOTION_TYPES[: self.joint_counts.shape[1]]

    def p_joint_given_movable(self) -> FloatArray:
        """Shape (n, K), P(J = k | movable) over :attr:`motion_types`."""
        p: FloatArray = self.joint_counts / self.joint_counts.sum(axis=1, keepdims=True)
        return p

    def p_joint(self) -> FloatArray:
        """Shape (n, 1 + K), the marginal of J over (nil, *motion_types); rows sum to 1."""
        ps = self.p_static()
        return np.concatenate([ps[:, None], (1.0 - ps)[:, None] * self.p_joint_given_movable()], 1)

    def most_probable_type(self) -> NDArray[np.intp]:
        """Shape (n,), each object's decided type: an index into (nil, *motion_types).

        The decision follows the belief's own hierarchy: static when
        P(static) ≥ ½ (an untouched object, as the prior has it), else the
        most probable J given movable. The argmax of the marginal
        :meth:`p_joint` would call an object static that has been seen moving
        once but whose motion type is split (P(static) = ⅓ after one motion
        of the paper's counts, against ⅓ · 2 / 2 = 0.29 for a free body on
        its free-type prior of ½), which no one reading the belief would.
        """
        k = 1 + np.argmax(self.p_joint_given_movable(), axis=1)
        out: NDArray[np.intp] = np.where(self.p_static() >= 0.5, 0, k).astype(np.intp)
        return out

    def theta_sd(self) -> FloatArray:
        """Shape (n, 2, 3), marginal sds of (lower, upper, friction) per joint."""
        sd: FloatArray = np.sqrt(np.diagonal(self.theta_cov, axis1=-2, axis2=-1))
        return sd

    # -- entropy -----------------------------------------------------------
    def entropy_terms(self, measure: EntropyMeasure | None = None) -> dict[str, FloatArray]:
        """The terms of each object's entropy (see :func:`dofscout.belief.entropy_terms`)."""
        c = self.config
        return entropy_terms(
            self.p_static(),
            self.p_joint_given_movable(),
            self.theta_sd(),
            measure=measure or c.measure,
            sigma_nil=c.sigma_nil,
            delta=np.asarray(c.delta),
        )

    def entropies(self, measure: EntropyMeasure | None = None) -> FloatArray:
        """Shape (n,), each object's entropy [nats] under ``measure`` (default: config's).

        Computed by the compiled kernel for the paper's two joint types;
        with ``free`` (scenes of a few hundred objects at most) by the NumPy
        :meth:`entropy_terms`, which is also the kernel's tested reference.
        """
        c = self.config
        if self.joint_counts.shape[1] != 2:
            return self.entropy_terms(measure)["total"]
        return entropy_kernel(
            self.object_counts,
            self.joint_counts,
            self.theta_sd(),
            measure=measure or c.measure,
            sigma_nil=c.sigma_nil,
            delta=np.asarray(c.delta, dtype=float),
        )

    def total_entropy(self, measure: EntropyMeasure | None = None) -> float:
        """Σ_i H(object i) [nats], the quantity the exploration minimises (Eq. 1)."""
        return float(self.entropies(measure).sum())

    # -- update ------------------------------------------------------------
    def update(self, obs: Observation) -> None:
        """Fuse one observation of one object (the only mutation of the belief).

        The action's outcome is counted per kind and the joint coordinate
        kept, whatever the outcome. A blocked push (no motion of an object
        seen moving before) changes no distribution. Not moved adds
        ``static_weight`` static counts. Moved adds one movable count, adds
        ``joint_evidence`` to the joint-type counts and, when parameters were
        measured, fuses them into θ of that joint: by a conjugate update with
        the measurement covariance, or by replacing θ with a posterior that
        was computed with the current θ as its prior.
        """
        i = obs.object
        if not 0 <= i < len(self.names):
            raise ConfigError(
                f"observation of object {i}; the belief has objects 0..{len(self) - 1}"
            )
        self._record_action(i, obs)
        if obs.blocked:
            # Held at a limit: no type evidence, but a limit measured where the
            # action left the joint, when the observation carries one.
            self._fuse_theta(i, obs)
            return
        if not obs.moved:
            w = float(obs.static_weight)
            if not (np.isfinite(w) and w >= 0.0):
                raise ConfigError(f"static_weight must be finite and >= 0, got {w}")
            self.object_counts[i, 0] += w
            self.no_motion_counts[i] += w
            return
        if obs.retract_no_motion:
            self.object_counts[i, 0] -= self.no_motion_counts[i]
            self.no_motion_counts[i] = 0.0
        self.object_counts[i, 1] += 1.0
        self.motion_counts[i] += 1.0
        evidence = self._evidence(obs.joint_evidence)
        if obs.recount_joint:
            # The motions themselves, not the movable counts less the prior's:
            # a prior added per object (a handle's) is no motion.
            motions = self.motion_counts[i]
            self.joint_counts[i] = np.asarray(self.config.joint_prior, float) + motions * evidence
        else:
            self.joint_counts[i] += evidence
        self._fuse_theta(i, obs)

    def _fuse_theta(self, i: int, obs: Observation) -> None:
        """Fuse the observation's θ measurement or posterior into θ of its joint, if any."""
        k = obs.theta_joint
        if k is None:
            return
        if obs.theta_mean is None or obs.theta_cov is None:
            raise ConfigError("theta_joint is set but theta_mean or theta_cov is missing")
        mean = np.asarray(obs.theta_mean, float)
        cov = np.asarray(obs.theta_cov, float)
        if (
            mean.shape != (3,)
            or cov.shape != (3, 3)
            or not (np.all(np.isfinite(mean)) and np.all(np.isfinite(cov)))
        ):
            raise ConfigError("theta_mean must be shape (3,) and theta_cov (3, 3), finite")
        if not 0.0 < obs.theta_restitution <= 1.0:
            raise ConfigError(
                f"theta_restitution: a coefficient in (0, 1], got {obs.theta_restitution!r}"
            )
        self.theta_restitution[i, k] = obs.theta_restitution
        if obs.theta_is_posterior:
            self.theta_mean[i, k], self.theta_cov[i, k] = mean, 0.5 * (cov + cov.T)
        else:
            self.theta_mean[i, k], self.theta_cov[i, k] = conjugate_update(
                self.theta_mean[i, k], self.theta_cov[i, k], mean, cov
            )

    def update_each(
        self, joint: NDArray[np.int64], theta_mean: FloatArray, theta_cov: FloatArray
    ) -> None:
        """Fuse one observation of every object at once: :meth:`update`, vectorized.

        The same as one :meth:`update` per object i with a one-count outcome
        (no action kind): ``joint[i] = -1`` did not move (one static count);
        ``joint[i] = k`` in {0, 1} moved as joint k (a movable count, one-hot
        evidence for k, and ``theta_mean[i]`` with covariance ``theta_cov``
        fused into θ_k by the conjugate update).

        Args:
            joint: shape (n,), -1 static, else the joint type measured.
            theta_mean: shape (n, 3), the measured (lower, upper, friction).
            theta_cov: shape (3, 3), their measurement covariance.
        """
        n = len(self.names)
        joint = np.asarray(joint)
        theta_mean = np.asarray(theta_mean, float)
        theta_cov = np.asarray(theta_cov, float)
        if joint.shape != (n,) or np.any((joint < -1) | (joint > 1)):
            raise ConfigError(f"joint must be shape ({n},) with values in -1, 0, 1")
        if theta_mean.shape != (n, 3) or theta_cov.shape != (3, 3):
            raise ConfigError(f"theta_mean must be shape ({n}, 3) and theta_cov (3, 3)")
        if not (np.all(np.isfinite(theta_mean)) and np.all(np.isfinite(theta_cov))):
            raise ConfigError("theta_mean and theta_cov must be finite")
        moved = joint >= 0
        self.object_counts[:, 0] += ~moved
        self.no_motion_counts += ~moved
        self.object_counts[:, 1] += moved
        self.motion_counts += moved
        for k in (0, 1):
            idx = np.flatnonzero(joint == k)
            self.joint_counts[idx, k] += 1.0
            self.theta_mean[idx, k], self.theta_cov[idx, k] = conjugate_update(
                self.theta_mean[idx, k], self.theta_cov[idx, k], theta_mean[idx], theta_cov
            )

    def update_rows(self, observations: list[Observation]) -> None:
        """Fuse observation j into object j, for every j: :meth:`update` per row, batched.

        The plain outcomes (a no-motion, or a motion with a measured θ fused
        by the conjugate update; no action kind, joint coordinate,
        retraction of no-motions or recount of motions) are
        fused with array operations; any other goes through :meth:`update`.
        Their ``object`` fields are ignored: the row is the position.
        """
        n = len(self.names)
        if len(observations) != n:
            raise ConfigError(f"update_rows needs {n} observations, got {len(observations)}")
        still, weight, moving, k_of, means, covs, evidence = [], [], [], [], [], [], []
        k_joint = self.joint_counts.shape[1]
        for j, obs in enumerate(observations):
            plain = (
                obs.action_kind is None
                and obs.joint_q is None
                and not obs.blocked
                and not obs.retract_no_motion
                and not obs.recount_joint
            )
            if plain and not obs.moved:
                still.append(j)
                weight.append(obs.static_weight)
                continue
            ev = obs.joint_evidence
            if (
                plain
                and obs.theta_joint in (0, 1)
                and not obs.theta_is_posterior
                and obs.theta_mean is not None
                and obs.theta_cov is not None
                and ev is not None
                and np.shape(ev) == (k_joint,)
                and np.shape(obs.theta_mean) == (3,)
                and np.shape(obs.theta_cov) == (3, 3)
            ):
                moving.append(j)
                k_of.append(obs.theta_joint)
                means.append(obs.theta_mean)
                covs.append(obs.theta_cov)
                evidence.append(ev)
                continue
            self.update(replace(obs, object=j))
        if still:
            w = np.asarray(weight, dtype=float)
            if not np.all(np.isfinite(w) & (w >= 0.0)):
                raise ConfigError("static_weight must be finite and >= 0")
            self.object_counts[np.asarray(still), 0] += w
            self.no_motion_counts[np.asarray(still)] += w
        if not moving:
            return
        idx, k = np.asarray(moving), np.asarray(k_of)
        ev_all = np.asarray(evidence, dtype=float)
        z, r = np.asarray(means, dtype=float), np.asarray(covs, dtype=float)
        if not (np.all(np.isfinite(ev_all)) and np.all(ev_all >= 0)):
            raise ConfigError(
                f"joint_evidence must be finite non-negative weights over {self.motion_types}"
            )
        if not (np.all(np.isfinite(z)) and np.all(np.isfinite(r))):
            raise ConfigError("theta_mean must be shape (3,) and theta_cov (3, 3), finite")
        self.object_counts[idx, 1] += 1.0
        self.motion_counts[idx] += 1.0
        self.joint_counts[idx] += ev_all
        self.theta_mean[idx, k], self.theta_cov[idx, k] = conjugate_update(
            self.theta_mean[idx, k], self.theta_cov[idx, k], z, r
        )

    def _evidence(self, joint_evidence: FloatArray) -> FloatArray:
        """The joint-type evidence over this belief's motion types (a missing free weight is 0)."""
        k = self.joint_counts.shape[1]
        evidence = np.asarray(joint_evidence, float)
        if evidence.ndim != 1 or not 2 <= evidence.size <= 3:
            raise ConfigError(f"joint_evidence must be 2 or 3 weights over {MOTION_TYPES}")
        if evidence.size > k:
            if evidence[k:].sum() > 0:
                raise ConfigError(
                    "joint_evidence weighs 'free', but this belief has no free type "
                    "(BeliefConfig.free_count is None)"
                )
            evidence = evidence[:k]
        elif evidence.size < k:
            evidence = np.concatenate([evidence, np.zeros(k - evidence.size)])
        if np.any(~np.isfinite(evidence)) or np.any(evidence < 0):
            raise ConfigError(
                f"joint_evidence must be finite non-negative weights over {self.motion_types}"
            )
        return evidence

    def _record_action(self, i: int, obs: Observation) -> None:
        """Count the action's outcome by kind and keep the joint coordinate it left."""
        if obs.action_kind is not None:
            if not 0 <= obs.action_kind < len(ACTION_KINDS):
                raise ConfigError(
                    f"action_kind {obs.action_kind}; allowed 0..{len(ACTION_KINDS) - 1}"
                )
            self.action_outcomes[i, obs.action_kind, 0 if obs.moved else 1] += 1.0
        if obs.joint_q is not None and np.isfinite(obs.joint_q):
            self.joint_q[i] = float(obs.joint_q)

    def to_dict(self) -> dict[str, object]:
        """The belief in the render's JSON schema (see ``dofscout.viz``)."""
        pj = self.p_joint()
        h = self.entropies()
        k_best = np.argmax(pj[:, 1:3], axis=1)
        objects = []
        for i, name in enumerate(self.names):
            k = int(k_best[i])
            m, sd = self.theta_mean[i, k], self.theta_sd()[i, k]
            objects.append(
                {
                    "name": name,
                    "p_static": float(pj[i, 0]),
                    "p_revolute": float(pj[i, 1]),
                    "p_prismatic": float(pj[i, 2]),
                    **({"p_free": float(pj[i, 3])} if pj.shape[1] > 3 else {}),
                    "entropy": float(h[i]),
                    "joint": JOINT_TYPES[k],
                    "lower": float(m[0]),
                    "upper": float(m[1]),
                    "friction": float(m[2]),
                    "lower_sd": float(sd[0]),
                    "upper_sd": float(sd[1]),
                    "friction_sd": float(sd[2]),
                }
            )
        prior = SceneBelief(self.names[:1], self.config).total_entropy()
        return {"measure": self.config.measure, "entropy_scale": prior, "objects": objects}
