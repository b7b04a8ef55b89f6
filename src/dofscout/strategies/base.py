"""The strategy interface, the context a decision sees, and the registry."""

from __future__ import annotations

from abc import ABC, abstractmethod
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import ClassVar

import numpy as np
from numpy.typing import NDArray

from dofscout.belief.scene import SceneBelief
from dofscout.errors import ConfigError
from dofscout.observation import Observation

__all__ = [
    "STRATEGIES",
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
        theta_cov: shape (2, 3, 3), the effective measurement covariance of
            (lower, upper, friction) for each joint type: one interaction
            contracts θ's covariance Σ to Σ − Σ(Σ + R)⁻¹Σ. In the toy world it
            is the true parameter noise; in the physical loop it is learned
            from the contraction the dynamics inference actually delivered.
    """

    noise: float = 0.0
    theta_cov: FloatArray = field(default_factory=_default_theta_cov)

    def __post_init__(self) -> None:
        if not 0.0 <= self.noise <= 1.0:
            raise ConfigError(f"noise must be in [0, 1], got {self.noise}")
        if np.shape(self.theta_cov) != (2, 3, 3):
            raise ConfigError("theta_cov must have shape (2, 3, 3)")


@dataclass(frozen=True)
class SelectionContext:
    """What a strategy may look at besides the belief.

    Attributes:
        step: index of the decision in the episode (0 for the first).
        model: the measurement model (used by expected-change strategies).
        peek: for the clairvoyant oracle only: the observation that
            interacting with object i would actually produce next.
        available: shape (n,), which objects may be chosen (e.g. not the
            ones the agent found unreachable); ``None`` means all.
    """

    step: int = 0
    model: MeasurementModel = field(default_factory=MeasurementModel)
    peek: Callable[[int], Observation] | None = None
    available: NDArray[np.bool_] | None = None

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
    """Chooses the next object to interact with."""

    name: ClassVar[str]

    @abstractmethod
    def select(self, belief: SceneBelief, rng: np.random.Generator, ctx: SelectionContext) -> int:
        """Index of the object to explore next."""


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
