"""A loaded scene: MuJoCo model and data, the perceived object table, the ground truth.

The world is the one mutable thing of the physical pipeline: pushes change its
state and the state persists (a door stays where it was pushed) until
:meth:`World.reset`.
"""

import warnings
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from importlib import resources
from pathlib import Path
from types import MappingProxyType

import numpy as np
from numpy.typing import NDArray

from dofscout.errors import SceneError
from dofscout.worlds._mj import mujoco
from dofscout.worlds.build import (
    EFFECTOR_BODY,
    EFFECTOR_PREFIX,
    EMPTY_PREFIX_WARNING,
    INCLUDE_KEYFRAME,
    add_effector,
    mjspec_from_scene,
)
from dofscout.worlds.spec import IncludeSpec, SceneOptions, SceneSpec, load_scene_spec
from dofscout.worlds.truth import GroundTruth, ground_truth

__all__ = ["SHIPPED_SCENES", "PerceivedObject", "World", "load_world", "scene_path"]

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

    Attributes:
        name: object name (the body's name, or ``body<id>`` if it has none).
        body: MuJoCo body id.
        geoms: ids of the body's geoms.
        shape: primitive type of the largest geom (``box``, ``mesh``, ...).
        size: shape (3,), MuJoCo size of that geom [m].
        p_world: shape (3,), body frame origin at load time [m].
        quat_world: shape (4,), body orientation at load time, (x, y, z, w).
        aabb_world: shape (2, 3), world-aligned bounding box (min, max) of the
            body's geoms at load time [m].
        handle_geoms: ids of the body's geoms whose name contains ``handle``
            (any case): what a person would grip; empty when it has none.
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


def _perceive(
    model: "mujoco.MjModel", data: "mujoco.MjData", body: int, name: str
) -> PerceivedObject:
    start, n = int(model.body_geomadr[body]), int(model.body_geomnum[body])
    geoms = tuple(range(start, start + n))
    handles = tuple(
        g
        for g in geoms
        if "handle" in (mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_GEOM, g) or "").lower()
    )
    boxes = [_geom_aabb_world(model, data, g) for g in geoms]
    largest = max(geoms, key=lambda g: float(np.prod(model.geom_aabb[g, 3:])))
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
    )


