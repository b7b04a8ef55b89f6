"""The twin: the explored scene as perceived (same shapes), with the learned joints.

:func:`twin_scene` combines a learned model (:mod:`dofscout.export.model`)
with the geometry and inertia of the explored scene's compiled model into
format-free values, which :mod:`dofscout.export.mjcf` and
:mod:`dofscout.export.urdf` write out. Each object becomes one body hung from
the world (the learned joints are world-frame, so a nested scene is
flattened), with the body's own frame, geoms and inertia copied from the
scene and placed at the learned zero pose.

Friction. The point-mass model (:mod:`dofscout.dynamics.model`) learns a
Coulomb deceleration ``F`` [rad/s² or m/s²]: the kinetic energy ½·v² of the
unit-mass coordinate drops by ``F`` per unit travelled. MuJoCo's
``frictionloss`` ``f`` is a generalised dry-friction force [N m or N] on the
joint, so the coordinate decelerates by ``f / M_qq``, with ``M_qq`` the joint
space inertia (the body's moment of inertia about the hinge line, or its mass
along a slide). Hence ``f = F · M_qq`` with ::

    revolute:   M_qq = aᵀ·I_com·a + m·|r − (r·a)·a|²   (r = com − anchor)
    prismatic:  M_qq = m

(the parallel-axis theorem; ``a`` the unit axis, ``I_com`` the body's inertia
at its centre of mass, no armature), which is exactly what MuJoCo computes for
a body hung from the world by that one joint, so ``scene check`` reads back
``frictionloss / inertia = F``. The learned ``F`` also absorbs whatever else
slowed the joint (damping, imperfect limits), so the twin has no damping.

Limits are the learned (lower, upper) in the twin joint's own coordinate,
which is the loop's shared one: the body sits at the learned zero pose at
q = 0. They bounce with the scene builder's stiff, nearly elastic limit
(:data:`dofscout.worlds.build.LIMIT_SOLREF`), as the point-mass model assumes.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray
from scipy.spatial.transform import Rotation

from dofscout.errors import SceneError
from dofscout.export.model import ONE_DOF, LearnedObject, LearnedScene
from dofscout.worlds._mj import mujoco
from dofscout.worlds.build import LIMIT_SOLIMP, LIMIT_SOLREF

__all__ = [
    "GEOM_TYPES",
    "TwinBody",
    "TwinGeom",
    "TwinScene",
    "axis_inertia",
    "twin_scene",
]

FloatArray = NDArray[np.float64]

#: MuJoCo geom type → MJCF name, for the types a twin copies.
GEOM_TYPES: dict[int, str] = {
    int(mujoco.mjtGeom.mjGEOM_PLANE): "plane",
    int(mujoco.mjtGeom.mjGEOM_SPHERE): "sphere",
    int(mujoco.mjtGeom.mjGEOM_CAPSULE): "capsule",
    int(mujoco.mjtGeom.mjGEOM_ELLIPSOID): "ellipsoid",
    int(mujoco.mjtGeom.mjGEOM_CYLINDER): "cylinder",
    int(mujoco.mjtGeom.mjGEOM_BOX): "box",
    int(mujoco.mjtGeom.mjGEOM_MESH): "mesh",
}


@dataclass(frozen=True)
class TwinGeom:
    """One geom, in its body's frame.

    Attributes:
        name: the geom's name (``<body>_g<k>`` if it had none).
        type: an MJCF geom type (see :data:`GEOM_TYPES`).
        size: shape (3,), MuJoCo's size parameters [m].
        pos: shape (3,), in the body frame [m].
        quat: shape (4,), in the body frame, (w, x, y, z).
        rgba: shape (4,).
        friction: shape (3,), MuJoCo's sliding, torsional, rolling friction.
        contype: MuJoCo's contact type bits.
        conaffinity: MuJoCo's contact affinity bits.
        condim: contact dimensionality.
        mesh_vertices: shape (v, 3), the mesh in the geom frame [m], meshes only.
        mesh_faces: shape (f, 3), vertex indices, meshes only.
    """

    name: str
    type: str
    size: FloatArray
    pos: FloatArray
    quat: FloatArray
    rgba: FloatArray
    friction: FloatArray
    contype: int
    conaffinity: int
    condim: int
    mesh_vertices: FloatArray | None = None
    mesh_faces: NDArray[np.int32] | None = None


@dataclass(frozen=True)
class TwinBody:
    """One object of the twin, hung from the world.

    Attributes:
        learned: what was learned of it.
        p_world: shape (3,), the body origin at q = 0 [m].
        quat_world: shape (4,), its orientation at q = 0, (w, x, y, z).
        joint: ``static``, ``revolute``, ``prismatic`` or ``free``.
        axis_body: shape (3,), unit joint axis in the body frame (one-DOF).
        anchor_body: shape (3,), joint position in the body frame [m] (one-DOF).
        lower: lower limit [rad or m] (one-DOF, else NaN).
        upper: upper limit [rad or m] (one-DOF, else NaN).
        frictionloss: MuJoCo friction loss [N m or N] (one-DOF, else 0).
        mass: [kg].
        ipos: shape (3,), centre of mass in the body frame [m].
        iquat: shape (4,), principal axes of inertia in the body frame, (w, x, y, z).
        inertia: shape (3,), principal moments [kg m²].
        geoms: the body's geoms.
    """

    learned: LearnedObject
    p_world: FloatArray
    quat_world: FloatArray
    joint: str
    axis_body: FloatArray
    anchor_body: FloatArray
    lower: float
    upper: float
    frictionloss: float
    mass: float
    ipos: FloatArray
    iquat: FloatArray
    inertia: FloatArray
    geoms: tuple[TwinGeom, ...]

    @property
    def name(self) -> str:
        """The object's (and body's, and joint's) name."""
        return self.learned.name


