"""The Fetch robot inside a world: its coordinates, limits, collision checker and pose.

A :class:`FetchRobot` binds the robot attached with
:func:`~dofscout.motion.fetch.attach_fetch` to one :class:`World`: where its
11 planned coordinates live in ``qpos``, which geoms are its own, the box of
configurations the planner searches (the base within the objects' footprint,
at load and now,
the joints within their limits, continuous joints within one turn), and a
collision checker on a snapshot of the world.
"""

import numpy as np
from numpy.typing import NDArray

from dofscout.errors import ConfigError
from dofscout.motion.fetch import (
    ACCELERATION_LIMITS,
    ARM_TUCK,
    CONFIG_JOINTS,
    FETCH_PREFIX,
    STOW_TORSO,
    TIP_SITE,
    VELOCITY_LIMITS,
    attach_fetch,
)
from dofscout.motion.robot_checker import RobotChecker
from dofscout.motion.space import ConfigSpace
from dofscout.worlds._mj import mujoco
from dofscout.worlds.world import World, load_world

__all__ = ["FetchRobot", "has_fetch", "load_fetch_world", "wrap_angles"]

FloatArray = NDArray[np.float64]
_BASE_BODY = FETCH_PREFIX + "robot0:base_link"
# The torso's box would swallow the tucked arm: its hull is kept (the arm's
# proxies against one hull stay cheap).
_MESH_BODIES = (FETCH_PREFIX + "robot0:torso_lift_link",)
# Coordinates that are angles without limits (base yaw, the three roll joints):
# planned within one turn, wrapped into it after inverse kinematics.
_CONTINUOUS = (2, 6, 8, 10)


def has_fetch(world: World) -> bool:
    """Whether ``world`` contains the Fetch robot (attached before it was compiled)."""
    return bool(mujoco.mj_name2id(world.model, mujoco.mjtObj.mjOBJ_BODY, _BASE_BODY) >= 0)


def load_fetch_world(
    source: str, *, exclude: tuple[str, ...] = (), keep_robots: bool = False
) -> World:
    """Load a scene (as :func:`~dofscout.worlds.load_world`) with the Fetch robot in it.

    The flying ball stays in the model (the push keeps it on the contact) but
    is made invisible: the robot's gripper is the effector one sees.
    """
    world = load_world(source, exclude=exclude, attach=attach_fetch, keep_robots=keep_robots)
    ball = int(world.model.body_geomadr[world.effector_body])
    world.model.geom_rgba[ball, 3] = 0.0
    return world


def wrap_angles(q: FloatArray) -> FloatArray:
    """``q``, shape (11,), with the continuous joints wrapped into [-pi, pi)."""
    out = np.array(q, dtype=float)
    out[list(_CONTINUOUS)] = (out[list(_CONTINUOUS)] + np.pi) % (2.0 * np.pi) - np.pi
    return out


