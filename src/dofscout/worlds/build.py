"""Turn a validated :class:`SceneSpec` into a ``mujoco.MjSpec``, and add the effector.

Collision groups in built scenes: static parts (and the floor) use bit 1,
jointed parts bit 2, free parts both. Jointed parts therefore never touch the
static parts they are mounted in (a drawer inside its cabinet, a door in its
frame): their stops are the joint limits, and their dissipation is exactly the
joint's damping and friction loss — what the point-mass model assumes.

An object's parts are extra geoms of its body, named as
:meth:`ObjectSpec.part_names` says; its mass is spread over all its geoms in
proportion to their volumes (one uniform density).

Included URDF and MJCF files (``[[include]]``, read by
:mod:`dofscout.worlds.assets`) are attached at their pose with their prefix;
their geoms follow the same collision groups, their one-DOF joints the same
limit constraint, and their URDF joints without ``<dynamics>`` get the
scene's default friction loss and damping, with one warning naming them. An
included MJCF's first keyframe is kept as its initial state
(:data:`INCLUDE_KEYFRAME`).

Joint limits bounce: every joint limit of a built scene uses
:data:`LIMIT_SOLREF` / :data:`LIMIT_SOLIMP`, a stiff, undamped soft
constraint (see the module constants for the measured restitution).
"""

import warnings

import numpy as np
from scipy.spatial.transform import Rotation

from dofscout.errors import DofscoutWarning, SceneError
from dofscout.worlds._mj import mujoco
from dofscout.worlds.assets import Asset, load_asset
from dofscout.worlds.spec import IncludeSpec, ObjectSpec, PartSpec, SceneSpec

__all__ = [
    "EFFECTOR_BODY",
    "EFFECTOR_GRIP",
    "EFFECTOR_PREFIX",
    "ATTACH_CONFLICT_WARNING",
    "EMPTY_PREFIX_WARNING",
    "INCLUDE_KEYFRAME",
    "LIMIT_SOLIMP",
    "LIMIT_SOLREF",
    "add_effector",
    "attach_conflict_note",
    "mjspec_from_scene",
]

#: Name prefix reserved for what dofscout adds to a scene; never an object.
EFFECTOR_PREFIX = "dofscout_"
#: The flying ball's mocap body.
EFFECTOR_BODY = "dofscout_ball"
#: The ball's grip: a connect equality from the ball to the gripped body, off until a pull.
EFFECTOR_GRIP = "dofscout_grip"
#: Limit constraint reference in MuJoCo's direct form (-stiffness, -damping),
#: an acceleration law independent of the joint's inertia: a stiff spring
#: (natural frequency 300 rad/s, so ~3 mrad or 3 mm of overshoot at 1 unit/s,
#: and a bounce that lasts ~10 ms, a third of a 30 Hz sensor period) with
#: damping ratio 0.01, giving a coefficient of restitution of about
#: exp(-0.01 pi) ~ 0.97 at any speed. The bounce must be short against the
#: sensor period: the point-mass model reflects instantly, and with the softer
#: 100 rad/s spring each ~30 ms bounce shifted the phase of a bouncing drawer
#: so much that the model's best fit at the true parameters missed the
#: observed series by 1.7 cm RMS (0.45 cm with this spring; measured over
#: pushes of both drawers, a door and the sliding door). Without damping,
#: semi-implicit Euler makes the bounce gain energy; ω·timestep = 1 at the
#: default 300 Hz keeps the integration stable.
LIMIT_SOLREF: tuple[float, float] = (-9.0e4, -6.0)
#: Limit impedance: a narrow width so that the limit is stiff from first contact.
LIMIT_SOLIMP: tuple[float, float, float, float, float] = (0.95, 0.99, 0.001, 0.5, 2.0)

_GEOM_TYPES = {
    "box": mujoco.mjtGeom.mjGEOM_BOX,
    "cylinder": mujoco.mjtGeom.mjGEOM_CYLINDER,
    "capsule": mujoco.mjtGeom.mjGEOM_CAPSULE,
    "sphere": mujoco.mjtGeom.mjGEOM_SPHERE,
}
_COLLISION_BITS = {"static": 1, "revolute": 2, "prismatic": 2, "free": 3}


def _quat_wxyz(euler: tuple[float, float, float]) -> np.ndarray:
    xyzw = Rotation.from_euler("xyz", euler).as_quat()
    return np.roll(xyzw, 1)


def _volume(shape: str, size: tuple[float, ...]) -> float:
    """Volume of a MuJoCo primitive [m^3]."""
    if shape == "box":
        return 8.0 * size[0] * size[1] * size[2]
    if shape == "sphere":
        return 4.0 / 3.0 * np.pi * size[0] ** 3
    cylinder = np.pi * size[0] ** 2 * 2.0 * size[1]
    return cylinder + (4.0 / 3.0 * np.pi * size[0] ** 3 if shape == "capsule" else 0.0)


