"""Inverse kinematics of Fetch with mink: the finger tip at a point, pointing along an axis.

The kinematics are solved on the robot alone (its own compiled model, no
scene), base x, y and yaw free with the torso and the arm: a position task
for the tip site, an axis-alignment task for the gripper's approach axis
(roll about it is free) and a weak posture task towards the seed, under the
joint limits, by mink's differential IK iterated to convergence. Collisions
are not part of the IK: :func:`precontact_configuration` draws seeds (the
base in front of the surface, facing it) until a solution is also valid for
the planner's collision checker.
"""

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from dofscout.errors import ConfigError
from dofscout.motion.fetch import TIP_SITE, fetch_spec
from dofscout.motion.fetch_robot import wrap_angles
from dofscout.motion.space import StateChecker

__all__ = ["FetchIK", "IKConfig", "precontact_configuration"]

FloatArray = NDArray[np.float64]
#: The gripper's approach axis in its own frame: from the wrist out between the fingers.
APPROACH_AXIS = (1.0, 0.0, 0.0)


@dataclass(frozen=True)
class IKConfig:
    """Settings of the inverse kinematics and of the search for a valid pose.

    Attributes:
        iterations: differential-IK steps per seed.
        tolerance: largest tip position error accepted [m].
        angle_tolerance: largest angle between the gripper's approach axis
            and the wanted direction [rad].
        seeds: seeds tried per target before giving up.
        reach: range of the seed base's distance from the target, in the plane [m].
        posture_cost: weight of the posture task (towards the seed).
        align_cost: weight of the approach-axis task.
        max_tilt: after the first two seeds, the approach axis is tilted from
            the surface normal by up to this [rad].
    """

    iterations: int = 30
    tolerance: float = 0.003
    angle_tolerance: float = 0.3
    seeds: int = 16
    reach: tuple[float, float] = (0.55, 0.9)
    posture_cost: float = 0.02
    align_cost: float = 0.5
    max_tilt: float = 0.8

    def __post_init__(self) -> None:
        if self.iterations < 1 or self.seeds < 1:
            raise ConfigError("IKConfig: iterations and seeds must be >= 1")
        if not (self.tolerance > 0 and self.angle_tolerance > 0):
            raise ConfigError("IKConfig: tolerance and angle_tolerance must be > 0")
        if not 0 < self.reach[0] < self.reach[1]:
            raise ConfigError(f"IKConfig.reach: need 0 < min < max, got {self.reach}")


class FetchIK:
    """Differential IK (mink) of the Fetch finger tip, on the robot's own model.

    Args:
        config: IK settings.
    """

    def __init__(self, config: IKConfig | None = None) -> None:
        import mink  # noqa: PLC0415  (mink loads only when a robot plans)

        self.config = config if config is not None else IKConfig()
        self._mink = mink
        self.model = fetch_spec().compile()
        self._conf = mink.Configuration(self.model)
        self._tip = mink.FrameTask(TIP_SITE, "site", position_cost=1.0, orientation_cost=0.0)
        self._align = mink.AxisAlignTask(
            TIP_SITE, "site", axis=APPROACH_AXIS, cost=self.config.align_cost
        )
        self._posture = mink.PostureTask(self.model, cost=self.config.posture_cost)
        self._limits = [mink.ConfigurationLimit(self.model)]

    def solve(
        self, point_world: FloatArray, axis_world: FloatArray, seed: FloatArray
    ) -> tuple[FloatArray, float, float]:
        """Bring the tip to ``point_world`` with the approach axis along ``axis_world``.

        Args:
            point_world: shape (3,), tip target [m].
            axis_world: shape (3,), unit direction the gripper should point along.
            seed: shape (11,), the start of the iteration (and the posture target).

        Returns:
            ``(q, position_error, angle_error)``: the configuration, shape (11,),
            continuous joints wrapped; the tip's distance from the target [m];
            the angle between the approach axis and ``axis_world`` [rad].
        """
        mink = self._mink
        conf = self._conf
        conf.update(np.asarray(seed, dtype=float))
        self._tip.set_target(mink.SE3.from_translation(np.asarray(point_world, dtype=float)))
        self._align.set_target(np.asarray(axis_world, dtype=float))
        self._posture.set_target(np.asarray(seed, dtype=float))
        tasks = [self._tip, self._align, self._posture]
        pos_err, ang_err = np.inf, np.inf
        for _ in range(self.config.iterations):
            v = mink.solve_ik(conf, tasks, 1.0, "daqp", damping=1e-3, limits=self._limits)
            conf.integrate_inplace(v, 1.0)
            pos_err, ang_err = self._errors(point_world, axis_world)
            if (
                pos_err < 0.2 * self.config.tolerance
                and ang_err < 0.2 * self.config.angle_tolerance
            ):
                break
        return wrap_angles(conf.q), pos_err, ang_err

    def tip_frame(self, q: FloatArray) -> tuple[FloatArray, FloatArray]:
        """The tip point [m] and the gripper's approach axis at ``q``, shape (3,) each."""
        self._conf.update(np.asarray(q, dtype=float))
        pose = self._conf.get_transform_frame_to_world(TIP_SITE, "site")
        return pose.translation(), pose.rotation().as_matrix() @ np.asarray(APPROACH_AXIS)

    def _errors(self, point_world: FloatArray, axis_world: FloatArray) -> tuple[float, float]:
        pose = self._conf.get_transform_frame_to_world(TIP_SITE, "site")
        pos_err = float(np.linalg.norm(pose.translation() - point_world))
        axis = pose.rotation().as_matrix() @ np.asarray(APPROACH_AXIS)
        ang_err = float(np.arccos(np.clip(axis @ axis_world, -1.0, 1.0)))
        return pos_err, ang_err

    def ok(self, pos_err: float, ang_err: float) -> bool:
        """Whether errors are within the configured tolerances."""
        return pos_err <= self.config.tolerance and ang_err <= self.config.angle_tolerance


