"""URDF and MJCF assets: read one file into a ``mujoco.MjSpec`` ready to place into a scene.

A URDF compiles through MuJoCo's own URDF importer (angles in radians, mesh
paths relative to the URDF file; ``package://NAME/...`` found in a folder
``NAME`` above the URDF or on ``ROS_PACKAGE_PATH``; ``<mimic>`` becomes a
joint equality). A mesh file's disjoint pieces become a geom each
(:func:`split_mesh_pieces`), ASCII STL is read here, and a flat mesh is a
thin box (:func:`prepare_meshes`). Its links stay bodies of their own (MuJoCo
would otherwise fuse the links fixed to the world into it, and they would
leave the object table), only collision geometry is kept, and the geom names
are the ``<collision name=…>`` attributes (so a collision named ``*handle*``
is a handle). An MJCF part keeps its own compiler settings: its angles are
converted from degrees when it says so (MuJoCo's default); its mesh files'
disjoint pieces become a geom each too (alone or included).

Before MuJoCo sees a file, :func:`load_asset` checks what it would report
badly or not at all, each as a one-line :class:`~dofscout.errors.SceneError`
naming the file and the element: a missing file or mesh, a mesh format
MuJoCo cannot read (``.dae``), a revolute or
prismatic joint without limits, a joint kind dofscout cannot explore
(``floating``, ``planar``). A URDF ``continuous`` joint (a knob, a wheel),
or an MJCF hinge with ``limited="false"``, is a revolute joint without limits. URDF joints without
``<dynamics>`` are listed in :attr:`Asset.undamped` for the caller to give
them defaults (and to warn once).
"""

import math
import os
import warnings
import xml.etree.ElementTree as ET
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from numpy.typing import NDArray
from scipy.spatial.transform import Rotation

from dofscout.errors import DofscoutWarning, SceneError
from dofscout.worlds._mj import mujoco

__all__ = [
    "ASSET_SUFFIXES",
    "Asset",
    "check_mjcf_files",
    "is_urdf",
    "load_asset",
    "mujoco_message",
    "prepare_meshes",
    "quiet_mujoco_warnings",
    "split_mesh_pieces",
]

#: File name endings :func:`load_asset` reads.
ASSET_SUFFIXES: tuple[str, ...] = (".urdf", ".xml", ".mjcf")

_URDF_LIMITED = ("revolute", "prismatic")
_URDF_ALLOWED = ("revolute", "prismatic", "continuous", "fixed")
_URDF_MOVING = ("revolute", "prismatic", "continuous")


@dataclass(frozen=True)
class Asset:
    """One asset file, parsed.

    Attributes:
        path: the file.
        spec: its MuJoCo model specification (not compiled), names unprefixed.
        undamped: names of its joints without ``<dynamics>`` (URDF only).
    """

    path: Path
    spec: "mujoco.MjSpec"
    undamped: tuple[str, ...]


def is_urdf(path: str | Path) -> bool:
    """Whether a file is a URDF: named ``.urdf``, or an ``.xml`` whose root is ``<robot>``.

    Description packages also ship URDFs as ``robot.xml`` (MuJoCo reads them
    as URDF by their root); read as MJCF they would miss what the URDF
    import mends (``package://`` meshes, visual-only links, massless links).
    """
    path = Path(path)
    suffix = path.suffix.lower()
    if suffix == ".urdf":
        return True
    if suffix not in (".xml", ".mjcf") or not path.is_file():
        return False
    try:
        for _, element in ET.iterparse(path, events=("start",)):
            return bool(element.tag == "robot")
    except (ET.ParseError, OSError):
        return False
    return False


def _number(text: str | None) -> float:
    """A URDF attribute as a number; NaN where it is none (the caller refuses NaN)."""
    try:
        return float(text if text is not None else "nan")
    except ValueError:
        return math.nan