@dataclass(frozen=True)
class TwinScene:
    """A whole twin, format-free.

    Attributes:
        name: the twin's model name.
        timestep: physics step [s].
        gravity: shape (3,), [m/s²], the explored scene's.
        world_geoms: geoms of the world body (floor, ...).
        bodies: one per learned object, in the learned model's order.
        limit_solref: MuJoCo ``solreflimit`` of every one-DOF joint.
        limit_solimp: MuJoCo ``solimplimit`` of every one-DOF joint.
    """

    name: str
    timestep: float
    gravity: FloatArray
    world_geoms: tuple[TwinGeom, ...]
    bodies: tuple[TwinBody, ...]
    limit_solref: tuple[float, float] = LIMIT_SOLREF
    limit_solimp: tuple[float, float, float, float, float] = LIMIT_SOLIMP


def axis_inertia(
    mass: float,
    ipos: FloatArray,
    iquat: FloatArray,
    inertia: FloatArray,
    *,
    axis: FloatArray,
    anchor: FloatArray,
    joint: str,
) -> float:
    """Inertia of a body's coordinate about (revolute) or along (prismatic) an axis.

    Args:
        mass: [kg].
        ipos: shape (3,), centre of mass [m], in the frame of ``axis``/``anchor``.
        iquat: shape (4,), principal axes in that frame, (w, x, y, z).
        inertia: shape (3,), principal moments [kg m²].
        axis: shape (3,), unit axis.
        anchor: shape (3,), a point on the axis [m].
        joint: ``revolute`` or ``prismatic``.

    Returns:
        ``M_qq`` [kg m² or kg]; see the module docstring.
    """
    if joint == "prismatic":
        return float(mass)
    rot = Rotation.from_quat(np.roll(iquat, -1)).as_matrix()
    i_com = rot @ np.diag(inertia) @ rot.T
    r = np.asarray(ipos, dtype=float) - np.asarray(anchor, dtype=float)
    r_perp = r - float(r @ axis) * axis
    return float(axis @ i_com @ axis + mass * float(r_perp @ r_perp))


