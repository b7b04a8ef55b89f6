"""The twin as URDF: a root link ``world`` and one link per object, each on its own joint.

URDF places a link's frame at its joint, so a revolute object's link frame
sits on the hinge (its geoms and inertia shifted by the hinge's offset in the
body frame) while every other link's frame is the object's body frame. Static
objects hang on ``fixed`` joints, free ones on ``floating`` joints.

What URDF cannot say, and how it is written instead: a plane of the world is
left out (the simulator's ground stands in for it), a plane of an object
becomes a large thin box under it; a capsule becomes the cylinder of its straight part plus
its caps' length, an ellipsoid the box around it (noted in a comment); meshes
are written as OBJ files next to the URDF; per-geom contact bits, friction
and colours, the stiff limit and the gravity compensation of the learned joints
are MuJoCo's and stay in the MJCF twin.
A ``<mujoco>`` element keeps MuJoCo's importer from fusing the static links
into the world (their names stay objects) and sets the scene's time step.
Each link carries ``dofscout_identified`` and ``dofscout_p_<type>``
attributes; an unidentified object also gets a comment before its link.
"""

from __future__ import annotations

import dataclasses
import xml.etree.ElementTree as ET

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.spatial.transform import Rotation

from dofscout.export.mjcf import probability_note
from dofscout.export.twin import TwinBody, TwinGeom, TwinScene

__all__ = ["to_urdf"]

#: Half-extent of the box that stands in for an infinite plane [m].
PLANE_HALF = 50.0


def _f(x: float) -> str:
    return repr(float(x))


def _v(a: ArrayLike) -> str:
    return " ".join(_f(x) for x in np.asarray(a, dtype=float).ravel())


def _rpy(quat_wxyz: NDArray[np.float64]) -> str:
    return _v(Rotation.from_quat(np.roll(quat_wxyz, -1)).as_euler("xyz"))


def _obj_text(vertices: NDArray[np.float64], faces: NDArray[np.int32]) -> str:
    lines = [f"v {_v(v)}" for v in vertices]
    lines += [f"f {' '.join(str(int(i) + 1) for i in f)}" for f in faces]
    return "\n".join(lines) + "\n"


def _geometry(
    link: ET.Element,
    g: TwinGeom,
    offset: NDArray[np.float64],
    meshes: dict[str, str],
    mesh_dir: str,
) -> None:
    pos, quat = g.pos + offset, g.quat
    geometry = ET.Element("geometry")
    s = g.size
    if g.type == "box":
        ET.SubElement(geometry, "box", size=_v(2.0 * s))
    elif g.type == "sphere":
        ET.SubElement(geometry, "sphere", radius=_f(s[0]))
    elif g.type == "cylinder":
        ET.SubElement(geometry, "cylinder", radius=_f(s[0]), length=_f(2.0 * s[1]))
    elif g.type == "capsule":
        link.append(ET.Comment(f" {g.name}: a capsule, written as a cylinder of its length "))
        ET.SubElement(geometry, "cylinder", radius=_f(s[0]), length=_f(2.0 * (s[1] + s[0])))
    elif g.type == "ellipsoid":
        link.append(ET.Comment(f" {g.name}: an ellipsoid, written as its bounding box "))
        ET.SubElement(geometry, "box", size=_v(2.0 * s))
    elif g.type == "plane":
        link.append(ET.Comment(f" {g.name}: a plane, written as a thin box under it "))
        rot = Rotation.from_quat(np.roll(quat, -1)).as_matrix()
        pos = pos - rot @ np.array([0.0, 0.0, 0.05])
        ET.SubElement(geometry, "box", size=_v((2 * PLANE_HALF, 2 * PLANE_HALF, 0.1)))
    else:  # mesh
        assert g.mesh_vertices is not None and g.mesh_faces is not None
        filename = f"{mesh_dir}/{g.name}.obj"
        meshes[filename] = _obj_text(g.mesh_vertices, g.mesh_faces)
        ET.SubElement(geometry, "mesh", filename=filename)
    for tag, name in (("visual", f"{g.name}_visual"), ("collision", g.name)):
        el = ET.SubElement(link, tag, name=name)
        ET.SubElement(el, "origin", xyz=_v(pos), rpy=_rpy(quat))
        el.append(geometry)


