"""A loaded scene: MuJoCo model and data, the perceived object table, the ground truth.

The world is the one mutable thing of the physical pipeline: pushes change its
state and the state persists (a door stays where it was pushed) until
:meth:`World.reset`.
"""

import copy
import math
import warnings
from collections.abc import Callable, Collection, Iterator, Mapping, Sequence
from contextlib import contextmanager
from dataclasses import dataclass
from importlib import resources
from pathlib import Path
from types import MappingProxyType

import numpy as np
from numpy.typing import NDArray

from dofscout.errors import DofscoutWarning, SceneError
from dofscout.worlds._mj import mujoco
from dofscout.worlds.assets import (
    check_mjcf_files,
    is_urdf,
    load_asset,
    mujoco_message,
    prepare_meshes,
    quiet_mujoco_warnings,
    split_mesh_pieces,
    warn_of_radians_read_as_degrees,
)
from dofscout.worlds.build import (
    ATTACH_CONFLICT_WARNING,
    EFFECTOR_BODY,
    EFFECTOR_PREFIX,
    EMPTY_PREFIX_WARNING,
    INCLUDE_KEYFRAME,
    add_effector,
    attach_conflict_note,
    mjspec_from_scene,
)
from dofscout.worlds.robots import robot_bases
from dofscout.worlds.spec import IncludeSpec, SceneOptions, SceneSpec, load_scene_spec
from dofscout.worlds.truth import GroundTruth, ground_truth

__all__ = [
    "SHIPPED_SCENES",
    "PerceivedObject",
    "World",
    "collides",
    "is_bar_on_a_panel",
    "is_handle_geom",
    "is_marked_by_a_handle_site",
    "load_world",
    "rigid_groups",
    "scene_path",
]

#: Scenes shipped as package data, by name.
SHIPPED_SCENES: tuple[str, ...] = ("apartment", "home", "wall-and-door")

_GEOM_NAMES = {
    int(mujoco.mjtGeom.mjGEOM_PLANE): "plane",
    int(mujoco.mjtGeom.mjGEOM_SPHERE): "sphere",
    int(mujoco.mjtGeom.mjGEOM_CAPSULE): "capsule",
    int(mujoco.mjtGeom.mjGEOM_ELLIPSOID): "ellipsoid",
    int(mujoco.mjtGeom.mjGEOM_CYLINDER): "cylinder",
    int(mujoco.mjtGeom.mjGEOM_BOX): "box",
    int(mujoco.mjtGeom.mjGEOM_MESH): "mesh",
}


@dataclass(frozen=True)
class PerceivedObject:
    """What a robot could see of one object: no joint information.

    An object is a rigid group of bodies: a body with a joint of its own (or
    one hanging from the world), and every body below it welded to it without
    a joint (a door's handle modelled as a body of its own, a free kettle's
    shell). Its representative body, :attr:`body`, is the group's first body
    with geoms; forces applied to it at any of the group's points act on the
    whole rigid group.

    Attributes:
        name: object name (the representative body's name, or ``body<id>`` if
            it has none).
        body: MuJoCo body id of the representative body.
        geoms: ids of the group's geoms, visual-only ones included.
        shape: primitive type of the largest geom (``box``, ``mesh``, ...).
        size: shape (3,), MuJoCo size of that geom [m].
        p_world: shape (3,), body frame origin at load time [m].
        quat_world: shape (4,), body orientation at load time, (x, y, z, w).
        aabb_world: shape (2, 3), world-aligned bounding box (min, max) of the
            body's geoms at load time [m].
        handle_geoms: ids of the group's colliding geoms that are handles: a
            name containing ``handle`` (any case), or no name and a body whose
            name contains it; what a person would grip; empty when it has none.
        bodies: ids of every body of the group, :attr:`body` first.
        contact_geoms: where an agent touches it: the group's geoms that
            collide (``contype`` or ``conaffinity`` non-zero), or all of them
            when none does (a purely visual body, which can be pushed but not
            gripped). Visual shells beside collision geoms are not targets.
    """

    name: str
    body: int
    geoms: tuple[int, ...]
    shape: str
    size: NDArray[np.float64]
    p_world: NDArray[np.float64]
    quat_world: NDArray[np.float64]
    aabb_world: NDArray[np.float64]
    handle_geoms: tuple[int, ...] = ()
    bodies: tuple[int, ...] = ()
    contact_geoms: tuple[int, ...] = ()


def scene_path(name: str) -> Path:
    """The file of a shipped scene, by name."""
    if name not in SHIPPED_SCENES:
        raise SceneError(f"unknown scene {name!r}; shipped scenes: {', '.join(SHIPPED_SCENES)}")
    return Path(str(resources.files("dofscout.worlds") / "scenes" / f"{name}.toml"))


def _geom_aabb_world(model: "mujoco.MjModel", data: "mujoco.MjData", g: int) -> NDArray[np.float64]:
    centre, half = model.geom_aabb[g, :3], model.geom_aabb[g, 3:]
    rot = data.geom_xmat[g].reshape(3, 3)
    c = data.geom_xpos[g] + rot @ centre
    h = np.abs(rot) @ half
    return np.stack([c - h, c + h])


def collides(model: "mujoco.MjModel", geom: int) -> bool:
    """Whether a geom takes part in collisions (``contype`` or ``conaffinity`` non-zero)."""
    return bool(model.geom_contype[geom] or model.geom_conaffinity[geom])


def is_handle_geom(model: "mujoco.MjModel", geom: int) -> bool:
    """Whether a geom is a handle.

    It is when its name contains ``handle`` (any case), or a site named so
    marks it (:func:`is_marked_by_a_handle_site`: robosuite's grasp sites),
    or it has no name and its body's name does (a handle modelled as a body
    of its own), or it has no name and is shaped like one: a grab bar on a
    panel (:func:`is_bar_on_a_panel`), as a person sees a handle without a label.
    """
    name = mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_GEOM, geom)
    if name and "handle" in name.lower():
        return True
    if is_marked_by_a_handle_site(model, geom):
        return True
    if name:
        return False
    body = mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_BODY, int(model.geom_bodyid[geom]))
    return "handle" in (body or "").lower() or is_bar_on_a_panel(model, geom)


