"""The Fetch mobile manipulator, loaded from the installed ``gymnasium-robotics`` package.

The MJCF and meshes are read where pip put them (never copied into this
repository). The model is adapted for exploration: the mocap weld that drives
the gripper in the Gymnasium tasks, the task's table and floor are removed; a
yaw hinge is added to the base (its planar x, y slides are Fetch's own); the
head, the lift of the base and the fingers are fixed. In a world the robot is
kinematic, like the flying ball: its joints are set along planned
trajectories, gravity is compensated and its geoms do not collide in the
simulation (the push force is applied at the contact while the gripper
touches the object); collisions are checked in the planner's copy of the model
(:class:`~dofscout.motion.robot_checker.RobotChecker`), where the mesh links
become enclosing capsules and boxes. :mod:`dofscout.motion.fetch_robot` binds
the robot to a world, :mod:`dofscout.motion.fetch_ik` solves its IK (mink).
"""

import importlib.util
from pathlib import Path

import numpy as np

from dofscout.errors import ConfigError
from dofscout.worlds._mj import mujoco

__all__ = [
    "ACCELERATION_LIMITS",
    "ARM_TUCK",
    "CONFIG_JOINTS",
    "FETCH_PREFIX",
    "ROBOT_GROUP",
    "STOW_TORSO",
    "TIP_SITE",
    "VELOCITY_LIMITS",
    "attach_fetch",
    "fetch_assets",
    "fetch_spec",
]

#: Prefix of every name the robot adds to a scene (dofscout's reserved prefix:
#: the world's object table leaves these bodies out).
FETCH_PREFIX = "dofscout_fetch_"
#: The planned coordinates, in order: base x, y [m], yaw [rad], torso lift [m], 7 arm joints [rad].
CONFIG_JOINTS: tuple[str, ...] = (
    "robot0:slide0",
    "robot0:slide1",
    "robot0:base_yaw",
    "robot0:torso_lift_joint",
    "robot0:shoulder_pan_joint",
    "robot0:shoulder_lift_joint",
    "robot0:upperarm_roll_joint",
    "robot0:elbow_flex_joint",
    "robot0:forearm_roll_joint",
    "robot0:wrist_flex_joint",
    "robot0:wrist_roll_joint",
)
#: A stowed arm (shoulder pan ... wrist roll) [rad]: Fetch's usual tuck with the
#: shoulder and wrist opened a little, because MuJoCo collides meshes by their
#: convex hulls (and the planner by enclosing capsules and boxes, see
#: :mod:`dofscout.motion.proxies`) and those touch the gripper in the exact tuck.
ARM_TUCK: tuple[float, ...] = (1.32, 1.20, -0.2, 1.72, 0.0, 0.60, 0.0)
#: Torso lift of the stowed robot [m]: high enough that the tucked wrist clears
#: the base's proxy box by more than the planner's margin.
STOW_TORSO = 0.15
#: Velocity limits of the planned coordinates [m/s, rad/s]: the base's and
#: Fetch's published joint limits (torso 0.1 m/s, arm 1.26 to 2.27 rad/s).
VELOCITY_LIMITS: tuple[float, ...] = (
    0.6, 0.6, 1.0, 0.1, 1.256, 1.454, 1.571, 1.521, 1.571, 2.268, 2.268,
)  # fmt: skip
#: Acceleration limits of the planned coordinates [m/s^2, rad/s^2].
ACCELERATION_LIMITS: tuple[float, ...] = (
    1.0, 1.0, 1.5, 0.5, 3.0, 3.0, 3.0, 3.0, 3.0, 3.0, 3.0,
)  # fmt: skip
#: Geom group of the robot's geoms in a world (rendered by default, unlike groups 3 to 5).
ROBOT_GROUP = 2
#: A site between the finger tips: the point that touches [gripper frame, m].
TIP_SITE = "robot0:dofscout_tip"
_TIP_OFFSET = (0.045, 0.0, 0.0)
_FIXED_JOINTS = (
    "robot0:slide2",
    "robot0:head_pan_joint",
    "robot0:head_tilt_joint",
    "robot0:r_gripper_finger_joint",
    "robot0:l_gripper_finger_joint",
)