def _check_urdf(path: Path) -> tuple[tuple[str, ...], str | None, tuple[str, ...]]:
    """Validate a URDF's joints and meshes, and mend what a person would not see as wrong.

    Only ``<joint>`` elements of ``<robot>`` itself are joints (a
    ``<transmission>`` names its joint in a ``<joint>`` of its own). A revolute
    or prismatic joint whose lower and upper limits are equal cannot move: it
    becomes ``fixed``. A link with ``<visual>`` but no ``<collision>`` (what
    some description packages do for small parts) collides as it looks: its
    visuals are copied as collisions, or it would vanish with the visuals.

    Returns:
        The joints without ``<dynamics>``; the URDF's text with every mesh
        path absolute where the tree was changed or a mesh path was a
        ``package://`` or ``file://`` one (``None`` where MuJoCo can read the
        file as it is); one note per change made, for a warning.
    """
    try:
        root = ET.parse(path).getroot()
    except ET.ParseError as exc:
        raise SceneError(f"{path}: not valid URDF XML ({exc})") from None
    if root.tag != "robot":
        raise SceneError(f"{path}: not a URDF: the root element is <{root.tag}>, not <robot>")
    if any(el.tag.startswith("{http://www.ros.org/wiki/xacro}") for el in root.iter()):
        raise SceneError(f"{path}: a xacro file, not URDF: expand it first (xacro FILE > OUT.urdf)")
    for tag in ("link", "joint"):
        names = [el.get("name", "") for el in root.findall(tag)]
        twice = sorted({n for n in names if names.count(n) > 1})
        if twice:
            raise SceneError(f"{path}: {tag} '{twice[0]}' is defined more than once")
    undamped: list[str] = []
    notes: list[str] = []
    for joint in root.findall("joint"):
        if _check_urdf_joint(path, joint):
            notes.append(f"joint '{joint.get('name', '?')}' has lower = upper: fixed")
        elif joint.get("type") in _URDF_MOVING and joint.find("dynamics") is None:
            undamped.append(joint.get("name", "?"))
    moving = {
        child.get("link")
        for joint in root.findall("joint")
        if joint.get("type") in _URDF_MOVING and (child := joint.find("child")) is not None
    }
    for link in root.findall("link"):
        inertial = link.find("inertial")
        mass = inertial.find("mass") if inertial is not None else None
        if (
            inertial is not None
            and link.get("name") in moving
            and not (mass is not None and _number(mass.get("value")) > 0)
        ):
            link.remove(inertial)
            notes.append(f"link '{link.get('name')}' moves but has no mass: its geoms give it one")
        if link.find("collision") is None and link.find("visual") is not None:
            for visual in link.findall("visual"):
                collision = ET.SubElement(link, "collision", {"name": visual.get("name", "")})
                collision.extend(el for el in visual if el.tag in ("origin", "geometry"))
            notes.append(f"link '{link.get('name', '?')}' has no <collision>: its visuals collide")
    notes.extend(
        f"link '{link.get('name', '?')}': its principal inertias break A + B >= C "
        "(MuJoCo refuses them): each set to their mean"
        for link in root.findall("link")
        if _breaks_triangle_inequality(link.find("inertial"))
    )
    named = _name_collisions_after_visuals(root)
    rewritten = _resolve_urdf_meshes(path, root, always=bool(notes) or named)
    text = ET.tostring(root, encoding="unicode") if rewritten else None
    return tuple(undamped), text, tuple(notes)


def _breaks_triangle_inequality(inertial: ET.Element | None) -> bool:
    """Whether an ``<inertial>``'s principal moments break A + B >= C.

    CAD exporters round a thin disc's moments (Izz = 2 Ixx) to ones that do:
    ``ixx = iyy = 0.0006, izz = 0.0013``. MuJoCo refuses such a body; its
    ``balanceinertia`` sets the three to their mean.
    """
    element = inertial.find("inertia") if inertial is not None else None
    if element is None:
        return False
    value = {k: _number(element.get(k)) for k in ("ixx", "iyy", "izz", "ixy", "ixz", "iyz")}
    if not all(math.isfinite(v) for v in value.values()):
        return False
    full = np.array([
        [value["ixx"], value["ixy"], value["ixz"]],
        [value["ixy"], value["iyy"], value["iyz"]],
        [value["ixz"], value["iyz"], value["izz"]],
    ])  # fmt: skip
    a, b, c = np.linalg.eigvalsh(full)
    return bool(a > 0 and a + b < c)


def _element_key(element: ET.Element) -> tuple[object, ...]:
    """What a visual or collision is: its geometry and origin, numbers parsed."""

    def numbers(text: str | None) -> tuple[float, ...] | str:
        try:
            return tuple(round(float(v), 9) for v in (text or "").split())
        except ValueError:
            return text or ""

    origin = element.find("origin")
    geometry = element.find("geometry")
    shape = geometry[0] if geometry is not None and len(geometry) else None
    return (
        numbers(origin.get("xyz", "0 0 0")) if origin is not None else (0.0, 0.0, 0.0),
        numbers(origin.get("rpy", "0 0 0")) if origin is not None else (0.0, 0.0, 0.0),
        None if shape is None else shape.tag,
        () if shape is None else tuple(sorted((k, numbers(v)) for k, v in shape.attrib.items())),
    )


