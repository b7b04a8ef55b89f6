"""Information-driven strategies: max entropy (Eq. 9) and expected change (Eq. 8)."""

import numpy as np
from numpy.typing import NDArray

from dofscout.belief.entropy import hybrid_entropy
from dofscout.belief.gaussian import posterior_covariance
from dofscout.belief.kernels import eig_kernel
from dofscout.belief.scene import SceneBelief
from dofscout.strategies.base import (
    ActionSet,
    MeasurementModel,
    SelectionContext,
    Strategy,
    argmax_random_ties,
    register,
)

__all__ = [
    "ExpectedChangeStrategy",
    "InformationPerSecondStrategy",
    "MaxEntropyStrategy",
    "action_information",
    "eig_reference",
    "expected_change_of_entropy",
    "outcome_probabilities",
]

FloatArray = NDArray[np.float64]


def outcome_probabilities(belief: SceneBelief, noise: float) -> FloatArray:
    """Predictive probabilities of (static, movable + each motion type).

    The belief's predictive marginal, mixed with the uniform replacement of
    the observation-noise model: P(o) = (1 − noise)·P_belief(o) + noise / (1 + K).

    Returns:
        shape (n, 1 + K), rows summing to 1.
    """
    pj = belief.p_joint()
    p: FloatArray = (1.0 - noise) * pj + noise / pj.shape[1]
    return p


def expected_change_of_entropy(belief: SceneBelief, model: MeasurementModel) -> FloatArray:
    """Eq. 8 for every object, by the compiled kernel (see :func:`eig_reference`).

    With the free type (K = 3) the kernel does not apply and the NumPy
    enumeration of :func:`action_information` gives the same quantity.

    Returns:
        shape (n,), the expected decrease of each object's entropy [nats].
    """
    if belief.joint_counts.shape[1] != 2 or np.ndim(model.theta_cov) == 4:
        return _outcome_gain(belief, ActionSet.one_per_object(len(belief)), model)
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

    def select_action(
        self, belief: SceneBelief, rng: np.random.Generator, ctx: SelectionContext
    ) -> int:
        """argmax_a of :func:`action_information`, ties at random."""
        actions = ctx.action_set(len(belief))
        return argmax_random_ties(
            action_information(belief, actions, ctx.model), rng, _allowed(actions, ctx)
        )


def action_information(
    belief: SceneBelief, actions: ActionSet, model: MeasurementModel
) -> FloatArray:
    """Eq. 8 for every candidate action: the expected decrease of its object's entropy.

    An action on object i moves it with probability P(movable)·p_move (p_move
    alone where its object was seen moving, ``movable``); a motion is then
    read as in Eq. 8 (one movable count, a joint-type count, θ contracted). A
    no-motion outcome adds ``static_weight`` static counts (none for an object
    already seen moving), so an action predicted to be blocked is predicted to
    say little, except of the limit it presses into where the object rests at
    that end of its seen range (``stop_sd``).
    With ``p_move = static_weight = 1`` this is exactly
    :func:`expected_change_of_entropy` of the object, and that compiled
    kernel is used.

    Returns:
        shape (m,), the expected decrease of the acted-on object's entropy [nats].
    """
    if len(actions) == 0:
        return np.zeros(0)
    if actions.is_plain():
        per_object: FloatArray = expected_change_of_entropy(belief, model)[actions.object]
        return per_object
    return _outcome_gain(belief, actions, model)


