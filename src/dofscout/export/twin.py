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
``frictionloss / inertia = F``; a damping rate ``b`` [1/s] becomes
``damping = b · M_qq`` likewise.

Limits are in the twin joint's own coordinate, which is the loop's shared
one: the body sits at the learned zero pose at q = 0. They bounce as the
explored scene's do: with the limit constants the scene gives all its joints
(:func:`scene_limit_constants`; a built scene's are
:data:`dofscout.worlds.build.LIMIT_SOLREF` / ``LIMIT_SOLIMP``).

θ to joint (:func:`twin_joint`, ``correction``). The point-mass model's θ
has two biases against such a joint (:mod:`dofscout.export.calibrate`): its
limits lie a shift ``c·|v|`` beyond the soft ones and its friction has taken
the bounces' losses. ``none`` writes θ as learned; ``bias`` takes the
predicted shift off each limit and the restitution's share off the friction;
``refit-friction`` keeps that range and fits the friction again in the
twin's own physics to the object's observed free motions; ``refit`` (the
default) fits a damping rate as well (the point-mass model has none).

The learned model has no gravity term, so a one-DOF body of the twin is
gravity-compensated (``gravcomp = 1``): a learned axis a fraction of a degree
off the vertical must not make gravity turn the twin's door.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray
from scipy.spatial.transform import Rotation

from dofscout.errors import SceneError
from dofscout.export.calibrate import (
    CORRECTIONS,
    JointParameters,
    corrected_joint,
    limit_law,
    refit_joint,
)
from dofscout.export.model import ONE_DOF, LearnedObject, LearnedScene
from dofscout.worlds._mj import mujoco
from dofscout.worlds.build import LIMIT_SOLIMP, LIMIT_SOLREF

__all__ = [
    "DEFAULT_CORRECTION",
    "GEOM_TYPES",
    "TwinBody",
    "TwinGeom",
    "TwinScene",
    "axis_inertia",
    "scene_limit_constants",
    "twin_joint",
    "twin_scene",
]

