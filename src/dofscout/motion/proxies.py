"""Simple collision proxies for mesh geoms: the smallest enclosing capsule or box.

MuJoCo collides a mesh by its convex hull with general convex algorithms
(hundreds of microseconds for a robot's links against a room); a capsule or
a box uses MuJoCo's dedicated pair functions, an order of magnitude faster.
A proxy *encloses* every vertex of the mesh, so a configuration that is clear
with the proxies is clear with the meshes: the planner stays conservative.

For each mesh the candidates are the vertices' bounding box and a capsule
along each of the box's axes (the radius the largest distance of a vertex
from the axis, the half-length the least that keeps every vertex inside);
the candidate of least volume is used.
"""

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from dofscout.worlds._mj import mujoco

__all__ = ["Proxy", "apply_proxies", "fit_proxy"]

FloatArray = NDArray[np.float64]
_BOX = int(mujoco.mjtGeom.mjGEOM_BOX)
_CAPSULE = int(mujoco.mjtGeom.mjGEOM_CAPSULE)
_MESH = int(mujoco.mjtGeom.mjGEOM_MESH)
# Quaternions (w, x, y, z) that turn a capsule's own z axis onto x, y or z.
_AXIS_QUAT = (
    np.array([np.sqrt(0.5), 0.0, np.sqrt(0.5), 0.0]),
    np.array([np.sqrt(0.5), -np.sqrt(0.5), 0.0, 0.0]),
    np.array([1.0, 0.0, 0.0, 0.0]),
)


@dataclass(frozen=True)
class Proxy:
    """A primitive in a mesh's frame that encloses the mesh.

    Attributes:
        type: MuJoCo geom type (``mjGEOM_BOX`` or ``mjGEOM_CAPSULE``).
        size: shape (3,), MuJoCo size (box half-extents; capsule radius, half-length, 0) [m].
        pos: shape (3,), centre in the mesh's frame [m].
        quat: shape (4,), orientation in the mesh's frame (w, x, y, z).
        volume: enclosed volume [m^3].
    """

    type: int
    size: FloatArray
    pos: FloatArray
    quat: FloatArray
    volume: float


def fit_proxy(vertices: FloatArray) -> Proxy:
    """The enclosing box or capsule of least volume, aligned with the mesh frame's axes.

    Args:
        vertices: shape (k, 3), the mesh vertices in its frame [m].
    """
    v = np.asarray(vertices, dtype=float)
    lo, hi = v.min(axis=0), v.max(axis=0)
    centre, half = 0.5 * (lo + hi), 0.5 * (hi - lo)
    best = Proxy(_BOX, half.copy(), centre, np.array([1.0, 0.0, 0.0, 0.0]), float(8 * half.prod()))
    rel = v - centre
    for axis in range(3):
        others = [i for i in range(3) if i != axis]
        rho2 = (rel[:, others] ** 2).sum(axis=1)
        radius = float(np.sqrt(rho2.max()))
        # A vertex at height z and distance rho from the axis is inside when
        # |z| <= L + sqrt(r^2 - rho^2).
        half_length = float(
            max(0.0, (np.abs(rel[:, axis]) - np.sqrt(np.maximum(radius**2 - rho2, 0.0))).max())
        )
        volume = float(np.pi * radius**2 * (2.0 * half_length + 4.0 / 3.0 * radius))
        if volume < best.volume:
            size = np.array([radius, half_length, 0.0])
            best = Proxy(_CAPSULE, size, centre, _AXIS_QUAT[axis].copy(), volume)
    return best


def apply_proxies(model: "mujoco.MjModel", geoms: NDArray[np.int64]) -> dict[int, Proxy]:
    """Replace the mesh geoms among ``geoms`` by their proxies, in place.

    Only the collision fields change (type, size, pose, bounding sphere and
    box); meant for a planner's private copy of a model, never the world's.

    Returns:
        The proxy of each replaced geom, by geom id.
    """
    out: dict[int, Proxy] = {}
    for g in (int(x) for x in geoms):
        if int(model.geom_type[g]) != _MESH:
            continue
        mesh = int(model.geom_dataid[g])
        start, count = int(model.mesh_vertadr[mesh]), int(model.mesh_vertnum[mesh])
        proxy = fit_proxy(np.asarray(model.mesh_vert[start : start + count], dtype=float))
        rot = np.zeros(9)
        mujoco.mju_quat2Mat(rot, model.geom_quat[g])
        model.geom_pos[g] = model.geom_pos[g] + rot.reshape(3, 3) @ proxy.pos
        quat = np.zeros(4)
        mujoco.mju_mulQuat(quat, model.geom_quat[g], proxy.quat)
        model.geom_quat[g] = quat
        model.geom_type[g] = proxy.type
        model.geom_size[g] = proxy.size
        model.geom_dataid[g] = -1
        if proxy.type == _BOX:
            half = proxy.size
        else:
            r, h = float(proxy.size[0]), float(proxy.size[1])
            half = np.array([r, r, r + h])
        model.geom_aabb[g] = np.concatenate([np.zeros(3), half])
        model.geom_rbound[g] = float(np.linalg.norm(half)) if proxy.type == _BOX else r + h
        out[g] = proxy
    return out