def _part_in_body(obj: ObjectSpec, part: PartSpec) -> tuple[np.ndarray, np.ndarray]:
    """A part's position [m] and orientation (w, x, y, z) in its object's body frame."""
    if part.frame == "object":
        return np.asarray(part.pos, dtype=float), _quat_wxyz(part.euler)
    rot_world_body = Rotation.from_euler("xyz", obj.euler)
    p_body = rot_world_body.inv().apply(np.asarray(part.pos, dtype=float) - np.asarray(obj.pos))
    rot_body_part = rot_world_body.inv() * Rotation.from_euler("xyz", part.euler)
    return p_body, np.roll(rot_body_part.as_quat(), 1)


def _add_object(spec: "mujoco.MjSpec", obj: ObjectSpec) -> None:
    rot = Rotation.from_euler("xyz", obj.euler)
    pos = np.asarray(obj.pos, dtype=float)
    body = spec.worldbody.add_body(name=obj.name, pos=pos, quat=_quat_wxyz(obj.euler))
    bits = _COLLISION_BITS[obj.kind]
    shapes = [(obj.name, obj.shape, obj.size, np.zeros(3), np.array([1.0, 0, 0, 0]), obj.rgba)]
    for part, name in zip(obj.parts, obj.part_names(), strict=True):
        p_body, quat_body = _part_in_body(obj, part)
        rgba = part.rgba if part.rgba is not None else obj.rgba
        shapes.append((name, part.shape, part.size, p_body, quat_body, rgba))
    volumes = np.array([_volume(shape, size) for _, shape, size, *_ in shapes])
    for (name, shape, size_, p_body, quat_body, rgba), volume in zip(shapes, volumes, strict=True):
        size = np.zeros(3)
        size[: len(size_)] = size_
        geom = body.add_geom(
            name=name,
            type=_GEOM_TYPES[shape],
            size=size,
            pos=p_body,
            quat=quat_body,
            rgba=np.asarray(rgba),
            contype=bits,
            conaffinity=bits,
        )
        if obj.mass is not None and obj.kind != "static":
            geom.mass = obj.mass * volume / volumes.sum()
    if obj.kind == "free":
        body.add_freejoint(name=obj.name)
    elif obj.kind in ("revolute", "prismatic"):
        assert obj.axis is not None and obj.lower is not None and obj.upper is not None
        axis_world = np.asarray(obj.axis, dtype=float)
        axis_world /= np.linalg.norm(axis_world)
        anchor_world = np.asarray(obj.anchor if obj.anchor is not None else obj.pos, dtype=float)
        body.add_joint(
            name=obj.name,
            type=mujoco.mjtJoint.mjJNT_HINGE
            if obj.kind == "revolute"
            else mujoco.mjtJoint.mjJNT_SLIDE,
            axis=rot.inv().apply(axis_world),
            pos=rot.inv().apply(anchor_world - pos),
            range=np.array([obj.lower, obj.upper]),
            limited=mujoco.mjtLimited.mjLIMITED_TRUE,
            damping=obj.damping,
            frictionloss=obj.frictionloss,
            armature=obj.armature,
            solref_limit=np.array(LIMIT_SOLREF),
            solimp_limit=np.array(LIMIT_SOLIMP),
        )


def _add_stage(spec: "mujoco.MjSpec", scene: SceneSpec) -> None:
    """Floor, lights and a checker texture: what every built scene looks like."""
    spec.add_texture(
        name="dofscout_grid",
        type=mujoco.mjtTexture.mjTEXTURE_2D,
        builtin=mujoco.mjtBuiltin.mjBUILTIN_CHECKER,
        rgb1=np.array([0.82, 0.80, 0.76]),
        rgb2=np.array([0.72, 0.70, 0.66]),
        width=256,
        height=256,
    )
    mat = spec.add_material(name="dofscout_floor")
    mat.textures[mujoco.mjtTextureRole.mjTEXROLE_RGB] = "dofscout_grid"
    mat.texrepeat = np.array([8.0, 8.0])
    mat.texuniform = True
    if scene.scene.floor:
        spec.worldbody.add_geom(
            name="floor",
            type=mujoco.mjtGeom.mjGEOM_PLANE,
            size=np.array([0.0, 0.0, 0.05]),
            material="dofscout_floor",
            contype=1,
            conaffinity=1,
        )
    spec.worldbody.add_light(
        name="dofscout_sun", pos=np.array([1.0, -1.0, 6.0]), dir=np.array([-0.15, 0.15, -1.0]),
        type=mujoco.mjtLightType.mjLIGHT_DIRECTIONAL, castshadow=True,
        diffuse=np.array([0.7, 0.7, 0.7]),
    )  # fmt: skip