def _outcome_gain(belief: SceneBelief, actions: ActionSet, model: MeasurementModel) -> FloatArray:
    """H(b_i) − E_o[H(b_i | o)] for each of m actions, in NumPy.

    A motion informs θ by the action's ``direction``: towards the upper
    limit it measures that limit and the friction (information weights
    (0, 1, 1) on (lower, upper, friction)), towards the lower one (1, 0, 1);
    of unknown direction it is either, with probability ½ each (a mixture of
    the two outcomes, not half a measurement of both); without directions, one
    full measurement (1, 1, 1). A weight w interpolates in information:
    1/σ'² = 1/σ² + w·(1/σ₁² − 1/σ²), σ₁ the full measurement's posterior.
    """
    c = belief.config
    delta = np.asarray(c.delta, dtype=float)
    oc, jc = belief.object_counts, belief.joint_counts
    sd0 = belief.theta_sd()
    i = actions.object
    stroke_info = _stroke_information(actions)
    post_var = _measured_variance(belief, actions, model, stroke_info)
    k_types = jc.shape[1]
    p_move, static_weight = actions.p_move, actions.static_weight
    m = i.size
    if actions.direction is None:
        branches = [(np.ones(m), np.ones(3))]
    else:
        d = actions.direction
        p_up = np.where(d > 0, 1.0, np.where(d < 0, 0.0, 0.5))
        branches = [(1.0 - p_up, np.array([1.0, 0.0, 1.0])), (p_up, np.array([0.0, 1.0, 1.0]))]
    var0 = sd0[i] ** 2  # (m, 2, 3)
    # Hypothetical beliefs per action: after a motion read as each motion type
    # k (in each direction branch), after a no-motion (the static count grows
    # by the action's weight), and as now.
    stalls = _stall_outcomes(actions, stroke_info)
    o_rows, j_rows, sd_rows = _moved_beliefs(
        (oc[i], jc[i], sd0[i]), (var0, post_var, stroke_info), branches, stalls
    )
    o_rows += [oc[i] + np.stack([static_weight, np.zeros(m)], axis=1), oc[i]]
    j_rows += [jc[i], jc[i]]
    sd_rows += [_stopped_sd(sd0[i], actions), sd0[i]]
    o_all, j_all, sd_all = np.concatenate(o_rows), np.concatenate(j_rows), np.concatenate(sd_rows)
    h = hybrid_entropy(
        o_all[:, 0] / o_all.sum(axis=1), j_all / j_all.sum(axis=1, keepdims=True), sd_all,
        measure=c.measure, sigma_nil=c.sigma_nil, delta=delta,
    ).reshape(-1, m)  # fmt: skip
    nb, ns = len(branches), len(stalls)
    h_branch = h[: nb * ns * k_types].reshape(nb, ns, k_types, m)
    h_moved = sum(
        p_b * p_s * h_branch[b, s]
        for b, (p_b, _) in enumerate(branches)
        for s, (p_s, _) in enumerate(stalls)
    )  # (K, m)
    h_nm, h0 = h[nb * ns * k_types], h[nb * ns * k_types + 1]
    p_m = oc[i, 1] / oc[i].sum(axis=1)
    if actions.movable is not None:  # seen moving: movable, whatever the counts say
        p_m = np.where(actions.movable, 1.0, p_m)
    p_k = jc[i] / jc[i].sum(axis=1, keepdims=True)
    p_moved_k = (p_m * p_move)[:, None] * p_k  # (m, K)
    p_nm = 1.0 - p_moved_k.sum(axis=1)
    # The noise model: an outcome is replaced by a uniform draw over the K + 1 readings.
    eps = float(model.noise)
    p_nm = (1.0 - eps) * p_nm + eps / (k_types + 1)
    p_moved_k = (1.0 - eps) * p_moved_k + eps / (k_types + 1)
    expected = p_nm * h_nm + (p_moved_k * h_moved.T).sum(axis=1)
    gain: FloatArray = h0 - expected
    return gain


def _stall_outcomes(actions: ActionSet, stroke_info: FloatArray) -> list[tuple[FloatArray, bool]]:
    """A stroke's motion's outcomes: (probability (m,), whether it stalled and measured its stop).

    A stroke's motion stalls at the stop (and measures it) with
    ``stall_p``, else measures nothing: two outcomes, not one measurement
    whose sd is stretched by 1/sqrt(stall_p). Information is logarithmic in
    the sd: a stroke that stalled once in 21 tries (a faucet's lever held by
    friction inside MuJoCo's soft stop) was still worth 3.4 nats, not 0.4,
    and took 33 of 40 steps.
    """
    m = len(actions)
    if actions.stall_p is None or not np.any(stroke_info > 0.0):
        return [(np.ones(m), True)]
    return [(actions.stall_p, True), (1.0 - actions.stall_p, False)]


