"""Ground truth of a compiled model: what joins each object to the world.

Kept apart from what the agent perceives (:mod:`dofscout.worlds.objects`):
only evaluation code and ``dofscout scene check`` read it.
"""

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from dofscout.worlds._mj import mujoco

__all__ = ["DOMINANT_RATIO", "GROUND_TRUTH_KINDS", "GroundTruth", "ground_truth"]

#: Every kind :func:`ground_truth` reports.
GROUND_TRUTH_KINDS: tuple[str, ...] = ("static", "revolute", "prismatic", "free", "compound")

#: A compound part's chain has a dominant joint when that joint, run over its
#: range, moves the part's points (its centre of mass and its geoms' surface)
#: at least this many times as far as any other joint of the chain does
#: (:func:`_dominant_joint`, :func:`_sweep`).
DOMINANT_RATIO = 5.0

_KIND_OF_JOINT = {
    int(mujoco.mjtJoint.mjJNT_HINGE): "revolute",
    int(mujoco.mjtJoint.mjJNT_SLIDE): "prismatic",
    int(mujoco.mjtJoint.mjJNT_FREE): "free",
}


@dataclass(frozen=True)
class GroundTruth:
    """How one object is joined to the world, at the model's initial state.

    Attributes:
        name: the object's name.
        body: MuJoCo body id.
        kind: one of :data:`GROUND_TRUTH_KINDS`: ``static`` (no joint between
            the body and the world, or every one held by an equality:
            :attr:`locked_by`), ``revolute`` (one hinge), ``prismatic``
            (one slide), ``free`` (one free joint), ``compound`` (anything else).
        joints: ids of every joint between the body and the world.
        joint: the single joint's id (revolute, prismatic, free), else ``None``.
        joint_name: its name, or ``""``.
        axis_world: shape (3,), unit joint axis in the world (revolute,
            prismatic), else ``None``.
        anchor_world: shape (3,), a point on the joint axis in the world [m]
            (revolute, prismatic), else ``None``.
        lower: lower limit [rad or m]; ``-inf`` when unlimited, ``nan`` when
            there is no 1-DOF joint.
        upper: upper limit [rad or m], likewise.
        damping: viscous damping [N s/m or N m s/rad], ``nan`` without a 1-DOF joint.
        frictionloss: dry friction [N or N m], ``nan`` without a 1-DOF joint.
        inertia: effective inertia of the joint coordinate at the initial
            state, armature included [kg or kg m^2], ``nan`` without a 1-DOF joint.
        q0: the joint coordinate at the initial state [rad or m], ``nan``
            without a 1-DOF joint.
        stiffness: the joint's spring stiffness [N/m or N m/rad] (MJCF
            ``stiffness``: a self-closing flap, a latch), 0 without a spring,
            ``nan`` without a 1-DOF joint. The point-mass model has no spring.
        springref: the coordinate at which the spring is at rest [rad or m]
            (MJCF ``springref``), ``nan`` without a spring or a 1-DOF joint.
        locked_by: the names of the active equality constraints that hold
            every joint of the chain fixed (a door locked by a joint equality,
            a drawer welded shut); its kind is then ``static``, its joints
            still listed. Empty otherwise.
        coupled_with: the names of the joints that active equalities couple
            to the object's own joints (two doors on one fixed tendon held
            at its length, a URDF ``<mimic>`` joint, an MJCF joint equality
            between two joints): moving one moves the others. The object is
            still scored as its own joint, with its own limits; an action on
            a coupled part moves them all, and the loop observes each.
        coupled_by: the names of those equalities.
        dominant: for a compound part whose chain one joint dominates (it
            moves the part's points :data:`DOMINANT_RATIO` times as far as
            any other: a safe's dial, carried 0.36 m by the door's swing and
            turned 0.06 m at its rim by its own spin), that joint's type
            (``revolute``, ``prismatic``): the one-DOF motion the part
            makes in the world, which is what the loop observes and
            scores it as. Its ``joint``, axis, anchor, limits, ``q0`` and
            dynamics are then that joint's. ``""`` otherwise (the robosuite
            door's latch, whose grip its own turn moves 0.21 m and the
            door's swing 0.19 m; a pocket door that slides 0.15 m and swings
            its edge 0.09 m; a ball joint).
    """

    name: str
    body: int
    kind: str
    joints: tuple[int, ...]
    joint: int | None
    joint_name: str
    axis_world: NDArray[np.float64] | None
    anchor_world: NDArray[np.float64] | None
    lower: float
    upper: float
    damping: float
    frictionloss: float
    inertia: float
    q0: float
    stiffness: float = math.nan
    springref: float = math.nan
    locked_by: tuple[str, ...] = ()
    coupled_with: tuple[str, ...] = ()
    coupled_by: tuple[str, ...] = ()
    dominant: str = ""

    @property
    def scored_joint(self) -> int | None:
        """The joint whose coordinate the part is scored in, ``None`` where there is none.

        Its one-DOF joint, or a compound part's :attr:`dominant` joint.
        """
        if self.kind in ("revolute", "prismatic") or self.dominant:
            return self.joint
        return None

    @property
    def friction_decel(self) -> float:
        """Friction as the point-mass model's Coulomb deceleration, frictionloss / inertia.

        Returns:
            Deceleration [rad/s^2 or m/s^2]; ``nan`` without a 1-DOF joint.
        """
        return self.frictionloss / self.inertia if self.inertia > 0 else math.nan