def _name_collisions_after_visuals(root: ET.Element) -> bool:
    """Name each unnamed collision after the visual of its link with the same geometry.

    Part datasets label their parts on the visuals (PartNet-Mobility's
    ``<visual name="handle-3">``) and leave the matching collision unnamed;
    only collisions become geoms, and a geom named ``*handle*`` is a handle.
    Names stay unique in the file (``_2``, ``_3``, ... where one repeats).

    Returns:
        Whether a collision was named.
    """
    taken = {c.get("name") for c in root.iter("collision") if c.get("name")}
    named = False
    for link in root.findall("link"):
        labels = {_element_key(v): v.get("name") for v in link.findall("visual") if v.get("name")}
        for collision in link.findall("collision"):
            label = labels.get(_element_key(collision)) if not collision.get("name") else None
            if not label:
                continue
            name, k = label, 1
            while name in taken:
                k += 1
                name = f"{label}_{k}"
            collision.set("name", name)
            taken.add(name)
            named = True
    return named


def _check_urdf_joint(path: Path, joint: ET.Element) -> bool:
    """Check one URDF joint's type and limits; make one that cannot move fixed.

    Returns:
        Whether it was made fixed (its limits are equal).
    """
    name = joint.get("name", "?")
    kind = joint.get("type", "?")
    if kind not in _URDF_ALLOWED:
        raise SceneError(
            f"{path}: joint '{name}': type '{kind}' has no limits to explore; "
            f"allowed: {', '.join(_URDF_ALLOWED)}"
        )
    if kind not in _URDF_LIMITED:
        return False
    limit = joint.find("limit")
    if limit is None or limit.get("lower") is None or limit.get("upper") is None:
        raise SceneError(f"{path}: joint '{name}': a {kind} joint needs <limit lower=… upper=…>")
    lower, upper = _number(limit.get("lower")), _number(limit.get("upper"))
    if not (math.isfinite(lower) and math.isfinite(upper) and lower <= upper):
        raise SceneError(
            f"{path}: joint '{name}': <limit> needs finite lower < upper, got {lower}, {upper}"
        )
    if lower == upper:
        joint.set("type", "fixed")
        return True
    return False


def _package_roots(path: Path, package: str) -> list[Path]:
    """Where a ``package://PACKAGE/...`` path may point: the folders a ROS-style tree implies.

    The URDF's own folders upwards (a folder called ``PACKAGE``, or one
    holding a folder of that name: ``safe_description/urdf/safe.urdf``
    beside ``safe_description/meshes/``), then each entry of
    ``ROS_PACKAGE_PATH``.
    """
    roots: list[Path] = []
    entries = [p for p in os.environ.get("ROS_PACKAGE_PATH", "").split(os.pathsep) if p]
    for folder in [*path.resolve().parents, *(Path(p) for p in entries)]:
        roots += [folder] if folder.name == package else []
        roots.append(folder / package)
    # A folder named PACKAGE is found twice: as itself and below its parent.
    return [r for r in dict.fromkeys(r.resolve() for r in roots) if r.is_dir()]


def _mesh_file(path: Path, link: str, filename: str) -> Path:
    """The file a URDF mesh's ``filename`` names: relative to the URDF, ``file://`` or ``package://``.

    Raises:
        SceneError: the file is not there, or the package cannot be found.
    """
    where = f"{path}: link '{link}': mesh '{filename}'"
    if filename.startswith("package://"):
        package, _, rest = filename.removeprefix("package://").partition("/")
        roots = _package_roots(path, package)
        if not roots:
            raise SceneError(
                f"{where}: package '{package}' not found (looked for a folder of that name "
                f"above {path.parent} and in ROS_PACKAGE_PATH)"
            )
        found = [root / rest for root in roots if (root / rest).is_file()]
        if not found:
            raise SceneError(
                f"{where} not found (looked for {rest!r} in {', '.join(map(str, roots))})"
            )
        file = found[0]
    else:
        file = Path(filename.removeprefix("file://"))
        file = file if file.is_absolute() else path.parent / file
        if not file.is_file():
            raise SceneError(f"{where} not found (looked in {file.parent})")
    if file.suffix.lower() not in _MESH_SUFFIXES:
        raise SceneError(
            f"{where}: MuJoCo reads no {file.suffix or 'suffix-less'} meshes; "
            f"convert it to one of {', '.join(_MESH_SUFFIXES)}"
        )
    return file.resolve()


