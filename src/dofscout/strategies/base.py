"""The strategy interface, the context a decision sees, and the registry."""

from __future__ import annotations

from abc import ABC, abstractmethod
from collections.abc import Callable
from dataclasses import dataclass, field, replace
from typing import ClassVar

import numpy as np
from numpy.typing import NDArray

from dofscout.belief.scene import SceneBelief
from dofscout.errors import ConfigError
from dofscout.observation import ACTION_KINDS, Observation

__all__ = [
    "ACTION_KINDS",
    "STRATEGIES",
    "ActionSet",
    "MeasurementModel",
    "SelectionContext",
    "Strategy",
    "argmax_random_ties",
    "make_strategy",
    "register",
]

FloatArray = NDArray[np.float64]


def _default_theta_cov() -> FloatArray:
    return np.tile(np.eye(3), (2, 1, 1))


@dataclass(frozen=True)
class MeasurementModel:
    """What one interaction is expected to reveal, as the belief would fuse it.

    Attributes:
        noise: probability that the discrete outcome is replaced by a uniform
            draw over (static, movable + revolute, movable + prismatic).
        theta_cov: shape (2, 3, 3), or (r, 2, 3, 3) per row (an object, or
            an object and gesture: :attr:`ActionSet.model_row`), the effective
            measurement covariance of (lower, upper, friction) for each joint
            type: one interaction
            contracts θ's covariance Σ to Σ − Σ(Σ + R)⁻¹Σ. In the toy world it
            is the true parameter noise; in the physical loop it is learned
            from the contraction the dynamics inference actually delivered.
    """

    noise: float = 0.0
    theta_cov: FloatArray = field(default_factory=_default_theta_cov)

    def __post_init__(self) -> None:
        if not 0.0 <= self.noise <= 1.0:
            raise ConfigError(f"noise must be in [0, 1], got {self.noise}")
        if np.shape(self.theta_cov)[-3:] != (2, 3, 3) or np.ndim(self.theta_cov) not in (3, 4):
            raise ConfigError("theta_cov must have shape (2, 3, 3) or (n, 2, 3, 3)")


