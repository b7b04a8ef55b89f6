"""Collision checking of the flying ball: a sphere against every physical geom of the scene.

The scene is frozen at the moment the checker is built (doors where they
stand), on a scratch ``MjData``. A query moves only the ball's geom in that
scratch data and asks MuJoCo for distances (``mj_geomDistance``) to the geoms
whose bounding box is near; planes are exact half-spaces.
"""

from collections.abc import Sequence

import numba
import numpy as np
from numpy.typing import NDArray

from dofscout.motion.space import ConfigSpace, StateChecker
from dofscout.worlds._mj import mujoco
from dofscout.worlds.world import World

__all__ = ["BallChecker", "ball_space"]

FloatArray = NDArray[np.float64]
_PLANE = int(mujoco.mjtGeom.mjGEOM_PLANE)


@numba.njit(cache=True)
def _near_boxes(
    q: FloatArray, lo: FloatArray, hi: FloatArray, radius: float, cap: float
) -> NDArray[np.int64]:  # pragma: no cover  (compiled)
    """Indices of the boxes whose distance to the ball may be below ``cap``."""
    out = np.empty(lo.shape[0], dtype=np.int64)
    k = 0
    for g in range(lo.shape[0]):
        s = 0.0
        for i in range(3):
            gap = max(lo[g, i] - q[i], q[i] - hi[g, i], 0.0)
            s += gap * gap
        if np.sqrt(s) - radius < cap:
            out[k] = g
            k += 1
    return out[:k]


def ball_space(world: World, *, pad: float = 0.5, resolution: float = 0.01) -> ConfigSpace:
    """The ball's space: the box around every object, ``pad`` wider, above the floor.

    The box holds the objects where they were loaded and where they are now
    (:meth:`~dofscout.worlds.world.World.extent`): a door swung past the
    load-time box keeps its contacts, and their approach, inside the space.

    Args:
        world: the world.
        pad: extra room beyond the objects' bounding box in x, y and up [m].
        resolution: checking step [m].
    """
    extent = world.extent()
    if extent is not None:
        lo, hi = extent
    else:
        lo, hi = np.full(3, -1.0), np.full(3, 1.0)
    top = max(float(hi[2]) + pad, float(world.ball_home[2]) + 0.1)
    lower = np.array([lo[0] - pad, lo[1] - pad, max(float(lo[2]), 0.0) + world.ball_radius])
    upper = np.array([hi[0] + pad, hi[1] + pad, top])
    return ConfigSpace(("x", "y", "z"), lower, upper, np.full(3, resolution))


