"""Information-driven strategies: max entropy (Eq. 9) and expected change (Eq. 8)."""

import numpy as np
from numpy.typing import NDArray

from dofscout.belief.entropy import hybrid_entropy
from dofscout.belief.gaussian import posterior_covariance
from dofscout.belief.kernels import eig_kernel
from dofscout.belief.scene import SceneBelief
from dofscout.strategies.base import (
    MeasurementModel,
    SelectionContext,
    Strategy,
    argmax_random_ties,
    register,
)

__all__ = [
    "ExpectedChangeStrategy",
    "MaxEntropyStrategy",
    "eig_reference",
    "expected_change_of_entropy",
    "outcome_probabilities",
]

FloatArray = NDArray[np.float64]


def outcome_probabilities(belief: SceneBelief, noise: float) -> FloatArray:
    """Predictive probabilities of (static, movable + revolute, movable + prismatic).

    The belief's predictive marginal, mixed with the uniform replacement of
    the observation-noise model: P(o) = (1 − noise)·P_belief(o) + noise / 3.

    Returns:
        shape (n, 3), rows summing to 1.
    """
    p: FloatArray = (1.0 - noise) * belief.p_joint() + noise / 3.0
    return p


def expected_change_of_entropy(belief: SceneBelief, model: MeasurementModel) -> FloatArray:
    """Eq. 8 for every object, by the compiled kernel (see :func:`eig_reference`).

    Returns:
        shape (n,), the expected decrease of each object's entropy [nats].
    """
    c = belief.config
    return eig_kernel(
        belief.object_counts,
        belief.joint_counts,
        belief.theta_cov,
        np.ascontiguousarray(model.theta_cov, dtype=float),
        float(model.noise),
        measure=c.measure,
        sigma_nil=c.sigma_nil,
        delta=np.asarray(c.delta, dtype=float),
    )


def eig_reference(belief: SceneBelief, model: MeasurementModel) -> FloatArray:
    """Eq. 8 for every object: H(b_i) − E_o[H(b_i | o)], computed exactly in NumPy.

    The three outcomes are enumerated with their predictive probabilities
    under the belief and the noise model, and each hypothetical belief is the
    very update :meth:`SceneBelief.update` applies: one count for the object
    type, a one-hot joint-type count, and θ_k's covariance contracted by the
    measurement covariance (neither entropy measure depends on θ's mean, so
    the measured value need not be enumerated). All objects and outcomes go
    through one vectorized entropy evaluation.

    Returns:
        shape (n,), the expected decrease of each object's entropy [nats].
    """
    c = belief.config
    n = len(belief)
    oc, jc = belief.object_counts, belief.joint_counts
    sd0 = belief.theta_sd()
    # Covariance of θ_k after one measurement of joint k, for k = rev, pris.
    post_var = np.diagonal(
        posterior_covariance(belief.theta_cov, model.theta_cov[None]), axis1=-2, axis2=-1
    )
    oc_s = oc + np.array([1.0, 0.0])
    oc_m = oc + np.array([0.0, 1.0])
    jc_r = jc + np.array([1.0, 0.0])
    jc_p = jc + np.array([0.0, 1.0])
    sd_r, sd_p = sd0.copy(), sd0.copy()
    sd_r[:, 0] = np.sqrt(post_var[:, 0])
    sd_p[:, 1] = np.sqrt(post_var[:, 1])
    o_all = np.concatenate([oc, oc_s, oc_m, oc_m])
    j_all = np.concatenate([jc, jc, jc_r, jc_p])
    sd_all = np.concatenate([sd0, sd0, sd_r, sd_p])
    h = hybrid_entropy(
        o_all[:, 0] / o_all.sum(axis=1),
        j_all / j_all.sum(axis=1, keepdims=True),
        sd_all,
        measure=c.measure,
        sigma_nil=c.sigma_nil,
        delta=np.asarray(c.delta),
    ).reshape(4, n)
    p = outcome_probabilities(belief, model.noise)
    expected: FloatArray = h[0] - (p.T * h[1:]).sum(axis=0)
    return expected


@register
class MaxEntropyStrategy(Strategy):
    """The object of highest entropy under the belief's measure (Eq. 9)."""

    name = "max-entropy"

    def select(self, belief: SceneBelief, rng: np.random.Generator, ctx: SelectionContext) -> int:
        """argmax_i H(b_i), ties at random."""
        return argmax_random_ties(belief.entropies(), rng, ctx.available)


@register
class ExpectedChangeStrategy(Strategy):
    """The object of largest expected decrease of entropy (Eq. 8)."""

    name = "eig"

    def select(self, belief: SceneBelief, rng: np.random.Generator, ctx: SelectionContext) -> int:
        """argmax_i of :func:`expected_change_of_entropy`, ties at random."""
        return argmax_random_ties(expected_change_of_entropy(belief, ctx.model), rng, ctx.available)