#: Mesh file formats MuJoCo reads.
_MESH_SUFFIXES = (".stl", ".obj", ".msh")


def _resolve_urdf_meshes(path: Path, root: ET.Element, *, always: bool = False) -> bool:
    """Check every mesh a URDF's links name; give ``package://`` ones their absolute path.

    Args:
        path: the URDF.
        root: its tree, changed in place.
        always: make every path absolute even without a ``package://`` one
            (the tree was changed and MuJoCo will read it from a string).

    Returns:
        Whether the filenames were rewritten (every mesh of the tree is then
        absolute, so that MuJoCo can read the tree from a string).
    """
    meshes = [(link.get("name", "?"), m) for link in root.iter("link") for m in link.iter("mesh")]
    files = [_mesh_file(path, link, m.get("filename", "")) for link, m in meshes]
    special = any(m.get("filename", "").startswith(("package://", "file://")) for _, m in meshes)
    if not (special or always):
        return False
    for (_, mesh), file in zip(meshes, files, strict=True):
        mesh.set("filename", str(file))
    return True


def _check_mjcf(path: Path, spec: "mujoco.MjSpec") -> None:
    """Every slide limited, every hinge limited or explicitly not; every mesh file present."""
    one_dof = (mujoco.mjtJoint.mjJNT_HINGE, mujoco.mjtJoint.mjJNT_SLIDE)
    for joint in spec.joints:
        if joint.type not in one_dof:
            continue
        limited = joint.limited == mujoco.mjtLimited.mjLIMITED_TRUE or (
            joint.limited == mujoco.mjtLimited.mjLIMITED_AUTO
            and spec.compiler.autolimits
            and joint.range[0] < joint.range[1]
        )
        # limited="false" on a hinge says it turns without end (MJCF's
        # `continuous`: a dial, a wheel); a range merely left out is an error.
        endless = (
            joint.type == mujoco.mjtJoint.mjJNT_HINGE
            and joint.limited == mujoco.mjtLimited.mjLIMITED_FALSE
        )
        if not (limited or endless):
            raise SceneError(
                f"{path}: joint '{joint.name or '?'}': a hinge or slide joint needs a range "
                '(range="lower upper"; limited="false" for a hinge that turns without end)'
            )
    warn_of_radians_read_as_degrees(path, spec)
    check_mjcf_files(path, spec)


#: A hinge range written within ±this in an MJCF read in degrees (MuJoCo's
#: default) was likely written in radians: 1.57 for a quarter turn reads 1.57°.
_RADIAN_LOOKING = 2.0 * math.pi


def warn_of_radians_read_as_degrees(path: Path, spec: "mujoco.MjSpec") -> None:
    """One warning naming the hinges whose range looks like radians in an MJCF read in degrees.

    MJCF's angles are degrees unless ``<compiler angle="radian"/>`` says
    otherwise; a door written ``range="0 1.57"`` then turns 1.57°, and
    nothing fails: the door just never moves. A range both of whose ends lie
    within ±2π (a hinge of at most 12.6°) is named.
    """
    if not spec.compiler.degree:
        return
    named = [
        f"{joint.name or '?'} ({joint.range[0]:g} to {joint.range[1]:g})"
        for joint in spec.joints
        if joint.type == mujoco.mjtJoint.mjJNT_HINGE
        and joint.limited != mujoco.mjtLimited.mjLIMITED_FALSE
        and joint.range[0] < joint.range[1]
        and max(abs(float(joint.range[0])), abs(float(joint.range[1]))) <= _RADIAN_LOOKING
    ]
    if named:
        warnings.warn(
            f"{path}: hinge ranges are read in degrees (MJCF's default), and these span "
            f"a few degrees at most (radians where degrees are read? add "
            f'<compiler angle="radian"/>): {", ".join(named)}',
            DofscoutWarning,
            stacklevel=3,
        )


def check_mjcf_files(path: Path, spec: "mujoco.MjSpec") -> None:
    """Every mesh and texture file an MJCF names is there.

    MuJoCo's own message for a missing one names a mangled path.

    Raises:
        SceneError: names the mesh or texture, its file and the folder looked in.
    """
    for kind, folder, items in (
        ("mesh", spec.meshdir, spec.meshes),
        ("texture", spec.texturedir, spec.textures),
        ("height field", spec.meshdir, spec.hfields),
        ("skin", spec.meshdir, spec.skins),
    ):
        where = path.parent / (folder or "")
        for item in items:
            file = getattr(item, "file", "")
            if file and not ((where / file).is_file() or (path.parent / file).is_file()):
                raise SceneError(
                    f"{path}: {kind} '{item.name or Path(file).name}': file "
                    f"'{Path(file).name}' not found (looked in {where})"
                )