def _sweep(
    model: "mujoco.MjModel",
    data: "mujoco.MjData",
    body: int,
    joint: int,
    local: NDArray[np.float64],
) -> float:
    """How far ``joint`` alone, run over its range, moves ``body``'s points [m].

    The largest distance any of its points ``local`` (:func:`_body_points`:
    the centre of mass and points on its geoms' surfaces, in the body's
    frame) moves between two of
    five coordinates from the lower limit to the upper (an unlimited hinge:
    a whole turn from its initial coordinate; an unlimited slide:
    infinity), the chain's other joints where ``data`` has them. A turn
    about the part's own pivot counts, as the sensor sees it turn: the
    distance its centre of mass travels alone missed it (the robosuite
    latch's centre moves 0.025 m as it turns, its grip 0.21 m).
    """
    adr = int(model.jnt_qposadr[joint])
    q0 = float(data.qpos[adr])
    if model.jnt_limited[joint]:
        lo, hi = (float(v) for v in model.jnt_range[joint])
    elif int(model.jnt_type[joint]) == int(mujoco.mjtJoint.mjJNT_HINGE):
        lo, hi = q0 - math.pi, q0 + math.pi
    else:
        return math.inf
    scratch = mujoco.MjData(model)
    scratch.qpos[:] = data.qpos
    places = []
    for q in np.linspace(lo, hi, 5):
        scratch.qpos[adr] = q
        mujoco.mj_kinematics(model, scratch)
        places.append(scratch.xpos[body] + local @ scratch.xmat[body].reshape(3, 3).T)
    p = np.stack(places)  # (coordinate, point, xyz)
    return float(np.max(np.linalg.norm(p[:, None] - p[None], axis=-1)))


