"""The planner behind the flying ball's ``move_to``: :class:`OmplMover`."""

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from dofscout.agents.motion import Mover, Path
from dofscout.errors import ConfigError, PlanningError
from dofscout.motion.ball_checker import BallChecker
from dofscout.motion.planner import MotionPlan, PlannerConfig, plan_motion
from dofscout.worlds.world import World

__all__ = ["OmplMover", "TimedPath"]

FloatArray = NDArray[np.float64]


@dataclass(frozen=True)
class TimedPath(Path):
    """A planned path with its time parametrisation.

    Attributes:
        duration: travel time of the timed trajectory [s].
        plan: the motion plan with its statistics; ``None`` when the goal
            was not reached.
        error: why the goal was not reached (a :class:`PlanningError`), else ``None``.
    """

    duration: float = 0.0
    plan: MotionPlan | None = None
    error: PlanningError | None = None


class OmplMover(Mover):
    """RRT-Connect, shortcutting, optimisation and timing for the flying ball.

    Each plan checks collisions in a snapshot of the world taken when it is
    asked (on a scratch ``MjData``). A goal that cannot be reached gives a
    path that stays at the start with ``reached=False`` and the error attached
    (the :class:`Mover` contract), or raises it when ``strict``.

    Args:
        rng: randomness of every plan.
        config: planner settings.
        max_speed: velocity limit per axis [m/s].
        max_acceleration: acceleration limit per axis [m/s^2].
        margin: clearance kept from every geom [m].
        strict: raise :class:`PlanningError` instead of returning an unreached path.
    """

    def __init__(
        self,
        rng: np.random.Generator,
        config: PlannerConfig | None = None,
        *,
        max_speed: float = 1.0,
        max_acceleration: float = 2.0,
        margin: float = 0.005,
        strict: bool = False,
    ) -> None:
        if not (max_speed > 0 and max_acceleration > 0 and margin >= 0):
            raise ConfigError("OmplMover: max_speed and max_acceleration must be > 0, margin >= 0")
        self.rng = rng
        self.config = config if config is not None else PlannerConfig()
        self.max_speed = max_speed
        self.max_acceleration = max_acceleration
        self.margin = margin
        self.strict = strict
        self.last_plan: MotionPlan | None = None

    def checker(self, world: World) -> BallChecker:
        """A collision checker on a snapshot of ``world`` as it is now."""
        return BallChecker(world, margin=self.margin)

    def plan_motion(self, world: World, start: FloatArray, goal: FloatArray) -> MotionPlan:
        """The full motion plan from ``start`` to ``goal``, shape (3,) each [m].

        Raises:
            PlanningError: the goal cannot be reached (see :func:`plan_motion`).
        """
        plan = plan_motion(
            self.checker(world),
            np.asarray(start, dtype=float),
            np.asarray(goal, dtype=float),
            self.rng,
            vmax=np.full(3, self.max_speed),
            amax=np.full(3, self.max_acceleration),
            config=self.config,
        )
        self.last_plan = plan
        return plan

    def plan(self, world: World, start: FloatArray, goal: FloatArray) -> Path:
        """A timed path from ``start`` to ``goal``; unreached (at the start) on failure."""
        start = np.asarray(start, dtype=float)
        try:
            plan = self.plan_motion(world, start, goal)
        except PlanningError as exc:
            if self.strict:
                raise
            return TimedPath(np.stack([start, start]), False, 0.0, None, exc)
        return TimedPath(plan.trajectory.q, True, plan.trajectory.duration, plan, None)
