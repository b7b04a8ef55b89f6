"""The one protocol both worlds implement, and the registry that builds them.

An :class:`Environment` is what the episode loop (:mod:`dofscout.experiments.episode`)
runs over: its objects, the candidate actions of the next decision, ``act``,
``peek`` for the clairvoyant references, and scoring against its ground
truth. The toy world (:class:`dofscout.experiments.toy.ToyEnvironment`) and
the physical world (:class:`dofscout.experiments.physical.SceneEnvironment`)
implement it; the episode loop, the sweeps, the CLI and the Gymnasium
environment drive it.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Protocol

from dofscout.belief import SceneBelief
from dofscout.experiments.config import SceneWorldConfig, ToyWorldConfig, WorldConfig
from dofscout.observation import Observation
from dofscout.strategies import ActionSet, MeasurementModel

__all__ = [
    "IDENTIFY_FRACTION",
    "Environment",
    "Outcome",
    "Score",
    "make_environment",
    "object_names",
]

#: A learned limit counts as identified within this fraction of the true range.
IDENTIFY_FRACTION = 0.05


@dataclass(frozen=True)
class Outcome:
    """What one action produced.

    Attributes:
        observation: what the belief reads.
        record: the step's extra record fields (see
            :class:`dofscout.experiments.episode.StepRecord`), by name.
        others: what the action showed of other objects that moved with the
            acted one (parts coupled to it, things it knocked), one
            observation each; the belief reads them after ``observation``.
    """

    observation: Observation
    record: dict[str, Any] = field(default_factory=dict)
    others: tuple[Observation, ...] = ()


@dataclass(frozen=True)
class Score:
    """A belief scored against the ground truth (evaluation only, never fed back).

    Attributes:
        type_accuracy: objects whose most probable type is right, fraction.
        dof_identified: objects identified: movable ones whose type is right
            and whose two learned limits lie within 5 % of the range, plus
            static and free objects typed right (and parts of several
            joints typed free: :data:`~dofscout.experiments.accuracy.COMPOUND_AS`).
        dof_total: objects scored (the most that can be identified).
        limit_error: mean error of the reached limits [fraction of range], or None.
        axis_error_deg: mean axis error of the right-typed joints [deg], or None.
        objects: per-object details.
        dof_identified_raw: as ``dof_identified``, with the limits as the
            belief holds them where the world takes its simulator's
            soft-limit shift off them (None where it does not).
    """

    type_accuracy: float
    dof_identified: int
    dof_total: int
    limit_error: float | None = None
    axis_error_deg: float | None = None
    objects: tuple[dict[str, Any], ...] = ()
    dof_identified_raw: int | None = None


class Environment(Protocol):
    """A world the episode loop can explore.

    ``timed`` says whether its records carry wall-clock stage times (the
    physical world's do; the toy world's records are then byte-identical
    for the same seed).
    """

    timed: bool

    @property
    def names(self) -> tuple[str, ...]:
        """The perceived objects, in index order (the belief's objects)."""

    def perceive(self, belief: SceneBelief) -> None:
        """What the agent sees before it acts, added to the belief's prior (in place)."""

    def candidate_actions(self, belief: SceneBelief) -> ActionSet:
        """The actions available now, with what the world predicts of each."""

    def act(self, actions: ActionSet, a: int, belief: SceneBelief) -> Outcome:
        """Take action ``a`` of ``actions``; the world keeps the state it ends in."""

    def peek(self, actions: ActionSet, a: int, belief: SceneBelief) -> Observation:
        """The observation ``act`` would give, without changing the world."""

    def measurement_model(self) -> MeasurementModel:
        """What one interaction is expected to reveal (for expected-change strategies)."""

    def score(self, belief: SceneBelief) -> Score:
        """The belief against the ground truth."""

    def close(self) -> None:
        """Release what the world holds (renderers, videos)."""


def make_environment(
    world: WorldConfig, *, seed: int, run: int, loaded: Any = None, on_sample: Any = None
) -> Environment:
    """The environment of a world config for one run.

    Args:
        world: the world.
        seed: the experiment's seed.
        run: the run index (keys the world randomness).
        loaded: a world already loaded (scenes only; default: load it).
        on_sample: scenes only: called as ``on_sample(world, t)`` after every
            pose sample of every action (e.g. to record a video).
    """
    if isinstance(world, ToyWorldConfig):
        from dofscout.experiments.toy import ToyEnvironment  # noqa: PLC0415

        return ToyEnvironment(world, seed=seed, run=run)
    assert isinstance(world, SceneWorldConfig)
    from dofscout.experiments.physical import SceneEnvironment  # noqa: PLC0415

    return SceneEnvironment(world, seed=seed, run=run, loaded=loaded, on_sample=on_sample)


def object_names(world: WorldConfig) -> tuple[str, ...]:
    """The perceived objects of a world, in index order, without building its agent."""
    if isinstance(world, ToyWorldConfig):
        from dofscout.worlds.toy import make_toy_world  # noqa: PLC0415

        return make_toy_world(world.world, noise=world.noise, seed=0).names
    from dofscout.worlds import load_world  # noqa: PLC0415

    loaded = load_world(world.scene, exclude=world.exclude, keep_robots=world.keep_robots)
    names: tuple[str, ...] = loaded.names
    return names