#: A grab bar's two thinner half-sizes are at most this [m] (a bar a hand
#: closes round, up to 5 cm thick: the Franka kitchen's cabinet door and
#: sliding-door handles are cylinders of radius 2.2 cm) ...
BAR_MAX_HALF_THICKNESS = 0.025
#: ... its half-length at least this many times the larger of them ...
BAR_MIN_ASPECT = 3.0
#: ... and at most this [m] (longer: a rail, a shelf's edge).
BAR_MAX_HALF_LENGTH = 0.3
#: A panel's two larger half-sizes are at least this [m]: a door, a drawer
#: front, a sliding panel (a 4 cm knob is none: its grip ridge is no handle).
PANEL_MIN_HALF_WIDTH = 0.05


def _quat_mat(quat: NDArray[np.float64]) -> NDArray[np.float64]:
    rot = np.zeros(9)
    mujoco.mju_quat2Mat(rot, quat)
    return rot.reshape(3, 3)


def _part_bodies(model: "mujoco.MjModel", body: int) -> tuple[int, list[int]]:
    """The moving part a body belongs to: its first body with a joint, and every body welded to it.

    A handle modelled as a body of its own without a joint moves with the
    door it hangs from. A body with no jointed ancestor (a fixture of the
    scene) is a part of its own.
    """
    root = body
    while model.body_jntnum[root] == 0 and model.body_parentid[root] != 0:
        root = int(model.body_parentid[root])
    if model.body_jntnum[root] == 0:
        return body, [body]
    welded = []
    for b in range(model.nbody):
        up = b
        while up != root and model.body_jntnum[up] == 0 and up != 0:
            up = int(model.body_parentid[up])
        if up == root:
            welded.append(b)
    return root, welded


