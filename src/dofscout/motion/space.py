"""The configuration space of an agent and the collision checker that guards it.

A :class:`ConfigSpace` names the coordinates (a ball's x, y, z; a robot's base
and joints), bounds them, and sets the resolution at which motions are
checked: 1 cm for lengths, 0.01 rad for angles. A :class:`StateChecker` says
whether a configuration is free and how far it is from the nearest obstacle;
every checker works on its own scratch ``MjData``, never on the world's.
"""

from abc import ABC, abstractmethod
from dataclasses import dataclass

import numba
import numpy as np
from numpy.typing import NDArray

from dofscout.errors import ConfigError

__all__ = ["ConfigSpace", "StateChecker", "path_length"]

FloatArray = NDArray[np.float64]


@numba.njit(cache=True)
def _inside(q: FloatArray, lower: FloatArray, upper: FloatArray) -> bool:  # pragma: no cover
    # Compiled: called for every checked state, where NumPy's overhead dominates.
    for i in range(q.shape[0]):  # noqa: SIM110  (numba compiles loops, not generators)
        if not lower[i] <= q[i] <= upper[i]:
            return False
    return True


@dataclass(frozen=True)
class ConfigSpace:
    """A box of configurations.

    Attributes:
        names: one name per coordinate.
        lower: shape (n,), lower bounds [m or rad].
        upper: shape (n,), upper bounds [m or rad].
        resolution: shape (n,), the largest step between checked
            configurations [m or rad] (0.01 each by default).
    """

    names: tuple[str, ...]
    lower: FloatArray
    upper: FloatArray
    resolution: FloatArray

    def __post_init__(self) -> None:
        n = len(self.names)
        shapes = {a.shape for a in (self.lower, self.upper, self.resolution)}
        if shapes != {(n,)}:
            raise ConfigError(f"ConfigSpace: bounds and resolution must have shape ({n},)")
        if not np.all(self.upper > self.lower):
            raise ConfigError("ConfigSpace: every upper bound must exceed its lower bound")
        if not np.all(self.resolution > 0):
            raise ConfigError("ConfigSpace.resolution: must be > 0")

    @property
    def dim(self) -> int:
        """Number of coordinates."""
        return len(self.names)

    def contains(self, q: FloatArray) -> bool:
        """Whether ``q``, shape (n,), lies within the bounds."""
        return bool(_inside(q, self.lower, self.upper))

    def discretize(self, a: FloatArray, b: FloatArray) -> FloatArray:
        """Configurations from ``a`` to ``b``, both included, no step above the resolution.

        Returns:
            Shape (k, n), k >= 2.
        """
        steps = int(np.ceil(np.max(np.abs(b - a) / self.resolution)))
        s = np.linspace(0.0, 1.0, max(steps, 1) + 1)[:, None]
        return a + s * (b - a)

    def densify(self, path: FloatArray) -> FloatArray:
        """Every segment of ``path``, shape (k, n), discretized at the resolution."""
        parts = [self.discretize(a, b)[:-1] for a, b in zip(path[:-1], path[1:], strict=True)]
        return np.concatenate([*parts, path[-1:]]) if parts else path.copy()


def path_length(path: FloatArray) -> float:
    """Sum of the Euclidean segment lengths of ``path``, shape (k, n) [m, or m and rad]."""
    return float(np.linalg.norm(np.diff(path, axis=0), axis=1).sum())


class StateChecker(ABC):
    """Collision checking of one agent in a snapshot of a world.

    Attributes:
        space: the agent's configuration space.
        margin: a configuration is valid when its clearance is at least this [m].
    """

    space: ConfigSpace
    margin: float

    @abstractmethod
    def clearance(self, q: FloatArray, cap: float) -> float:
        """Signed distance from the agent at ``q`` to the nearest obstacle [m], at most ``cap``."""

    @abstractmethod
    def clearance_gradient(self, q: FloatArray, cap: float) -> tuple[float, FloatArray]:
        """Clearance as in :meth:`clearance` and its gradient, shape (n,) [m per unit of q].

        The gradient is zero where the clearance is capped.
        """

    def valid(self, q: FloatArray) -> bool:
        """Whether ``q`` is within bounds and at least ``margin`` from every obstacle."""
        return self.space.contains(q) and self.clearance(q, self.margin) >= self.margin

    def segment_valid(self, a: FloatArray, b: FloatArray) -> bool:
        """Whether every configuration from ``a`` to ``b`` at the resolution is valid."""
        return all(self.valid(q) for q in self.space.discretize(a, b)[1:])

    def path_clearance(self, path: FloatArray, cap: float = 1.0) -> float:
        """Least clearance along ``path``, shape (k, n), checked at the resolution [m]."""
        return min(self.clearance(q, cap) for q in self.space.densify(path))