FloatArray = NDArray[np.float64]
#: How a twin turns learned θ into its joints unless told otherwise (see :func:`twin_joint`).
DEFAULT_CORRECTION = "refit"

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
        damping: MuJoCo viscous damping [N m s/rad or N s/m] (one-DOF, else 0).
        gravcomp: MuJoCo gravity compensation of the body (1: none acts on it).
        joint_note: how the joint's range, friction and damping were found.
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
    damping: float = 0.0
    gravcomp: float = 0.0
    joint_note: str = ""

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
        limit_margin: MuJoCo ``margin`` of every one-DOF joint [rad or m].
        correction: how learned θ became the joints' parameters.
    """

    name: str
    timestep: float
    gravity: FloatArray
    world_geoms: tuple[TwinGeom, ...]
    bodies: tuple[TwinBody, ...]
    limit_solref: tuple[float, float] = LIMIT_SOLREF
    limit_solimp: tuple[float, float, float, float, float] = LIMIT_SOLIMP
    limit_margin: float = 0.0
    correction: str = "none"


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


def scene_limit_constants(
    model: mujoco.MjModel,
) -> tuple[tuple[float, float], tuple[float, float, float, float, float], float]:
    """The limit constants the explored scene gives its joints: (solref, solimp, margin).

    A built scene gives every joint :data:`~dofscout.worlds.build.LIMIT_SOLREF`
    and :data:`~dofscout.worlds.build.LIMIT_SOLIMP`; an MJCF scene whatever its
    defaults declare. These are the scene's, not one joint's: if the scene's
    hinge and slide joints do not all share one set, the scene builder's
    constants are used.
    """
    one_dof = [
        j
        for j in range(model.njnt)
        if int(model.jnt_type[j])
        in (int(mujoco.mjtJoint.mjJNT_HINGE), int(mujoco.mjtJoint.mjJNT_SLIDE))
    ]
    sets = {
        (
            tuple(float(x) for x in model.jnt_solref[j]),
            tuple(float(x) for x in model.jnt_solimp[j]),
            float(model.jnt_margin[j]),
        )
        for j in one_dof
    }
    if len(sets) == 1:
        solref, solimp, margin = sets.pop()
        return (
            (solref[0], solref[1]),
            (solimp[0], solimp[1], solimp[2], solimp[3], solimp[4]),
            margin,
        )
    return LIMIT_SOLREF, LIMIT_SOLIMP, 0.0


def twin_joint(
    learned: LearnedObject,
    *,
    correction: str,
    timestep: float,
    solref: tuple[float, float] = LIMIT_SOLREF,
    solimp: tuple[float, float, float, float, float] = LIMIT_SOLIMP,
) -> JointParameters:
    """The twin joint's range, deceleration and damping rate from a learned one-DOF object.

    Args:
        learned: a revolute or prismatic learned object.
        correction: one of :data:`~dofscout.export.calibrate.CORRECTIONS`:
            ``none`` (θ as learned), ``bias`` (θ less the soft limit's
            predicted biases), ``refit-friction`` (that range, the friction
            refitted in the twin's physics) or ``refit`` (friction and damping
            refitted).
        timestep: the twin's physics step [s].
        solref: the twin's limit reference.
        solimp: the twin's limit impedance.

    Raises:
        SceneError: an unknown correction.
    """
    assert learned.theta_mean is not None
    theta = np.asarray(learned.theta_mean, dtype=float)
    joint = JointParameters(float(theta[0]), float(theta[1]), max(float(theta[2]), 0.0))
    if correction not in CORRECTIONS:
        raise SceneError(f"correction: unknown {correction!r}; allowed: {', '.join(CORRECTIONS)}")
    if correction == "none" or not learned.series or learned.series_dt is None:
        return joint
    law = limit_law(timestep, solref, solimp)
    joint = corrected_joint(
        learned.series, learned.series_dt, theta, law, at_rest=frozenset(learned.rest_limits),
        restitution=learned.restitution,
    )  # fmt: skip
    if correction.startswith("refit"):
        joint = refit_joint(
            learned.joint_type, learned.series, learned.series_dt, joint, timestep=timestep,
            damping=correction == "refit", solref=solref, solimp=solimp,
        )  # fmt: skip
    return joint


def _body(
    model: mujoco.MjModel,
    learned: LearnedObject,
    *,
    correction: str,
    solref: tuple[float, float],
    solimp: tuple[float, float, float, float, float],
    timestep: float,
) -> TwinBody:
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
    frictionloss = damping = gravcomp = 0.0
    note = ""
    joint = learned.joint_type
    if joint in ONE_DOF:
        assert learned.axis_world is not None and learned.anchor_world is not None
        rot = Rotation.from_quat(learned.quat_world).as_matrix()  # body → world
        axis_body = rot.T @ learned.axis_world
        axis_body = axis_body / np.linalg.norm(axis_body)
        anchor_body = (
            rot.T @ (learned.anchor_world - learned.p_world) if joint == "revolute" else np.zeros(3)
        )
        params = twin_joint(
            learned, correction=correction, timestep=timestep, solref=solref, solimp=solimp
        )
        lower, upper, note = params.lower, params.upper, params.note
        m_qq = axis_inertia(
            mass, ipos, iquat, inertia, axis=axis_body, anchor=anchor_body, joint=joint
        )
        frictionloss = params.decel * m_qq
        damping = params.damping_rate * m_qq
        gravcomp = 1.0  # see the module docstring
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
        damping=damping,
        gravcomp=gravcomp,
        joint_note=note,
    )


def twin_scene(
    model: mujoco.MjModel,
    learned: LearnedScene,
    *,
    name: str = "twin",
    correction: str = DEFAULT_CORRECTION,
) -> TwinScene:
    """The twin of a learned scene, with the shapes and inertia of the explored scene's model.

    Args:
        model: the explored scene's compiled model (the world's).
        learned: the learned model of that scene.
        name: the twin's model name.
        correction: how learned θ becomes each joint's parameters (see :func:`twin_joint`).

    Raises:
        SceneError: a learned object whose body is not the scene's body of
            that name, a geom type no twin format can hold, or an unknown
            correction.
    """
    solref, solimp, margin = scene_limit_constants(model)
    timestep = float(model.opt.timestep)
    return TwinScene(
        name=name,
        timestep=timestep,
        gravity=np.array(model.opt.gravity, dtype=float),
        world_geoms=_geoms(model, 0, "world"),
        bodies=tuple(
            _body(model, o, correction=correction, solref=solref, solimp=solimp, timestep=timestep)
            for o in learned.objects
        ),
        limit_solref=solref,
        limit_solimp=solimp,
        limit_margin=margin,
        correction=correction,
    )
