"""Collision checking of a jointed robot (base, torso, arm) in a snapshot of a world.

The world's model is copied once per checker, its collision bits rewritten so
that MuJoCo's own collision pipeline finds only what matters: the robot's
geoms against the scene and against each other (MuJoCo already skips
parent-child pairs), the base never against the floor it stands on, scene
geoms never against each other. The robot's geoms get a margin equal to the
queried distance, so ``mj_collision`` reports every pair nearer than it with
its signed distance and normal; the gradient of the least distance follows
from the bodies' point Jacobians.

By default the robot's mesh links are replaced in the checker's copy by
enclosing capsules or boxes (:mod:`dofscout.motion.proxies`): a check costs
tens of microseconds instead of hundreds, and stays conservative (clear with
the proxies implies clear with the meshes). Robot geom pairs that overlap at
almost every posture with the proxies (neighbours two links apart whose
proxies swell into each other) are left out of the self-collision check; they
are found once per checker from random postures.
"""

import copy
from collections.abc import Sequence

import numpy as np
from numpy.typing import NDArray

from dofscout.motion.proxies import apply_proxies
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
        proxies: collide the robot's mesh links as enclosing capsules or boxes.
        keep_meshes: robot geoms that keep their mesh (a link whose proxy
            would swallow its neighbours).
        rng: draws the postures that find the always-overlapping pairs
            (a fixed seed if ``None``: the pairs are a property of the model).
        ignored_pairs: those pairs (``g1 * ngeom + g2``), if already known
            (:attr:`ignored_pairs` of another checker of the same robot).
        query_limit: the farthest distance measured [m]: MuJoCo finds every
            pair nearer than the query, so a long one costs; clearances beyond
            it are reported as ``query_limit`` (a lower bound).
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
        proxies: bool = True,
        keep_meshes: Sequence[int] = (),
        rng: np.random.Generator | None = None,
        ignored_pairs: NDArray[np.int64] | None = None,
        query_limit: float = 0.1,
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
        if proxies:
            apply_proxies(m, np.setdiff1d(robot, np.asarray(keep_meshes, dtype=int)))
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
        self._ngeom = int(m.ngeom)
        self.query_limit = query_limit
        self._ignored = np.zeros(0, dtype=np.int64)
        if ignored_pairs is None:
            rng = rng if rng is not None else np.random.default_rng(0)
            ignored_pairs = self._always_overlapping(rng)
        self._ignored = np.asarray(ignored_pairs, dtype=np.int64)

    @property
    def ignored_pairs(self) -> NDArray[np.int64]:
        """Robot geom pairs left out of the self-collision check (``g1 * ngeom + g2``)."""
        return self._ignored.copy()

    def refresh(self, world: World) -> None:
        """Take a new snapshot of ``world``'s state (same model: objects moved, robot moved)."""
        self._data.qpos[:] = world.data.qpos

    def _always_overlapping(self, rng: np.random.Generator, samples: int = 200) -> np.ndarray:
        """Robot geom pairs (as ``g1 * ngeom + g2``) that overlap in >= 95 % of random postures."""
        counts: dict[int, int] = {}
        robot = set(self._robot.tolist())
        for _ in range(samples):
            self._collide(rng.uniform(self.space.lower, self.space.upper), 0.0)
            c = self._data.contact
            n = self._data.ncon
            pairs = {
                int(a) * self._ngeom + int(b)
                for a, b, dist in zip(c.geom1[:n], c.geom2[:n], c.dist[:n], strict=True)
                if a in robot and b in robot and dist < 0
            }
            for p in pairs:
                counts[p] = counts.get(p, 0) + 1
        return np.array(sorted(p for p, k in counts.items() if k >= 0.95 * samples), dtype=np.int64)

    def _distances(self) -> np.ndarray:
        """Signed distances of the current contacts, the ignored pairs left out."""
        d = self._data
        n = d.ncon
        dist = np.asarray(d.contact.dist[:n])
        if len(self._ignored) and n:
            key = d.contact.geom1[:n].astype(np.int64) * self._ngeom + d.contact.geom2[:n]
            dist = np.where(np.isin(key, self._ignored), np.inf, dist)
        return dist

    def _collide(self, q: FloatArray, cap: float) -> None:
        m, d = self._model, self._data
        cap = min(cap, self.query_limit)
        if cap != self._cap:
            m.geom_margin[self._robot] = max(cap, 0.0)
            self._cap = cap
        d.qpos[self._adr] = q
        mujoco.mj_kinematics(m, d)
        mujoco.mj_collision(m, d)

    def clearance(self, q: FloatArray, cap: float) -> float:
        """Least signed distance between the robot at ``q`` and anything [m], at most ``cap``."""
        self._collide(np.asarray(q, dtype=float), cap)
        cap = min(cap, self.query_limit)
        if self._data.ncon == 0:
            return float(cap)
        return float(min(float(self._distances().min()), cap))

    def clearance_gradient(self, q: FloatArray, cap: float) -> tuple[float, FloatArray]:
        """Clearance at ``q`` and its gradient, shape (n,), from the nearest pair's normal."""
        self._collide(np.asarray(q, dtype=float), cap)
        cap = min(cap, self.query_limit)
        m, d = self._model, self._data
        if d.ncon == 0:
            return float(cap), np.zeros(self.space.dim)
        dist = self._distances()
        i = int(np.argmin(dist))
        c = float(dist[i])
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