def _body_in_root(
    model: "mujoco.MjModel", body: int, root: int
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """A body's frame in the frame of body ``root`` (itself or an ancestor): position, rotation."""
    chain = []
    b = body
    while b != root:
        chain.append(b)
        b = int(model.body_parentid[b])
    pos, rot = np.zeros(3), np.eye(3)
    for b in reversed(chain):
        pos, rot = pos + rot @ model.body_pos[b], rot @ _quat_mat(model.body_quat[b])
    return pos, rot


def _local_box(
    model: "mujoco.MjModel", geom: int, root: int
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """A geom's bounding box in the frame of body ``root`` (its own body or one it is welded to).

    Returns:
        The box's centre, shape (3,), and its axes, shape (3, 3).
    """
    pos, rot = _body_in_root(model, int(model.geom_bodyid[geom]), root)
    r = rot @ _quat_mat(model.geom_quat[geom])
    return pos + rot @ model.geom_pos[geom] + r @ model.geom_aabb[geom, :3], r


def is_bar_on_a_panel(model: "mujoco.MjModel", geom: int) -> bool:
    """Whether a colliding geom is a grab bar standing off a panel of its own part.

    A bar: two half-sizes at most :data:`BAR_MAX_HALF_THICKNESS`, the third
    :data:`BAR_MIN_ASPECT` times longer and at most
    :data:`BAR_MAX_HALF_LENGTH`. A panel: another colliding geom of the part
    (the bar's body and the bodies welded to it without a joint: a handle
    modelled as a body of its own on a door) whose two larger half-sizes are
    at least :data:`PANEL_MIN_HALF_WIDTH`. The bar stands off the largest
    such panel when its centre lies beyond the panel's box along the panel's
    thinnest axis, its face normal (a handle on a door's face; not a spout
    off a kettle's side).
    """
    if not collides(model, geom) or model.geom_rbound[geom] <= 0.0:
        return False
    thin, mid, long = np.sort(model.geom_aabb[geom, 3:])
    if not (mid <= BAR_MAX_HALF_THICKNESS and BAR_MIN_ASPECT * mid <= long <= BAR_MAX_HALF_LENGTH):
        return False
    root, bodies = _part_bodies(model, int(model.geom_bodyid[geom]))
    panels = [
        g for b in bodies for g in _body_geoms(model, b)
        if g != geom and collides(model, g) and model.geom_rbound[g] > 0.0
        and np.sort(model.geom_aabb[g, 3:])[1] >= PANEL_MIN_HALF_WIDTH
    ]  # fmt: skip
    if not panels:
        return False
    panel = max(panels, key=lambda g: float(np.prod(model.geom_aabb[g, 3:])))
    centre, rot = _local_box(model, panel, root)
    bar, _ = _local_box(model, geom, root)
    half = np.maximum(model.geom_aabb[panel, 3:], 1e-9)
    offset = (rot.T @ (bar - centre)) / half
    normal = int(np.argmin(half))
    return bool(abs(offset[normal]) > 1.0 and int(np.argmax(np.abs(offset))) == normal)


def _site_in_root(model: "mujoco.MjModel", site: int, root: int) -> NDArray[np.float64]:
    """A site's position in the frame of body ``root`` (its own body or one it is welded to)."""
    pos, rot = _body_in_root(model, int(model.site_bodyid[site]), root)
    return np.asarray(pos + rot @ model.site_pos[site], dtype=float)


def is_marked_by_a_handle_site(model: "mujoco.MjModel", geom: int) -> bool:
    """Whether a site named ``*handle*`` of the geom's part lies on a colliding geom no panel.

    robosuite and other packages mark where to grasp with a site (``handle``,
    ``Door_handle``, often drawn with alpha 0) and name the geom under it
    anything (``grip``) or nothing. The geom is marked when the site's centre
    lies within its bounding box grown by the site's radius, and the geom is
    no panel: its middle half-size below :data:`PANEL_MIN_HALF_WIDTH` and
    its longest at most :data:`BAR_MAX_HALF_LENGTH` (a site on a door's face
    makes the handle under it the handle, not the door).
    """
    if model.nsite == 0 or not collides(model, geom) or model.geom_rbound[geom] <= 0.0:
        return False
    half = np.asarray(model.geom_aabb[geom, 3:], dtype=float)
    _, mid, long = np.sort(half)
    if mid >= PANEL_MIN_HALF_WIDTH or long > BAR_MAX_HALF_LENGTH:
        return False
    sites = [
        s for s in range(model.nsite)
        if "handle" in (mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_SITE, s) or "").lower()
    ]  # fmt: skip
    if not sites:
        return False
    root, bodies = _part_bodies(model, int(model.geom_bodyid[geom]))
    mine = [s for s in sites if int(model.site_bodyid[s]) in bodies]
    if not mine:
        return False
    centre, rot = _local_box(model, geom, root)
    for site in mine:
        local = rot.T @ (_site_in_root(model, site, root) - centre)
        if np.all(np.abs(local) <= half + float(model.site_size[site, 0])):
            return True
    return False


def _body_geoms(model: "mujoco.MjModel", body: int) -> range:
    start = int(model.body_geomadr[body])
    return range(start, start + int(model.body_geomnum[body])) if start >= 0 else range(0)


def _perceive(
    model: "mujoco.MjModel", data: "mujoco.MjData", bodies: Sequence[int], name: str
) -> PerceivedObject:
    geoms = tuple(g for b in bodies for g in _body_geoms(model, b))
    touchable = tuple(g for g in geoms if collides(model, g)) or geoms
    handles = tuple(g for g in touchable if is_handle_geom(model, g))
    boxes = [_geom_aabb_world(model, data, g) for g in geoms]
    largest = max(geoms, key=lambda g: float(np.prod(model.geom_aabb[g, 3:])))
    body = bodies[0]
    return PerceivedObject(
        name=name,
        body=body,
        geoms=geoms,
        shape=_GEOM_NAMES.get(int(model.geom_type[largest]), "other"),
        size=np.array(model.geom_size[largest], dtype=float),
        p_world=np.array(data.xpos[body], dtype=float),
        quat_world=np.roll(np.array(data.xquat[body], dtype=float), -1),
        aabb_world=np.stack([np.min([b[0] for b in boxes], 0), np.max([b[1] for b in boxes], 0)]),
        handle_geoms=handles,
        bodies=tuple(bodies),
        contact_geoms=touchable,
    )


def rigid_groups(model: "mujoco.MjModel", dropped: set[int]) -> list[list[int]]:
    """The model's bodies grouped into rigid objects, each group's bodies in tree order.

    A body starts a group when it has a joint of its own or hangs from the
    world; a body without a joint joins its parent's group when that group
    has a joint or geoms of its own at its first body (so that the frame
    bodies of a kitchen, which carry neither, do not fuse every fixture
    below them into one object). Bodies in ``dropped`` and their subtrees are
    left out.

    Returns:
        The groups, each a list of body ids, in order of their first body.
    """
    group_of: dict[int, int] = {}
    groups: dict[int, list[int]] = {}
    for body in range(1, model.nbody):
        parent = int(model.body_parentid[body])
        if body in dropped:
            continue
        root = group_of.get(parent) if parent != 0 and model.body_jntnum[body] == 0 else None
        if root is not None and (model.body_jntnum[root] > 0 or model.body_geomnum[root] > 0):
            group_of[body] = root
            groups[root].append(body)
        else:
            group_of[body] = body
            groups[body] = [body]
    return list(groups.values())


def _check_finite(model: "mujoco.MjModel", source: Path) -> None:
    """Refuse geometry or masses that are not finite: every pose would come out NaN.

    Raises:
        SceneError: names the first geom or body with a non-finite value.
    """
    geoms = np.hstack([model.geom_size, model.geom_aabb, model.geom_pos, model.geom_quat])
    bodies = np.hstack([model.body_mass[:, None], model.body_inertia, model.body_pos,
                        model.body_quat, model.body_ipos, model.body_iquat])  # fmt: skip
    joints = np.hstack([model.jnt_pos, model.jnt_axis])
    # An unlimited joint's range is unused; a limited one's must be finite.
    ranges = np.where(model.jnt_limited[:, None] > 0, model.jnt_range, 0.0)
    for kind, values, what in (
        (mujoco.mjtObj.mjOBJ_GEOM, geoms.reshape(model.ngeom, -1), "size, position or orientation"),
        (mujoco.mjtObj.mjOBJ_BODY, bodies, "mass, inertia, position or orientation"),
        (mujoco.mjtObj.mjOBJ_JOINT, np.hstack([joints, ranges]), "position, axis or range"),
        (mujoco.mjtObj.mjOBJ_KEY, np.hstack([model.key_qpos, model.key_ctrl]), "qpos or ctrl"),
    ):
        bad = np.flatnonzero(~np.all(np.isfinite(values), axis=1))
        if bad.size:
            i = int(bad[0])
            label = {
                mujoco.mjtObj.mjOBJ_GEOM: "geom", mujoco.mjtObj.mjOBJ_BODY: "body",
                mujoco.mjtObj.mjOBJ_JOINT: "joint", mujoco.mjtObj.mjOBJ_KEY: "keyframe",
            }[kind]  # fmt: skip
            name = mujoco.mj_id2name(model, kind, i) or f"{label}{i}"
            raise SceneError(f"{source}: {label} '{name}': its {what} is not finite")


def _check_compiled(model: "mujoco.MjModel", source: Path) -> None:
    """Refuse a compiled scene with non-finite values or an inverted joint range."""
    _check_finite(model, source)
    _check_ranges(model, source)


def _check_ranges(model: "mujoco.MjModel", source: Path) -> None:
    """Refuse a hinge or slide whose range has its lower end above its upper.

    MuJoCo compiles such a joint as unlimited (``limited="auto"``), so a
    slip of the pen would leave a door that swings round and a drawer that
    falls out, and ground truth without limits.

    Raises:
        SceneError: names the first such joint and its range.
    """
    one_dof = np.isin(model.jnt_type, (mujoco.mjtJoint.mjJNT_HINGE, mujoco.mjtJoint.mjJNT_SLIDE))
    inverted = np.flatnonzero(one_dof & (model.jnt_range[:, 0] > model.jnt_range[:, 1]))
    if inverted.size:
        j = int(inverted[0])
        name = mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_JOINT, j) or f"joint{j}"
        lo, hi = (float(x) for x in model.jnt_range[j])
        raise SceneError(
            f"{source}: joint '{name}': its range has the lower end above the upper "
            f'({lo:g} > {hi:g}); give range="lower upper" '
            "with lower < upper"
        )