def _geoms(model: mujoco.MjModel, body: int, prefix: str) -> tuple[TwinGeom, ...]:
    start, n = int(model.body_geomadr[body]), int(model.body_geomnum[body])
    out = []
    for k, g in enumerate(range(start, start + n)):
        kind = GEOM_TYPES.get(int(model.geom_type[g]))
        if kind is None:
            raise SceneError(
                f"body {prefix!r}: geom {g} of type {int(model.geom_type[g])} cannot be exported; "
                f"allowed: {', '.join(GEOM_TYPES.values())}"
            )
        verts = faces = None
        if kind == "mesh":
            mid = int(model.geom_dataid[g])
            va, vn = int(model.mesh_vertadr[mid]), int(model.mesh_vertnum[mid])
            fa, fn = int(model.mesh_faceadr[mid]), int(model.mesh_facenum[mid])
            verts = np.array(model.mesh_vert[va : va + vn], dtype=float)
            faces = np.array(model.mesh_face[fa : fa + fn], dtype=np.int32)
        name = mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_GEOM, g) or f"{prefix}_g{k}"
        out.append(
            TwinGeom(
                name=name,
                type=kind,
                size=np.array(model.geom_size[g], dtype=float),
                pos=np.array(model.geom_pos[g], dtype=float),
                quat=np.array(model.geom_quat[g], dtype=float),
                rgba=np.array(model.geom_rgba[g], dtype=float),
                friction=np.array(model.geom_friction[g], dtype=float),
                contype=int(model.geom_contype[g]),
                conaffinity=int(model.geom_conaffinity[g]),
                condim=int(model.geom_condim[g]),
                mesh_vertices=verts,
                mesh_faces=faces,
            )
        )
    return tuple(out)


def _body(model: mujoco.MjModel, learned: LearnedObject) -> TwinBody:
    # By name: an agent added to the scene may shift body ids, never names.
    b = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, learned.name)
    if b < 0 and 0 < learned.body < model.nbody:
        unnamed = mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_BODY, learned.body) is None
        b = learned.body if unnamed and learned.name == f"body{learned.body}" else -1
    if b <= 0:
        raise SceneError(
            f"object {learned.name!r}: no such body in the explored scene; "
            "was the run made on another scene?"
        )
    quat_world = np.roll(np.asarray(learned.quat_world, dtype=float), 1)  # xyzw → wxyz
    mass = float(model.body_mass[b])
    ipos = np.array(model.body_ipos[b], dtype=float)
    iquat = np.array(model.body_iquat[b], dtype=float)
    inertia = np.array(model.body_inertia[b], dtype=float)
    nan = float("nan")
    axis_body = anchor_body = np.zeros(3)
    lower = upper = nan
    frictionloss = 0.0
    joint = learned.joint_type
    if joint in ONE_DOF:
        assert learned.axis_world is not None and learned.anchor_world is not None
        assert learned.theta_mean is not None
        rot = Rotation.from_quat(learned.quat_world).as_matrix()  # body → world
        axis_body = rot.T @ learned.axis_world
        axis_body = axis_body / np.linalg.norm(axis_body)
        anchor_body = (
            rot.T @ (learned.anchor_world - learned.p_world) if joint == "revolute" else np.zeros(3)
        )
        lower, upper = float(learned.theta_mean[0]), float(learned.theta_mean[1])
        decel = max(float(learned.theta_mean[2]), 0.0)
        m_qq = axis_inertia(
            mass, ipos, iquat, inertia, axis=axis_body, anchor=anchor_body, joint=joint
        )
        frictionloss = decel * m_qq
    return TwinBody(
        learned=learned,
        p_world=np.asarray(learned.p_world, dtype=float),
        quat_world=quat_world,
        joint=joint,
        axis_body=axis_body,
        anchor_body=anchor_body,
        lower=lower,
        upper=upper,
        frictionloss=frictionloss,
        mass=mass,
        ipos=ipos,
        iquat=iquat,
        inertia=inertia,
        geoms=_geoms(model, b, learned.name),
    )


def twin_scene(
    model: mujoco.MjModel,
    learned: LearnedScene,
    *,
    name: str = "twin",
    substeps: int = 1,
    limit_solref: tuple[float, float] = LIMIT_SOLREF,
) -> TwinScene:
    """The twin of a learned scene, with the shapes and inertia of the explored scene's model.

    Args:
        model: the explored scene's compiled model (the world's).
        learned: the learned model of that scene.
        name: the twin's model name.
        substeps: physics steps of the twin per step of the scene.
        limit_solref: the joints' limit reference (MuJoCo's direct form).

    Raises:
        SceneError: a learned object whose body is not the scene's body of
            that name, or a geom type no twin format can hold.
    """
    return TwinScene(
        name=name,
        timestep=float(model.opt.timestep) / substeps,
        gravity=np.array(model.opt.gravity, dtype=float),
        world_geoms=_geoms(model, 0, "world"),
        bodies=tuple(_body(model, o) for o in learned.objects),
        limit_solref=limit_solref,
    )