class FetchRobot:
    """The Fetch robot of one world.

    Args:
        world: a world loaded with the robot (:func:`load_fetch_world`).
        pad: room for the base beyond the objects' footprint in x and y [m].

    Attributes:
        space: the 11 planned coordinates (:data:`~dofscout.motion.fetch.CONFIG_JOINTS`);
            the base's x and y follow the scene (:meth:`checker`).
        pad: ``pad``.
        vmax: shape (11,), velocity limits [m/s, rad/s].
        amax: shape (11,), acceleration limits [m/s^2, rad/s^2].
        qpos_adr: shape (11,), the coordinates' ``qpos`` addresses.
        geoms: the robot's geom ids.
        base_geoms: the base's geom ids (they stand on the floor).
        tip_site: site id of the point between the finger tips.

    Raises:
        ConfigError: the world has no Fetch robot.
    """

    def __init__(self, world: World, *, pad: float = 0.0) -> None:
        if not has_fetch(world):
            raise ConfigError(
                f"scene {world.name!r}: no Fetch robot in the world; load it with "
                "dofscout.motion.fetch_robot.load_fetch_world "
                "(or load_world(..., attach=attach_fetch))"
            )
        self.world = world
        m = world.model
        joints = [
            mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, FETCH_PREFIX + j) for j in CONFIG_JOINTS
        ]
        self.qpos_adr = np.array([int(m.jnt_qposadr[j]) for j in joints], dtype=int)
        self.dof_adr = np.array([int(m.jnt_dofadr[j]) for j in joints], dtype=int)
        names = [
            mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_BODY, int(b)) or "" for b in m.geom_bodyid
        ]
        self.geoms = tuple(g for g in range(m.ngeom) if names[g].startswith(FETCH_PREFIX))
        self.base_geoms = tuple(g for g in self.geoms if names[g] == _BASE_BODY)
        self._mesh_geoms = tuple(g for g in self.geoms if names[g] in _MESH_BODIES)
        self.tip_site = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_SITE, FETCH_PREFIX + TIP_SITE)
        lower = np.full(len(joints), -np.pi)
        upper = np.full(len(joints), np.pi)
        for i, j in enumerate(joints):
            if i not in _CONTINUOUS and bool(m.jnt_limited[j]):
                lower[i], upper[i] = m.jnt_range[j]
        self.pad = pad
        lower[:2], upper[:2] = self._base_box()
        self.space = ConfigSpace(CONFIG_JOINTS, lower, upper, np.full(len(joints), 0.01))
        self.vmax = np.array(VELOCITY_LIMITS)
        self.amax = np.array(ACCELERATION_LIMITS)
        self._checkers: dict[float, RobotChecker] = {}
        self._ignored: NDArray[np.int64] | None = None

    def _base_box(self) -> tuple[FloatArray, FloatArray]:
        """Shape (2,) each: the x-y box round the objects at load and now, ``pad`` beyond [m].

        :meth:`~dofscout.worlds.World.extent`: a door swung open, a drawer
        pulled out or a kettle knocked off the counter reaches beyond the
        load-time footprint, and the robot must be able to stand in front of
        it. ``[-2, 2]`` m without objects.
        """
        extent = self.world.extent()
        if extent is None:
            return np.full(2, -2.0), np.full(2, 2.0)
        return extent[0, :2] - self.pad, extent[1, :2] + self.pad

    def _follow_the_scene(self) -> None:
        """Widen the base's box to hold the objects where they are now (:meth:`_base_box`).

        It never narrows: where the robot stood before (in front of a door
        since closed) stays within it. The checkers made so far plan in it.
        """
        lo, hi = self._base_box()
        space = self.space
        lo, hi = np.minimum(lo, space.lower[:2]), np.maximum(hi, space.upper[:2])
        if np.array_equal(space.lower[:2], lo) and np.array_equal(space.upper[:2], hi):
            return
        lower, upper = np.array(space.lower), np.array(space.upper)
        lower[:2], upper[:2] = lo, hi
        self.space = ConfigSpace(space.names, lower, upper, space.resolution)
        for checker in self._checkers.values():
            checker.space = self.space

    @property
    def q(self) -> FloatArray:
        """The robot's current configuration in the world, shape (11,)."""
        return np.array(self.world.data.qpos[self.qpos_adr], dtype=float)

    def stow(self, base: FloatArray | None = None) -> FloatArray:
        """The stowed configuration (arm tucked, torso low), shape (11,).

        Args:
            base: shape (3,), base x, y [m] and yaw [rad]; where it stands now if ``None``.
        """
        here = self.q[:3] if base is None else np.asarray(base, dtype=float)
        return np.array([*here, STOW_TORSO, *ARM_TUCK])

    def place(self, q: FloatArray) -> None:
        """Put the robot at ``q``, shape (11,), at once (at rest; no physics stepped)."""
        d = self.world.data
        d.qpos[self.qpos_adr] = q
        d.qvel[self.dof_adr] = 0.0
        mujoco.mj_kinematics(self.world.model, d)

    def tip(self) -> FloatArray:
        """The finger-tip point in the world now, shape (3,) [m]."""
        return np.array(self.world.data.site_xpos[self.tip_site], dtype=float)

    def checker(self, *, margin: float = 0.01) -> RobotChecker:
        """A collision checker on a snapshot of the world as it is now.

        One checker per margin is kept and refreshed with the world's state
        (copying the model and finding the self-overlapping pairs is done once).

        Args:
            margin: clearance a valid configuration keeps [m].
        """
        self._follow_the_scene()
        checker = self._checkers.get(margin)
        if checker is None:
            checker = RobotChecker(
                self.world,
                self.space,
                self.qpos_adr.tolist(),
                self.geoms,
                self.base_geoms,
                margin=margin,
                keep_meshes=self._mesh_geoms,
                ignored_pairs=self._ignored,
            )
            self._ignored = checker.ignored_pairs
            self._checkers[margin] = checker
        else:
            checker.refresh(self.world)
        return checker
