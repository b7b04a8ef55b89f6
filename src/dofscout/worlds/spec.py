"""The TOML scene format: objects with shape, pose, colour and joint, validated on load.

A scene file has an optional ``[scene]`` table and one ``[[objects]]`` table per
object. Poses and joint geometry are in the world frame at joint coordinate
``q = 0``; angles are radians, lengths metres, masses kilograms::

    [scene]
    name = "wall-and-door"

    [[objects]]
    name = "door"
    shape = "box"
    size = [0.45, 0.03, 1.0]        # half-extents for a box [m]
    pos = [0.0, 0.0, 1.0]
    kind = "prismatic"
    axis = [1.0, 0.0, 0.0]
    lower = -0.3
    upper = 0.6
    frictionloss = 4.0              # [N] (prismatic) or [N m] (revolute)
    mass = 20.0
    q0 = 0.3                        # starts here (default 0), within [lower, upper]

    [[objects.parts]]               # extra geoms of the same body
    name = "handle"
    shape = "box"
    size = [0.02, 0.02, 0.1]
    pos = [0.35, -0.05, 0.0]        # in the object's frame (frame = "world": world)
    handle = true                   # geom named "door_handle": agents prefer it

    [[include]]                     # a URDF or MJCF asset placed into the scene
    path = "assets/cabinet.urdf"    # relative to this file
    pos = [2.0, 1.0, 0.0]
    euler = [0.0, 0.0, 1.57]
    prefix = "cab_"                 # prepended to its bodies', joints' and geoms' names
"""

import math
import tomllib
from pathlib import Path
from typing import Any, Literal

from pydantic import BaseModel, ConfigDict, Field, ValidationError, model_validator

from dofscout.errors import SceneError

__all__ = [
    "KINDS",
    "MAX_SIZE",
    "MIN_SIZE",
    "SHAPES",
    "IncludeSpec",
    "ObjectSpec",
    "PartSpec",
    "SceneOptions",
    "SceneSpec",
    "load_scene_spec",
    "parse_scene_spec",
]

#: Object kinds a scene file may declare.
KINDS: tuple[str, ...] = ("static", "revolute", "prismatic", "free")
#: Geometric primitives a scene file may use, with the number of size values each takes.
SHAPES: dict[str, int] = {"box": 3, "cylinder": 2, "capsule": 2, "sphere": 1}

Vec3 = tuple[float, float, float]

#: The smallest and largest primitive size a scene file may give [m]: outside
#: them the volumes that spread an object's mass underflow or overflow.
MIN_SIZE, MAX_SIZE = 1e-6, 1e4


def _check_size(shape: str, size: tuple[float, ...]) -> None:
    n = SHAPES[shape]
    if len(size) != n:
        raise ValueError(f"field 'size': a {shape} takes {n} values, got {len(size)}")
    if any(not MIN_SIZE <= s <= MAX_SIZE for s in size):
        raise ValueError(
            f"field 'size': every value must be positive, in [{MIN_SIZE:g}, {MAX_SIZE:g}] m"
        )


def _check_rgba(rgba: tuple[float, ...] | None) -> None:
    if rgba is not None and any(not 0.0 <= c <= 1.0 for c in rgba):
        raise ValueError("field 'rgba': every channel must lie in [0, 1]")


