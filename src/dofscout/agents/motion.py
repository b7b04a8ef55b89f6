"""How an agent's end effector gets from one point to another: the replaceable mover.

A :class:`Mover` turns a start and a goal into a path of waypoints; the agent
follows it. :class:`StraightMover` goes in a straight line and stops before a
collision; a motion planner can take its place behind the same interface.
"""

from abc import ABC, abstractmethod
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from dofscout.worlds._mj import mujoco
from dofscout.worlds.world import World

__all__ = ["Mover", "Path", "StraightMover", "sphere_clearance"]

FloatArray = NDArray[np.float64]


@dataclass(frozen=True)
class Path:
    """A path of the effector.

    Attributes:
        waypoints: shape (k, 3), from the start to where the motion ends [m].
        reached: whether the last waypoint is the requested goal.
    """

    waypoints: FloatArray
    reached: bool

    @property
    def length(self) -> float:
        """Total length [m]."""
        return float(np.linalg.norm(np.diff(self.waypoints, axis=0), axis=1).sum())


class Mover(ABC):
    """Plans the effector's motion between two points."""

    @abstractmethod
    def plan(self, world: World, start: FloatArray, goal: FloatArray) -> Path:
        """A path from ``start`` towards ``goal``, shape (3,) each [m]."""


def sphere_clearance(world: World, centre: FloatArray, *, cap: float = 1.0) -> float:
    """Distance from the effector sphere placed at ``centre`` to the nearest colliding geom.

    Args:
        world: the world, whose geoms are at their current poses.
        centre: shape (3,), sphere centre [m].
        cap: distances beyond this are reported as ``cap`` [m].

    Returns:
        Signed distance [m]; negative when the sphere overlaps a geom.
    """
    m, d = world.model, world.data
    ball = int(m.body_geomadr[world.effector_body])
    saved = np.array(d.geom_xpos[ball])
    d.geom_xpos[ball] = centre
    # A cheap bounding-sphere test first: mj_geomDistance only for geoms that may be near.
    gap = np.linalg.norm(d.geom_xpos - centre, axis=1) - m.geom_rbound - world.ball_radius
    # Visual-only geoms stop nothing: the ball passes through them.
    near = np.flatnonzero(((gap < cap) | (m.geom_rbound == 0.0)) & world.physical_geoms)
    best = cap
    for g in near:
        if g == ball:
            continue
        best = min(best, mujoco.mj_geomDistance(m, d, ball, int(g), cap, None))
    d.geom_xpos[ball] = saved
    return float(best)


class StraightMover(Mover):
    """A straight line to the goal that stops before the first collision.

    The segment is swept by sphere tracing: from each point it advances by
    the current clearance (nothing can be hit within it), so open space costs
    few distance queries.

    Args:
        margin: the clearance at which the motion stops [m].
    """

    def __init__(self, margin: float = 0.005) -> None:
        self.margin = margin

    def plan(self, world: World, start: FloatArray, goal: FloatArray) -> Path:
        """A path from ``start`` to ``goal`` or to just before the first collision."""
        start, goal = np.asarray(start, float), np.asarray(goal, float)
        length = float(np.linalg.norm(goal - start))
        if length < 1e-12:
            return Path(np.stack([start, goal]), True)
        direction = (goal - start) / length
        s = 0.0
        c = sphere_clearance(world, start)
        # Starting inside something (an object swung into the resting ball): the
        # ball may leave as long as the overlap shrinks.
        while c < self.margin and s < length:
            s += 0.5 * self.margin
            c_next = sphere_clearance(world, start + s * direction)
            if c_next < c:
                return Path(np.stack([start, start]), False)
            c = c_next
        while s < length:
            c = sphere_clearance(world, start + s * direction)
            if c < self.margin:
                # Back off so the stopping point keeps the margin.
                stop = max(s - self.margin, 0.0)
                return Path(np.stack([start, start + stop * direction]), False)
            s += max(c - 0.5 * self.margin, 0.5 * self.margin)
        if sphere_clearance(world, goal) < self.margin:
            return Path(
                np.stack([start, start + max(length - self.margin, 0.0) * direction]), False
            )
        return Path(np.stack([start, goal]), True)
