"""URDF and MJCF assets: read one file into a ``mujoco.MjSpec`` ready to place into a scene.

A URDF compiles through MuJoCo's own URDF importer (angles in radians, mesh
paths relative to the URDF file). Its links stay bodies of their own (MuJoCo
would otherwise fuse the links fixed to the world into it, and they would
leave the object table), only collision geometry is kept, and the geom names
are the ``<collision name=…>`` attributes (so a collision named ``*handle*``
is a handle). An MJCF part keeps its own compiler settings: its angles are
converted from degrees when it says so (MuJoCo's default).

Before MuJoCo sees a file, :func:`load_asset` checks what it would report
badly or not at all, each as a one-line :class:`~dofscout.errors.SceneError`
naming the file and the element: a missing file or mesh, a revolute or
prismatic joint without limits, a joint kind dofscout cannot explore
(``floating``, ``planar``). A URDF ``continuous`` joint (a knob, a wheel),
or an MJCF hinge with ``limited="false"``, is a revolute joint without limits. URDF joints without
``<dynamics>`` are listed in :attr:`Asset.undamped` for the caller to give
them defaults (and to warn once).
"""

import math
import warnings
import xml.etree.ElementTree as ET
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from numpy.typing import NDArray
from scipy.spatial.transform import Rotation

from dofscout.errors import DofscoutWarning, SceneError
from dofscout.worlds._mj import mujoco

__all__ = ["ASSET_SUFFIXES", "Asset", "load_asset"]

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


def _number(text: str | None) -> float:
    """A URDF attribute as a number; NaN where it is none (the caller refuses NaN)."""
    try:
        return float(text if text is not None else "nan")
    except ValueError:
        return math.nan


def _check_urdf(path: Path) -> tuple[str, ...]:
    """Validate a URDF's joints and meshes; return the joints without ``<dynamics>``."""
    try:
        root = ET.parse(path).getroot()
    except ET.ParseError as exc:
        raise SceneError(f"{path}: not valid URDF XML ({exc})") from None
    if root.tag != "robot":
        raise SceneError(f"{path}: not a URDF: the root element is <{root.tag}>, not <robot>")
    undamped: list[str] = []
    for joint in root.iter("joint"):
        name = joint.get("name", "?")
        kind = joint.get("type", "?")
        if kind not in _URDF_ALLOWED:
            raise SceneError(
                f"{path}: joint '{name}': type '{kind}' has no limits to explore; "
                f"allowed: {', '.join(_URDF_ALLOWED)}"
            )
        if kind not in _URDF_MOVING:
            continue
        if kind == "continuous":
            if joint.find("dynamics") is None:
                undamped.append(name)
            continue
        limit = joint.find("limit")
        if limit is None or limit.get("lower") is None or limit.get("upper") is None:
            raise SceneError(
                f"{path}: joint '{name}': a {kind} joint needs <limit lower=… upper=…>"
            )
        lower, upper = _number(limit.get("lower")), _number(limit.get("upper"))
        if not (math.isfinite(lower) and math.isfinite(upper) and lower < upper):
            raise SceneError(
                f"{path}: joint '{name}': <limit> needs finite lower < upper, got {lower}, {upper}"
            )
        if joint.find("dynamics") is None:
            undamped.append(name)
    _check_urdf_meshes(path, root)
    return tuple(undamped)


def _check_urdf_meshes(path: Path, root: ET.Element) -> None:
    """Every mesh a URDF's links name is a file next to it (no ``package://``)."""
    for link in root.iter("link"):
        for mesh in link.iter("mesh"):
            filename = mesh.get("filename", "")
            if filename.startswith("package://"):
                raise SceneError(
                    f"{path}: link '{link.get('name', '?')}': mesh '{filename}': "
                    "package:// paths are not resolved; give a path relative to the URDF"
                )
            if not (path.parent / filename).is_file():
                raise SceneError(
                    f"{path}: link '{link.get('name', '?')}': mesh '{filename}' not found "
                    f"(looked in {path.parent})"
                )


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
    meshdir = path.parent / (spec.meshdir or "")
    for mesh in spec.meshes:
        if mesh.file and not (meshdir / mesh.file).is_file():
            raise SceneError(
                f"{path}: mesh '{mesh.name or mesh.file}': file '{mesh.file}' not found "
                f"(looked in {meshdir})"
            )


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
    undamped = _check_urdf(path) if suffix == ".urdf" else ()
    try:
        spec = mujoco.MjSpec.from_file(str(path))
    except ValueError as exc:
        kind = "URDF" if suffix == ".urdf" else "MJCF"
        raise SceneError(f"{path}: not a valid {kind} file: {str(exc).splitlines()[0]}") from None
    if suffix == ".urdf":
        spec.compiler.fusestatic = False
        spec.compiler.discardvisual = True
        meshdir = path.parent
    else:
        _check_mjcf(path, spec)
        meshdir = path.parent / (spec.meshdir or "")
    flat = flatten_planar_meshes(spec, meshdir)
    if flat:
        warnings.warn(
            f"{path}: meshes whose vertices lie in one plane (MuJoCo cannot make a convex hull "
            f"of them) are boxes {2 * _FLAT_HALF_THICKNESS * 1000:g} mm thick: {', '.join(flat)}",
            DofscoutWarning,
            stacklevel=2,
        )
    return Asset(path=path, spec=spec, undamped=undamped)


#: Half the thickness of the box that stands in for a flat mesh [m].
_FLAT_HALF_THICKNESS = 0.001


def _mesh_vertices(file: Path) -> NDArray[np.float64] | None:
    """The vertices of an ``.obj`` or ``.stl`` file, shape (n, 3); ``None`` for other formats."""
    suffix = file.suffix.lower()
    if suffix == ".obj":
        rows = [
            line.split()[1:4]
            for line in file.read_text(errors="replace").splitlines()
            if line.startswith("v ")
        ]
        return np.array(rows, dtype=float).reshape(-1, 3)
    if suffix == ".stl":
        data = file.read_bytes()
        count = int.from_bytes(data[80:84], "little") if len(data) >= 84 else -1
        if len(data) == 84 + 50 * count:  # binary: 50 bytes a triangle
            tri = np.frombuffer(data[84:], dtype=np.dtype([("n", "<f4", 3), ("v", "<f4", (3, 3)),
                                                              ("a", "<u2")]))  # fmt: skip
            return np.asarray(tri["v"], dtype=float).reshape(-1, 3)
        rows = [ln.split()[1:4] for ln in data.decode(errors="replace").splitlines()
                if ln.strip().startswith("vertex")]  # fmt: skip
        return np.array(rows, dtype=float).reshape(-1, 3)
    return None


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
        if file is None or not file.is_file():
            continue
        verts = _mesh_vertices(file)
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