class PartSpec(BaseModel):
    """One extra geom of an object: a panel of a carcass, a handle, a kettle's spout.

    A part belongs to its object's body and moves with it. Its geom is named
    ``<object>_<name>``; a handle's name always contains ``handle`` (the
    convention by which agents prefer handles), so a handle part called
    ``bar`` becomes ``<object>_bar_handle``.

    Attributes:
        name: part name, unique within the object; default ``part<i>`` (or
            ``handle<i>`` for a handle).
        shape: one of :data:`SHAPES`.
        size: MuJoCo primitive size, as for :class:`ObjectSpec` [m].
        pos: shape (3,), centre of the primitive at q = 0 [m], in the frame
            named by ``frame``.
        euler: shape (3,), orientation as extrinsic x-y-z Euler angles [rad],
            in that frame.
        frame: ``"object"`` (the object's pose, default) or ``"world"``.
        rgba: colour; default the object's.
        handle: whether the part is a handle.
    """

    model_config = ConfigDict(extra="forbid", frozen=True)

    name: str | None = Field(default=None, min_length=1)
    shape: Literal["box", "cylinder", "capsule", "sphere"]
    size: tuple[float, ...]
    pos: Vec3 = (0.0, 0.0, 0.0)
    euler: Vec3 = (0.0, 0.0, 0.0)
    frame: Literal["object", "world"] = "object"
    rgba: tuple[float, float, float, float] | None = None
    handle: bool = False

    @model_validator(mode="after")
    def _check(self) -> "PartSpec":
        _check_size(self.shape, self.size)
        _check_rgba(self.rgba)
        return self


class ObjectSpec(BaseModel):
    """One object of a scene: a rigid primitive, optionally on one joint.

    Attributes:
        name: unique object name.
        shape: one of :data:`SHAPES`.
        size: MuJoCo primitive size: box half-extents (3), cylinder or capsule
            (radius, half-length), sphere (radius) [m].
        pos: shape (3,), centre of the primitive in the world at q = 0 [m].
        euler: shape (3,), orientation as extrinsic x-y-z Euler angles [rad].
        rgba: colour, each channel in [0, 1].
        kind: one of :data:`KINDS`.
        axis: shape (3,), joint axis in the world (revolute, prismatic).
        anchor: shape (3,), a point on the hinge line in the world [m]
            (revolute; ignored otherwise).
        lower: lower joint limit [rad or m].
        upper: upper joint limit [rad or m].
        damping: viscous joint damping [N s/m or N m s/rad].
        frictionloss: dry joint friction [N or N m].
        armature: rotor inertia added to the joint coordinate [kg m^2 or kg]
            (revolute, prismatic): keeps a light lever's speed under a push finite.
        mass: mass of a moving object [kg], spread over its geoms in proportion
            to their volumes.
        q0: initial joint coordinate [rad or m] (revolute, prismatic): the
            world starts, and resets, there; it must lie in [lower, upper].
            The pose, axis and limits stay given at q = 0.
        parts: extra geoms of the object's body (:class:`PartSpec`).
    """

    model_config = ConfigDict(extra="forbid", frozen=True)

    name: str = Field(min_length=1)
    shape: Literal["box", "cylinder", "capsule", "sphere"]
    size: tuple[float, ...]
    pos: Vec3
    euler: Vec3 = (0.0, 0.0, 0.0)
    rgba: tuple[float, float, float, float] = (0.7, 0.7, 0.7, 1.0)
    kind: Literal["static", "revolute", "prismatic", "free"]
    axis: Vec3 | None = None
    anchor: Vec3 | None = None
    lower: float | None = None
    upper: float | None = None
    damping: float = Field(default=0.0, ge=0.0)
    frictionloss: float = Field(default=0.0, ge=0.0)
    armature: float = Field(default=0.0, ge=0.0)
    mass: float | None = Field(default=None, gt=0.0)
    q0: float = 0.0
    parts: tuple[PartSpec, ...] = ()

    @model_validator(mode="after")
    def _check(self) -> "ObjectSpec":
        _check_size(self.shape, self.size)
        _check_rgba(self.rgba)
        if self.kind != "static" and self.mass is None:
            raise ValueError(f"field 'mass': required for a {self.kind} object (a mass > 0 [kg])")
        if self.kind in ("revolute", "prismatic"):
            self._check_joint()
        elif self.q0 != 0.0:
            raise ValueError(
                f"field 'q0': only a revolute or prismatic object has one, not a {self.kind}"
            )
        names = [p for p in self.part_names() if p is not None]
        for i, name in enumerate(names):
            if name in names[:i]:
                raise ValueError(f"part '{name}': field 'name': part names must be unique")
        return self

    def part_names(self) -> tuple[str, ...]:
        """The MuJoCo geom name of each part, in order (see :class:`PartSpec`)."""
        out = []
        for i, part in enumerate(self.parts):
            base = part.name or (f"handle{i}" if part.handle else f"part{i}")
            if part.handle and "handle" not in base:
                base += "_handle"
            out.append(f"{self.name}_{base}")
        return tuple(out)

    def _check_joint(self) -> None:
        for name in ("axis", "lower", "upper"):
            if getattr(self, name) is None:
                raise ValueError(f"field '{name}': required for a {self.kind} object")
        if self.kind == "revolute" and self.anchor is None:
            raise ValueError("field 'anchor': required for a revolute object (a hinge point [m])")
        assert self.axis is not None and self.lower is not None and self.upper is not None
        if math.hypot(*self.axis) < 1e-9:
            raise ValueError("field 'axis': must be a non-zero vector")
        if not self.lower < self.upper:
            raise ValueError(
                f"fields 'lower', 'upper': need lower < upper, got {self.lower} >= {self.upper}"
            )
        if not self.lower <= 0.0 <= self.upper:
            raise ValueError(
                "fields 'lower', 'upper': the pose is given at q = 0, "
                "which must lie in [lower, upper]"
            )
        if not self.lower <= self.q0 <= self.upper:
            raise ValueError(
                f"field 'q0': must lie in [lower, upper] = [{self.lower}, {self.upper}], "
                f"got {self.q0}"
            )


