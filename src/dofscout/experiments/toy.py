"""The toy world as an environment of the episode loop, and the data of the paper's Fig. 6.

Within one run every strategy meets the same world (same seed: common random
numbers), so strategies compare paired.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from dofscout.belief import BeliefConfig, SceneBelief
from dofscout.experiments.config import ToyWorldConfig
from dofscout.experiments.environment import IDENTIFY_FRACTION, Outcome, Score
from dofscout.observation import Observation
from dofscout.strategies import ActionSet, MeasurementModel
from dofscout.worlds.toy import make_toy_world

__all__ = [
    "PAPER_STRATEGIES",
    "ToyEnvironment",
    "FIG6_TOP_K",
    "belief_after_each_explored",
    "fig6_objects_shown",
    "fig6_summary",
    "true_type_accuracy",
    "world_seed",
]

PAPER_STRATEGIES: tuple[str, ...] = ("random", "round-robin", "max-entropy", "eig")
TYPE_NAMES = ("static", "revolute", "prismatic")
#: Fig. 6 keeps one value per object up to this many; beyond, the objects of
#: highest entropy and histograms over all.
FIG6_TOP_K = 20
#: Bins of Fig. 6's histograms.
FIG6_BINS = 40
#: Spawn key of the stream Fig. 6's rounds are drawn from (apart from the world's own).
FIG6_STREAM = 2**31 + 6


def toy_measurement_model(noise: float, theta_sd: float) -> MeasurementModel:
    """The toy world's own observation model, as the expected-change strategy assumes it."""
    return MeasurementModel(noise=noise, theta_cov=np.tile(theta_sd**2 * np.eye(3), (2, 1, 1)))


def true_type_accuracy(belief: SceneBelief, true_types: tuple[str, ...]) -> float:
    """Fraction of objects whose most probable type (static/revolute/prismatic) is right."""
    best = belief.most_probable_type()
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
        best = belief.most_probable_type()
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

    def perceive(self, belief: SceneBelief) -> None:
        """Nothing: the toy world's objects look alike."""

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

    Each run's world is explored ``times`` rounds, every object once per
    round (the order within a round does not matter: one object's
    observation changes only its own belief), all objects of a round drawn
    at once by :meth:`~dofscout.worlds.toy.ToyWorld.observe_each` from the
    run's own stream. The returned per-object values are means over runs:
    probabilities of the object and joint types (with nil), each entropy
    term, the total entropy and the expected change of entropy (Eq. 8)
    under the configured measure.
    """
    from dofscout.strategies import expected_change_of_entropy  # noqa: PLC0415 — keeps imports light

    config = world_config
    acc: dict[str, list[np.ndarray]] = {}
    names: tuple[str, ...] = ()
    model = toy_measurement_model(config.noise, config.theta_sd)
    for run in range(runs):
        wseed = world_seed(seed, run)
        world = make_toy_world(
            config.world, noise=config.noise, theta_sd=config.theta_sd, seed=wseed
        )
        rng = np.random.default_rng(np.random.SeedSequence(wseed, spawn_key=(FIG6_STREAM,)))
        names = world.names
        belief = SceneBelief(world.names, belief_config)
        for _ in range(times):
            o = world.observe_each(rng)
            belief.update_each(o.outcome - 1, o.theta_mean, o.theta_sd**2 * np.eye(3))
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


def fig6_objects_shown(fig6: dict[str, Any], top_k: int = FIG6_TOP_K) -> np.ndarray:
    """Indices of the objects Fig. 6 shows one by one: all, or the ``top_k`` of highest entropy.

    Returns:
        shape (min(n, top_k),), in index order when all fit, else by
        decreasing total entropy (ties: lower index first).
    """
    total = np.asarray(fig6["total"], dtype=float)
    if total.size <= top_k:
        return np.arange(total.size)
    top = np.argpartition(-total, top_k - 1)[:top_k]
    return top[np.lexsort((top, -total[top]))]


def fig6_summary(fig6: dict[str, Any], top_k: int = FIG6_TOP_K) -> dict[str, Any]:
    """Fig. 6's data as the summary keeps it (and the figure reads it).

    Up to ``top_k`` objects: ``fig6`` itself. Beyond: the per-object values
    of the ``top_k`` objects of highest total entropy only, ``n_objects``,
    and ``histograms`` of the total entropy and the expected change over
    every object (``edges`` shape (bins + 1,), ``counts`` shape (bins,)), so
    that the summary's size does not grow with the number of objects.
    """
    n = len(fig6["objects"])
    if n <= top_k:
        return fig6
    shown = fig6_objects_shown(fig6, top_k)
    out: dict[str, Any] = {"times": fig6["times"], "measure": fig6["measure"], "n_objects": n}
    for key, value in fig6.items():
        if isinstance(value, list) and len(value) == n:
            out[key] = [value[i] for i in shown.tolist()]
    histograms = {}
    for key in ("total", "eig"):
        counts, edges = np.histogram(np.asarray(fig6[key], dtype=float), bins=FIG6_BINS)
        histograms[key] = {"edges": edges.tolist(), "counts": counts.tolist()}
    out["histograms"] = histograms
    return out