@dataclass(frozen=True)
class ActionSet:
    """The candidate actions of one decision, as a struct of arrays over m actions.

    What the environment predicts of each action is all a strategy needs to
    weigh it; the contacts themselves stay with the environment.

    Attributes:
        object: shape (m,), the object each action acts on.
        kind: shape (m,), index into :data:`ACTION_KINDS`.
        p_move: shape (m,), probability that the action moves the object if
            the object is movable (a closed drawer pushed inward: near 0).
        static_weight: shape (m,), the static pseudo-count a no-motion outcome
            of the action adds: the probability that the no-motion was a
            reading of "static" rather than an action that could not move
            the object (0 when a no-motion says nothing, e.g. for an object
            already seen moving, which must be held at a limit).
        seconds: shape (m,), predicted agent time of the action (travel and
            action) [s].
        direction: shape (m,), the sign of the action's effect on the joint
            coordinate where the world knows it (+1 towards the upper limit,
            −1 towards the lower), 0 where it does not (either, half each).
            A motion measures the limit it moves towards and the friction,
            not the other limit. ``None``: the paper's one measurement of
            all three.
        family: shape (m,), the environment's label of the kind of contact
            and direction (in scenes 0: a push or a pull out of the face, 1:
            a drag along it); the clairvoyant references peek at the first
            action of each (object, kind, family). ``None``: one family.
        model_row: shape (m,), the row of a per-row measurement model
            (:attr:`MeasurementModel.theta_cov` of shape (r, 2, 3, 3)) that
            predicts each action (in scenes: one row per object and
            gesture). ``None``: the action's object.
        stop_sd: shape (m, 2), per joint type, the sd with which a no-motion
            outcome of the action would measure the limit on its side
            (``direction``): the joint rests at the end of the range it was
            seen in, so an action that cannot move it further presses it
            into that stop. ``inf`` (or ``None`` for all): a no-motion
            measures no limit.
        stroke_sd: shape (m, 2), per joint type, the sd with which a motion
            outcome of the action measures the limit on its side: a stroke
            drives the part until it stalls at the stop it meets, and
            informs nothing else of θ (no free slide, no friction). ``inf``
            (or ``None`` for all): an impulse, whose motion informs θ as the
            measurement model predicts.
        stall_p: shape (m,), the probability that a stroke that moves its
            part stalls at a stop, and so measures it with ``stroke_sd``;
            otherwise its motion measures nothing. ``None``: every stroke's
            motion stalls.
        movable: shape (m,), whether each action's object was seen moving:
            it is movable, so the action moves it with ``p_move``, not with
            the belief's P(movable)·``p_move`` (the paper's counts keep
            P(static) at 1/3 after one motion, and every action on a part
            that moved was predicted a third less likely to show anything).
            ``None``: none was.
    """

    object: NDArray[np.intp]
    kind: NDArray[np.intp]
    p_move: FloatArray
    static_weight: FloatArray
    seconds: FloatArray
    direction: FloatArray | None = None
    family: NDArray[np.intp] | None = None
    model_row: NDArray[np.intp] | None = None
    stop_sd: FloatArray | None = None
    stroke_sd: FloatArray | None = None
    stall_p: FloatArray | None = None
    movable: NDArray[np.bool_] | None = None

    def __post_init__(self) -> None:
        m = np.shape(self.object)[0] if np.ndim(self.object) == 1 else -1
        for name in ("kind", "p_move", "static_weight", "seconds"):
            if np.shape(getattr(self, name)) != (m,):
                raise ConfigError(f"ActionSet.{name} must have shape ({m},)")
        if self.direction is not None and np.shape(self.direction) != (m,):
            raise ConfigError(f"ActionSet.direction must have shape ({m},)")
        if self.family is not None and np.shape(self.family) != (m,):
            raise ConfigError(f"ActionSet.family must have shape ({m},)")
        if self.model_row is not None and np.shape(self.model_row) != (m,):
            raise ConfigError(f"ActionSet.model_row must have shape ({m},)")
        if self.stop_sd is not None and (
            self.direction is None or np.shape(self.stop_sd) != (m, 2)
        ):
            raise ConfigError(f"ActionSet.stop_sd must have shape ({m}, 2), with directions")
        if self.stroke_sd is not None and (
            self.direction is None or np.shape(self.stroke_sd) != (m, 2)
        ):
            raise ConfigError(f"ActionSet.stroke_sd must have shape ({m}, 2), with directions")
        if self.stall_p is not None and (
            np.shape(self.stall_p) != (m,)
            or not np.all((np.asarray(self.stall_p) >= 0.0) & (np.asarray(self.stall_p) <= 1.0))
        ):
            raise ConfigError(f"ActionSet.stall_p must have shape ({m},), each in [0, 1]")
        if self.movable is not None and np.shape(self.movable) != (m,):
            raise ConfigError(f"ActionSet.movable must have shape ({m},)")

    def __len__(self) -> int:
        return int(self.object.shape[0])

    @classmethod
    def one_per_object(
        cls, n: int, available: NDArray[np.bool_] | None = None, kind: str = "touch"
    ) -> ActionSet:
        """One sure action per available object: the paper's abstract interaction."""
        idx = np.arange(n) if available is None else np.flatnonzero(available)
        m = idx.size
        return cls(
            object=idx.astype(np.intp),
            kind=np.full(m, ACTION_KINDS.index(kind), dtype=np.intp),
            p_move=np.ones(m),
            static_weight=np.ones(m),
            seconds=np.ones(m),
        )

    def objects_available(self, n: int) -> NDArray[np.bool_]:
        """Shape (n,), which objects have at least one action."""
        mask = np.zeros(n, dtype=bool)
        mask[self.object] = True
        return mask

    def is_plain(self) -> bool:
        """Whether every action is the paper's sure interaction (Eq. 8 applies as is)."""
        return bool(
            np.all(self.p_move == 1.0)
            and np.all(self.static_weight == 1.0)
            and self.direction is None
            and (self.movable is None or not np.any(self.movable))
        )

    def subset(self, index: NDArray[np.intp]) -> ActionSet:
        """The actions at ``index``, in that order."""
        return ActionSet(
            self.object[index], self.kind[index], self.p_move[index],
            self.static_weight[index], self.seconds[index],
            None if self.direction is None else self.direction[index],
            None if self.family is None else self.family[index],
            None if self.model_row is None else self.model_row[index],
            None if self.stop_sd is None else self.stop_sd[index],
            None if self.stroke_sd is None else self.stroke_sd[index],
            None if self.stall_p is None else self.stall_p[index],
            None if self.movable is None else self.movable[index],
        )  # fmt: skip