class BallChecker(StateChecker):
    """Clearance of the flying ball at a point, in a snapshot of the world.

    Args:
        world: the world; its current state is copied, not kept.
        space: the ball's space; :func:`ball_space` if ``None``.
        margin: the clearance a valid configuration keeps [m]. With a check
            every ``resolution`` along a motion and a margin of at least half
            of it, the swept sphere is free between the checks too (the
            clearance changes at most as fast as the ball moves).
        ignore_bodies: bodies whose geoms are not obstacles (e.g. a robot).
    """

    def __init__(
        self,
        world: World,
        space: ConfigSpace | None = None,
        *,
        margin: float = 0.005,
        ignore_bodies: Sequence[int] = (),
    ) -> None:
        self.space = space if space is not None else ball_space(world)
        self.margin = margin
        m = world.model
        self._model = m
        self._data = mujoco.MjData(m)
        self._data.qpos[:] = world.data.qpos
        self._data.mocap_pos[:] = world.data.mocap_pos
        mujoco.mj_kinematics(m, self._data)
        self.radius = world.ball_radius
        self._ball = int(m.body_geomadr[world.effector_body])
        ignored = {world.effector_body, *ignore_bodies}
        physical = (m.geom_contype | m.geom_conaffinity) != 0
        keep = [
            g
            for g in range(m.ngeom)
            if physical[g] and int(m.geom_bodyid[g]) not in ignored and g != self._ball
        ]
        d = self._data
        planes = [g for g in keep if int(m.geom_type[g]) == _PLANE]
        self._geoms = np.array([g for g in keep if int(m.geom_type[g]) != _PLANE], dtype=int)
        # World-aligned boxes of the obstacles: a cheap lower bound on each distance.
        centre = m.geom_aabb[self._geoms, :3]
        half = m.geom_aabb[self._geoms, 3:]
        rot = d.geom_xmat[self._geoms].reshape(-1, 3, 3)
        c = d.geom_xpos[self._geoms] + np.einsum("gij,gj->gi", rot, centre)
        h = np.einsum("gij,gj->gi", np.abs(rot), half)
        self._box_lo, self._box_hi = c - h, c + h
        self._plane_normal = np.array([d.geom_xmat[g].reshape(3, 3)[:, 2] for g in planes])
        self._plane_offset = np.array(
            [float(self._plane_normal[i] @ d.geom_xpos[g]) for i, g in enumerate(planes)]
        )
        self._planes = [
            (tuple(float(x) for x in nrm), float(off))
            for nrm, off in zip(self._plane_normal, self._plane_offset, strict=True)
        ]
        self._fromto = np.zeros(6)

    def _nearest(self, q: FloatArray, cap: float) -> tuple[float, int]:
        """Least distance below ``cap`` and its geom (-1: a plane, -2: none)."""
        best, which = cap, -2
        for normal, offset in self._planes:
            dp = normal[0] * q[0] + normal[1] * q[1] + normal[2] * q[2] - offset - self.radius
            if dp < best:
                best, which = dp, -1
        near = self._geoms[_near_boxes(q, self._box_lo, self._box_hi, self.radius, best)]
        if len(near):
            m, d = self._model, self._data
            d.geom_xpos[self._ball] = q
            for g in near:
                # A negative distmax makes MuJoCo skip deeper overlaps; keep it positive.
                dist = mujoco.mj_geomDistance(m, d, self._ball, int(g), max(best, 1e-6), None)
                if dist < best:
                    best, which = dist, int(g)
        return float(best), which

    def segment_valid(self, a: FloatArray, b: FloatArray) -> bool:
        """Whether the ball stays ``margin`` clear from ``a`` to ``b`` (``a`` assumed valid).

        Sphere tracing: the clearance changes no faster than the ball moves,
        so from a point with clearance ``c`` the next ``c - margin`` are free
        and need no check; steps are never below the resolution, so this is at
        least as strict as checking every centimetre.
        """
        a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
        if not (self.space.contains(a) and self.space.contains(b)):
            return False
        length = float(np.linalg.norm(b - a))
        if length == 0.0:
            return self.valid(b)
        direction = (b - a) / length
        step_min = float(np.min(self.space.resolution))
        s = step_min
        while s < length:
            c = self.clearance(a + s * direction, 0.5)
            if c < self.margin:
                return False
            s += max(c - self.margin, step_min)
        return self.valid(b)

    def clearance(self, q: FloatArray, cap: float) -> float:
        """Signed distance from the ball centred at ``q``, shape (3,) [m], to the scene, <= cap."""
        return self._nearest(np.asarray(q, dtype=float), cap)[0]

    def clearance_gradient(self, q: FloatArray, cap: float) -> tuple[float, FloatArray]:
        """Clearance at ``q`` and its gradient, shape (3,) (a unit vector or zero)."""
        q = np.asarray(q, dtype=float)
        c, which = self._nearest(q, cap)
        if which == -2:
            return c, np.zeros(3)
        if which == -1:
            dp = self._plane_normal @ q - self._plane_offset
            return c, self._plane_normal[int(np.argmin(dp))].copy()
        m, d = self._model, self._data
        d.geom_xpos[self._ball] = q
        mujoco.mj_geomDistance(m, d, self._ball, which, cap, self._fromto)
        # The nearest points: on the ball, then on the obstacle; the distance
        # grows along the line from the obstacle's point through the centre.
        away = q - self._fromto[3:]
        norm = float(np.linalg.norm(away))
        if norm < 1e-9:
            return c, np.zeros(3)
        sign = 1.0 if c > -self.radius else -1.0
        return c, sign * away / norm
