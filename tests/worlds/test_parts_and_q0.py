"""Multi-geom objects (parts, handles) and initial joint positions (q0) of TOML scenes."""

import json
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.spatial.transform import Rotation

from dofscout.cli import main
from dofscout.errors import SceneError
from dofscout.worlds import load_world
from dofscout.worlds._mj import mujoco
from dofscout.worlds.build import mjspec_from_scene
from dofscout.worlds.spec import parse_scene_spec

SCENE = """
[scene]
name = "parts"
[[objects]]
name = "drawer"
shape = "box"
size = [0.2, 0.25, 0.1]
pos = [0.0, 0.0, 0.5]
euler = [0.0, 0.0, 1.5707963267948966]
kind = "prismatic"
axis = [1.0, 0.0, 0.0]
lower = -0.1
upper = 0.3
q0 = 0.3
mass = 4.0
[[objects.parts]]
name = "bar"
shape = "box"
size = [0.01, 0.05, 0.01]
pos = [0.0, -0.27, 0.0]
handle = true
[[objects.parts]]
shape = "sphere"
size = [0.02]
pos = [0.5, 0.5, 1.0]
frame = "world"
rgba = [1.0, 0.0, 0.0, 1.0]
[[objects]]
name = "shelf"
shape = "box"
size = [0.3, 0.3, 0.02]
pos = [1.0, 0.0, 0.3]
kind = "static"
"""


@pytest.fixture
def world(tmp_path):
    path = tmp_path / "parts.toml"
    path.write_text(SCENE)
    return load_world(path)


def _geom(world, name):
    return mujoco.mj_name2id(world.model, mujoco.mjtObj.mjOBJ_GEOM, name)


def test_parts_are_geoms_of_the_body_named_after_it(world):
    drawer = world.object("drawer")
    names = [mujoco.mj_id2name(world.model, mujoco.mjtObj.mjOBJ_GEOM, g) for g in drawer.geoms]
    assert names == ["drawer", "drawer_bar_handle", "drawer_part1"]
    assert drawer.handle_geoms == (_geom(world, "drawer_bar_handle"),)
    assert world.object("shelf").handle_geoms == ()
    # The mass is spread by volume and sums to the object's.
    m = world.model
    assert m.body_mass[drawer.body] == pytest.approx(4.0)
    volumes = np.array([8 * 0.2 * 0.25 * 0.1, 8 * 0.01 * 0.05 * 0.01, 4 / 3 * np.pi * 0.02**3])
    p_body = np.array([m.geom_pos[g] for g in drawer.geoms])
    np.testing.assert_allclose(
        m.body_ipos[drawer.body], volumes @ p_body / volumes.sum(), atol=1e-9
    )


def test_part_positions_in_the_object_and_the_world_frame(world):
    world.data.qpos[:] = 0.0  # the pose is given at q = 0
    mujoco.mj_forward(world.model, world.data)
    # Object frame turned 90 deg about z: the bar's -y offset points along +x.
    np.testing.assert_allclose(
        world.data.geom_xpos[_geom(world, "drawer_bar_handle")], [0.27, 0.0, 0.5], atol=1e-9
    )
    np.testing.assert_allclose(
        world.data.geom_xpos[_geom(world, "drawer_part1")], [0.5, 0.5, 1.0], atol=1e-9
    )
    np.testing.assert_allclose(
        world.model.geom_rgba[_geom(world, "drawer_part1")], [1, 0, 0, 1], atol=1e-7
    )
    world.reset()


def test_q0_is_the_initial_state_and_the_limits_stay(world, capsys):
    gt = world.truth["drawer"]
    assert (gt.lower, gt.upper, gt.q0) == pytest.approx((-0.1, 0.3, 0.3))
    assert world.joint_q("drawer") == pytest.approx(0.3)
    np.testing.assert_allclose(world.object("drawer").p_world, [0.3, 0.0, 0.5], atol=1e-9)
    adr = world.model.jnt_qposadr[gt.joint]
    world.data.qpos[adr] = 0.0
    world.reset()
    assert world.joint_q("drawer") == pytest.approx(0.3)
    assert main(["scene", "check", str(world.source), "--json"]) == 0
    rows = {r["name"]: r for r in json.loads(capsys.readouterr().out)["objects"]}
    assert rows["drawer"]["q0"] == pytest.approx(0.3)
    assert rows["drawer"]["lower"] == pytest.approx(-0.1)
    assert rows["shelf"]["q0"] is None