class IncludeSpec(BaseModel):
    """A URDF or MJCF file placed into the scene (see :mod:`dofscout.worlds.assets`).

    Attributes:
        path: the file, ``.urdf``, ``.xml`` or ``.mjcf``; a relative path is
            relative to the scene file.
        pos: shape (3,), where the asset's world frame goes in the scene [m].
        euler: shape (3,), its orientation as extrinsic x-y-z Euler angles [rad].
        prefix: prepended to the names of its bodies, joints and geoms.
    """

    model_config = ConfigDict(extra="forbid", frozen=True)

    path: str = Field(min_length=1)
    pos: Vec3 = (0.0, 0.0, 0.0)
    euler: Vec3 = (0.0, 0.0, 0.0)
    prefix: str = ""

    @model_validator(mode="after")
    def _check(self) -> "IncludeSpec":
        suffix = Path(self.path).suffix.lower()
        if suffix not in (".urdf", ".xml", ".mjcf"):
            raise ValueError(
                f"field 'path': unknown asset format {suffix!r}; allowed: .urdf, .xml, .mjcf"
            )
        if self.prefix.startswith("dofscout_"):
            raise ValueError("field 'prefix': the prefix 'dofscout_' is reserved")
        return self


class SceneOptions(BaseModel):
    """Scene-wide settings.

    Attributes:
        name: the scene's name.
        timestep: physics step [s]; 1/300 s makes the 30 Hz sensor period 10 steps.
        floor: whether to add a ground plane at z = 0.
        ball_start: shape (3,), where the flying ball waits [m]; ``None`` puts it
            above the scene's centre.
        default_frictionloss: dry friction given to every joint of an included
            URDF that has no ``<dynamics>`` [N or N m].
        default_damping: viscous damping given to those joints [N s/m or N m s/rad].
    """

    model_config = ConfigDict(extra="forbid", frozen=True)

    name: str = "scene"
    timestep: float = Field(default=1.0 / 300.0, gt=0.0, le=0.01)
    floor: bool = True
    ball_start: Vec3 | None = None
    default_frictionloss: float = Field(default=1.0, ge=0.0)
    default_damping: float = Field(default=0.0, ge=0.0)


