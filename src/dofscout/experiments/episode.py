"""The one episode loop: a strategy acting in an environment, one typed record per step.

:class:`Exploration` holds an episode's state (environment, belief, records)
and takes one action at a time — the Gymnasium environment drives it with
the agent's actions; :func:`run_episode` drives it with a strategy's. Both
give the same records for the same seed and choices.
"""

from __future__ import annotations

import time
import zlib
from dataclasses import dataclass, fields
from typing import Any

import numpy as np

from dofscout.belief import SceneBelief
from dofscout.errors import ConfigError, SceneError
from dofscout.experiments.config import EpisodeConfig
from dofscout.experiments.environment import Environment, Score, make_environment
from dofscout.observation import ACTION_KINDS
from dofscout.progress import progress
from dofscout.strategies import ActionSet, SelectionContext, Strategy, make_strategy

__all__ = ["Episode", "Exploration", "StepRecord", "run_episode", "strategy_rng"]

#: Strategies that need the world's peek (clairvoyant references).
CLAIRVOYANT = ("oracle", "oracle-identify")


@dataclass(frozen=True)
class StepRecord:
    """One step of an episode (step 0: the prior, before any action).

    Attributes:
        step: the step's index.
        object: the acted-on object's name (None at step 0).
        action: the action's kind (``touch``, ``push``, ``pull``).
        total_entropy: the belief's total entropy after the step [nats].
        object_entropy: each object's entropy after the step [nats].
        type_accuracy: fraction of objects whose most probable type is right.
        dof_identified: objects identified (see :class:`~dofscout.experiments.environment.Score`).
        dof_identified_raw: the same with the belief's limits as they are,
            without the simulator's soft-limit shift taken off (scenes).
        dof_total: objects scored.
        limit_error: mean error of the reached limits [fraction of range].
        axis_error_deg: mean axis error of the right-typed joints [deg].
        agent_seconds: the agent's simulated time of the step's action [s].
        predicted_p_move: the world's prediction that the action moves a movable object.
        predicted_seconds: the world's prediction of the agent time [s].
        force_world: the unit direction of the action's force (push or pull).
        handle: whether the action's contact was on a handle.
        stroke: whether the action was a stroke, held until the part stalled
            (scenes), not an impulse.
        stalled: for a stroke that moved the part, whether it stalled under
            the force (met a stop, which the stall then measured).
        also_moved: the other objects the sensor saw move during the action
            (a door coupled to the acted one, a cup knocked over), whose
            tracks and belief gained that motion (scenes); None where none did.
        wall_select: wall time of the strategy's decision [s].
        wall_update: wall time of the belief update [s].
        The other fields are the physical world's: what the action showed
        (``moved``, ``sim_seconds``), the stages' wall time (``wall_plan``,
        ``wall_push``, ``wall_fit``, ``wall_infer``), the articulation fit
        (``fit_type``, ``p_*``, ``fit_axis``) and the dynamics posterior
        (``inferred_joint``, limits and friction with their sd, sampler
        diagnostics); ``note`` says why parameters were not measured and
        ``error`` why an action failed.
    """

    step: int
    object: str | None
    total_entropy: float
    object_entropy: list[float]
    type_accuracy: float
    dof_identified: int
    dof_total: int
    action: str | None = None
    limit_error: float | None = None
    axis_error_deg: float | None = None
    dof_identified_raw: int | None = None
    agent_seconds: float | None = None
    predicted_p_move: float | None = None
    predicted_seconds: float | None = None
    force_world: list[float] | None = None
    handle: bool | None = None
    stroke: bool | None = None
    stalled: bool | None = None
    also_moved: list[str] | None = None
    wall_select: float | None = None
    wall_update: float | None = None
    moved: bool | None = None
    sim_seconds: float | None = None
    wall_plan: float | None = None
    wall_push: float | None = None
    wall_fit: float | None = None
    wall_infer: float | None = None
    note: str | None = None
    error: str | None = None
    fit_type: str | None = None
    p_rigid: float | None = None
    p_prismatic: float | None = None
    p_revolute: float | None = None
    p_free: float | None = None
    fit_axis: list[float] | None = None
    inferred_joint: str | None = None
    lower: float | None = None
    lower_sd: float | None = None
    upper: float | None = None
    upper_sd: float | None = None
    friction: float | None = None
    friction_sd: float | None = None
    mcmc_acceptance: float | None = None
    mcmc_ess_min: float | None = None

    def to_row(self) -> dict[str, Any]:
        """Plain dict (every field, for Parquet); shallow, the lists are shared."""
        return {name: getattr(self, name) for name in _FIELD_NAMES}


_FIELD_NAMES = tuple(f.name for f in fields(StepRecord))
_FIELDS = set(_FIELD_NAMES)


def strategy_rng(seed: int, run: int, strategy: str) -> np.random.Generator:
    """The strategy's own stream, keyed by its name so subsets of strategies do not shift it."""
    key = zlib.crc32(strategy.encode())
    return np.random.default_rng(np.random.SeedSequence(seed, spawn_key=(run, key)))


def _first_per_object_kind(actions: ActionSet) -> tuple[ActionSet, np.ndarray]:
    """The first action of each (object, kind, family): the clairvoyant references' candidates."""
    key = actions.object * len(ACTION_KINDS) + actions.kind
    if actions.family is not None:
        key = key * (int(actions.family.max(initial=0)) + 1) + actions.family
    _, first = np.unique(key, return_index=True)
    first = np.sort(first)
    return actions.subset(first), first