def _seed(
    point_world: FloatArray, normal_world: FloatArray, rng: np.random.Generator, config: IKConfig
) -> FloatArray:
    """A base in front of the surface facing the point, a random torso and a loosely bent arm."""
    horizontal = np.asarray(normal_world[:2], dtype=float)
    norm = float(np.linalg.norm(horizontal))
    heading = (
        float(np.arctan2(horizontal[1], horizontal[0])) + rng.uniform(-0.6, 0.6)
        if norm > 0.3
        else rng.uniform(-np.pi, np.pi)
    )
    r = rng.uniform(*config.reach)
    base = point_world[:2] + r * np.array([np.cos(heading), np.sin(heading)])
    yaw = heading + np.pi + rng.uniform(-0.4, 0.4)
    torso = rng.uniform(0.05, 0.38)
    arm = rng.uniform(
        [-0.6, -0.6, -0.5, -1.5, -0.5, -1.0, -0.5], [0.6, 0.6, 0.5, 1.5, 0.5, 1.0, 0.5]
    )
    return wrap_angles(np.array([*base, yaw, torso, *arm]))


def precontact_configuration(
    ik: FetchIK,
    checker: StateChecker,
    point_world: FloatArray,
    normal_world: FloatArray,
    rng: np.random.Generator,
) -> FloatArray | None:
    """A valid configuration with the tip at ``point_world``, pointing against ``normal_world``.

    Args:
        ik: the robot's IK.
        checker: the planner's collision checker on the world.
        point_world: shape (3,), the tip's target [m] (outside the surface).
        normal_world: shape (3,), unit outward normal of the surface to approach.
        rng: draws the seeds.

    Returns:
        Shape (11,), or ``None`` when no seed gives a valid solution.
    """
    normal = np.asarray(normal_world, dtype=float)
    for k in range(ik.config.seeds):
        axis = _approach_axis(normal, rng, tilt=0.0 if k < 2 else ik.config.max_tilt)
        seed = _seed(point_world, normal, rng, ik.config)
        q, pos_err, ang_err = ik.solve(point_world, axis, seed)
        if ik.ok(pos_err, ang_err) and checker.valid(q):
            return q
    return None


def _approach_axis(normal: FloatArray, rng: np.random.Generator, *, tilt: float) -> FloatArray:
    """Against the normal, tilted by up to ``tilt`` [rad], mostly downwards.

    A gripper pointing straight at a low surface would put the forearm in
    the floor; a downward tilt reaches it.
    """
    axis = -normal
    if tilt <= 0:
        return axis
    down = np.array([0.0, 0.0, -1.0])
    side = down - (down @ axis) * axis
    if float(np.linalg.norm(side)) < 0.1:
        side = np.cross(axis, rng.normal(size=3))
    side /= np.linalg.norm(side)
    other = np.cross(axis, side)
    angle = rng.uniform(0.0, tilt)
    spin = rng.normal(scale=0.5)  # around "down", mostly
    turn = np.cos(spin) * side + np.sin(spin) * other
    out: FloatArray = np.cos(angle) * axis + np.sin(angle) * turn
    return out
