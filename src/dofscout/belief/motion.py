"""Will an action move an object? The belief's prediction, from its joint state and history.

A closed drawer pushed inward does not move; pulled, it does. Before an
object was seen moving, nothing is known of its joint's geometry, so each
kind of action carries a Beta belief over its success, learned from the
object's own outcomes (prior: a pull, which grips and so can open a closed
mechanism either way, usually succeeds; a push only does where the
mechanism is free on the pushed side). Once the joint is known (a fitted
axis, hence the action's direction in the joint coordinate, and the current
coordinate q within the learned limits), the prediction is the probability
that the limit on the action's side lies beyond a small step from q.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray
from scipy.special import ndtr

from dofscout.belief.scene import SceneBelief
from dofscout.observation import ACTION_KINDS

__all__ = ["KIND_PRIOR", "MIN_STEP_FRACTION", "motion_probability"]

FloatArray = NDArray[np.float64]

#: Beta prior (successes, failures) of each kind moving a movable object,
#: before its joint is known.
KIND_PRIOR: dict[str, tuple[float, float]] = {
    "touch": (1e6, 1e-6),
    "push": (1.0, 1.0),
    "pull": (2.0, 0.5),
}
#: The smallest motion that counts, as a fraction of the learned range.
MIN_STEP_FRACTION = 0.03


def motion_probability(
    belief: SceneBelief,
    objects: NDArray[np.intp],
    kinds: NDArray[np.intp],
    direction: FloatArray,
    joint: NDArray[np.intp],
    *,
    outcomes: FloatArray | None = None,
) -> FloatArray:
    """P(the action moves object i | i is movable), for m candidate actions.

    Args:
        belief: the scene belief (joint coordinates, limits, outcome counts).
        objects: shape (m,), the acted-on objects.
        kinds: shape (m,), indices into :data:`ACTION_KINDS`.
        direction: shape (m,), the sign of the action's effect on the joint
            coordinate (+1, −1), or 0 where the joint's geometry is unknown.
        joint: shape (m,), the index of the believed joint type (into θ's
            first axis) used for the limits where ``direction`` is known.
        outcomes: shape (m, 2), the (moved, did not move) record that bears
            on each action (e.g. earlier actions at similar contacts); default
            the object's record of the action's kind.

    Returns:
        shape (m,), in (0, 1).
    """
    prior = np.array([KIND_PRIOR[k] for k in ACTION_KINDS])  # (kinds, 2)
    record = belief.action_outcomes[objects, kinds] if outcomes is None else outcomes
    counts = record + prior[kinds]
    p_kind = counts[:, 0] / counts.sum(axis=1)
    q = belief.joint_q[objects]
    known = (direction != 0) & np.isfinite(q)
    if not np.any(known):
        p_only: FloatArray = np.clip(p_kind, 1e-6, 1.0 - 1e-6)
        return p_only
    mean = belief.theta_mean[objects, joint]  # (m, 3)
    sd = np.sqrt(np.diagonal(belief.theta_cov[objects, joint], axis1=-2, axis2=-1))  # (m, 3)
    span = np.maximum(np.abs(mean[:, 1] - mean[:, 0]), 1e-3)
    step = MIN_STEP_FRACTION * span
    up = direction > 0
    limit = np.where(up, mean[:, 1], mean[:, 0])
    limit_sd = np.maximum(np.where(up, sd[:, 1], sd[:, 0]), 1e-6)
    room = np.where(up, limit - q - step, q - step - limit)
    p_geom = ndtr(room / limit_sd)
    p: FloatArray = np.clip(np.where(known, p_geom, p_kind), 1e-6, 1.0 - 1e-6)
    return p