def _dropped_bodies(
    m: "mujoco.MjModel", prefixes: tuple[str, ...], roots: Collection[int] = ()
) -> set[int]:
    """The bodies named with one of ``prefixes`` or in ``roots``, with their subtrees."""
    dropped: set[int] = set()
    for body in range(1, m.nbody):
        bname = mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_BODY, body) or ""
        # Excluding a body drops its subtree: a robot's links hang below its base.
        if bname.startswith(prefixes) or body in roots or int(m.body_parentid[body]) in dropped:
            dropped.add(body)
    return dropped


def _leave_out_robots(
    m: "mujoco.MjModel", prefixes: tuple[str, ...], source: Path, *, keep: bool
) -> tuple[int, ...]:
    """The bases of the robots standing in the scene (:mod:`dofscout.worlds.robots`), warned of.

    ``()`` with ``keep``, or where none is found outside the bodies ``prefixes`` drop.
    """
    if keep:
        return ()
    bases = robot_bases(m, _dropped_bodies(m, prefixes))
    if not bases:
        return ()
    below = len(_dropped_bodies(m, (), bases)) - len(bases)
    names = ", ".join(
        mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_BODY, b) or f"body{b}" for b in bases
    )
    warnings.warn(
        f"{source}: left out of the objects as a robot (a chain of arm joints, one below another): "
        f"{names} and the {below} bodies below; to explore its links as objects, pass "
        "--keep-robots (keep_robots=True)",
        DofscoutWarning,
        stacklevel=3,
    )
    return tuple(bases)


def _scene_table(
    m: "mujoco.MjModel",
    data: "mujoco.MjData",
    exclude: tuple[str, ...],
    source: Path,
    keep_robots: bool,
) -> tuple[list[PerceivedObject], dict[str, GroundTruth], tuple[str, ...]]:
    """The object table of a loaded scene, its ground truth, and the robots left out of it.

    The ball and the ``exclude`` prefixes are left out, and the robots
    standing in the scene unless ``keep_robots``; a free object's tiny
    inertia is raised first (:func:`_bound_free_inertia`).
    """
    prefixes = (EFFECTOR_PREFIX, *exclude)
    robots = _leave_out_robots(m, prefixes, source, keep=keep_robots)
    objects, truth = _object_table(m, data, prefixes, source, robots)
    if _bound_free_inertia(m, data, objects, truth, source):
        objects, truth = _object_table(m, data, prefixes, source, robots)
    names = tuple(mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_BODY, b) or f"body{b}" for b in robots)
    return objects, truth, names


def _object_table(
    m: "mujoco.MjModel",
    data: "mujoco.MjData",
    prefixes: tuple[str, ...],
    source: Path,
    robots: Collection[int] = (),
) -> tuple[list[PerceivedObject], dict[str, GroundTruth]]:
    """The perceived objects and their ground truth.

    Bodies whose name starts with one of ``prefixes``, and the robots' bases
    ``robots``, are dropped with their subtrees (a robot's links hang below
    its base); the rest are grouped by :func:`rigid_groups`. The warnings on
    the table name ``source``.
    """
    dropped = _dropped_bodies(m, prefixes, robots)
    objects: list[PerceivedObject] = []
    truth: dict[str, GroundTruth] = {}
    for group in rigid_groups(m, dropped):
        with_geoms = [b for b in group if m.body_geomnum[b] > 0]
        if not with_geoms:
            continue
        # The first body with geoms names the object and carries its pose.
        bodies = [with_geoms[0], *(b for b in group if b != with_geoms[0])]
        bname = mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_BODY, bodies[0]) or f"body{bodies[0]}"
        objects.append(_perceive(m, data, bodies, bname))
        truth[bname] = ground_truth(m, data, bodies[0], bname)
    _warn_of_degrees(truth, source)
    _warn_of_millimetres(objects, truth, source)
    _warn_of_springs(truth, source)
    return objects, truth


def _warn_of_springs(truth: Mapping[str, GroundTruth], source: Path) -> None:
    """One warning naming the one-DOF parts on a spring, and those it moves from their start.

    A self-closing flap or a latch (MJCF ``stiffness``) returns by itself
    after an action, and the point-mass model has no spring to explain it; a
    spring at rest away from the part's initial coordinate (``springref``
    not ``ref``) moves the part before anything touches it.
    """
    sprung = {n: gt for n, gt in truth.items() if gt.stiffness > 0.0}
    if not sprung:
        return
    named = ", ".join(
        f"{n} (stiffness {gt.stiffness:g}, rest {gt.springref:g})" for n, gt in sprung.items()
    )
    away = [n for n, gt in sprung.items() if abs(gt.springref - gt.q0) > 1e-9]
    moving = f"; it moves by itself from its initial position: {', '.join(away)}" if away else ""
    warnings.warn(
        f"{source}: parts on a spring (it returns them after an action; the dynamics model has no "
        f"spring): {named}{moving}",
        DofscoutWarning,
        stacklevel=3,
    )


#: The least principal inertia a free object's body keeps [kg m^2]: below it
#: (a 5 g spoon about its long axis, 3e-7) MuJoCo's contacts at the usual
#: 2-3 ms steps spin it up until the simulation resets (7 of 8 pulls on such
#: a spoon); 1e-5 is a 10 g, 10 cm rod's.
MIN_FREE_INERTIA = 1e-5


def _bound_free_inertia(
    m: "mujoco.MjModel",
    d: "mujoco.MjData",
    objects: Sequence[PerceivedObject],
    truth: Mapping[str, GroundTruth],
    source: Path,
) -> bool:
    """Raise a free object's principal inertias to :data:`MIN_FREE_INERTIA`, with one warning.

    Returns:
        Whether any was raised (the model's constants and the state are then updated).
    """
    raised = []
    for obj in objects:
        if truth[obj.name].kind != "free":
            continue
        for b in obj.bodies:
            if m.body_mass[b] > 0 and np.any(m.body_inertia[b] < MIN_FREE_INERTIA):
                m.body_inertia[b] = np.maximum(m.body_inertia[b], MIN_FREE_INERTIA)
                raised.append(obj.name)
    if not raised:
        return False
    mujoco.mj_setConst(m, d)
    mujoco.mj_forward(m, d)
    warnings.warn(
        f"{source}: free objects with a principal inertia below {MIN_FREE_INERTIA:g} kg m^2 "
        f"(unstable in MuJoCo) get that much: {', '.join(dict.fromkeys(raised))}",
        DofscoutWarning,
        stacklevel=3,
    )
    return True


