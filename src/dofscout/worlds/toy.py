"""The paper's toy world: objects with ground truth and a noisy observer, no physics.

Each object's k-th interaction draws its randomness from its own stream,
``SeedSequence(seed, spawn_key=(object, k))``: the outcome of an interaction
does not depend on what was explored before, so every strategy in a run
meets the same world randomness (common random numbers), and the next
observation of any object can be peeked at without consuming it (the oracle).
"""

from __future__ import annotations

import functools
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from dofscout.errors import ConfigError
from dofscout.observation import JOINT_TYPES, Observation

__all__ = [
    "TOY_WORLDS",
    "ToyObject",
    "ToyOutcomes",
    "ToyWorld",
    "check_toy_world_name",
    "make_toy_world",
]

FloatArray = NDArray[np.float64]
KINDS = ("static", *JOINT_TYPES)
#: Parameters a spurious "movable" outcome of an object without that joint
#: is measured around: the belief's default prior means, so that noise
#: carries no information about any real parameter.
PHANTOM_THETA = (-1.0, 2.0, 0.0)


@dataclass(frozen=True)
class ToyObject:
    """One object's ground truth.

    Attributes:
        name: unique name.
        kind: ``static``, ``revolute`` or ``prismatic``.
        theta: (lower, upper, friction) of its joint; ignored when static.
    """

    name: str
    kind: str
    theta: tuple[float, float, float] = (0.0, 0.0, 0.0)

    def __post_init__(self) -> None:
        if self.kind not in KINDS:
            raise ConfigError(f"object {self.name!r}: kind {self.kind!r}; allowed: {KINDS}")
        if self.kind != "static" and self.theta[0] > self.theta[1]:
            raise ConfigError(f"object {self.name!r}: lower limit above upper limit")


@dataclass(frozen=True)
class ToyOutcomes:
    """One observation of each object, as arrays.

    Attributes:
        outcome: shape (n,), 0 static (not moved), 1 moved as revolute, 2 moved as prismatic.
        theta_mean: shape (n, 3), the measured (lower, upper, friction) of the
            outcome's joint (meaningless where static).
        theta_sd: sd of each measured parameter (isotropic, uncorrelated).
    """

    outcome: NDArray[np.int64]
    theta_mean: FloatArray
    theta_sd: float


class ToyWorld:
    """Objects and a noisy observer.

    Args:
        objects: the ground truth.
        noise: probability that an outcome is replaced by a uniform draw over
            (static, movable + revolute, movable + prismatic), in [0, 1].
        theta_sd: sd of the Gaussian noise on measured (lower, upper,
            friction), > 0.
        seed: the world's randomness (an int or a SeedSequence entropy).
    """

    def __init__(
        self, objects: list[ToyObject], *, noise: float, theta_sd: float = 1.0, seed: int = 0
    ) -> None:
        if not objects:
            raise ConfigError("a toy world needs at least one object")
        if len({o.name for o in objects}) != len(objects):
            raise ConfigError("toy object names must be unique")
        if not 0.0 <= noise <= 1.0:
            raise ConfigError(f"noise must be in [0, 1], got {noise}")
        if not theta_sd > 0.0:
            raise ConfigError(f"theta_sd must be > 0, got {theta_sd}")
        self.objects = tuple(objects)
        self.noise = float(noise)
        self.theta_sd = float(theta_sd)
        self._seed = seed
        self._visits = np.zeros(len(objects), dtype=np.int64)
        self._peeked: dict[int, Observation] = {}
        self._names = tuple(o.name for o in self.objects)
        self._kinds = np.array([KINDS.index(o.kind) for o in self.objects], dtype=np.int64)
        self._theta = np.array([o.theta for o in self.objects], dtype=float).reshape(-1, 3)

    @property
    def names(self) -> tuple[str, ...]:
        """Object names in index order."""
        return self._names

    def true_types(self) -> tuple[str, ...]:
        """Each object's true type: static, revolute or prismatic."""
        return tuple(o.kind for o in self.objects)

    def _draw(self, i: int, visit: int) -> Observation:
        rng = np.random.default_rng(np.random.SeedSequence(self._seed, spawn_key=(i, visit)))
        obj = self.objects[i]
        outcome = KINDS.index(obj.kind)
        if rng.random() < self.noise:
            outcome = int(rng.integers(3))
        if outcome == 0:
            return Observation(object=i, moved=False)
        k = outcome - 1
        center = np.asarray(obj.theta if obj.kind == JOINT_TYPES[k] else PHANTOM_THETA, float)
        z = center + self.theta_sd * rng.standard_normal(3)
        return Observation(
            object=i,
            moved=True,
            joint_evidence=np.eye(2)[k],
            theta_joint=k,
            theta_mean=z,
            theta_cov=self.theta_sd**2 * np.eye(3),
        )

    def peek(self, i: int) -> Observation:
        """The observation :meth:`observe` would return for object ``i`` now.

        Kept until ``i`` is observed, so that a clairvoyant reference peeking
        at every object each step draws only the acted-on object's anew.
        """
        obs = self._peeked.get(i)
        if obs is None:
            obs = self._peeked[i] = self._draw(i, int(self._visits[i]))
        return obs

    def observe(self, i: int) -> Observation:
        """Interact with object ``i``: its next observation."""
        obs = self.peek(i)
        del self._peeked[i]
        self._visits[i] += 1
        return obs

    def observe_each(self, rng: np.random.Generator) -> ToyOutcomes:
        """One observation of every object at once, drawn from ``rng``.

        The same observer as :meth:`observe` (outcome replaced by a uniform
        draw with probability ``noise``; parameters measured around the true
        ones, or around :data:`PHANTOM_THETA` for a spurious joint), but from
        one stream for all objects, vectorized: for statistics over many
        rounds, not for episodes (it neither reads nor advances the
        per-object streams of :meth:`observe`).
        """
        n = len(self._kinds)
        outcome = self._kinds.copy()
        replaced = rng.random(n) < self.noise
        outcome[replaced] = rng.integers(3, size=int(replaced.sum()))
        true_joint = self._kinds == outcome
        center = np.where(true_joint[:, None], self._theta, np.asarray(PHANTOM_THETA))
        z = center + self.theta_sd * rng.standard_normal((n, 3))
        return ToyOutcomes(outcome=outcome, theta_mean=z, theta_sd=self.theta_sd)