def _moved_beliefs(
    now: tuple[FloatArray, FloatArray, FloatArray],
    variances: tuple[FloatArray, FloatArray, FloatArray],
    branches: list[tuple[FloatArray, FloatArray]],
    stalls: list[tuple[FloatArray, bool]],
) -> tuple[list[FloatArray], list[FloatArray], list[FloatArray]]:
    """The hypothetical (object counts, joint counts, θ sds) after each motion outcome.

    One per direction branch × stall outcome × motion type k, in that
    order: one movable count, one count of k, and θ of k contracted by the
    measurement (``variances``: the belief's (m, 2, 3), a full
    measurement's, and the stall's information (m, 2) on the branch's side)
    from the acted-on objects' (object counts, joint counts, θ sds) ``now``.
    """
    oc, jc, sd0 = now
    var0, post_var, stroke_info = variances
    k_types, n_theta = jc.shape[1], sd0.shape[1]
    o_rows, j_rows, sd_rows = [], [], []
    for _, w_theta in branches:
        measured = 1.0 / var0 + w_theta * (1.0 / post_var - 1.0 / var0)
        for _, stalled in stalls:
            info = measured.copy()
            if stalled:
                info[:, :, int(w_theta[1] > 0)] += stroke_info  # the stall, on the branch's side
            sd_meas = np.sqrt(1.0 / info)  # (m, 2, 3)
            for k in range(k_types):
                sd_k = sd0.copy()
                if k < n_theta:
                    sd_k[:, k] = sd_meas[:, k]
                o_rows.append(oc + np.array([0.0, 1.0]))
                j_rows.append(jc + np.eye(k_types)[k])
                sd_rows.append(sd_k)
    return o_rows, j_rows, sd_rows


def _measured_variance(
    belief: SceneBelief, actions: ActionSet, model: MeasurementModel, stroke_info: FloatArray
) -> FloatArray:
    """Shape (m, 2, 3): each action's θ variances after a full measurement of its motion.

    A stroke infers no dynamics (its motion informs only the limit it stalls
    at, which :func:`_outcome_gain` adds): its variances stay the belief's.
    """
    i = actions.object
    if np.ndim(model.theta_cov) == 4:
        meas = model.theta_cov[i if actions.model_row is None else actions.model_row]
    else:
        meas = model.theta_cov[None]
    cov = belief.theta_cov[i]
    post_var = np.diagonal(posterior_covariance(cov, meas), axis1=-2, axis2=-1)
    stroke = np.any(stroke_info > 0.0, axis=1)
    out: FloatArray = np.where(
        stroke[:, None, None], np.diagonal(cov, axis1=-2, axis2=-1), post_var
    )
    return out


def _stroke_information(actions: ActionSet) -> FloatArray:
    """Shape (m, 2), per joint type, the information of each action's stall (0: an impulse)."""
    if actions.stroke_sd is None:
        return np.zeros((len(actions), 2))
    out: FloatArray = 1.0 / actions.stroke_sd**2
    return out


def _stopped_sd(sd: FloatArray, actions: ActionSet) -> FloatArray:
    """θ's sds (m, 2, 3) after each action's no-motion: the limit it presses into, measured.

    An action whose object rests at the end of its seen range and that
    pushes it further that way is blocked by the stop there, and the blocked
    action measures that limit (``stop_sd``, fused as information) — the
    outcome the environment's no-motion reading gives. Elsewhere unchanged.
    """
    if actions.stop_sd is None or actions.direction is None:
        return sd
    out = sd.copy()
    rows = np.flatnonzero(np.isfinite(actions.stop_sd).any(axis=1) & (actions.direction != 0))
    side = (actions.direction[rows] > 0).astype(np.intp)
    for k in range(actions.stop_sd.shape[1]):
        s_k = sd[rows, k, side]
        out[rows, k, side] = 1.0 / np.sqrt(1.0 / s_k**2 + 1.0 / actions.stop_sd[rows, k] ** 2)
    return out


@register
class InformationPerSecondStrategy(Strategy):
    """The action of largest expected information per second of agent time.

    The paper's cost-aware future work: :func:`action_information` divided
    by the action's predicted travel and action time.
    """

    name = "eig-per-second"

    def select(self, belief: SceneBelief, rng: np.random.Generator, ctx: SelectionContext) -> int:
        """The object of the best action."""
        actions = ctx.action_set(len(belief))
        return int(actions.object[self.select_action(belief, rng, ctx)])

    def select_action(
        self, belief: SceneBelief, rng: np.random.Generator, ctx: SelectionContext
    ) -> int:
        """argmax_a of information / seconds, ties at random."""
        actions = ctx.action_set(len(belief))
        gain = action_information(belief, actions, ctx.model)
        score = gain / np.maximum(actions.seconds, 1e-3)
        return argmax_random_ties(score, rng, _allowed(actions, ctx))


def _allowed(actions: ActionSet, ctx: SelectionContext) -> NDArray[np.bool_] | None:
    if ctx.available is None:
        return None
    allowed: NDArray[np.bool_] = ctx.available[actions.object]
    return allowed