#: A revolute part whose limits span more than this [rad] was likely given
#: in degrees where radians were read (URDF, or MJCF with angle="radian").
_MAX_REVOLUTE_SPAN = 2.0 * math.pi


def _warn_of_degrees(truth: Mapping[str, GroundTruth], source: Path) -> None:
    """One warning naming the revolute objects whose limits span more than a turn."""
    wide = [
        f"{name} ({gt.lower:g} to {gt.upper:g})"
        for name, gt in truth.items()
        if gt.kind == "revolute"
        and math.isfinite(gt.upper - gt.lower)
        and gt.upper - gt.lower > _MAX_REVOLUTE_SPAN + 1e-9
    ]
    if wide:
        warnings.warn(
            f"{source}: revolute joints whose limits span more than a turn (degrees where "
            f"radians are read?): {', '.join(wide)}",
            DofscoutWarning,
            stacklevel=3,
        )


#: A prismatic part whose range is longer than this many times the whole
#: scene was likely given in millimetres where metres were read.
_MAX_PRISMATIC_SPAN_PER_SCENE = 10.0


def _warn_of_millimetres(
    objects: Sequence[PerceivedObject], truth: Mapping[str, GroundTruth], source: Path
) -> None:
    """One warning naming the prismatic objects whose range dwarfs the scene they are in.

    A URDF's lengths are metres; a slide written ``upper="350"`` for 350 mm
    slides 350 m. Nothing fails, but the part's range is read 1000 times too
    long.
    """
    if not objects:
        return
    lo = np.min([o.aabb_world[0] for o in objects], axis=0)
    hi = np.max([o.aabb_world[1] for o in objects], axis=0)
    size = float(np.max(hi - lo))
    long = [
        f"{name} ({gt.lower:g} to {gt.upper:g})"
        for name, gt in truth.items()
        if gt.kind == "prismatic"
        and math.isfinite(gt.upper - gt.lower)
        and gt.upper - gt.lower > _MAX_PRISMATIC_SPAN_PER_SCENE * size
    ]
    if long:
        warnings.warn(
            f"{source}: prismatic joints whose range is more than "
            f"{_MAX_PRISMATIC_SPAN_PER_SCENE:g} times "
            f"the scene's {size:.3g} m (millimetres where metres are read?): {', '.join(long)}",
            DofscoutWarning,
            stacklevel=3,
        )


def _warn_of_unmatched_prefixes(m: "mujoco.MjModel", exclude: Sequence[str], source: Path) -> None:
    """One warning naming the ``exclude`` prefixes that no body's name starts with.

    A mistyped prefix (``panda_`` for ``panda0_``) leaves the robot standing
    in the scene in the object table, to be explored link by link.
    """
    names = [mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_BODY, b) or "" for b in range(1, m.nbody)]
    unmatched = [p for p in exclude if not any(n.startswith(p) for n in names)]
    if unmatched:
        top = [
            n
            for b, n in enumerate(names, 1)
            if n and int(m.body_parentid[b]) == 0 and not n.startswith(EFFECTOR_PREFIX)
        ]
        warnings.warn(
            f"{source}: exclude: no body's name starts with "
            f"{', '.join(repr(p) for p in unmatched)} (nothing left out for it); "
            f"the top-level bodies: {', '.join(top[:8]) or '(none)'}"
            f"{', ...' if len(top) > 8 else ''}",
            DofscoutWarning,
            stacklevel=3,
        )


def _meet_joint_couplings(m: "mujoco.MjModel", qpos: NDArray[np.float64]) -> None:
    """Put each joint coupled by an active joint equality where the coupling says, in place.

    A URDF ``<mimic>`` with an offset (a gear's output shaft at ``-2 q +
    0.5``) or an MJCF ``<equality><joint polycoef="c0 ...">`` with ``c0``
    not zero holds at no state the file writes: MuJoCo would snap the
    coupled joint (and drag its leader) in the first steps, and the part
    would move before anything touches it, away from its ground truth's
    ``q0``. The coupled joint ``q1`` is set to ``q1_0 + sum_k c_k (q2 -
    q2_0)^k`` (``q_0``: ``qpos0``), leaders first (a mimic of a mimic),
    where the result lies within its limits.
    """
    one_dof = (int(mujoco.mjtJoint.mjJNT_HINGE), int(mujoco.mjtJoint.mjJNT_SLIDE))
    couplings = [
        e for e in range(m.neq)
        if int(m.eq_type[e]) == int(mujoco.mjtEq.mjEQ_JOINT) and m.eq_active0[e]
        and int(m.jnt_type[m.eq_obj1id[e]]) in one_dof
    ]  # fmt: skip
    for _ in range(len(couplings)):  # enough passes for a chain of them
        changed = False
        for e in couplings:
            j1, j2 = int(m.eq_obj1id[e]), int(m.eq_obj2id[e])
            a1 = int(m.jnt_qposadr[j1])
            dq2 = float(qpos[m.jnt_qposadr[j2]] - m.qpos0[m.jnt_qposadr[j2]]) if j2 >= 0 else 0.0
            coef = m.eq_data[e, :5]
            q1 = float(m.qpos0[a1] + sum(c * dq2**k for k, c in enumerate(coef)))
            lo, hi = m.jnt_range[j1] if m.jnt_limited[j1] else (-math.inf, math.inf)
            if abs(q1 - qpos[a1]) > 1e-12 and lo <= q1 <= hi:
                qpos[a1] = q1
                changed = True
        if not changed:
            return


#: How long a world is left alone at load to see which parts move by themselves [s] ...
REST_CHECK_SECONDS = 0.2
#: ... and by how much of their range they must move to be named.
REST_CHECK_FRACTION = 0.01


#: The ball's home keeps at least this between its surface and any geom's box [m].
HOME_CLEARANCE = 0.05


