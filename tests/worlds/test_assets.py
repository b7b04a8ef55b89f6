"""Scenes composed from URDF and MJCF assets: placement, prefixes, truth, warnings, bad assets."""

import json
import math
import shutil
import warnings
from pathlib import Path

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from dofscout.cli import main
from dofscout.errors import DofscoutWarning, SceneError
from dofscout.worlds import load_world
from dofscout.worlds._mj import mujoco

ASSETS = Path(__file__).parent / "assets"
CABINET = ASSETS / "cabinet.urdf"


def _load_quietly(path):
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        world = load_world(path)
    return world, [w for w in caught if issubclass(w.category, DofscoutWarning)]


@pytest.fixture(scope="module")
def composed():
    return _load_quietly(ASSETS / "kitchen.toml")


def test_includes_compose_with_prefixes(composed):
    world, _ = composed
    assert world.names == (
        "table",
        "left_carcass", "left_door", "left_drawer",
        "right_carcass", "right_door", "right_drawer",
        "toy_box", "toy_lid",
    )  # fmt: skip
    kinds = {n: gt.kind for n, gt in world.truth.items()}
    assert kinds["left_carcass"] == kinds["toy_box"] == kinds["table"] == "static"
    assert kinds["left_door"] == kinds["toy_lid"] == "revolute"
    assert kinds["right_drawer"] == "prismatic"
    assert world.truth["right_door"].joint_name == "right_door_hinge"
    # The collision names of the URDF are the geom names; a "*handle*" one is a handle.
    handle = world.object("left_door").handle_geoms
    assert [mujoco.mj_id2name(world.model, mujoco.mjtObj.mjOBJ_GEOM, g) for g in handle] == [
        "left_door_handle"
    ]
    assert world.model.nmesh == 2  # the knob, once per cabinet


def test_one_warning_names_the_joints_without_dynamics(composed):
    _, caught = composed
    assert len(caught) == 1
    text = str(caught[0].message)
    assert "left_drawer_slide" in text and "right_drawer_slide" in text
    assert "door_hinge" not in text
    assert "friction loss 6.0 and damping 0.5" in text


def test_truth_of_included_parts(composed):
    world, _ = composed
    door, drawer, lid = (world.truth[n] for n in ("left_door", "left_drawer", "toy_lid"))
    # URDF limits are radians and metres, the MJCF part's range="0 90" degrees.
    assert (door.lower, door.upper) == pytest.approx((0.0, 1.6))
    assert (drawer.lower, drawer.upper) == pytest.approx((0.0, 0.35))
    assert (lid.lower, lid.upper) == pytest.approx((0.0, math.pi / 2))
    # <dynamics> where given, the scene's defaults where not; the MJCF's own values.
    assert (door.damping, door.frictionloss) == pytest.approx((0.2, 1.5))
    assert (drawer.damping, drawer.frictionloss) == pytest.approx((0.5, 6.0))
    assert (lid.damping, lid.frictionloss) == pytest.approx((0.05, 0.3))
    # Inertia about the hinge from the URDF's <inertial>: izz + m d^2.
    assert door.inertia == pytest.approx(0.128 + 5.0 * (0.277**2 + 0.01**2), rel=1e-6)
    assert drawer.inertia == pytest.approx(3.0, rel=1e-9)
    assert door.q0 == drawer.q0 == 0.0
    # Included joints bounce like the scene's own.
    j = door.joint
    np.testing.assert_allclose(world.model.jnt_solref[j], [-9.0e4, -6.0])


def test_an_included_mjcf_starts_at_its_first_keyframe(composed):
    world, _ = composed
    assert world.truth["toy_lid"].q0 == pytest.approx(0.3)
    assert world.truth["left_door"].q0 == 0.0
    world.data.qpos[:] = 0.0
    world.reset()
    assert world.joint_q("toy_lid") == pytest.approx(0.3)
    assert world.joint_q("right_drawer") == 0.0


