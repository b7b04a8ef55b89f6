"""Collision checking of a jointed robot (base, torso, arm) in a snapshot of a world.

The world's model is copied once per checker, its collision bits rewritten so
that MuJoCo's own collision pipeline finds only what matters: the robot's
geoms against the scene and against each other (MuJoCo already skips
parent-child pairs), the base never against the floor it stands on, scene
geoms never against each other. The robot's geoms get a margin equal to the
queried distance, so ``mj_collision`` reports every pair nearer than it with
its signed distance and normal; the gradient of the least distance follows
from the bodies' point Jacobians.
"""

import copy
from collections.abc import Sequence

import numpy as np
from numpy.typing import NDArray

from dofscout.motion.space import ConfigSpace, StateChecker
from dofscout.worlds._mj import mujoco
from dofscout.worlds.world import World

__all__ = ["RobotChecker"]

FloatArray = NDArray[np.float64]
_PLANE = int(mujoco.mjtGeom.mjGEOM_PLANE)
# Collision bits in the checker's model (contype, conaffinity).
_SCENE, _FLOOR, _ROBOT, _BASE = (1, 0), (4, 0), (1, 5), (1, 1)


class RobotChecker(StateChecker):
    """Clearance of a robot at a configuration, in a snapshot of the world.

    Args:
        world: the world with the robot attached; its state is copied.
        space: the robot's configuration space.
        qpos_adr: shape (n,), the ``qpos`` address of each coordinate.
        robot_geoms: the robot's geom ids.
        base_geoms: those of them that stand on the floor (never checked against planes).
        margin: the clearance a valid configuration keeps [m].
    """

    def __init__(
        self,
        world: World,
        space: ConfigSpace,
        qpos_adr: Sequence[int],
        robot_geoms: Sequence[int],
        base_geoms: Sequence[int],
        *,
        margin: float = 0.01,
    ) -> None:
        self.space = space
        self.margin = margin
        m = copy.deepcopy(world.model)
        physical = (m.geom_contype | m.geom_conaffinity) != 0
        planes = m.geom_type == _PLANE
        m.geom_contype[:] = np.where(physical, _SCENE[0], 0)
        m.geom_conaffinity[:] = 0
        m.geom_contype[physical & planes] = _FLOOR[0]
        robot = np.asarray(robot_geoms, dtype=int)
        m.geom_contype[robot], m.geom_conaffinity[robot] = _ROBOT
        base = np.asarray(base_geoms, dtype=int)
        m.geom_contype[base], m.geom_conaffinity[base] = _BASE
        # The broad phase filters bodies by the union of their geoms' bits,
        # computed at compile time: recompute it for the new bits.
        m.body_contype[:] = 0
        m.body_conaffinity[:] = 0
        for g in range(m.ngeom):
            b = int(m.geom_bodyid[g])
            m.body_contype[b] |= m.geom_contype[g]
            m.body_conaffinity[b] |= m.geom_conaffinity[g]
        m.geom_margin[:] = 0.0
        m.geom_gap[:] = 0.0
        self._model = m
        self._data = mujoco.MjData(m)
        self._data.qpos[:] = world.data.qpos
        self._adr = np.asarray(qpos_adr, dtype=int)
        self._robot = robot
        self._cap = -1.0
        # The dof of each coordinate: hinge and slide joints have one each.
        jnt = [int(np.flatnonzero(m.jnt_qposadr == a)[0]) for a in self._adr]
        self._dof = np.array([int(m.jnt_dofadr[j]) for j in jnt], dtype=int)
        self._jacp = np.zeros((3, m.nv))

    def _collide(self, q: FloatArray, cap: float) -> None:
        m, d = self._model, self._data
        if cap != self._cap:
            m.geom_margin[self._robot] = max(cap, 0.0)
            self._cap = cap
        d.qpos[self._adr] = q
        mujoco.mj_kinematics(m, d)
        mujoco.mj_collision(m, d)

    def clearance(self, q: FloatArray, cap: float) -> float:
        """Least signed distance between the robot at ``q`` and anything [m], at most ``cap``."""
        self._collide(np.asarray(q, dtype=float), cap)
        n = self._data.ncon
        if n == 0:
            return float(cap)
        return float(min(float(self._data.contact.dist[:n].min()), cap))

    def clearance_gradient(self, q: FloatArray, cap: float) -> tuple[float, FloatArray]:
        """Clearance at ``q`` and its gradient, shape (n,), from the nearest pair's normal."""
        self._collide(np.asarray(q, dtype=float), cap)
        m, d = self._model, self._data
        n = d.ncon
        if n == 0:
            return float(cap), np.zeros(self.space.dim)
        i = int(np.argmin(d.contact.dist[:n]))
        c = float(d.contact.dist[i])
        if c >= cap:
            return float(cap), np.zeros(self.space.dim)
        # frame[:3] points from geom1 to geom2: the distance grows as geom2's
        # point moves along it and geom1's against it.
        normal = np.array(d.contact.frame[i, :3])
        point = np.array(d.contact.pos[i])
        grad = np.zeros(self.space.dim)
        for geom, sign in ((int(d.contact.geom1[i]), -1.0), (int(d.contact.geom2[i]), 1.0)):
            body = int(m.geom_bodyid[geom])
            mujoco.mj_jac(m, d, self._jacp, None, point, body)
            grad += sign * (normal @ self._jacp[:, self._dof])
        return c, grad