def _free_height(
    boxes: NDArray[np.float64], xy: tuple[float, float], z0: float, *, lowest: float, radius: float
) -> float:
    """The height for a sphere above ``(x, y)`` nearest ``z0`` that clears every box.

    The ball waits above the scene's centre, half a metre above the highest
    object; a scene's own geoms that are no objects (a worldbody counter,
    a range hood, a ceiling) may fill that point, and a ball inside one finds
    no route anywhere. Then the nearest free height at or below ``z0`` (down
    to ``lowest``: still above every object) is taken, else the nearest above.

    Args:
        boxes: shape (n, 2, 3), world boxes (min, max) of the obstacles [m].
        xy: where the ball waits in the plane [m].
        z0: the preferred height [m].
        lowest: the lowest height allowed below ``z0`` [m].
        radius: the sphere's radius, clearance included [m].
    """
    x, y = xy
    over = (
        (boxes[:, 0, 0] - radius <= x) & (x <= boxes[:, 1, 0] + radius)
        & (boxes[:, 0, 1] - radius <= y) & (y <= boxes[:, 1, 1] + radius)
    )  # fmt: skip
    blocked = np.stack([boxes[over, 0, 2] - radius, boxes[over, 1, 2] + radius], axis=1)

    def free(z: float) -> bool:
        return not bool(np.any((blocked[:, 0] < z) & (z < blocked[:, 1])))

    if free(z0):
        return z0
    eps = 1e-6
    below = sorted(
        (float(lo) - eps for lo in blocked[:, 0] if lowest <= lo - eps < z0), reverse=True
    )
    for z in below:
        if free(z):
            return z
    above = sorted(float(hi) + eps for hi in blocked[:, 1] if hi + eps > z0)
    return next(z for z in above if free(z))