def _link(
    robot: ET.Element, b: TwinBody, meshes: dict[str, str], mesh_dir: str
) -> NDArray[np.float64]:
    """Add the object's link; returns the body origin in the link frame."""
    lo = b.learned
    attrs = {"name": b.name, "dofscout_identified": str(lo.identified).lower()}
    attrs.update({f"dofscout_p_{k}": f"{v:.6g}" for k, v in lo.probabilities.items()})
    if not lo.identified:
        robot.append(ET.Comment(probability_note(b)))
    link = ET.SubElement(robot, "link", attrs)
    offset = -b.anchor_body if b.joint == "revolute" else np.zeros(3)
    if b.mass > 0:
        inertial = ET.SubElement(link, "inertial")
        ET.SubElement(inertial, "origin", xyz=_v(b.ipos + offset), rpy=_rpy(b.iquat))
        ET.SubElement(inertial, "mass", value=_f(b.mass))
        ixx, iyy, izz = b.inertia
        ET.SubElement(
            inertial, "inertia", ixx=_f(ixx), ixy="0", ixz="0", iyy=_f(iyy), iyz="0", izz=_f(izz)
        )
    for g in b.geoms:
        _geometry(link, g, offset, meshes, mesh_dir)
    return offset


def _joint(robot: ET.Element, b: TwinBody) -> None:
    kind = {"static": "fixed", "free": "floating"}.get(b.joint, b.joint)
    joint = ET.SubElement(robot, "joint", name=b.name, type=kind)
    ET.SubElement(joint, "parent", link="world")
    ET.SubElement(joint, "child", link=b.name)
    rot = Rotation.from_quat(np.roll(b.quat_world, -1))
    origin = b.p_world + rot.apply(b.anchor_body) if b.joint == "revolute" else b.p_world
    ET.SubElement(joint, "origin", xyz=_v(origin), rpy=_v(rot.as_euler("xyz")))
    if b.joint in ("revolute", "prismatic"):
        ET.SubElement(joint, "axis", xyz=_v(b.axis_body))
        ET.SubElement(
            joint, "limit", lower=_f(b.lower), upper=_f(b.upper), effort="1e6", velocity="1e3"
        )
        ET.SubElement(joint, "dynamics", damping=_f(b.damping), friction=_f(b.frictionloss))


def to_urdf(twin: TwinScene, *, mesh_dir: str = "meshes") -> tuple[str, dict[str, str]]:
    """The twin as a URDF document.

    Args:
        twin: the twin.
        mesh_dir: folder, relative to the URDF, of the mesh files.

    Returns:
        ``(urdf_text, meshes)``: the document, and mesh file (relative path)
        → OBJ text for every mesh geom (empty without meshes).
    """
    meshes: dict[str, str] = {}
    robot = ET.Element("robot", name=twin.name)
    robot.append(
        ET.Comment(
            " dofscout twin: the explored scene's shapes with the learned joints; "
            "limits in each joint's own zero (the link's pose here) "
        )
    )
    mj = ET.SubElement(robot, "mujoco")
    ET.SubElement(mj, "compiler", fusestatic="false", discardvisual="true", strippath="false")
    ET.SubElement(mj, "option", timestep=_f(twin.timestep), gravity=_v(twin.gravity))
    world = ET.SubElement(robot, "link", name="world")
    for g in twin.world_geoms:
        if g.type == "plane":
            # The ground is the reader's: a scene that places this URDF has its own floor,
            # and a box standing in for it would be the lowest geom, on which dofscout's
            # loader rests a lone URDF (lifting the whole twin by the box's thickness).
            world.append(ET.Comment(f" {g.name}: a plane, left to the simulator's own ground "))
            continue
        # prefixed: a scene that places this URDF adds a floor of its own, named "floor"
        g_world = dataclasses.replace(g, name=f"twin_{g.name}")
        _geometry(world, g_world, np.zeros(3), meshes, mesh_dir)
    for b in twin.bodies:
        _link(robot, b, meshes, mesh_dir)
        _joint(robot, b)
    ET.indent(robot)
    return ET.tostring(robot, encoding="unicode") + "\n", meshes