def test_mjcf_q0_comes_from_the_first_keyframe(tmp_path, capsys):
    path = tmp_path / "key.xml"
    path.write_text(
        """<mujoco><compiler angle="radian"/><worldbody>
        <body name="door"><joint name="hinge" type="hinge" range="-1 1"/>
        <geom type="box" size="0.3 0.02 0.5" pos="0.3 0 0" mass="5"/></body>
        </worldbody><keyframe><key qpos="0.7"/></keyframe></mujoco>"""
    )
    world = load_world(path)
    assert world.truth["door"].q0 == pytest.approx(0.7)
    assert world.joint_q("door") == pytest.approx(0.7)
    assert main(["scene", "check", str(path), "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["objects"][0]["q0"] == pytest.approx(0.7)


def _raw(**changes):
    obj = {
        "name": "door", "shape": "box", "size": [0.4, 0.02, 1.0], "pos": [0.0, 0.0, 1.0],
        "kind": "revolute", "axis": [0.0, 0.0, 1.0], "anchor": [-0.4, 0.0, 1.0],
        "lower": 0.0, "upper": 1.5, "mass": 8.0,
    }  # fmt: skip
    obj.update(changes)
    return {"objects": [obj]}


@pytest.mark.parametrize(
    ("changes", "match"),
    [
        ({"q0": 1.6}, r"object 'door': field 'q0': must lie in \[lower, upper\] = \[0.0, 1.5\]"),
        ({"q0": -0.1}, "field 'q0': must lie in"),
        ({"kind": "free", "q0": 0.2}, "field 'q0': only a revolute or prismatic object"),
        ({"parts": [{"shape": "box", "size": [0.1]}]}, "object 'door': part #1: field 'size'"),
        ({"parts": [{"shape": "cone", "size": [0.1]}]}, "part #1: field 'shape'"),
        ({"parts": [{"shape": "sphere", "size": [0.1], "frame": "body"}]}, "field 'frame'"),
        (
            {"parts": [{"name": "a", "shape": "sphere", "size": [0.1]}] * 2},
            "part 'door_a': field 'name': part names must be unique",
        ),
    ],
)
def test_bad_parts_and_q0_fail_on_one_line(changes, match):
    with pytest.raises(SceneError, match=match) as info:
        parse_scene_spec(_raw(**changes), "s.toml")
    assert "\n" not in str(info.value)
    assert str(info.value).startswith("s.toml: ")


def test_a_part_name_that_clashes_with_another_object_fails():
    raw = _raw(parts=[{"name": "knob", "shape": "sphere", "size": [0.05]}])
    raw["objects"].append({**raw["objects"][0], "name": "door_knob", "parts": []})
    with pytest.raises(SceneError, match="object 'door_knob': geom name 'door_knob' is taken"):
        parse_scene_spec(raw, "s.toml")


_angles = st.tuples(*[st.floats(-math.pi, math.pi)] * 3)
_points = st.tuples(*[st.floats(-2.0, 2.0)] * 3)


@settings(max_examples=25, deadline=None, derandomize=True, database=None)
@given(obj_pos=_points, obj_euler=_angles, part_pos=_points, part_euler=_angles)
def test_a_part_in_the_world_frame_lands_where_it_is_given(
    obj_pos, obj_euler, part_pos, part_euler
):
    """World-frame parts are placed as given, whatever the object's own pose."""
    part = {"name": "p", "shape": "box", "size": [0.1, 0.2, 0.3], "pos": list(part_pos),
            "euler": list(part_euler), "frame": "world"}  # fmt: skip
    raw = {"objects": [{"name": "o", "shape": "sphere", "size": [0.1], "pos": list(obj_pos),
                        "euler": list(obj_euler), "kind": "static", "parts": [part]}]}  # fmt: skip
    model = mjspec_from_scene(parse_scene_spec(raw)).compile()
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    g = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, "o_p")
    np.testing.assert_allclose(data.geom_xpos[g], part_pos, atol=1e-9)
    want = Rotation.from_euler("xyz", part_euler).as_matrix()
    np.testing.assert_allclose(data.geom_xmat[g].reshape(3, 3), want, atol=1e-9)