class World:
    """A compiled scene with its state, perceived objects and ground truth.

    Attributes:
        name: scene name.
        source: the file it was loaded from.
        model: the MuJoCo model (the effector ball included).
        data: the MuJoCo data: the world's current state.
        objects: the perceived objects, in body order.
        truth: ground truth per object name; never read by the belief.
        effector_body: body id of the flying ball (a mocap body).
        effector_mocap: its mocap index.
        ball_radius: the ball's radius [m].
        ball_home: shape (3,), where the ball waits [m].
        exclude: the body-name prefixes left out of the object table.
        keep_robots: whether robots standing in the scene were kept among the objects.
        robots: the base bodies of the robots standing in the scene that were
            left out (:mod:`dofscout.worlds.robots`).
    """

    def __init__(
        self,
        spec: "mujoco.MjSpec",
        *,
        name: str,
        source: Path,
        exclude: Sequence[str] = (),
        ball_radius: float = 0.04,
        ball_home: Sequence[float] | None = None,
        initial: Mapping[str, float] | None = None,
        keep_robots: bool = False,
    ) -> None:
        if any(not prefix for prefix in exclude):
            raise SceneError(f"{source}: exclude: an empty prefix drops every body; give a name")
        add_effector(spec, ball_radius)
        try:
            with warnings.catch_warnings(record=True) as said, quiet_mujoco_warnings(source):
                warnings.simplefilter("always")
                warnings.filterwarnings("ignore", message=EMPTY_PREFIX_WARNING)
                self.model = spec.compile()
        except ValueError as exc:
            raise SceneError(f"{source}: MuJoCo cannot compile it: {mujoco_message(exc)}") from None
        seen: set[tuple[type[Warning], str]] = set()
        for w in said:  # MuJoCo's attach conflicts as one line each; the rest as they were, once
            text = str(w.message)
            if (w.category, text) in seen:
                continue
            seen.add((w.category, text))
            if text.startswith(ATTACH_CONFLICT_WARNING):
                warnings.warn(f"{source}: {attach_conflict_note(text)}", DofscoutWarning, 2)
            else:
                warnings.warn_explicit(w.message, w.category, w.filename, w.lineno)
        _check_compiled(self.model, source)
        self.name = name
        self.source = source
        self.data = mujoco.MjData(self.model)
        m = self.model
        self.effector_body = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, EFFECTOR_BODY)
        self.effector_mocap = int(m.body_mocapid[self.effector_body])
        self.ball_radius = ball_radius
        self._set_initial(source, initial)
        _meet_joint_couplings(m, self.data.qpos)
        mujoco.mj_forward(m, self.data)
        _warn_of_unmatched_prefixes(m, exclude, source)
        self.exclude, self.keep_robots = tuple(exclude), keep_robots
        objects, truth, robots = _scene_table(m, self.data, self.exclude, source, keep_robots)
        self.robots: tuple[str, ...] = robots
        self.objects: tuple[PerceivedObject, ...] = tuple(objects)
        self.truth: Mapping[str, GroundTruth] = MappingProxyType(truth)
        self._physical = np.array([collides(m, g) for g in range(m.ngeom)], dtype=bool)
        self._ray_depth = 0
        self._object_geoms = np.array(sorted({g for o in objects for g in o.geoms}), dtype=np.intp)
        self._load_extent = (
            np.stack(
                [
                    np.min([o.aabb_world[0] for o in objects], axis=0),
                    np.max([o.aabb_world[1] for o in objects], axis=0),
                ]
            )
            if objects
            else None
        )
        if ball_home is None:
            top = max((float(o.aabb_world[1, 2]) for o in objects), default=1.0)
            centre = np.asarray(m.stat.center, dtype=float)
            z = _free_height(
                self._obstacle_boxes(), (float(centre[0]), float(centre[1])), top + 0.5,
                lowest=top + ball_radius + HOME_CLEARANCE, radius=ball_radius + HOME_CLEARANCE,
            )  # fmt: skip
            ball_home = (float(centre[0]), float(centre[1]), z)
        self.ball_home = np.asarray(ball_home, dtype=float)
        self._qpos0 = np.array(self.data.qpos)
        self._ctrl0 = np.array(self.data.ctrl)
        self._mocap0 = (np.array(self.data.mocap_pos), np.array(self.data.mocap_quat))
        self.reset()

    def motion_at_rest(self, seconds: float | None = None) -> dict[str, float]:
        """The one-DOF parts that move by themselves from the initial state, and where to.

        Left alone for ``seconds`` (a copy of the state: the world's own is
        untouched), a lid written ajar falls shut, a sprung flap swings to
        its spring's rest, a part that starts inside another is pushed out:
        its ground truth's ``q0`` is not where it rests when the first action
        comes. A part counts when it moves by more than
        :data:`REST_CHECK_FRACTION` of its range (of a radian or metre when
        unlimited).

        Args:
            seconds: how long; :data:`REST_CHECK_SECONDS` if ``None``.

        Returns:
            Object name to its joint coordinate after ``seconds`` [rad or m],
            for the parts that moved, in table order.
        """
        m = self.model
        moving = {
            n: gt for n, gt in self.truth.items()
            if gt.kind in ("revolute", "prismatic") and gt.joint is not None
        }  # fmt: skip
        if not moving:
            return {}
        d = copy.copy(self.data)
        duration = REST_CHECK_SECONDS if seconds is None else seconds
        mujoco.mj_step(m, d, max(1, round(duration / m.opt.timestep)))
        moved = {}
        for name, gt in moving.items():
            q = float(d.qpos[m.jnt_qposadr[gt.joint]])
            span = gt.upper - gt.lower
            if abs(q - gt.q0) > REST_CHECK_FRACTION * (span if math.isfinite(span) else 1.0):
                moved[name] = q
        return moved

    def _obstacle_boxes(self) -> NDArray[np.float64]:
        """Shape (n, 2, 3), the world boxes of the colliding geoms but planes, at load [m]."""
        m, d = self.model, self.data
        geoms = [
            g for g in range(m.ngeom)
            if self._physical[g] and m.geom_type[g] != mujoco.mjtGeom.mjGEOM_PLANE
        ]  # fmt: skip
        if not geoms:
            return np.zeros((0, 2, 3))
        return np.stack([_geom_aabb_world(m, d, g) for g in geoms])

    def _set_initial(self, source: Path, initial: Mapping[str, float] | None) -> None:
        """Initial joint state, from qpos0.

        Without ``initial`` (an MJCF scene): its first keyframe, if any, with
        its controls and mocap poses (the actuators that hold a robot standing in the scene
        keep it where the keyframe puts it). With
        it (a built scene): each included asset's keyframe where it differs
        from qpos0 (MuJoCo fills the rest of an attached keyframe with
        qpos0), then ``initial``, joint name to coordinate [rad or m].
        """
        m = self.model
        if initial is None and m.nkey > 0:
            self.data.qpos[:] = m.key_qpos[0]
            self.data.ctrl[:] = m.key_ctrl[0]
            # A robot held by a mocap body (a weld to it) stands where the keyframe puts the mocap.
            self.data.mocap_pos[:] = m.key_mpos[0].reshape(-1, 3)
            self.data.mocap_quat[:] = m.key_mquat[0].reshape(-1, 4)
        for k in range(m.nkey if initial is not None else 0):
            name = mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_KEY, k) or ""
            if INCLUDE_KEYFRAME in name:
                own = m.key_qpos[k] != m.qpos0
                self.data.qpos[own] = m.key_qpos[k][own]
        for joint, q in (initial or {}).items():
            j = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, joint)
            if j < 0:
                raise SceneError(f"{source}: initial position of unknown joint {joint!r}")
            self.data.qpos[m.jnt_qposadr[j]] = q

    @property
    def names(self) -> tuple[str, ...]:
        """Object names, in table order."""
        return tuple(o.name for o in self.objects)

    def object(self, name: str) -> PerceivedObject:
        """The perceived object called ``name``.

        Raises:
            SceneError: no such object; the message lists the known names.
        """
        for obj in self.objects:
            if obj.name == name:
                return obj
        raise SceneError(
            f"scene {self.name!r}: unknown object {name!r}; objects: {', '.join(self.names)}"
        )

    @contextmanager
    def physical_rays(self, also: Sequence[int] = ()) -> Iterator[None]:
        """Within it, MuJoCo's rays (``mj_ray``, ``mj_multiRay``) see just the geoms that collide.

        A visual-only geom (``contype = conaffinity = 0``: a mesh shell, a
        bezel, a glow) is no surface an agent can touch nor one that stops
        it, and a collision geom drawn invisible (alpha 0, which rays skip)
        is. MuJoCo's rays skip a geom whose colour (or material's) has alpha
        0, so for the duration every colliding geom is made opaque and every
        other geom transparent, without a material; both are restored after.
        Nested uses are cheap (and keep the outer use's view).

        Args:
            also: ids of visual-only geoms the rays see as well (a purely
                visual object's own geoms, to touch it).
        """
        if self._ray_depth > 0:
            self._ray_depth += 1
            try:
                yield
            finally:
                self._ray_depth -= 1
            return
        m = self.model
        alpha = np.array(m.geom_rgba[:, 3])
        matid = np.array(m.geom_matid)
        m.geom_rgba[:, 3] = self._physical
        m.geom_rgba[list(also), 3] = 1.0
        m.geom_matid[:] = -1
        self._ray_depth = 1
        try:
            yield
        finally:
            self._ray_depth = 0
            m.geom_rgba[:, 3] = alpha
            m.geom_matid[:] = matid

    @property
    def physical_geoms(self) -> NDArray[np.bool_]:
        """Shape (ngeom,), which geoms collide (the ball's geom never does)."""
        return self._physical

    def extent(self) -> NDArray[np.float64] | None:
        """Shape (2, 3), the box (min, max) round every object, at load and now [m].

        The union of the objects' load-time boxes (:attr:`PerceivedObject.aabb_world`)
        and their geoms' boxes in the current state: a door swung open, a
        drawer pulled out or a kettle knocked off the counter reaches beyond
        where the scene was loaded, and the agents' spaces must hold it.
        ``None`` for a world without objects.
        """
        if self._load_extent is None:
            return None
        m, d, g = self.model, self.data, self._object_geoms
        rot = d.geom_xmat[g].reshape(-1, 3, 3)
        centre = d.geom_xpos[g] + np.einsum("gij,gj->gi", rot, m.geom_aabb[g, :3])
        half = np.einsum("gij,gj->gi", np.abs(rot), m.geom_aabb[g, 3:])
        lo = np.minimum(self._load_extent[0], np.min(centre - half, axis=0))
        hi = np.maximum(self._load_extent[1], np.max(centre + half, axis=0))
        return np.stack([lo, hi])

    def centre_of_mass(self, name: str) -> NDArray[np.float64]:
        """Shape (3,), the current centre of mass of an object's rigid group of bodies [m]."""
        bodies = list(self.object(name).bodies)
        mass = self.model.body_mass[bodies]
        xipos = self.data.xipos[bodies]
        total = float(mass.sum())
        if total <= 0.0:
            return np.array(xipos[0], dtype=float)
        return np.asarray(mass @ xipos / total, dtype=float)

    def reset(self) -> None:
        """Return to the initial state: every joint at its load value, all at rest."""
        mujoco.mj_resetData(self.model, self.data)
        self.data.qpos[:] = self._qpos0
        self.data.ctrl[:] = self._ctrl0
        self.data.mocap_pos[:], self.data.mocap_quat[:] = self._mocap0
        self.data.mocap_pos[self.effector_mocap] = self.ball_home
        mujoco.mj_forward(self.model, self.data)

    def pose(self, name: str) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """Current true pose of an object's body frame.

        Returns:
            ``(p_world, quat_world)``: shape (3,) [m] and shape (4,) (x, y, z, w).
        """
        body = self.object(name).body
        return (
            np.array(self.data.xpos[body], dtype=float),
            np.roll(np.array(self.data.xquat[body], dtype=float), -1),
        )

    def joint_q(self, name: str) -> float | None:
        """True joint coordinate [rad or m] of a revolute or prismatic object, else ``None``."""
        gt = self.truth[self.object(name).name]
        if gt.kind not in ("revolute", "prismatic") or gt.joint is None:
            return None
        return float(self.data.qpos[self.model.jnt_qposadr[gt.joint]])