class Exploration:
    """The state of one episode, advanced one action at a time.

    Args:
        env: the environment.
        belief: the belief to update (its names must be the environment's).
    """

    def __init__(self, env: Environment, belief: SceneBelief) -> None:
        if tuple(belief.names) != tuple(env.names):
            raise ConfigError("the belief's objects are not the environment's")
        self.env, self.belief = env, belief
        env.perceive(belief)
        self.step_index = 0
        self.records: list[StepRecord] = [self._record(None, None, {})]
        self.actions: ActionSet = env.candidate_actions(belief)

    @property
    def done(self) -> bool:
        """Whether no action is left (every object unreachable)."""
        return len(self.actions) == 0

    def context(self, strategy: Strategy | None = None) -> tuple[SelectionContext, np.ndarray]:
        """The decision's context and the indices of its actions into :attr:`actions`."""
        actions, index = self.actions, np.arange(len(self.actions))
        peek = identified = None
        if strategy is not None and strategy.name in CLAIRVOYANT:
            actions, index = _first_per_object_kind(self.actions)

            def peek(a: int) -> Any:
                return self.env.peek(self.actions, int(index[a]), self.belief)

            def identified(b: SceneBelief) -> int:
                return self.env.score(b).dof_identified

        ctx = SelectionContext(
            step=self.step_index, model=self.env.measurement_model(), peek=peek,
            actions=actions, identified=identified,
        )  # fmt: skip
        return ctx, index

    def step(self, a: int, *, wall_select: float | None = None) -> StepRecord:
        """Take action ``a`` of :attr:`actions`, update the belief, record the step."""
        if not 0 <= a < len(self.actions):
            raise ConfigError(f"action {a}; allowed 0..{len(self.actions) - 1}")
        i = int(self.actions.object[a])
        outcome = self.env.act(self.actions, a, self.belief)
        t0 = time.perf_counter()
        self.belief.update(outcome.observation)
        for other in outcome.others:
            self.belief.update(other)
        extra = dict(outcome.record)
        extra.setdefault("action", ACTION_KINDS[int(self.actions.kind[a])])
        if self.env.timed:  # wall-clock columns only where the world records its stages'
            extra["wall_update"] = time.perf_counter() - t0
            extra["wall_select"] = wall_select
        self.step_index += 1
        record = self._record(self.env.names[i], self.step_index, extra)
        self.records.append(record)
        self.actions = self.env.candidate_actions(self.belief)
        return record

    def _record(self, name: str | None, step: int | None, extra: dict[str, Any]) -> StepRecord:
        h = self.belief.entropies()
        score: Score = self.env.score(self.belief)
        unknown = set(extra) - _FIELDS
        if unknown:
            raise ConfigError(f"unknown step record fields: {', '.join(sorted(unknown))}")
        return StepRecord(
            step=0 if step is None else step, object=name, total_entropy=float(h.sum()),
            object_entropy=h.tolist(), type_accuracy=score.type_accuracy,
            dof_identified=score.dof_identified, dof_total=score.dof_total,
            limit_error=score.limit_error, dof_identified_raw=score.dof_identified_raw,
            axis_error_deg=score.axis_error_deg, **extra,
        )  # fmt: skip


@dataclass
class Episode:
    """What one episode leaves: its records, the final belief and the environment."""

    records: list[StepRecord]
    belief: SceneBelief
    env: Environment

    @property
    def rows(self) -> list[dict[str, Any]]:
        """The records as plain dicts."""
        return [r.to_row() for r in self.records]

    @property
    def final_score(self) -> Score:
        """The final belief against the ground truth."""
        return self.env.score(self.belief)

    @property
    def world(self) -> Any:
        """The physical world (scenes) or the toy world."""
        return getattr(self.env, "world", None)

    @property
    def tracks(self) -> Any:
        """Each object's observed history (scenes; None for the toy world)."""
        return getattr(self.env, "tracks", None)


def run_episode(
    config: EpisodeConfig,
    *,
    env: Environment | None = None,
    quiet: bool = True,
    loaded: Any = None,
    on_sample: Any = None,
) -> Episode:
    """Act ``config.steps`` times with the configured strategy; one record per step.

    Args:
        config: the episode.
        env: the environment (default: built from ``config.world``).
        quiet: no progress bar.
        loaded: a loaded physical world to explore (scenes only).
        on_sample: scenes only: called as ``on_sample(world, t)`` after every
            pose sample of every action (e.g. to record a video).
    """
    if env is None:
        env = make_environment(
            config.world, seed=config.seed, run=config.run, loaded=loaded, on_sample=on_sample
        )
    strategy = make_strategy(config.strategy)
    rng = strategy_rng(config.seed, config.run, config.strategy)
    ex = Exploration(env, SceneBelief(env.names, config.belief_config()))
    if ex.done:
        reasons = getattr(env, "reasons", {})
        detail = "; ".join(f"{k}: {v}" for k, v in reasons.items()) or "no candidate action"
        raise SceneError(f"no object can be acted on ({detail})")
    for _ in progress(range(config.steps), total=config.steps, desc="explore", quiet=quiet):
        if ex.done:
            break
        t0 = time.perf_counter()
        ctx, index = ex.context(strategy)
        a = int(index[strategy.select_action(ex.belief, rng, ctx)])
        ex.step(a, wall_select=time.perf_counter() - t0)
    return Episode(records=ex.records, belief=ex.belief, env=env)