def add_effector(spec: "mujoco.MjSpec", radius: float = 0.04) -> None:
    """Add the flying ball: a mocap body with a sphere that collides with nothing.

    The ball is a visible, kinematic marker; the push itself is applied as an
    external force on the object at the contact point, so the ball never
    exerts a contact force of its own (and cannot linger on the object).

    Args:
        spec: the model being built, modified in place.
        radius: ball radius [m].
    """
    body = spec.worldbody.add_body(name=EFFECTOR_BODY, mocap=True, pos=np.array([0.0, 0.0, 3.0]))
    body.add_geom(
        name=EFFECTOR_BODY,
        type=mujoco.mjtGeom.mjGEOM_SPHERE,
        size=np.array([radius, 0.0, 0.0]),
        rgba=np.array([0.1, 0.8, 0.2, 1.0]),
        contype=0,
        conaffinity=0,
    )
    # The ball's suction grip for pulls: inactive; the agent sets the gripped
    # body (eq_obj2id), the anchors (eq_data) and eq_active at the contact.
    spec.add_equality(
        name=EFFECTOR_GRIP,
        type=mujoco.mjtEq.mjEQ_CONNECT,
        objtype=mujoco.mjtObj.mjOBJ_BODY,
        name1=EFFECTOR_BODY,
        name2="world",
        active=False,
    )


def mjspec_from_scene(scene: SceneSpec) -> "mujoco.MjSpec":
    """Build the MuJoCo model specification of a scene (without the effector).

    Angles are radians throughout (``compiler.degree = False``).
    """
    spec = mujoco.MjSpec()
    spec.modelname = scene.scene.name
    spec.compiler.degree = False
    spec.option.timestep = scene.scene.timestep
    # Software GL (EGL on llvmpipe) pays per sample: no multisampling halves a
    # frame; a 2048 shadow map is sharp enough for a room and cheaper than 4096.
    spec.visual.quality.shadowsize = 2048
    spec.visual.quality.offsamples = 0
    # Walls facing the camera sideways would be black under the sun alone.
    spec.visual.headlight.ambient = np.array([0.35, 0.35, 0.35])
    spec.visual.headlight.diffuse = np.array([0.35, 0.35, 0.35])
    _add_stage(spec, scene)
    for obj in scene.objects:
        _add_object(spec, obj)
    owners = {
        name: f"object '{obj.name}'"
        for obj in scene.objects
        for name in (obj.name, *obj.part_names())
    }
    undamped: list[str] = []
    for i, inc in enumerate(scene.include):
        asset = load_asset(inc.path)
        _prepare_asset(asset, scene)
        # The asset's first keyframe is its initial state: renamed so that the
        # world finds it among the attached ones, the others dropped.
        for key in list(asset.spec.keys)[1:]:
            asset.spec.delete(key)
        if asset.spec.keys:
            asset.spec.keys[0].name = f"{INCLUDE_KEYFRAME}{i}"
        _claim_names(asset, inc, f"include #{i + 1} ({asset.path})", owners)
        if asset.undamped:
            undamped.append(f"{asset.path}: {', '.join(inc.prefix + j for j in asset.undamped)}")
        frame = spec.worldbody.add_frame(
            pos=np.asarray(inc.pos, dtype=float), quat=_quat_wxyz(inc.euler)
        )
        _attach(spec, asset, inc.prefix, frame)
    if undamped:
        warnings.warn(
            f"joints without <dynamics> get the scene's default friction loss "
            f"{scene.scene.default_frictionloss} and damping {scene.scene.default_damping}: "
            + "; ".join(undamped),
            DofscoutWarning,
            stacklevel=2,
        )
    return spec


#: Name (after the include's prefix, before its index) of the keyframe that
#: carries an included asset's initial state: its first keyframe.
INCLUDE_KEYFRAME = "dofscout_initial"
#: What MuJoCo says of an attachment without a prefix (compiling such a spec
#: repeats it as a Python warning): that the model may not save back to XML
#: unchanged. An empty prefix is how a lone URDF keeps its names.
EMPTY_PREFIX_WARNING = "Attaching a spec with an empty prefix"
#: What MuJoCo says, at the attachment and again (with the values) when the
#: scene compiles, of an included MJCF whose ``<option>`` or ``<size>``
#: differ from the scene's: the scene's are kept, by design (one timestep
#: for the whole scene).
ATTACH_CONFLICT_WARNING = "Attach conflict when attaching"


