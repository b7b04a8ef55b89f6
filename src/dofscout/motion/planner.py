"""The whole motion generation: checks, RRT-Connect, shortcutting, optimisation, timing.

:func:`plan_motion` is what agents call. Every returned trajectory has been
checked sample by sample at the space's resolution (1 cm, 0.01 rad): no
sample is closer than the margin to an obstacle.
"""

import time
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

from dofscout.errors import ConfigError, PlanningError
from dofscout.motion.optimise import OptimiseConfig, optimise_path
from dofscout.motion.rrt import rrt_connect, shortcut
from dofscout.motion.space import StateChecker, path_length
from dofscout.motion.timing import Trajectory, time_polyline, time_spline

__all__ = ["MotionPlan", "PlannerConfig", "plan_motion"]

FloatArray = NDArray[np.float64]


@dataclass(frozen=True)
class PlannerConfig:
    """Settings of one motion generation.

    Attributes:
        timeout: RRT-Connect time limit [s].
        step: RRT extension range [config units]; OMPL's default if ``None``.
        shortcut_tries: random shortcut attempts.
        optimise: whether to run the least-squares optimisation.
        optimiser: its settings.
        escape: how far a start in collision may be backed out of it along
            the clearance gradient [config units] before planning.
        direct_first: try the straight segment to the goal first; when it is
            collision-free at the resolution it is the plan (the shortest
            path; RRT-Connect would find it in one extension, and neither
            shortcutting nor the optimisation could shorten it), and only the
            timing remains. Most of the flying ball's legs are such.
    """

    timeout: float = 2.0
    step: float | None = None
    shortcut_tries: int = 40
    optimise: bool = True
    optimiser: OptimiseConfig = field(default_factory=OptimiseConfig)
    escape: float = 0.1
    direct_first: bool = True

    def __post_init__(self) -> None:
        if not self.timeout > 0:
            raise ConfigError(f"PlannerConfig.timeout: must be > 0, got {self.timeout}")
        if self.shortcut_tries < 0 or self.escape < 0:
            raise ConfigError("PlannerConfig: shortcut_tries and escape must be >= 0")


@dataclass(frozen=True)
class MotionPlan:
    """A planned, optimised and timed motion, with its statistics.

    Attributes:
        trajectory: the timed motion, checked at the resolution.
        raw: shape (k, n), RRT-Connect's path.
        shortened: shape (k', n), after shortcutting.
        optimised: shape (k'', n), after the optimisation (the timed path).
        plan_seconds: wall time of checks, RRT-Connect and shortcutting [s].
        optimise_seconds: wall time of the optimisation [s].
        timing_seconds: wall time of time parametrisation and the final check [s].
        min_clearance: least clearance along the trajectory's samples [m].
    """

    trajectory: Trajectory
    raw: FloatArray
    shortened: FloatArray
    optimised: FloatArray
    plan_seconds: float
    optimise_seconds: float
    timing_seconds: float
    min_clearance: float

    @property
    def raw_length(self) -> float:
        """Length of the RRT path [config units]."""
        return path_length(self.raw)

    @property
    def optimised_length(self) -> float:
        """Length of the optimised path [config units]."""
        return path_length(self.optimised)

    def stats(self) -> dict[str, float | bool | str]:
        """Plain statistics for reports (times in ms)."""
        return {
            "success": True,
            "plan_ms": 1e3 * self.plan_seconds,
            "optimise_ms": 1e3 * self.optimise_seconds,
            "timing_ms": 1e3 * self.timing_seconds,
            "length_raw": self.raw_length,
            "length_shortcut": path_length(self.shortened),
            "length_optimised": self.optimised_length,
            "min_clearance": self.min_clearance,
            "duration_s": self.trajectory.duration,
            "timing_method": self.trajectory.method,
        }


def _escape(checker: StateChecker, start: FloatArray, limit: float) -> FloatArray | None:
    """A short straight backing-out of a start in collision, or ``None``."""
    c, g = checker.clearance_gradient(start, 1.0)
    norm = float(np.linalg.norm(g))
    if norm < 1e-9:
        return None
    direction = g / norm
    res = float(np.min(checker.space.resolution))
    for s in np.arange(res, limit + res, res):
        q = start + s * direction
        if not checker.space.contains(q):
            return None
        c_next = checker.clearance(q, 1.0)
        if c_next < c - 1e-9:
            return None
        if c_next >= checker.margin:
            return q
        c = c_next
    return None