#: Root elements MuJoCo does not read as a model, and what the file is.
_MODEL_TYPES = {
    "mujocoinclude": "a <mujocoinclude> fragment, not a model: give the MJCF file that "
    "<include>s it",
    "sdf": "an SDF file (Gazebo), not MJCF or URDF: convert it to one of them first",
}
#: tinyxml's error codes, as a person reads them.
_XML_ERRORS = {
    "PARSING": "unclosed elements or text after the end (a truncated file?)",
    "PARSING_ELEMENT": "a malformed element (a stray quote or bracket?)",
    "PARSING_ATTRIBUTE": "a malformed attribute",
    "MISMATCHED_ELEMENT": "an element left open (a missing or mistyped end tag, or a truncated "
    "file?)",
    "EMPTY_DOCUMENT": "no elements",
}


def mujoco_message(exc: Exception) -> str:
    """MuJoCo's error as one line: its first line, with the element it names where it does."""
    lines = [line.strip() for line in str(exc).splitlines() if line.strip()]
    if not lines:
        return type(exc).__name__
    kind = lines[0].partition("Unrecognized XML model type: ")[2].strip("'")
    if kind:
        return _MODEL_TYPES.get(
            kind, f"the root element is <{kind}>; an MJCF model's is <mujoco>, a URDF's <robot>"
        )
    if lines[0].startswith("XML parse error") and len(lines) > 1:
        # tinyxml's "Error=XML_ERROR_MISMATCHED_ELEMENT ErrorID=14 (0xe) Line
        # number=3: XMLElement name=body": the error and the line it is on.
        fields = dict(
            part.split("=", 1) for part in lines[1].replace(": ", " ").split() if "=" in part
        )
        code = fields.get("Error", "").removeprefix("XML_ERROR_")
        kind = _XML_ERRORS.get(code, code.replace("_", " ").lower())
        line = lines[1].partition("Line number=")[2].split(":")[0].strip()
        where = f" at line {line}" if line else ""
        element = lines[1].partition("XMLElement name=")[2].strip()
        return f"not well-formed XML: {kind or 'parse error'}{where}" + (
            f" (element '{element}')" if element else ""
        )
    element = next((line for line in lines[1:] if line.startswith("Element")), "")
    quoted = element.split("'")
    if element.startswith("Element name") and len(quoted) >= 3:
        return f"{lines[0]} (element '{quoted[1]}')"
    # The parser's "Element 'joint', line 2": the tag and the line.
    return f"{lines[0]} ({element[0].lower()}{element[1:]})" if element else lines[0]


@contextmanager
def quiet_mujoco_warnings(source: Path) -> Iterator[None]:
    """Within it, MuJoCo's C warnings become :class:`DofscoutWarning` s, not lines on stdout.

    MuJoCo's parser prints e.g. "XML contains a 'NaN'" itself; the finite
    check of the compiled model names the element instead, so that warning
    is dropped.
    """
    handler = mujoco.get_mju_user_warning()

    def warn(message: str) -> None:
        if "NaN" not in message:
            warnings.warn(f"{source}: MuJoCo: {message.strip()}", DofscoutWarning, stacklevel=2)

    mujoco.set_mju_user_warning(warn)
    try:
        yield
    finally:
        mujoco.set_mju_user_warning(handler)


def load_asset(path: str | Path) -> Asset:
    """Read a URDF or MJCF file into a model specification, checking it first.

    Args:
        path: a ``.urdf``, ``.xml`` or ``.mjcf`` file.

    Returns:
        The parsed asset.

    Raises:
        SceneError: the file is missing, not valid, has a joint without limits,
            or refers to a mesh that is not there; one line naming the file
            and the element.
    """
    path = Path(path)
    suffix = path.suffix.lower()
    if suffix not in ASSET_SUFFIXES:
        raise SceneError(
            f"{path}: unknown asset format {suffix!r}; allowed: {', '.join(ASSET_SUFFIXES)}"
        )
    if not path.is_file():
        raise SceneError(f"{path}: no such asset file")
    urdf = is_urdf(path)
    undamped, text, notes = _check_urdf(path) if urdf else ((), None, ())
    if notes:
        warnings.warn(f"{path}: {'; '.join(notes)}", DofscoutWarning, stacklevel=2)
    try:
        with quiet_mujoco_warnings(path):
            spec = (
                mujoco.MjSpec.from_file(str(path))
                if text is None
                else mujoco.MjSpec.from_string(text)
            )
    except ValueError as exc:
        kind = "URDF" if urdf else "MJCF"
        raise SceneError(f"{path}: not a valid {kind} file: {mujoco_message(exc)}") from None
    if urdf:
        spec.compiler.fusestatic = False
        spec.compiler.discardvisual = True
        # Only the inertias that break A + B >= C change: to their mean (named in the notes).
        spec.compiler.balanceinertia = True
        meshdir = path.parent
        split_mesh_pieces(spec, meshdir)
    else:
        _check_mjcf(path, spec)
        meshdir = path.parent / (spec.meshdir or "")
        split_mesh_pieces(spec, meshdir)
    prepare_meshes(spec, meshdir, path)
    return Asset(path=path, spec=spec, undamped=undamped)