def _floor_lift(path: Path) -> float:
    """How far to raise a lone URDF so that its lowest geom rests on the floor [m].

    Part datasets (PartNet-Mobility and others) centre each object on its
    origin, so placed as it is half of it would sink into the floor.
    """
    with warnings.catch_warnings():
        # The scene's own load of the asset says the same again.
        warnings.simplefilter("ignore", DofscoutWarning)
        asset = load_asset(path)
    try:
        model = asset.spec.compile()
    except ValueError as exc:
        raise SceneError(f"{path}: MuJoCo cannot compile it: {mujoco_message(exc)}") from None
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    lows = [float(_geom_aabb_world(model, data, g)[0, 2]) for g in range(model.ngeom)]
    return -min(lows) if lows else 0.0


def load_world(
    source: str | Path,
    *,
    exclude: Sequence[str] = (),
    ball_radius: float = 0.04,
    attach: Callable[["mujoco.MjSpec"], None] | None = None,
    keep_robots: bool = False,
) -> World:
    """Load a shipped scene by name, a TOML scene file, or any MJCF file.

    Args:
        source: a shipped scene's name (:data:`SHIPPED_SCENES`), or a path
            ending in ``.toml`` (a dofscout scene), ``.urdf`` (placed on a
            floor as a scene's one include, raised until its lowest geom
            rests on it, with the default joint dynamics
            of :class:`~dofscout.worlds.spec.SceneOptions`) or ``.xml`` /
            ``.mjcf`` (MJCF, with includes, meshes and nested bodies; degrees
            converted on compile).
        exclude: body-name prefixes to drop from the object table, with their
            subtrees (e.g. a robot standing in the scene).
        keep_robots: keep a robot standing in the scene among the objects;
            by default one found by its actuated chain
            (:mod:`dofscout.worlds.robots`) is left out, with a warning.
        ball_radius: radius of the flying ball added to the scene [m].
        attach: called with the scene's ``MjSpec`` before it is compiled, to
            add something to it (e.g. a robot, whose names should start with
            ``dofscout_`` so that the object table leaves it out).

    Returns:
        The world at its initial state: each TOML object's ``q0`` and each
        included MJCF's first keyframe, or an MJCF scene's first keyframe
        (``qpos0`` where there is none).

    Raises:
        SceneError: unknown name, unreadable or invalid file.
    """
    text = str(source)
    if text in SHIPPED_SCENES:
        path = scene_path(text)
    else:
        path = Path(text)
        if not path.exists():
            raise SceneError(
                f"{text}: no such scene file; give a path or a shipped scene: "
                f"{', '.join(SHIPPED_SCENES)}"
            )
    suffix = ".urdf" if is_urdf(path) else path.suffix.lower()
    if suffix in (".toml", ".urdf"):
        scene = (
            load_scene_spec(path)
            if suffix == ".toml"
            else SceneSpec(
                scene=SceneOptions(name=path.stem),
                include=(IncludeSpec(path=text, pos=(0.0, 0.0, _floor_lift(path))),),
            )
        )
        home = scene.scene.ball_start
        built = mjspec_from_scene(scene)
        if attach is not None:
            attach(built)
        initial = {o.name: o.q0 for o in scene.objects if o.kind in ("revolute", "prismatic")}
        return World(
            built, name=scene.scene.name, source=path, exclude=exclude,
            ball_radius=ball_radius, ball_home=home, initial=initial, keep_robots=keep_robots,
        )  # fmt: skip
    if suffix in (".xml", ".mjcf"):
        try:
            with quiet_mujoco_warnings(path):
                spec = mujoco.MjSpec.from_file(str(path))
        except ValueError as exc:
            raise SceneError(f"{path}: not a valid MJCF file: {mujoco_message(exc)}") from None
        check_mjcf_files(path, spec)
        warn_of_radians_read_as_degrees(path, spec)
        split_mesh_pieces(spec, path.parent / (spec.meshdir or ""))
        prepare_meshes(spec, path.parent / (spec.meshdir or ""), path)
        if attach is not None:
            attach(spec)
        return World(
            spec, name=path.stem, source=path, exclude=exclude, ball_radius=ball_radius,
            keep_robots=keep_robots,
        )  # fmt: skip
    raise SceneError(f"{path}: unknown scene format {suffix!r}; allowed: .toml, .urdf, .xml, .mjcf")