def _reason_check(checker: StateChecker, start: FloatArray, goal: FloatArray) -> None:
    space = checker.space
    for name, q in (("start", start), ("goal", goal)):
        if q.shape != (space.dim,) or not np.all(np.isfinite(q)):
            raise ConfigError(f"plan: {name} must be {space.dim} finite numbers, got {q}")
        if not space.contains(q):
            outside = [
                f"{space.names[i]}={q[i]:.3f} not in [{space.lower[i]:.3f}, {space.upper[i]:.3f}]"
                for i in range(space.dim)
                if not space.lower[i] <= q[i] <= space.upper[i]
            ]
            raise PlanningError("out_of_bounds", f"{name} outside the space: {', '.join(outside)}")
    if not checker.valid(goal):
        c = checker.clearance(goal, 1.0)
        raise PlanningError(
            "goal_in_collision",
            f"goal in collision: clearance {c:.4f} m < margin {checker.margin} m",
        )


def plan_motion(
    checker: StateChecker,
    start: FloatArray,
    goal: FloatArray,
    rng: np.random.Generator,
    *,
    vmax: FloatArray,
    amax: FloatArray,
    config: PlannerConfig | None = None,
) -> MotionPlan:
    """Plan, shorten, optimise and time a motion from ``start`` to ``goal``.

    Args:
        checker: collision checking of the agent in a snapshot of the world.
        start: shape (n,), start configuration.
        goal: shape (n,), goal configuration.
        rng: randomness of the planner and the shortcuts.
        vmax: shape (n,), velocity limits [m/s or rad/s].
        amax: shape (n,), acceleration limits [m/s^2 or rad/s^2].
        config: planner settings.

    Returns:
        The motion and its statistics.

    Raises:
        PlanningError: with ``reason`` ``out_of_bounds``, ``start_in_collision``
            (and no short way out), ``goal_in_collision`` or ``timeout``.
    """
    config = config if config is not None else PlannerConfig()
    start, goal = np.asarray(start, dtype=float), np.asarray(goal, dtype=float)
    t0 = time.perf_counter()
    _reason_check(checker, start, goal)
    prefix = start[None]
    if not checker.valid(start):
        out = _escape(checker, start, config.escape) if config.escape > 0 else None
        if out is None:
            c = checker.clearance(start, 1.0)
            raise PlanningError(
                "start_in_collision",
                f"start in collision: clearance {c:.4f} m < margin {checker.margin} m, "
                "and no straight way out",
            )
        prefix = np.stack([start, out])
    if config.direct_first and checker.segment_valid(prefix[-1], goal):
        raw = short = smooth = np.stack([prefix[-1], goal])
        t1 = t2 = time.perf_counter()
        traj = time_polyline(smooth, checker.space, vmax, amax)
    else:
        raw = rrt_connect(checker, prefix[-1], goal, rng, timeout=config.timeout, step=config.step)
        short = shortcut(checker, raw, rng, tries=config.shortcut_tries)
        t1 = time.perf_counter()
        smooth = optimise_path(checker, short, config.optimiser) if config.optimise else short
        t2 = time.perf_counter()
        spline = time_spline(smooth, checker.space, vmax, amax)
        if spline is None or not all(checker.valid(q) for q in spline.q[1:]):
            traj = time_polyline(smooth, checker.space, vmax, amax)
        else:
            traj = spline
    if len(prefix) > 1:
        lead = time_polyline(prefix, checker.space, vmax, amax)
        traj = Trajectory(
            np.concatenate([lead.t, lead.t[-1] + traj.t[1:]]),
            np.concatenate([lead.q, traj.q[1:]]),
            traj.method,
        )
        raw = np.concatenate([prefix[:1], raw])
        short = np.concatenate([prefix[:1], short])
        smooth = np.concatenate([prefix[:1], smooth])
    clearance = min(checker.clearance(q, 1.0) for q in traj.q[len(prefix) - 1 :])
    t3 = time.perf_counter()
    return MotionPlan(
        trajectory=traj,
        raw=raw,
        shortened=short,
        optimised=smooth,
        plan_seconds=t1 - t0,
        optimise_seconds=t2 - t1,
        timing_seconds=t3 - t2,
        min_clearance=float(clearance),
    )