def _body_points(model: "mujoco.MjModel", body: int) -> NDArray[np.float64]:
    """Points of ``body`` in its own frame: its centre of mass and its geoms' surfaces.

    A box's corners, a cylinder's or capsule's rims (8 each) and ends, a
    sphere's or ellipsoid's six poles, up to 64 of a mesh's vertices.
    """
    geom = mujoco.mjtGeom
    ring = np.linspace(0.0, 2.0 * math.pi, 8, endpoint=False)
    unit = np.array([[x, y, z] for x in (-1, 1) for y in (-1, 1) for z in (-1, 1)], dtype=float)
    out = [np.array(model.body_ipos[body], dtype=float)[None]]
    start = int(model.body_geomadr[body])
    for g in range(start, start + int(model.body_geomnum[body])):
        kind, size = int(model.geom_type[g]), np.array(model.geom_size[g], dtype=float)
        if kind == int(geom.mjGEOM_BOX):
            pts = unit * size
        elif kind in (int(geom.mjGEOM_CYLINDER), int(geom.mjGEOM_CAPSULE)):
            r, h = size[0], size[1]
            rims = [[r * math.cos(a), r * math.sin(a), z] for a in ring for z in (-h, h)]
            end = h + (r if kind == int(geom.mjGEOM_CAPSULE) else 0.0)
            pts = np.array([*rims, [0.0, 0.0, end], [0.0, 0.0, -end]])
        elif kind in (int(geom.mjGEOM_SPHERE), int(geom.mjGEOM_ELLIPSOID)):
            radii = size if kind == int(geom.mjGEOM_ELLIPSOID) else np.full(3, size[0])
            pts = np.concatenate([np.diag(radii), -np.diag(radii)])
        elif kind == int(geom.mjGEOM_MESH) and int(model.geom_dataid[g]) >= 0:
            mesh = int(model.geom_dataid[g])
            a, n = int(model.mesh_vertadr[mesh]), int(model.mesh_vertnum[mesh])
            pts = np.array(model.mesh_vert[a : a + n], dtype=float)[:: max(1, n // 64)]
        else:  # a plane, a height field: no part's shape
            continue
        rot = np.zeros(9)
        mujoco.mju_quat2Mat(rot, model.geom_quat[g])
        out.append(np.array(model.geom_pos[g], dtype=float) + pts @ rot.reshape(3, 3).T)
    return np.concatenate(out)


def _dominant_joint(
    model: "mujoco.MjModel", data: "mujoco.MjData", body: int, joints: tuple[int, ...]
) -> int | None:
    """The joint of a chain of hinges and slides that dominates the body's motion, if one does.

    It moves the body's points :data:`DOMINANT_RATIO` times as far as any
    other joint of the chain that no equality holds (:func:`_sweep`); where
    one joint alone is not held (a latch on a locked door), that one. A
    chain with a ball or free joint has none.
    """
    one_dof = (int(mujoco.mjtJoint.mjJNT_HINGE), int(mujoco.mjtJoint.mjJNT_SLIDE))
    if len(joints) < 2 or any(int(model.jnt_type[j]) not in one_dof for j in joints):
        return None
    held, _ = _held(model, joints)
    free = tuple(j for j in joints if j not in held)
    if not free:
        return None
    local = _body_points(model, body)  # the same points for every joint of the chain
    sweeps = np.array([_sweep(model, data, body, j, local) for j in free])
    order = np.argsort(-sweeps, kind="stable")
    best = float(sweeps[order[0]])
    second = float(sweeps[order[1]]) if len(free) > 1 else 0.0
    if not math.isfinite(best) or best <= 0.0 or best < DOMINANT_RATIO * second:
        return None
    return free[int(order[0])]


def _chain_joints(model: "mujoco.MjModel", body: int) -> tuple[int, ...]:
    joints: list[int] = []
    b = body
    while b > 0:
        start, n = int(model.body_jntadr[b]), int(model.body_jntnum[b])
        joints.extend(range(start, start + n))
        b = int(model.body_parentid[b])
    return tuple(joints)


def _locks(model: "mujoco.MjModel", joints: tuple[int, ...]) -> tuple[str, ...]:
    """The active equalities that hold every one of ``joints`` fixed; ``()`` if one is free."""
    held, names = _held(model, joints)
    return tuple(names) if joints and set(joints) <= held else ()


def _held(model: "mujoco.MjModel", joints: tuple[int, ...]) -> tuple[set[int], list[str]]:
    """The joints of ``joints`` active equalities hold fixed, and those equalities' names.

    A joint equality without a second joint fixes its joint at its initial
    coordinate (MJCF ``<equality><joint joint1="hinge"/>``: a locked door);
    a weld between a body below the joints and a body with no joint above
    it (the world, a carcass) fixes every joint between them (a drawer glued
    shut). A joint coupled to another joint is not held.
    """
    held: set[int] = set()
    names: list[str] = []
    for e in range(model.neq):
        if not model.eq_active0[e]:
            continue
        kind, one, two = int(model.eq_type[e]), int(model.eq_obj1id[e]), int(model.eq_obj2id[e])
        if kind == int(mujoco.mjtEq.mjEQ_JOINT) and two < 0 and one in joints:
            fixed = {one}
        elif kind == int(mujoco.mjtEq.mjEQ_WELD) and int(model.eq_objtype[e]) == int(
            mujoco.mjtObj.mjOBJ_BODY
        ):
            a, b = _chain_joints(model, one), _chain_joints(model, two)
            fixed = set(a) if not b else set(b) if not a else set()
        else:
            continue
        if fixed & set(joints):
            held |= fixed
            names.append(_equality_name(model, e))
    return held & set(joints), names


def _equality_name(model: "mujoco.MjModel", e: int) -> str:
    """An equality's name; an unnamed one (a URDF ``<mimic>``) named by what it ties.

    ``"output_shaft_joint mimics handwheel_joint"`` for a joint equality
    between two joints, ``"hinge held"`` for one that fixes its joint,
    ``"tendon doors held"``, ``"weld drawer to carcass"`` (a connect alike);
    ``equality<id>`` where its objects are unnamed too.
    """
    name = str(mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_EQUALITY, e) or "")
    if name:
        return name
    kind, one, two = int(model.eq_type[e]), int(model.eq_obj1id[e]), int(model.eq_obj2id[e])
    of = {
        int(mujoco.mjtEq.mjEQ_JOINT): mujoco.mjtObj.mjOBJ_JOINT,
        int(mujoco.mjtEq.mjEQ_TENDON): mujoco.mjtObj.mjOBJ_TENDON,
        int(mujoco.mjtEq.mjEQ_WELD): mujoco.mjtObj.mjOBJ_BODY,
        int(mujoco.mjtEq.mjEQ_CONNECT): mujoco.mjtObj.mjOBJ_BODY,
    }.get(kind)
    if of is None or int(model.eq_objtype[e]) not in (int(of), int(mujoco.mjtObj.mjOBJ_UNKNOWN)):
        return f"equality{e}"  # a site-based weld, a flex: no body names to give
    a = mujoco.mj_id2name(model, of, one) if one >= 0 else None
    b = mujoco.mj_id2name(model, of, two) if two >= 0 else None
    if not a or (two >= 0 and not b):
        return f"equality{e}"
    if kind == int(mujoco.mjtEq.mjEQ_JOINT):
        return f"{a} mimics {b}" if b else f"{a} held"
    if kind == int(mujoco.mjtEq.mjEQ_TENDON):
        return f"tendon {a} and {b} held" if b else f"tendon {a} held"
    word = "weld" if kind == int(mujoco.mjtEq.mjEQ_WELD) else "connect"
    return f"{word} {a} to {b or 'world'}"


def _tendon_joints(model: "mujoco.MjModel", tendon: int) -> set[int]:
    """The joints a fixed tendon's length is made of (none for a spatial one)."""
    start, n = int(model.tendon_adr[tendon]), int(model.tendon_num[tendon])
    wraps = range(start, start + n)
    joint = int(mujoco.mjtWrap.mjWRAP_JOINT)
    return {int(model.wrap_objid[w]) for w in wraps if int(model.wrap_type[w]) == joint}


def _couplings(
    model: "mujoco.MjModel", joints: tuple[int, ...]
) -> tuple[tuple[str, ...], tuple[str, ...]]:
    """The joints active equalities couple to ``joints``, and those equalities' names.

    A joint equality between two joints (a URDF mimic), and a tendon
    equality over fixed tendons (one tendon held at its length couples the
    joints it sums; two tendons couple all of theirs).
    """
    mine = set(joints)
    others: list[int] = []
    names: list[str] = []
    for e in range(model.neq):
        if not model.eq_active0[e]:
            continue
        kind, one, two = int(model.eq_type[e]), int(model.eq_obj1id[e]), int(model.eq_obj2id[e])
        if kind == int(mujoco.mjtEq.mjEQ_JOINT) and two >= 0:
            coupled = {one, two}
        elif kind == int(mujoco.mjtEq.mjEQ_TENDON):
            coupled = set().union(*(_tendon_joints(model, t) for t in (one, two) if t >= 0))
        else:
            continue
        if not coupled & mine or coupled <= mine:
            continue
        others.extend(j for j in sorted(coupled - mine) if j not in others)
        names.append(_equality_name(model, e))
    joint_names = tuple(
        mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_JOINT, j) or f"joint{j}" for j in others
    )
    return joint_names, tuple(names)