@dataclass(frozen=True)
class SelectionContext:
    """What a strategy may look at besides the belief.

    Attributes:
        step: index of the decision in the episode (0 for the first).
        model: the measurement model (used by expected-change strategies).
        peek: for the clairvoyant references only: the observation that
            action ``a`` of :attr:`actions` would actually produce next.
        available: shape (n,), which objects may be chosen (e.g. not the
            ones the agent found unreachable); ``None`` means all.
        actions: the candidate actions; ``None`` means one sure action per
            available object.
        identified: for ``oracle-identify`` only: how many objects a belief
            has identified against the ground truth.
    """

    step: int = 0
    model: MeasurementModel = field(default_factory=MeasurementModel)
    peek: Callable[[int], Observation] | None = None
    available: NDArray[np.bool_] | None = None
    actions: ActionSet | None = None
    identified: Callable[[SceneBelief], int] | None = None

    def action_set(self, n: int) -> ActionSet:
        """The candidate actions (one per available object when none were given)."""
        if self.actions is not None:
            return self.actions
        return ActionSet.one_per_object(n, self.available)

    def candidates(self, n: int) -> NDArray[np.intp]:
        """Indices of the objects that may be chosen."""
        if self.available is None:
            return np.arange(n)
        idx = np.flatnonzero(self.available)
        if idx.size == 0:
            raise ConfigError("no object is available to explore")
        return idx


def argmax_random_ties(
    scores: FloatArray, rng: np.random.Generator, available: NDArray[np.bool_] | None = None
) -> int:
    """Index of the maximum over the available objects; ties broken uniformly at random.

    Scores within 1e-9 (relative) of the maximum count as tied.
    """
    if available is not None:
        scores = np.where(available, scores, -np.inf)
    best = float(np.max(scores))
    tol = 1e-9 * max(1.0, abs(best))
    candidates = np.flatnonzero(scores >= best - tol)
    return int(candidates[rng.integers(candidates.size)])


class Strategy(ABC):
    """Chooses the next object to interact with, and the action on it."""

    name: ClassVar[str]

    @abstractmethod
    def select(self, belief: SceneBelief, rng: np.random.Generator, ctx: SelectionContext) -> int:
        """Index of the object to explore next."""

    def select_action(
        self, belief: SceneBelief, rng: np.random.Generator, ctx: SelectionContext
    ) -> int:
        """Index into ``ctx.action_set`` of the action to take next.

        By default the object is chosen by :meth:`select` and one of its
        actions uniformly at random (no draw when it has only one).
        """
        actions = ctx.action_set(len(belief))
        if len(actions) == 0:
            raise ConfigError("no object is available to explore")
        mask = actions.objects_available(len(belief))
        if ctx.available is not None:
            mask &= ctx.available
        i = self.select(belief, rng, replace(ctx, available=mask))
        mine = np.flatnonzero(actions.object == i)
        return int(mine[0] if mine.size == 1 else mine[rng.integers(mine.size)])


STRATEGIES: dict[str, type[Strategy]] = {}


def register(cls: type[Strategy]) -> type[Strategy]:
    """Class decorator: add a strategy to the registry under ``cls.name``."""
    STRATEGIES[cls.name] = cls
    return cls


def make_strategy(name: str) -> Strategy:
    """A new strategy by registry name; unknown names list the allowed ones."""
    try:
        return STRATEGIES[name]()
    except KeyError:
        raise ConfigError(
            f"unknown strategy {name!r}; allowed: {', '.join(sorted(STRATEGIES))}"
        ) from None