def test_include_pose_places_axes_and_anchors(composed):
    world, _ = composed
    rot = Rotation.from_euler("xyz", [0.0, 0.0, math.pi / 2])
    offset = np.array([2.0, 0.5, 0.0])
    left, right = world.truth["left_door"], world.truth["right_door"]
    np.testing.assert_allclose(left.anchor_world, [-0.277, -0.25, 0.6], atol=1e-9)
    np.testing.assert_allclose(
        right.anchor_world, rot.apply([-0.277, -0.25, 0.6]) + offset, atol=1e-9
    )
    np.testing.assert_allclose(right.axis_world, [0.0, 0.0, -1.0], atol=1e-9)
    np.testing.assert_allclose(world.truth["right_drawer"].axis_world, [1.0, 0.0, 0.0], atol=1e-9)
    lid = world.truth["toy_lid"]
    np.testing.assert_allclose(lid.anchor_world, [1.0, -0.85, 0.5 + 0.303], atol=1e-9)
    np.testing.assert_allclose(lid.axis_world, [-1.0, 0.0, 0.0], atol=1e-9)


def test_included_parts_use_the_scene_collision_groups(composed):
    world, _ = composed
    m = world.model
    for name, bits in (("left_carcass", 1), ("left_door", 2), ("toy_lid", 2), ("toy_box", 1)):
        geoms = world.object(name).geoms
        assert set(m.geom_contype[list(geoms)]) == {bits}, name


def test_a_door_pushed_open_moves_and_stops(composed):
    world, _ = composed
    m, d = world.model, world.data
    gt = world.truth["left_door"]
    d.qvel[m.jnt_dofadr[gt.joint]] = 2.0
    mujoco.mj_step(m, d, 900)
    q = world.joint_q("left_door")
    assert 0.3 < q <= gt.upper + 0.01
    world.reset()
    assert world.joint_q("left_door") == 0.0


def test_a_urdf_loads_directly_and_scene_check_reads_it(capsys):
    assert main(["scene", "check", str(CABINET), "--json"]) == 0
    out, err = capsys.readouterr()
    assert err.count("dofscout: warning:") == 1
    assert "drawer_slide" in err
    doc = json.loads(out)
    rows = {r["name"]: r for r in doc["objects"]}
    assert doc["scene"] == "cabinet"
    assert set(rows) == {"carcass", "door", "drawer"}
    assert rows["door"]["joint"] == "door_hinge"
    assert rows["door"]["upper"] == pytest.approx(1.6)
    assert rows["drawer"]["frictionloss"] == pytest.approx(1.0)  # SceneOptions' default
    assert rows["drawer"]["q0"] == 0.0


def _copy_cabinet(tmp_path, replace=None):
    shutil.copytree(ASSETS / "meshes", tmp_path / "meshes")
    text = CABINET.read_text()
    for old, new in (replace or {}).items():
        assert old in text
        text = text.replace(old, new)
    path = tmp_path / "cabinet.urdf"
    path.write_text(text)
    return path


def _scene(tmp_path, includes, objects=""):
    body = "\n".join(f'[[include]]\npath = "{p}"\nprefix = "{prefix}"\n' for p, prefix in includes)
    path = tmp_path / "scene.toml"
    path.write_text(body + objects)
    return path


def _one_line_error(path, match):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", DofscoutWarning)
        with pytest.raises(SceneError, match=match) as info:
            load_world(path)
    assert "\n" not in str(info.value)
    return str(info.value)


def test_a_missing_include_names_the_file(tmp_path):
    _one_line_error(
        _scene(tmp_path, [("nowhere.urdf", "a_")]), r"nowhere\.urdf: no such asset file"
    )


def test_a_missing_mesh_names_the_file_link_and_mesh(tmp_path):
    path = _copy_cabinet(tmp_path, {"meshes/knob.obj": "meshes/gone.obj"})
    msg = _one_line_error(path, r"link 'door': mesh 'meshes/gone\.obj' not found")
    assert msg.startswith(str(path))


def test_a_joint_without_limits_is_an_error(tmp_path):
    path = _copy_cabinet(tmp_path, {'<limit lower="0" upper="0.35" effort="10" velocity="1"/>': ""})
    _one_line_error(path, r"cabinet\.urdf: joint 'drawer_slide': a prismatic joint needs <limit")
    path = _copy_cabinet(tmp_path / "c", {'type="revolute"': 'type="floating"'})
    _one_line_error(path, "joint 'door_hinge': type 'floating' has no limits to explore")


