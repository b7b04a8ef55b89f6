"""The agent interface: an end effector that moves through a world behind a mover."""

from abc import ABC, abstractmethod
from collections.abc import Sequence

import numpy as np
from numpy.typing import NDArray

from dofscout.agents.motion import Mover, Path, StraightMover
from dofscout.worlds.world import World

__all__ = ["Agent"]

FloatArray = NDArray[np.float64]


class Agent(ABC):
    """An end effector in a world; its motion is planned by a replaceable :class:`Mover`.

    Args:
        world: the world the agent acts in.
        mover: plans each motion; a straight line that stops before collisions
            by default.
        speed: travel speed of the effector [m/s].
    """

    def __init__(self, world: World, *, mover: Mover | None = None, speed: float = 1.0) -> None:
        self.world = world
        self.mover: Mover = mover if mover is not None else StraightMover()
        self.speed = speed

    @property
    @abstractmethod
    def position(self) -> FloatArray:
        """Current effector position, shape (3,) [m]."""

    @abstractmethod
    def place(self, position: FloatArray) -> None:
        """Put the effector at ``position`` at once: no planning, no physics stepped."""

    def plan(self, target: Sequence[float] | FloatArray, start: FloatArray | None = None) -> Path:
        """The path the mover would take to ``target`` from ``start`` (default: here)."""
        here = self.position if start is None else np.asarray(start, float)
        return self.mover.plan(self.world, here, np.asarray(target, float))

    def move_to(self, target: Sequence[float] | FloatArray) -> float:
        """Move towards ``target`` along the mover's path.

        The rest of the world is at rest while the effector travels, so no
        physics is stepped; the travel time is the timed trajectory's duration
        when the mover times its paths, else the path length over the speed.

        Args:
            target: shape (3,), goal [m].

        Returns:
            Simulated seconds of travel [s]; the effector stops short of the
            target when the path is blocked (compare :attr:`position`).
        """
        path = self.plan(target)
        self.place(path.waypoints[-1])
        # A planner's time parametrisation (velocity and acceleration
        # limits) gives the travel time; a bare path travels at ``speed``.
        duration = getattr(path, "duration", None)
        return float(duration) if duration else path.length / self.speed

    def follow(self, waypoints: FloatArray) -> float:
        """Move through ``waypoints``, shape (k, 3) [m]; returns simulated seconds [s]."""
        return float(sum(self.move_to(w) for w in np.asarray(waypoints, float)))
