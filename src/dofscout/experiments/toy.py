"""The toy world as an environment of the episode loop, and the data of the paper's Fig. 6.

Within one run every strategy meets the same world (same seed: common random
numbers), so strategies compare paired.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from dofscout.belief import BeliefConfig, SceneBelief
from dofscout.experiments.config import ToyWorldConfig
from dofscout.experiments.environment import Outcome, Score
from dofscout.observation import Observation
from dofscout.strategies import ActionSet, MeasurementModel
from dofscout.worlds.toy import make_toy_world

__all__ = [
    "IDENTIFY_FRACTION",
    "PAPER_STRATEGIES",
    "ToyEnvironment",
    "belief_after_each_explored",
    "true_type_accuracy",
    "world_seed",
]

PAPER_STRATEGIES: tuple[str, ...] = ("random", "round-robin", "max-entropy", "eig")
TYPE_NAMES = ("static", "revolute", "prismatic")
#: A learned limit counts as identified within this fraction of the true range.
IDENTIFY_FRACTION = 0.05


def toy_measurement_model(noise: float, theta_sd: float) -> MeasurementModel:
    """The toy world's own observation model, as the expected-change strategy assumes it."""
    return MeasurementModel(noise=noise, theta_cov=np.tile(theta_sd**2 * np.eye(3), (2, 1, 1)))


def true_type_accuracy(belief: SceneBelief, true_types: tuple[str, ...]) -> float:
    """Fraction of objects whose most probable type (static/revolute/prismatic) is right."""
    best = np.argmax(belief.p_joint(), axis=1)
    truth = np.array([TYPE_NAMES.index(t) for t in true_types])
    return float(np.mean(best == truth))


def world_seed(seed: int, run: int) -> int:
    """The world seed of one run, shared by every strategy of that run."""
    return int(np.random.SeedSequence(seed, spawn_key=(run,)).generate_state(1)[0])


class ToyEnvironment:
    """The toy world as an :class:`~dofscout.experiments.environment.Environment`.

    One sure action (``touch``) per object; the world's own observation model
    is the strategies' measurement model.
    """

    timed = False

    def __init__(self, config: ToyWorldConfig, *, seed: int, run: int) -> None:
        self.config = config
        self.world = make_toy_world(
            config.world, noise=config.noise, theta_sd=config.theta_sd, seed=world_seed(seed, run)
        )
        self._actions = ActionSet.one_per_object(len(self.world.names))
        self._model = toy_measurement_model(config.noise, config.theta_sd)
        truth = self.world.true_types()
        self._truth = np.array([TYPE_NAMES.index(t) for t in truth])
        theta = np.array([o.theta for o in self.world.objects], dtype=float)
        self._limits = theta[:, :2]

    @property
    def names(self) -> tuple[str, ...]:
        """The objects, in index order."""
        return self.world.names

    def candidate_actions(self, belief: SceneBelief) -> ActionSet:
        """One sure action per object."""
        return self._actions

    def act(self, actions: ActionSet, a: int, belief: SceneBelief) -> Outcome:
        """Observe the object of action ``a``."""
        return Outcome(self.world.observe(int(actions.object[a])))

    def peek(self, actions: ActionSet, a: int, belief: SceneBelief) -> Observation:
        """The observation :meth:`act` would give (the world's next draw)."""
        return self.world.peek(int(actions.object[a]))

    def measurement_model(self) -> MeasurementModel:
        """The toy world's own observation model."""
        return self._model

    def score(self, belief: SceneBelief) -> Score:
        """Type accuracy, and objects identified (type right; limits within 5 % of the range)."""
        pj = belief.p_joint()
        best = np.argmax(pj, axis=1)
        right = best == self._truth
        movable = self._truth > 0
        k = np.clip(self._truth - 1, 0, 1)
        learned = belief.theta_mean[np.arange(len(best)), k, :2]
        span = np.maximum(self._limits[:, 1] - self._limits[:, 0], 1e-9)
        close = np.all(np.abs(learned - self._limits) <= IDENTIFY_FRACTION * span[:, None], axis=1)
        ident = right & (~movable | close)
        return Score(
            type_accuracy=float(np.mean(right)), dof_identified=int(ident.sum()),
            dof_total=len(right),
        )  # fmt: skip

    def close(self) -> None:
        """Nothing to release."""


def belief_after_each_explored(
    world_config: ToyWorldConfig,
    *,
    runs: int,
    seed: int,
    belief_config: BeliefConfig,
    times: int = 5,
) -> dict[str, Any]:
    """The paper's Fig. 6 data: the belief once every object was explored ``times`` times.

    Each run's world is explored round robin for ``times × n`` steps; the
    returned per-object values are means over runs: probabilities of the
    object and joint types (with nil), each entropy term, the total entropy and
    the expected change of entropy (Eq. 8) under the configured measure.
    """
    from dofscout.strategies import expected_change_of_entropy  # noqa: PLC0415 — keeps imports light

    config = world_config
    acc: dict[str, list[np.ndarray]] = {}
    names: tuple[str, ...] = ()
    for run in range(runs):
        world = make_toy_world(
            config.world, noise=config.noise, theta_sd=config.theta_sd, seed=world_seed(seed, run)
        )
        names = world.names
        belief = SceneBelief(world.names, belief_config)
        for _ in range(times):
            for i in range(len(world.names)):
                belief.update(world.observe(i))
        model = MeasurementModel(
            noise=config.noise, theta_cov=np.tile(config.theta_sd**2 * np.eye(3), (2, 1, 1))
        )
        values = dict(belief.entropy_terms())
        pj = belief.p_joint()
        values.update(
            p_static=pj[:, 0],
            p_nil=pj[:, 0],
            p_revolute=pj[:, 1],
            p_prismatic=pj[:, 2],
            p_movable=1.0 - pj[:, 0],
            eig=expected_change_of_entropy(belief, model),
        )
        for key, v in values.items():
            acc.setdefault(key, []).append(np.asarray(v))
    return {
        "objects": list(names),
        "times": times,
        "measure": belief_config.measure,
        **{k: np.mean(v, axis=0).tolist() for k, v in acc.items()},
    }