def test_a_continuous_joint_is_a_revolute_without_limits(tmp_path):
    path = _copy_cabinet(tmp_path, {'type="revolute"': 'type="continuous"'})
    with pytest.warns(DofscoutWarning, match="drawer_slide"):
        gt = load_world(path).truth["door"]
    assert gt.kind == "revolute"
    assert gt.lower == -math.inf
    assert gt.upper == math.inf


def test_an_mjcf_hinge_without_range_is_an_error(tmp_path):
    path = tmp_path / "lid.xml"
    path.write_text((ASSETS / "lidbox.xml").read_text().replace(' range="0 90"', ""))
    _one_line_error(_scene(tmp_path, [(path.name, "t_")]), r"lid\.xml: joint 'hinge': a hinge")


def test_an_mjcf_hinge_limited_false_turns_without_end(tmp_path):
    path = tmp_path / "lid.xml"
    text = (ASSETS / "lidbox.xml").read_text()
    path.write_text(text.replace(' range="0 90"', ' limited="false"'))
    gt = load_world(_scene(tmp_path, [(path.name, "t_")])).truth["t_lid"]
    assert gt.kind == "revolute"
    assert (gt.lower, gt.upper) == (-math.inf, math.inf)


def test_a_name_clash_between_includes_is_an_error(tmp_path):
    shutil.copy(CABINET, tmp_path / "cabinet.urdf")
    shutil.copytree(ASSETS / "meshes", tmp_path / "meshes")
    scene = _scene(tmp_path, [("cabinet.urdf", "k_"), ("cabinet.urdf", "k_")])
    _one_line_error(
        scene, r"cabinet\.urdf: body 'carcass' \(as 'k_carcass'\) clashes with a name of include"
    )
    objects = (
        '[[objects]]\nname = "k_door"\nshape = "sphere"\nsize = [0.1]\n'
        'pos = [3, 0, 1]\nkind = "static"\n'
    )
    scene = _scene(tmp_path, [("cabinet.urdf", "k_")], objects)
    _one_line_error(scene, r"body 'door' \(as 'k_door'\) clashes with a name of object 'k_door'")


def test_a_bad_include_table_fails_on_one_line(tmp_path):
    path = tmp_path / "scene.toml"
    path.write_text('[[include]]\npath = "model.obj"\n')
    _one_line_error(path, r"include #1: field 'path': unknown asset format '\.obj'")
    path.write_text('[scene]\nname = "empty"\n')
    _one_line_error(path, "a scene needs at least one object or include")


def test_a_flat_mesh_becomes_a_thin_box(tmp_path):
    (tmp_path / "pane.obj").write_text(
        "v 0 0 0\nv 0.3 0 0\nv 0.3 0 0.4\nv 0 0 0.4\nf 1 2 3\nf 1 3 4\n"
    )
    (tmp_path / "window.urdf").write_text(
        '<robot name="window"><link name="frame"><collision><geometry>'
        '<box size="0.5 0.5 0.1"/></geometry></collision></link>'
        '<link name="pane"><collision><origin xyz="0 0 0.1"/><geometry>'
        '<mesh filename="pane.obj"/></geometry></collision></link>'
        '<joint name="j" type="revolute"><parent link="frame"/><child link="pane"/>'
        '<axis xyz="1 0 0"/><limit lower="0" upper="1"/><dynamics friction="1"/></joint>'
        "</robot>"
    )
    with pytest.warns(DofscoutWarning, match="one plane.*2 mm thick: pane"):
        world = load_world(tmp_path / "window.urdf")
    (g,) = world.object("pane").geoms
    assert world.model.geom_type[g] == mujoco.mjtGeom.mjGEOM_BOX
    np.testing.assert_allclose(np.sort(world.model.geom_size[g]), [0.001, 0.15, 0.2])
    # The lone URDF rests on the floor: the frame's box is 0.1 m tall, centred on the origin.
    np.testing.assert_allclose(
        world.object("pane").aabb_world, [[0, -0.001, 0.15], [0.3, 0.001, 0.55]], atol=1e-9
    )