def prepare_meshes(spec: "mujoco.MjSpec", meshdir: Path, source: Path) -> None:
    """Make a spec's meshes ones MuJoCo compiles: ASCII STL read here, flat meshes boxes.

    MuJoCo reads binary STL only; ROS description packages ship ASCII STL
    too, whose triangles are given to MuJoCo as the mesh's own vertices. A
    mesh whose vertices lie in one plane becomes a thin box
    (:func:`flatten_planar_meshes`), with one warning naming them.

    Args:
        spec: the model specification, changed in place.
        meshdir: the folder its mesh files are relative to.
        source: the file it came from, for the warning.
    """
    for mesh in spec.meshes:
        file = meshdir / mesh.file if mesh.file else None
        if file is None or file.suffix.lower() != ".stl" or not file.is_file():
            continue
        verts = _ascii_stl_vertices(file)
        if verts is None:
            continue
        if len(verts) < 3 or len(verts) % 3:
            raise SceneError(f"{source}: mesh '{mesh.name or mesh.file}': {file} has no triangles")
        mesh.file = ""
        mesh.uservert = verts.ravel()
        mesh.userface = np.arange(len(verts), dtype=np.int32)
        mesh.usernormal = np.zeros(0)
    flat = flatten_planar_meshes(spec, meshdir)
    if flat:
        warnings.warn(
            f"{source}: meshes whose vertices lie in one plane (MuJoCo cannot make a convex hull "
            f"of them) are boxes {2 * _FLAT_HALF_THICKNESS * 1000:g} mm thick: {', '.join(flat)}",
            DofscoutWarning,
            stacklevel=3,
        )


def _ascii_stl_vertices(file: Path) -> NDArray[np.float64] | None:
    """The triangle corners of an ASCII STL, shape (3 n, 3); ``None`` for a binary one."""
    data = file.read_bytes()
    count = int.from_bytes(data[80:84], "little") if len(data) >= 84 else -1
    if len(data) == 84 + 50 * count or not data.lstrip().startswith(b"solid"):
        return None
    verts = _mesh_vertices(file)
    return verts if verts is not None and np.all(np.isfinite(verts)) else np.zeros((0, 3))


def _mesh_triangles(file: Path) -> tuple[NDArray[np.float64], NDArray[np.int64]] | None:
    """Vertices (n, 3) and triangles (k, 3) of an ``.obj`` or ``.stl`` file; ``None`` otherwise.

    Corners are merged where they coincide: an STL stores each triangle's
    own, and many exporters write an OBJ as a triangle soup too. An OBJ's
    polygons are fanned into triangles.
    """
    verts = _mesh_vertices(file)
    if verts is None or len(verts) == 0:
        return None
    if file.suffix.lower() == ".stl":
        if len(verts) % 3:
            return None
        return _welded(verts, np.arange(len(verts), dtype=np.int64).reshape(-1, 3))
    faces: list[list[int]] = []
    for line in file.read_text(errors="replace").splitlines():
        if not line.startswith("f "):
            continue
        try:
            idx = [int(tok.split("/")[0]) for tok in line.split()[1:]]
        except ValueError:
            raise SceneError(f"{file}: a face that is not vertex indices: {line!r}") from None
        idx = [i - 1 if i > 0 else len(verts) + i for i in idx]
        faces += [[idx[0], idx[k], idx[k + 1]] for k in range(1, len(idx) - 1)]
    tri = np.asarray(faces, dtype=np.int64).reshape(-1, 3)
    if tri.size and (tri.min() < 0 or tri.max() >= len(verts)):
        raise SceneError(f"{file}: a face names a vertex that is not there")
    return _welded(verts, tri)