# Pairs whose convex hulls (MuJoCo collides meshes by their hulls) overlap
# at every posture: the torso's hull encloses the shoulder.
_EXCLUDED_PAIRS = (
    ("robot0:torso_lift_link", "robot0:shoulder_lift_link"),
    ("robot0:torso_lift_link", "robot0:upperarm_roll_link"),
    ("robot0:torso_fixed_link", "robot0:shoulder_pan_link"),
    ("robot0:torso_fixed_link", "robot0:shoulder_lift_link"),
)


def fetch_assets() -> Path:
    """The installed Fetch MJCF directory of ``gymnasium-robotics``.

    The package is located without importing it (importing registers every
    Gymnasium environment and warns).

    Raises:
        ConfigError: the package or its Fetch assets are missing.
    """
    spec = importlib.util.find_spec("gymnasium_robotics")
    if spec is None or not spec.submodule_search_locations:
        raise ConfigError("robot: the Fetch model needs the package gymnasium-robotics")
    folder = Path(next(iter(spec.submodule_search_locations))) / "envs" / "assets" / "fetch"
    if not (folder / "reach.xml").exists():
        raise ConfigError(f"robot: no Fetch model at {folder}; reinstall gymnasium-robotics")
    return folder


def fetch_spec(timestep: float | None = None) -> "mujoco.MjSpec":
    """The Fetch robot as an ``MjSpec``: base at the origin, 11 planned joints.

    Args:
        timestep: the physics step of the scene it will join [s]; keeps the
            attach from reporting a conflict.
    """
    spec = mujoco.MjSpec.from_file(str(fetch_assets() / "reach.xml"))
    for eq in list(spec.equalities):
        spec.delete(eq)
    for name in ("robot0:mocap", "floor0", "table0"):
        spec.delete(spec.body(name))
    for element in [*spec.worldbody.geoms, *spec.worldbody.lights]:
        spec.delete(element)
    for name in _FIXED_JOINTS:
        spec.delete(spec.joint(name))
    for b1, b2 in _EXCLUDED_PAIRS:
        spec.add_exclude(bodyname1=b1, bodyname2=b2)
    if timestep is not None:
        spec.option.timestep = timestep
    base = spec.body("robot0:base_link")
    base.pos = np.zeros(3)
    base.add_joint(
        name="robot0:base_yaw", type=mujoco.mjtJoint.mjJNT_HINGE, axis=np.array([0.0, 0.0, 1.0])
    )
    spec.body("robot0:gripper_link").add_site(name=TIP_SITE, pos=np.array(_TIP_OFFSET))
    for body in spec.bodies:
        if body.name.startswith("robot0:"):
            body.gravcomp = 1.0
    for joint in spec.joints:
        # Kinematic in the simulation: implicit damping holds every joint.
        # (MuJoCo 4 stores damping and stiffness as polynomial coefficients.)
        joint.damping = np.array([1e11, 0.0, 0.0])
        joint.stiffness = np.zeros(3)
    return spec


def attach_fetch(scene: "mujoco.MjSpec") -> None:
    """Attach the robot to ``scene`` (at the origin; its base joints place it).

    Its geoms are made non-colliding in the simulation (the motion planner's
    checker gives them collision bits of its own) and put in geom group
    :data:`ROBOT_GROUP`, so that rays cast to find contact points can leave
    the robot out.
    """
    robot = fetch_spec(float(scene.option.timestep))
    for geom in robot.geoms:
        geom.contype = 0
        geom.conaffinity = 0
        geom.group = ROBOT_GROUP
    frame = scene.worldbody.add_frame(pos=np.zeros(3))
    frame.attach_body(robot.body("robot0:base_link"), FETCH_PREFIX, "")