class SceneSpec(BaseModel):
    """A whole scene file.

    Attributes:
        scene: scene-wide settings.
        objects: the objects, with unique names.
        include: the URDF and MJCF files placed into the scene (TOML
            ``[[include]]``); a scene has at least one object or include.
    """

    model_config = ConfigDict(extra="forbid", frozen=True)

    scene: SceneOptions = SceneOptions()
    objects: tuple[ObjectSpec, ...] = ()
    include: tuple[IncludeSpec, ...] = ()

    @model_validator(mode="after")
    def _unique(self) -> "SceneSpec":
        if not self.objects and not self.include:
            raise ValueError("table 'objects': a scene needs at least one object or include")
        seen: set[str] = set()
        geoms: set[str] = set()
        for obj in self.objects:
            if obj.name in seen:
                raise ValueError(f"object '{obj.name}': field 'name': names must be unique")
            if obj.name.startswith("dofscout_"):
                raise ValueError(
                    f"object '{obj.name}': field 'name': the prefix 'dofscout_' is reserved"
                )
            seen.add(obj.name)
            for geom in (obj.name, *obj.part_names()):
                if geom in geoms:
                    raise ValueError(
                        f"object '{obj.name}': geom name '{geom}' is taken by another "
                        "object or part; rename one"
                    )
                geoms.add(geom)
        return self


def _describe(error: Any, raw: dict[str, Any]) -> str:
    """One line naming the object and field of a pydantic error."""
    loc = list(error.get("loc", ()))
    msg = str(error.get("msg", "invalid")).removeprefix("Value error, ")
    where = ""
    if len(loc) >= 2 and loc[0] == "objects" and isinstance(loc[1], int):
        objs = raw.get("objects")
        name = None
        if isinstance(objs, list) and loc[1] < len(objs) and isinstance(objs[loc[1]], dict):
            name = objs[loc[1]].get("name")
        where = f"object '{name}'" if name else f"object #{loc[1] + 1}"
        loc = loc[2:]
        if len(loc) >= 2 and loc[0] == "parts" and isinstance(loc[1], int):
            where += f": part #{loc[1] + 1}"
            loc = loc[2:]
    elif len(loc) >= 2 and loc[0] == "include" and isinstance(loc[1], int):
        where = f"include #{loc[1] + 1}"
        loc = loc[2:]
    elif loc:
        where = f"table '{loc[0]}'"
        loc = loc[1:]
    field = [str(p) for p in loc if not isinstance(p, int)]
    if error.get("type") == "missing" and field:
        msg = "missing required field"
    parts = [p for p in (where, f"field '{field[0]}'" if field else "") if p]
    if error.get("type") == "literal_error" and field and field[0] == "kind":
        msg = f"unknown kind; allowed: {', '.join(KINDS)}"
    if error.get("type") == "literal_error" and field and field[0] == "shape":
        msg = f"unknown shape; allowed: {', '.join(SHAPES)}"
    return ": ".join([*parts, msg])


def parse_scene_spec(raw: dict[str, Any], source: str = "<scene>") -> SceneSpec:
    """Validate a parsed TOML document as a scene.

    Args:
        raw: the TOML document as a dict.
        source: the file name used in error messages.

    Returns:
        The validated scene.

    Raises:
        SceneError: one line naming the file, object, field and what is allowed.
    """
    try:
        return SceneSpec.model_validate(raw)
    except ValidationError as exc:
        raise SceneError(f"{source}: {_describe(exc.errors()[0], raw)}") from None


def load_scene_spec(path: str | Path) -> SceneSpec:
    """Read and validate a TOML scene file.

    Relative ``[[include]]`` paths come back relative to the working
    directory, i.e. joined to the scene file's folder.

    Raises:
        SceneError: the file is missing, not TOML, or not a valid scene.
    """
    path = Path(path)
    try:
        raw = tomllib.loads(path.read_text(encoding="utf-8"))
    except OSError as exc:
        raise SceneError(f"{path}: cannot read scene file ({exc.strerror})") from None
    except UnicodeDecodeError:
        raise SceneError(f"{path}: not a scene file (not UTF-8 text)") from None
    except tomllib.TOMLDecodeError as exc:
        raise SceneError(f"{path}: not valid TOML ({exc})") from None
    includes = raw.get("include")
    if isinstance(includes, list):
        for inc in includes:
            if isinstance(inc, dict) and isinstance(inc.get("path"), str):
                inc["path"] = str(path.parent / inc["path"])
    return parse_scene_spec(raw, str(path))