def _welded(
    verts: NDArray[np.float64], tri: NDArray[np.int64]
) -> tuple[NDArray[np.float64], NDArray[np.int64]]:
    """The mesh with coincident vertices (to 1e-9 of its size) made one."""
    scale = max(float(np.ptp(verts)), 1e-12)
    _, first, inverse = np.unique(
        np.round(verts / scale, 9), axis=0, return_index=True, return_inverse=True
    )
    return verts[first], inverse.reshape(-1)[tri]


def _connected_pieces(file: Path) -> list[tuple[NDArray[np.float64], NDArray[np.int64]]]:
    """The pieces of a mesh file that share no vertex: each its vertices and triangles."""
    from scipy.sparse import coo_matrix  # noqa: PLC0415 — only URDF loads need it
    from scipy.sparse.csgraph import connected_components  # noqa: PLC0415

    read = _mesh_triangles(file)
    if read is None or len(read[1]) == 0:
        return []
    verts, tri = read
    edges = np.concatenate([tri[:, [0, 1]], tri[:, [1, 2]]])
    graph = coo_matrix((np.ones(len(edges)), (edges[:, 0], edges[:, 1])), (len(verts),) * 2)
    _, label = connected_components(graph, directed=False)
    parts = []
    for k in np.unique(label[tri[:, 0]]):
        faces = tri[label[tri[:, 0]] == k]
        used, local = np.unique(faces, return_inverse=True)
        parts.append((verts[used], local.reshape(-1, 3)))
    return parts


#: Most pieces a mesh file is split into; one with more stays whole.
_MAX_PIECES = 16
#: What a piece's geom takes from the geom of the whole mesh.
_PIECE_COPIED = ("contype", "conaffinity", "condim", "group", "priority", "friction", "solmix",
                 "solref", "solimp", "margin", "gap", "rgba", "material", "density", "pos",
                 "quat", "typeinertia")  # fmt: skip


def _geom_per_piece(geom: "mujoco.MjsGeom", meshes: list[str], share: NDArray[np.float64]) -> None:
    """Make ``geom`` the first piece's and add one like it per other piece, mass shared."""
    body = geom.parent
    mass = float(geom.mass)
    geoms = [geom]
    for k, name in enumerate(meshes[1:], start=1):
        new = body.add_geom()
        for attr in _PIECE_COPIED:
            setattr(new, attr, getattr(geom, attr))
        new.type = mujoco.mjtGeom.mjGEOM_MESH
        new.name = f"{geom.name}_{k}" if geom.name else ""
        new.meshname = name
        # An MJCF geom's orientation may be given as euler, axisangle, xyaxes or zaxis.
        for attr in ("type", "axisangle", "xyaxes", "zaxis", "euler"):
            setattr(new.alt, attr, getattr(geom.alt, attr))
        if geom.frame is not None:
            new.set_frame(geom.frame)
        geoms.append(new)
    geom.meshname = meshes[0]
    if math.isfinite(mass):  # an explicit mass; else each piece's own volume gives its mass
        for g, part in zip(geoms, share, strict=True):
            g.mass = mass * float(part)


def split_mesh_pieces(spec: "mujoco.MjSpec", meshdir: Path) -> list[str]:
    """Give each separate piece of a mesh file a geom of its own.

    MuJoCo collides a mesh as its convex hull. A part dataset's mesh file
    often holds several pieces that do not touch (a sash's four rails, a
    carcass's panels); their one hull is a solid block that fills the gaps
    and hides what lies in them (the glass behind a frame, a drawer in its
    carcass) from a ball that would fit. Each connected piece (of at most
    :data:`_MAX_PIECES`) becomes a mesh
    of its own (``<mesh>_<k>``), and each geom of the mesh one geom per
    piece, on the same body with the same settings (an explicit mass shared
    by the pieces' bounding-box volumes). A connected but non-convex piece
    stays one hull.

    Returns:
        The names of the meshes split.
    """
    pieces: dict[str, list[tuple[NDArray[np.float64], NDArray[np.int64]]]] = {}
    for mesh in spec.meshes:
        file = meshdir / mesh.file if mesh.file else None
        parts = _connected_pieces(file) if file is not None and file.is_file() else []
        # Many fragments are a detailed model, not a few panels: one hull then.
        if 1 < len(parts) <= _MAX_PIECES:
            pieces[mesh.name] = parts
    if not pieces:
        return []
    for mesh in list(spec.meshes):
        if mesh.name not in pieces:
            continue
        names = []
        for k, (verts, faces) in enumerate(pieces[mesh.name]):
            piece = spec.add_mesh(name=f"{mesh.name}_{k}")
            piece.uservert = verts.ravel()
            piece.userface = faces.ravel().astype(np.int32)
            piece.scale = np.array(mesh.scale)
            names.append(piece.name)
        volumes = np.array(
            [np.prod(np.maximum(np.ptp(v, axis=0), 1e-6)) for v, _ in pieces[mesh.name]]
        )
        share = volumes / volumes.sum()
        for geom in [g for g in spec.geoms if g.meshname == mesh.name]:
            _geom_per_piece(geom, names, share)
        spec.delete(mesh)
    return list(pieces)


