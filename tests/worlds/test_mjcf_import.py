"""Any MJCF scene: includes, nested bodies, degrees, every ground-truth kind, exclusion."""

import math

import numpy as np
import pytest

from dofscout.cli import main
from dofscout.errors import SceneError
from dofscout.worlds import load_world
from dofscout.worlds._mj import mujoco

MAIN = """
<mujoco model="handmade">
  <include file="parts.xml"/>
  <worldbody>
    <geom name="ground" type="plane" size="5 5 0.1"/>
    <body name="shelf" pos="0 2 0.5">
      <geom type="box" size="0.5 0.2 0.5"/>
      <body name="shelf_top" pos="0 0 0.6">
        <geom type="box" size="0.4 0.2 0.05"/>
      </body>
    </body>
    <body name="door" pos="1 0 1" euler="0 0 90">
      <joint name="hinge" type="hinge" axis="0 0 1" pos="0.4 0 0" range="-30 90"
             damping="0.5" frictionloss="2"/>
      <geom type="box" size="0.4 0.02 1" mass="10"/>
      <body name="handle" pos="-0.3 0.05 0">
        <geom type="capsule" size="0.01 0.05"/>
      </body>
    </body>
    <body name="drawer" pos="-1 0 0.3">
      <joint name="slide" type="slide" axis="1 0 0" range="-0.1 0.3"/>
      <geom type="box" size="0.2 0.2 0.1" mass="3"/>
    </body>
    <body name="crate" pos="0 -1 0.2">
      <freejoint/>
      <geom type="box" size="0.2 0.2 0.2" mass="2"/>
    </body>
    <body name="arm" pos="2 2 1">
      <joint type="hinge" axis="0 0 1"/>
      <joint type="hinge" axis="0 1 0"/>
      <geom type="capsule" size="0.05 0.3"/>
    </body>
    <body name="robot_base" pos="-2 -2 0.1">
      <geom type="cylinder" size="0.3 0.1"/>
      <body name="robot_link" pos="0 0 0.3">
        <joint type="hinge" axis="0 0 1"/>
        <geom type="capsule" size="0.05 0.2"/>
      </body>
    </body>
  </worldbody>
</mujoco>
"""

PARTS = """
<mujoco>
  <worldbody>
    <body name="lamp" pos="2 -2 0.5">
      <geom type="sphere" size="0.2"/>
    </body>
  </worldbody>
</mujoco>
"""


@pytest.fixture
def scene(tmp_path):
    (tmp_path / "parts.xml").write_text(PARTS)
    path = tmp_path / "scene.xml"
    path.write_text(MAIN)
    return path


def test_kinds_and_limits_in_radians(scene):
    world = load_world(scene)
    truth = world.truth
    kinds = {name: gt.kind for name, gt in truth.items()}
    # A body without a joint of its own belongs to its parent's object: the
    # shelf's top to the shelf, the door's handle to the door.
    assert kinds == {
        "shelf": "static",
        "door": "revolute",
        "drawer": "prismatic",
        "crate": "free",
        "arm": "compound",
        "robot_base": "static",
        "robot_link": "revolute",
        "lamp": "static",
    }
    door = truth["door"]
    handle_body = mujoco.mj_name2id(world.model, mujoco.mjtObj.mjOBJ_BODY, "handle")
    assert world.object("door").bodies[1:] == (handle_body,)
    assert int(world.model.body_geomadr[handle_body]) in world.object("door").geoms
    assert (door.lower, door.upper) == pytest.approx((math.radians(-30), math.radians(90)))
    # The body is turned 90 degrees about z: its local hinge offset (0.4, 0, 0) lands at +y.
    np.testing.assert_allclose(door.anchor_world, [1.0, 0.4, 1.0], atol=1e-9)
    np.testing.assert_allclose(door.axis_world, [0, 0, 1], atol=1e-9)
    assert door.damping == pytest.approx(0.5)
    assert door.frictionloss == pytest.approx(2.0)
    # Slab about its edge plus the handle's share.
    assert door.inertia > 10 * (0.4**2 + 0.02**2) / 3 + 10 * 0.4**2
    drawer = truth["drawer"]
    assert (drawer.lower, drawer.upper) == pytest.approx((-0.1, 0.3))
    np.testing.assert_allclose(drawer.axis_world, [1, 0, 0])
    assert drawer.inertia == pytest.approx(3.0)
    assert truth["crate"].joint is not None
    assert math.isnan(truth["crate"].lower)
    assert math.isinf(truth["robot_link"].upper)  # unlimited hinge
    assert world.joint_q("drawer") == 0.0
    assert world.joint_q("crate") is None


def test_exclude_drops_a_subtree_by_prefix(scene):
    world = load_world(scene, exclude=["robot"])
    assert "robot_base" not in world.names
    assert "robot_link" not in world.names
    assert "door" in world.names


def test_radian_mjcf_is_read_as_radians(tmp_path):
    path = tmp_path / "rad.xml"
    path.write_text(
        '<mujoco><compiler angle="radian"/><worldbody><body name="flap">'
        '<joint type="hinge" range="-0.5 1.2"/><geom type="box" size=".1 .1 .1"/>'
        "</body></worldbody></mujoco>"
    )
    gt = load_world(path).truth["flap"]
    assert (gt.lower, gt.upper) == pytest.approx((-0.5, 1.2))


def test_bad_mjcf_is_a_scene_error(tmp_path, capsys):
    path = tmp_path / "broken.xml"
    path.write_text("<mujoco><worldbody><body><geom type='nothing'/></body></worldbody></mujoco>")
    with pytest.raises(SceneError, match="broken.xml"):
        load_world(path)
    assert main(["scene", "check", str(path)]) == 2
    err = capsys.readouterr().err
    assert err.startswith("dofscout: error: ") and len(err.strip().splitlines()) == 1


def test_scene_check_lists_mjcf_objects(scene, capsys):
    assert main(["scene", "check", str(scene)]) == 0
    out = capsys.readouterr().out
    assert "door" in out and "compound" in out and "prismatic" in out
    # The hinge's -30..90 degrees, shown in radians.
    assert "-0.5236" in out and "1.571" in out