def ground_truth(
    model: "mujoco.MjModel", data: "mujoco.MjData", body: int, name: str
) -> GroundTruth:
    """Extract the ground truth of one body.

    Args:
        model: compiled model.
        data: data after ``mj_forward`` at the initial state.
        body: body id.
        name: object name to record.

    Returns:
        The body's ground truth; limits are in radians (MuJoCo converts an
        MJCF's degrees when compiling).
    """
    joints = _chain_joints(model, body)
    kind = "static"
    if len(joints) == 1:
        kind = _KIND_OF_JOINT.get(int(model.jnt_type[joints[0]]), "compound")
    elif joints:
        kind = "compound"
    nan = math.nan
    locks = _locks(model, joints)
    if locks:  # every joint held: nothing an agent does moves it
        kind = "static"
    coupled_with, coupled_by = _couplings(model, joints) if joints and not locks else ((), ())
    dominant = _dominant_joint(model, data, body, joints) if kind == "compound" else None
    if kind not in ("revolute", "prismatic") and dominant is None:
        joint = joints[0] if kind == "free" else None
        jname = (
            mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_JOINT, joint) if joint is not None else ""
        )
        return GroundTruth(
            name, body, kind, joints, joint, jname or "", None, None, nan, nan, nan, nan, nan, nan,
            locked_by=locks, coupled_with=coupled_with, coupled_by=coupled_by,
        )  # fmt: skip
    j = joints[0] if dominant is None else dominant
    dof = int(model.jnt_dofadr[j])
    full = np.zeros((model.nv, model.nv))
    mujoco.mj_fullM(model, data, full)
    if model.jnt_limited[j]:
        lower, upper = (float(v) for v in model.jnt_range[j])
    else:
        lower, upper = -math.inf, math.inf
    stiffness = float(model.jnt_stiffness[j])
    return GroundTruth(
        name=name,
        body=body,
        kind=kind,
        joints=joints,
        joint=j,
        joint_name=mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_JOINT, j) or "",
        axis_world=np.array(data.xaxis[j], dtype=float),
        anchor_world=np.array(data.xanchor[j], dtype=float),
        lower=lower,
        upper=upper,
        damping=float(model.dof_damping[dof]),
        frictionloss=float(model.dof_frictionloss[dof]),
        inertia=float(full[dof, dof]),
        q0=float(data.qpos[model.jnt_qposadr[j]]),
        stiffness=stiffness,
        springref=float(model.qpos_spring[model.jnt_qposadr[j]]) if stiffness > 0 else math.nan,
        coupled_with=coupled_with,
        coupled_by=coupled_by,
        dominant=_KIND_OF_JOINT[int(model.jnt_type[j])] if dominant is not None else "",
    )