#: MuJoCo's numbers for the options an attach conflict names, as the MJCF writes them.
_OPTION_NAMES = {
    "integrator": {"0": "Euler", "1": "RK4", "2": "implicit", "3": "implicitfast"},
    "cone": {"0": "pyramidal", "1": "elliptic"},
    "jacobian": {"0": "dense", "1": "sparse", "2": "auto"},
    "solver": {"0": "PGS", "1": "CG", "2": "Newton"},
}


def attach_conflict_note(message: str) -> str:
    """MuJoCo's multi-line attach-conflict warning as one line: the model and what it loses.

    Args:
        message: the warning, ``Attach conflict when attaching 'NAME' ...``
            followed by lines ``key: parent has A, child has B, keeping parent value``.

    Returns:
        ``included model 'NAME': the scene's settings replace its own: key B (scene A), ...``.
    """
    lines = [line.strip() for line in message.splitlines() if line.strip()]
    quoted = lines[0].split("'") if lines else []
    model = quoted[1] if len(quoted) >= 3 else "?"
    kept = []
    for line in lines[1:]:
        key, _, rest = line.partition(":")
        parent, _, child = rest.partition(", child has ")
        parent = parent.strip().removeprefix("parent has ").removesuffix(" (default)")
        child = child.split(",")[0].strip().removesuffix(" (default)")
        names = _OPTION_NAMES.get(key.strip(), {})
        parent, child = names.get(parent, parent), names.get(child, child)
        if key and child:
            kept.append(f"{key.strip()} {child} (scene {parent})")
    what = ", ".join(kept) if kept else "some <option> or <size> values"
    return f"included model '{model}': the scene's settings replace its own: {what}"


def _attach(spec: "mujoco.MjSpec", asset: Asset, prefix: str, frame: "mujoco.MjsFrame") -> None:
    handler = mujoco.get_mju_user_warning()
    # Neither message is for the user here: an empty prefix is how a lone
    # URDF keeps its names, and the options' conflicts are said, with their
    # values, once the scene compiles (World).
    mujoco.set_mju_user_warning(
        lambda msg: (
            None
            if (not prefix and EMPTY_PREFIX_WARNING in msg) or ATTACH_CONFLICT_WARNING in msg
            else warnings.warn(
                f"{asset.path}: MuJoCo: {msg.strip()}", DofscoutWarning, stacklevel=2
            )
        )
    )
    try:
        spec.attach(asset.spec, prefix=prefix, frame=frame)
    except ValueError as exc:
        raise SceneError(
            f"{asset.path}: cannot place it into the scene: {str(exc).splitlines()[0]}"
        ) from None
    finally:
        mujoco.set_mju_user_warning(handler)


def _prepare_asset(asset: Asset, scene: SceneSpec) -> None:
    """Give an asset the built scene's collision groups, limit constraint and default dynamics."""
    one_dof = (mujoco.mjtJoint.mjJNT_HINGE, mujoco.mjtJoint.mjJNT_SLIDE)
    for joint in asset.spec.joints:
        if joint.type in one_dof:
            joint.solref_limit = np.array(LIMIT_SOLREF)
            joint.solimp_limit = np.array(LIMIT_SOLIMP)
        if joint.name in asset.undamped:
            joint.damping = np.array([scene.scene.default_damping, 0.0, 0.0])
            joint.frictionloss = scene.scene.default_frictionloss
    for body in asset.spec.bodies:
        kinds: set[mujoco.mjtJoint] = set()
        b = body
        while b.name != "world":
            kinds.update(j.type for j in b.joints)
            b = b.parent
        bits = 3 if mujoco.mjtJoint.mjJNT_FREE in kinds else 2 if kinds else 1
        for geom in body.geoms:
            if geom.contype or geom.conaffinity:  # visual-only geoms stay so
                geom.contype = geom.conaffinity = bits


def _claim_names(asset: Asset, inc: IncludeSpec, mine: str, owners: dict[str, str]) -> None:
    """Record the asset's prefixed names in ``owners``; a name taken already is an error."""
    s = asset.spec
    elements = [
        *(("body", b.name) for b in s.bodies if b.name != "world"),
        *(("joint", j.name) for j in s.joints),
        *(("geom", g.name) for g in s.geoms),
        *(("site", x.name) for x in s.sites),
        *(("mesh", x.name) for x in s.meshes),
        *(("material", x.name) for x in s.materials),
        *(("texture", x.name) for x in s.textures),
    ]
    for element, name in elements:
        if not name:
            continue
        full = inc.prefix + name
        owner = owners.get(full)
        if owner is not None and owner != mine:
            raise SceneError(
                f"{asset.path}: {element} '{name}' (as '{full}') clashes with a name of "
                f"{owner}; give the include a different prefix"
            )
        owners[full] = mine