#: Half the thickness of the box that stands in for a flat mesh [m].
_FLAT_HALF_THICKNESS = 0.001


def _mesh_vertices(file: Path) -> NDArray[np.float64] | None:
    """The vertices of an ``.obj`` or ``.stl`` file, shape (n, 3); ``None`` for other formats.

    Raises:
        SceneError: a vertex line that does not hold three numbers.
    """
    suffix = file.suffix.lower()
    if suffix == ".obj":
        rows = [
            line.split()[1:4]
            for line in file.read_text(errors="replace").splitlines()
            if line.startswith("v ")
        ]
    elif suffix == ".stl":
        data = file.read_bytes()
        count = int.from_bytes(data[80:84], "little") if len(data) >= 84 else -1
        if len(data) == 84 + 50 * count:  # binary: 50 bytes a triangle
            tri = np.frombuffer(data[84:], dtype=np.dtype([("n", "<f4", 3), ("v", "<f4", (3, 3)),
                                                              ("a", "<u2")]))  # fmt: skip
            return np.asarray(tri["v"], dtype=float).reshape(-1, 3)
        rows = [ln.split()[1:4] for ln in data.decode(errors="replace").splitlines()
                if ln.strip().startswith("vertex")]  # fmt: skip
    else:
        return None
    try:
        return np.array(rows, dtype=float).reshape(-1, 3)
    except ValueError:
        raise SceneError(f"{file}: a vertex that is not three numbers") from None


def flatten_planar_meshes(spec: "mujoco.MjSpec", meshdir: Path) -> list[str]:
    """Replace every geom of a mesh whose vertices lie in one plane by a thin box.

    MuJoCo refuses to compile such a mesh (it cannot make its convex hull);
    part datasets have them (a window's pane, a label). The box spans the
    vertices in their plane and is ``2 mm`` thick, in the geom's frame.

    Returns:
        The names (or files) of the meshes replaced.
    """
    flat: dict[str, tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]] = {}
    names: list[str] = []
    for mesh in spec.meshes:
        file = meshdir / mesh.file if mesh.file else None
        if file is not None and file.is_file():
            verts = _mesh_vertices(file)
        elif file is None and len(mesh.uservert):
            verts = np.asarray(mesh.uservert, dtype=float).reshape(-1, 3)
        else:
            continue
        if verts is None or len(verts) == 0:
            continue
        verts = verts * np.asarray(mesh.scale, dtype=float)
        centre = 0.5 * (verts.min(axis=0) + verts.max(axis=0))
        _, sv, vt = np.linalg.svd(verts - verts.mean(axis=0), full_matrices=True)
        extent = float(np.max(np.ptp(verts, axis=0)))
        if len(verts) >= 4 and sv.size == 3 and sv[2] > 1e-9 * max(extent, 1e-12) * len(verts):
            continue
        rot = vt.T if np.linalg.det(vt) > 0 else vt.T * np.array([1.0, 1.0, -1.0])
        local = (verts - centre) @ rot
        half = np.maximum(0.5 * np.ptp(local, axis=0), _FLAT_HALF_THICKNESS)
        flat[mesh.name] = (centre, rot, half)
        names.append(mesh.name or mesh.file)
    if not flat:
        return []
    for geom in spec.geoms:
        if geom.type != mujoco.mjtGeom.mjGEOM_MESH or geom.meshname not in flat:
            continue
        centre, rot, half = flat[geom.meshname]
        r_geom = Rotation.from_quat(np.roll(np.asarray(geom.quat, dtype=float), -1))
        geom.type = mujoco.mjtGeom.mjGEOM_BOX
        geom.size = half
        geom.pos = np.asarray(geom.pos, dtype=float) + r_geom.apply(centre)
        geom.quat = np.roll((r_geom * Rotation.from_matrix(rot)).as_quat(), 1)
        geom.meshname = ""
    for mesh in list(spec.meshes):
        if mesh.name in flat:
            spec.delete(mesh)
    return names
