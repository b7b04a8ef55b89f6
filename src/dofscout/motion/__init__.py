"""Motion generation: RRT-Connect (OMPL) with MuJoCo collision checking, optimisation, timing.

The paper (Sec. VI-A) plans every motion with a bidirectional RRT in joint
space, checks collisions, optimises the path and executes it. Here:
:func:`plan_motion` chains the checks, :func:`rrt_connect`,
:func:`shortcut`, :func:`optimise_path` and the time parametrisation, for any
agent with a :class:`StateChecker`; :class:`OmplMover` puts it behind the
flying ball's ``move_to``.
"""

from dofscout.motion.ball_checker import BallChecker, ball_space
from dofscout.motion.mover import OmplMover, TimedPath
from dofscout.motion.optimise import OptimiseConfig, optimise_path, resample
from dofscout.motion.planner import MotionPlan, PlannerConfig, plan_motion
from dofscout.motion.rrt import rrt_connect, seed_ompl, shortcut
from dofscout.motion.space import ConfigSpace, StateChecker, path_length
from dofscout.motion.timing import Trajectory, time_polyline, time_spline

__all__ = [
    "BallChecker",
    "ConfigSpace",
    "MotionPlan",
    "OmplMover",
    "OptimiseConfig",
    "PlannerConfig",
    "StateChecker",
    "TimedPath",
    "Trajectory",
    "ball_space",
    "optimise_path",
    "path_length",
    "plan_motion",
    "resample",
    "rrt_connect",
    "seed_ompl",
    "shortcut",
    "time_polyline",
    "time_spline",
]
