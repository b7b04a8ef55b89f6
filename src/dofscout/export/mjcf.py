"""The twin as MJCF: one body per object under the world, angles in radians.

Every object's probabilities are kept in the file as a ``<custom><numeric>``
named ``dofscout_p_<object>`` (in the order of the ``dofscout_types`` text);
an object that was never identified gets an XML comment before its body and a
``<custom><text>`` named ``dofscout_unidentified_<object>`` saying so.
"""

from __future__ import annotations

import xml.etree.ElementTree as ET

import numpy as np
from numpy.typing import ArrayLike

from dofscout.export.twin import TwinBody, TwinGeom, TwinScene

__all__ = ["probability_note", "to_mjcf"]


def _f(x: float) -> str:
    return repr(float(x))


def _v(a: ArrayLike) -> str:
    return " ".join(_f(x) for x in np.asarray(a, dtype=float).ravel())


def probability_note(body: TwinBody) -> str:
    """One line on an object's type: identified or not, its probabilities."""
    lo = body.learned
    probs = ", ".join(f"p_{k}={v:.3f}" for k, v in lo.probabilities.items())
    state = "identified" if lo.identified else "NOT identified"
    rule = "the loop's score" if lo.identified_by == "loop" else "the belief's thresholds"
    return f" {lo.name}: {state} ({rule}) as {lo.best_type}, exported {body.joint}; {probs} "


def _geom(parent: ET.Element, g: TwinGeom, assets: ET.Element) -> None:
    attrs = {
        "name": g.name,
        "type": g.type,
        "pos": _v(g.pos),
        "quat": _v(g.quat),
        "rgba": _v(g.rgba),
        "friction": _v(g.friction),
        "contype": str(g.contype),
        "conaffinity": str(g.conaffinity),
        "condim": str(g.condim),
    }
    if g.type == "mesh":
        assert g.mesh_vertices is not None and g.mesh_faces is not None
        mesh = f"{g.name}_mesh"
        ET.SubElement(
            assets, "mesh", name=mesh, vertex=_v(g.mesh_vertices.ravel()),
            face=" ".join(str(int(i)) for i in g.mesh_faces.ravel()),
        )  # fmt: skip
        attrs["mesh"] = mesh
    else:
        attrs["size"] = _v(g.size)
    ET.SubElement(parent, "geom", attrs)


def _body(world: ET.Element, b: TwinBody, assets: ET.Element, twin: TwinScene) -> None:
    if not b.learned.identified:
        world.append(ET.Comment(probability_note(b)))
    body = ET.SubElement(world, "body", name=b.name, pos=_v(b.p_world), quat=_v(b.quat_world))
    if b.gravcomp:
        body.set("gravcomp", _f(b.gravcomp))
    if b.mass > 0:
        ET.SubElement(
            body, "inertial", pos=_v(b.ipos), quat=_v(b.iquat), mass=_f(b.mass),
            diaginertia=_v(b.inertia),
        )  # fmt: skip
    if b.joint in ("revolute", "prismatic"):
        ET.SubElement(
            body, "joint", name=b.name, type="hinge" if b.joint == "revolute" else "slide",
            pos=_v(b.anchor_body), axis=_v(b.axis_body), limited="true",
            range=_v((b.lower, b.upper)), frictionloss=_f(b.frictionloss), damping=_f(b.damping),
            armature="0", solreflimit=_v(twin.limit_solref), solimplimit=_v(twin.limit_solimp),
            margin=_f(twin.limit_margin),
        )  # fmt: skip
    elif b.joint == "free":
        ET.SubElement(body, "freejoint", name=b.name)
    for g in b.geoms:
        _geom(body, g, assets)


def to_mjcf(twin: TwinScene) -> str:
    """The twin as an MJCF document (a string MuJoCo compiles)."""
    root = ET.Element("mujoco", model=twin.name)
    root.append(
        ET.Comment(
            " dofscout twin: the explored scene's shapes with the learned joints; "
            "limits in each joint's own zero (the body's pose here) "
        )
    )
    ET.SubElement(root, "compiler", angle="radian", inertiafromgeom="false", autolimits="true")
    ET.SubElement(root, "option", timestep=_f(twin.timestep), gravity=_v(twin.gravity))
    custom = ET.SubElement(root, "custom")
    types = list(twin.bodies[0].learned.probabilities) if twin.bodies else []
    ET.SubElement(custom, "text", name="dofscout_types", data=" ".join(types) or "none")
    for b in twin.bodies:
        probs = [b.learned.probabilities[t] for t in types]
        ET.SubElement(custom, "numeric", name=f"dofscout_p_{b.name}", data=_v(probs))
        if not b.learned.identified:
            ET.SubElement(
                custom, "text", name=f"dofscout_unidentified_{b.name}",
                data=probability_note(b).strip(),
            )  # fmt: skip
    assets = ET.SubElement(root, "asset")
    world = ET.SubElement(root, "worldbody")
    ET.SubElement(
        world, "light", name="twin_sun", pos="1 -1 6", dir="-0.15 0.15 -1", directional="true",
        diffuse="0.7 0.7 0.7",
    )  # fmt: skip
    for g in twin.world_geoms:
        _geom(world, g, assets)
    for b in twin.bodies:
        _body(world, b, assets, twin)
    if len(assets) == 0:
        root.remove(assets)
    ET.indent(root)
    return ET.tostring(root, encoding="unicode") + "\n"