def _wall_and_door(_: np.random.Generator) -> list[ToyObject]:
    return [ToyObject("wall", "static"), ToyObject("door", "prismatic", (0.0, 0.8, 0.3))]


def _five(_: np.random.Generator) -> list[ToyObject]:
    return [
        ToyObject("wall", "static"),
        ToyObject("drawer-1", "prismatic", (0.0, 0.4, 0.5)),
        ToyObject("drawer-2", "prismatic", (0.0, 0.3, 1.0)),
        ToyObject("door-1", "revolute", (0.0, 1.57, 0.2)),
        ToyObject("door-2", "revolute", (-1.57, 0.0, 0.4)),
    ]


def _random(n: int, rng: np.random.Generator) -> list[ToyObject]:
    kinds = rng.integers(len(KINDS), size=n)
    lower = -rng.uniform(0.0, 1.0, size=n)
    upper = lower + rng.uniform(0.2, 2.0, size=n)
    friction = rng.uniform(0.0, 2.0, size=n)
    theta = np.stack([lower, upper, friction], axis=1).tolist()
    return [
        ToyObject(f"object-{i}", KINDS[k], tuple(t))
        for i, (k, t) in enumerate(zip(kinds.tolist(), theta, strict=True))
    ]


TOY_WORLDS: tuple[str, ...] = ("wall-and-door", "five", "random:N")


def check_toy_world_name(name: str) -> None:
    """Raise a one-line ConfigError unless ``name`` is a preset toy world (builds nothing)."""
    if name in ("wall-and-door", "five"):
        return
    if name.startswith("random:") and name[7:].isdigit() and int(name[7:]) >= 1:
        return
    raise ConfigError(
        f"unknown toy world {name!r}; allowed: {', '.join(TOY_WORLDS)} (N ≥ 1 an integer)"
    )


def make_toy_world(name: str, *, noise: float, theta_sd: float = 1.0, seed: int = 0) -> ToyWorld:
    """A preset toy world by name: ``wall-and-door``, ``five`` or ``random:N``.

    ``random:N`` draws N objects (types uniform, plausible limits and
    friction) from ``seed``, so each run of an experiment meets its own world.
    """
    check_toy_world_name(name)
    return ToyWorld(list(_layout(name, seed)), noise=noise, theta_sd=theta_sd, seed=seed)


@functools.lru_cache(maxsize=4)
def _layout(name: str, seed: int) -> tuple[ToyObject, ...]:
    """The objects of a preset (immutable, so a sweep's repeated builds share them)."""
    layout_rng = np.random.default_rng(np.random.SeedSequence(seed, spawn_key=(2**31,)))
    if name == "wall-and-door":
        return tuple(_wall_and_door(layout_rng))
    if name == "five":
        return tuple(_five(layout_rng))
    return tuple(_random(int(name[7:]), layout_rng))