def _check_finite(model: "mujoco.MjModel", source: Path) -> None:
    """Refuse geometry or masses that are not finite: every pose would come out NaN.

    Raises:
        SceneError: names the first geom or body with a non-finite value.
    """
    geoms = np.hstack([model.geom_size, model.geom_aabb, model.geom_pos]).reshape(model.ngeom, -1)
    bodies = np.hstack([model.body_mass[:, None], model.body_inertia, model.body_pos])
    for kind, values, what in (
        (mujoco.mjtObj.mjOBJ_GEOM, geoms, "size or position"),
        (mujoco.mjtObj.mjOBJ_BODY, bodies, "mass, inertia or position"),
    ):
        bad = np.flatnonzero(~np.all(np.isfinite(values), axis=1))
        if bad.size:
            i = int(bad[0])
            label = "geom" if kind == mujoco.mjtObj.mjOBJ_GEOM else "body"
            name = mujoco.mj_id2name(model, kind, i) or f"{label}{i}"
            raise SceneError(f"{source}: {label} '{name}': its {what} is not finite")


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
    ) -> None:
        if any(not prefix for prefix in exclude):
            raise SceneError(f"{source}: exclude: an empty prefix drops every body; give a name")
        add_effector(spec, ball_radius)
        try:
            with warnings.catch_warnings():
                warnings.filterwarnings("ignore", message=EMPTY_PREFIX_WARNING)
                self.model = spec.compile()
        except ValueError as exc:
            raise SceneError(
                f"{source}: MuJoCo cannot compile it: {str(exc).splitlines()[0]}"
            ) from None
        _check_finite(self.model, source)
        self.name = name
        self.source = source
        self.data = mujoco.MjData(self.model)
        m = self.model
        self.effector_body = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, EFFECTOR_BODY)
        self.effector_mocap = int(m.body_mocapid[self.effector_body])
        self.ball_radius = ball_radius
        self._set_initial(source, initial)
        mujoco.mj_forward(m, self.data)
        prefixes = (EFFECTOR_PREFIX, *exclude)
        dropped: set[int] = set()
        objects: list[PerceivedObject] = []
        truth: dict[str, GroundTruth] = {}
        for body in range(1, m.nbody):
            bname = mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_BODY, body) or f"body{body}"
            # Excluding a body drops its subtree: a robot's links hang below its base.
            if bname.startswith(prefixes) or int(m.body_parentid[body]) in dropped:
                dropped.add(body)
                continue
            if m.body_geomnum[body] == 0:
                continue
            objects.append(_perceive(m, self.data, body, bname))
            truth[bname] = ground_truth(m, self.data, body, bname)
        self.objects: tuple[PerceivedObject, ...] = tuple(objects)
        self.truth: Mapping[str, GroundTruth] = MappingProxyType(truth)
        if ball_home is None:
            top = max((float(o.aabb_world[1, 2]) for o in objects), default=1.0)
            centre = np.asarray(m.stat.center, dtype=float)
            ball_home = (float(centre[0]), float(centre[1]), top + 0.5)
        self.ball_home = np.asarray(ball_home, dtype=float)
        self._qpos0 = np.array(self.data.qpos)
        self.reset()

    def _set_initial(self, source: Path, initial: Mapping[str, float] | None) -> None:
        """Initial joint state, from qpos0.

        Without ``initial`` (an MJCF scene): its first keyframe, if any. With
        it (a built scene): each included asset's keyframe where it differs
        from qpos0 (MuJoCo fills the rest of an attached keyframe with
        qpos0), then ``initial``, joint name to coordinate [rad or m].
        """
        m = self.model
        if initial is None and m.nkey > 0:
            self.data.qpos[:] = m.key_qpos[0]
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

    def reset(self) -> None:
        """Return to the initial state: every joint at its load value, all at rest."""
        mujoco.mj_resetData(self.model, self.data)
        self.data.qpos[:] = self._qpos0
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


def load_world(
    source: str | Path,
    *,
    exclude: Sequence[str] = (),
    ball_radius: float = 0.04,
    attach: Callable[["mujoco.MjSpec"], None] | None = None,
) -> World:
    """Load a shipped scene by name, a TOML scene file, or any MJCF file.

    Args:
        source: a shipped scene's name (:data:`SHIPPED_SCENES`), or a path
            ending in ``.toml`` (a dofscout scene), ``.urdf`` (placed on a
            floor as a scene's one include, with the default joint dynamics
            of :class:`~dofscout.worlds.spec.SceneOptions`) or ``.xml`` /
            ``.mjcf`` (MJCF, with includes, meshes and nested bodies; degrees
            converted on compile).
        exclude: body-name prefixes to drop from the object table, with their
            subtrees (e.g. a robot standing in the scene).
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
    suffix = path.suffix.lower()
    if suffix in (".toml", ".urdf"):
        scene = (
            load_scene_spec(path)
            if suffix == ".toml"
            else SceneSpec(scene=SceneOptions(name=path.stem), include=(IncludeSpec(path=text),))
        )
        home = scene.scene.ball_start
        built = mjspec_from_scene(scene)
        if attach is not None:
            attach(built)
        initial = {o.name: o.q0 for o in scene.objects if o.kind in ("revolute", "prismatic")}
        return World(
            built, name=scene.scene.name, source=path, exclude=exclude,
            ball_radius=ball_radius, ball_home=home, initial=initial,
        )  # fmt: skip
    if suffix in (".xml", ".mjcf"):
        try:
            spec = mujoco.MjSpec.from_file(str(path))
        except ValueError as exc:
            raise SceneError(f"{path}: not a valid MJCF file: {str(exc).splitlines()[0]}") from None
        if attach is not None:
            attach(spec)
        return World(spec, name=path.stem, source=path, exclude=exclude, ball_radius=ball_radius)
    raise SceneError(f"{path}: unknown scene format {suffix!r}; allowed: .toml, .urdf, .xml, .mjcf")
