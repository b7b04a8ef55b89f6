"""Scenes written the way other packages ship them: ``fixtures/foreign/``.

PartNet-Mobility-style URDFs (``mobility.urdf`` beside ``textured_objs/``,
a laptop and a double-hung window with a mimic joint), ROS-package URDFs
(``package://`` meshes, binary STL in millimetres, an ASCII STL, fixed-joint
chains, tiny inertials: a faucet and a safe) and an MJCF kitchen (includes,
nested default classes through ``childclass``, meshdir and texturedir,
degrees, a joint equality, actuators on joints, free parts of 1-5 g, a robot
hanging from a mocap body). The meshes are written by ``make_meshes.py``.
"""

import json
import math
import warnings
from pathlib import Path

import numpy as np
import pytest

from dofscout.agents import FlyingBall, candidate_contacts
from dofscout.cli import main
from dofscout.errors import DofscoutWarning, SceneError
from dofscout.worlds import load_world
from dofscout.worlds._mj import mujoco

FOREIGN = Path(__file__).parent / "fixtures" / "foreign"
LAPTOP = FOREIGN / "laptop" / "mobility.urdf"
FAUCET = FOREIGN / "faucet" / "faucet.urdf"
WINDOW = FOREIGN / "window" / "mobility.urdf"
SAFE = FOREIGN / "safe_description" / "urdf" / "safe.urdf"
KITCHEN = FOREIGN / "mjkitchen" / "kitchen.xml"
CABINET = FOREIGN / "ros_cabinet.urdf"

#: fixture -> (exclude, {object: kind}) of what a person would see.
EXPECTED = {
    LAPTOP: ((), {"link_1": "static", "link_0": "revolute"}),
    FAUCET: ((), {"deck_plate": "static", "spout": "revolute", "lever": "revolute"}),
    WINDOW: ((), {"frame": "static", "sash_low": "prismatic", "sash_high": "prismatic"}),
    SAFE: ((), {"safe_base": "static", "door": "revolute", "dial": "compound"}),
    # The latch's joint has lower = upper: fixed, part of the carcass.
    CABINET: ((), {"base_link": "static", "door": "revolute", "lever": "revolute"}),
    KITCHEN: (
        ("robot_",),
        {
            "counter": "static", "drawer": "prismatic", "toaster_lever_body": "prismatic",
            "knob": "revolute", "wardrobe": "static", "wardrobe_door_l": "revolute",
            "wardrobe_door_r": "revolute", "kettle": "free", "spoon": "free",
            "bottle_cap": "free",
        },
    ),
}  # fmt: skip
IDS = ["laptop", "faucet", "window", "safe", "ros-cabinet", "mjkitchen"]


def _load(path, exclude=()):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", DofscoutWarning)
        return load_world(path, exclude=list(exclude))


@pytest.fixture(scope="module", params=list(EXPECTED), ids=IDS)
def loaded(request):
    exclude, kinds = EXPECTED[request.param]
    return request.param, _load(request.param, exclude), kinds


def test_objects_are_the_rigid_parts_a_person_sees(loaded):
    _, world, kinds = loaded
    assert {name: gt.kind for name, gt in world.truth.items()} == kinds


def test_q0_lies_within_the_limits_and_limits_are_radians(loaded):
    _, world, _ = loaded
    for name, gt in world.truth.items():
        if gt.kind not in ("revolute", "prismatic"):
            continue
        assert gt.lower <= gt.q0 <= gt.upper, name
        assert math.isfinite(gt.lower) and math.isfinite(gt.upper), name
        # Every part but the faucet's spout (it swivels) starts closed, at a limit.
        assert name == "spout" or min(abs(gt.q0 - gt.lower), abs(gt.q0 - gt.upper)) < 1e-6, name
        if gt.kind == "revolute":  # no degrees left unconverted
            assert gt.upper - gt.lower < 2 * math.pi, name
        assert np.all(np.isfinite(gt.axis_world)) and np.all(np.isfinite(gt.anchor_world))


def test_every_articulated_part_is_reachable(loaded):
    _, world, _ = loaded
    world.reset()
    ball = FlyingBall(world)
    for name, gt in world.truth.items():
        if gt.kind == "static":
            continue
        contacts = candidate_contacts(world, name, np.random.default_rng(0), 4, ball=ball)
        assert contacts, name
        assert all(c.geom in world.object(name).contact_geoms for c in contacts), name


def test_no_other_body_keeps_a_part_short_of_its_limits(loaded):
    """Each one-DOF part, driven by a force on its joint alone, reaches both limits.

    A part that another body blocks (the kitchen's knob once stood in front of
    its drawer and stopped it 1 cm out of 35) cannot be learned by any
    strategy, and its ground truth would score every run wrong.
    """
    _, world, _ = loaded
    m, d = world.model, world.data
    for name, gt in world.truth.items():
        if gt.kind not in ("revolute", "prismatic"):
            continue
        dof, adr = m.jnt_dofadr[gt.joint], m.jnt_qposadr[gt.joint]
        push = 5 * gt.frictionloss + 200 * max(gt.inertia, 1e-4)
        push += 1.0 if gt.kind == "prismatic" else 0.05  # gravity and springs
        for sign, limit in ((-1.0, gt.lower), (1.0, gt.upper)):
            world.reset()
            for _ in range(2000):  # 4 s at the fixtures' 2 ms
                d.qfrc_applied[:] = 0.0
                d.qfrc_applied[dof] = sign * push
                mujoco.mj_step(m, d)
            short = sign * (limit - d.qpos[adr])  # > 0: stopped before the limit
            assert short < 0.05 * (gt.upper - gt.lower), (name, limit, float(d.qpos[adr]))
    world.reset()


def test_limits_and_units_as_the_files_give_them():
    laptop = _load(LAPTOP).truth["link_0"]
    assert (laptop.lower, laptop.upper, laptop.q0) == pytest.approx((0.0, 1.9198621771937625, 0))
    # The Y-up part is turned Z-up: the lid's hinge is horizontal, along the base's rear edge.
    np.testing.assert_allclose(np.abs(laptop.axis_world), [0, 1, 0], atol=1e-9)
    kitchen = _load(KITCHEN, ("robot_",)).truth
    # MJCF's default degrees, through a default class and childclass.
    assert (kitchen["wardrobe_door_l"].lower, kitchen["wardrobe_door_l"].upper) == pytest.approx(
        (-math.radians(110), 0.0)
    )
    assert kitchen["knob"].lower == pytest.approx(-math.pi / 2)
    assert kitchen["wardrobe_door_l"].damping == pytest.approx(2.0)  # the door class's
    assert kitchen["drawer"].frictionloss == pytest.approx(0.5)  # the kitchen class's
    assert (kitchen["drawer"].lower, kitchen["drawer"].upper) == pytest.approx((0.0, 0.35))
    faucet = _load(FAUCET).truth
    # A 1.5 g lever with a 1e-9 kg m^2 inertial: MuJoCo keeps what the file says.
    assert faucet["lever"].inertia < 1e-4
    assert faucet["spout"].frictionloss == pytest.approx(0.3)


def test_package_paths_resolve_from_the_package_folder(monkeypatch, tmp_path):
    world = _load(SAFE)
    dial = world.object("dial")
    assert world.model.geom_type[dial.geoms[0]] == mujoco.mjtGeom.mjGEOM_MESH
    # The ASCII STL dial was read: 16-sided, 3 cm radius.
    assert dial.size[0] == pytest.approx(0.03, rel=0.05) or max(dial.size) == pytest.approx(
        0.03, rel=0.05
    )
    # Elsewhere, the package is found through ROS_PACKAGE_PATH.
    urdf = tmp_path / "elsewhere" / "safe.urdf"
    urdf.parent.mkdir()
    urdf.write_text(SAFE.read_text())
    with pytest.raises(SceneError, match="package 'safe_description' not found"):
        _load(urdf)
    monkeypatch.setenv("ROS_PACKAGE_PATH", str(FOREIGN))
    assert _load(urdf).truth["door"].kind == "revolute"


def test_what_a_description_package_leaves_out_is_mended():
    with pytest.warns(DofscoutWarning, match="latch_joint.*lower = upper.*'door' has no <coll"):
        world = load_world(CABINET)
    m = world.model
    latch = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, "latch")
    assert latch in world.object("base_link").bodies
    # The door's visuals collide; the one named *handle* is its handle.
    door = world.object("door")
    assert len(door.contact_geoms) == 2 and len(door.handle_geoms) == 1
    # The lever's all-zero <inertial> is replaced by its geom's (density 1000).
    lever = m.body_mass[world.object("lever").body]
    assert lever == pytest.approx(1000 * 0.08 * 0.02 * 0.02, rel=1e-6)


def test_handles_labelled_on_the_visuals_are_handles():
    # PartNet-Mobility labels parts on <visual name=...>; the collisions are unnamed.
    cabinet = _load(FOREIGN.parent / "partnet" / "cabinet.urdf")
    m = cabinet.model
    for name, label in (("link_0", "handle-3"), ("link_1", "handle-5")):
        handles = cabinet.object(name).handle_geoms
        assert [mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_GEOM, g) for g in handles] == [label]
    assert not cabinet.object("link_2").handle_geoms
    contact = candidate_contacts(cabinet, "link_1", np.random.default_rng(0), 4,
                                 ball=FlyingBall(cabinet))[0]  # fmt: skip
    assert contact.handle


def test_a_xacro_file_is_refused_on_one_line(tmp_path):
    path = tmp_path / "arm.urdf"
    path.write_text(
        '<robot name="a" xmlns:xacro="http://www.ros.org/wiki/xacro">'
        '<xacro:property name="w" value="0.1"/><link name="l"/></robot>'
    )
    with pytest.raises(SceneError, match="xacro file, not URDF: expand it first"):
        load_world(path)


def test_mimic_and_equality_couplings_are_kept():
    window = _load(WINDOW)
    m, d = window.model, window.data
    assert m.neq >= 2  # the mimic, beside the ball's grip
    low = window.truth["sash_low"]
    d.qpos[m.jnt_qposadr[low.joint]] = 0.3
    mujoco.mj_step(m, d, 200)
    # The upper sash follows the lower one the other way.
    assert window.joint_q("sash_high") == pytest.approx(-window.joint_q("sash_low"), abs=0.02)
    window.reset()
    kitchen = _load(KITCHEN, ("robot_",))
    names = [mujoco.mj_id2name(kitchen.model, mujoco.mjtObj.mjOBJ_EQUALITY, i)
             for i in range(kitchen.model.neq)]  # fmt: skip
    assert "wardrobe_mirror" in names and "robot_hold" in names


def test_the_window_sash_rests_closed_under_gravity():
    window = _load(WINDOW)
    mujoco.mj_step(window.model, window.data, 500)
    assert window.joint_q("sash_low") == pytest.approx(0.0, abs=2e-3)
    window.reset()


def test_the_robot_hangs_from_its_mocap_and_is_left_out():
    kitchen = _load(KITCHEN, ("robot_",))
    assert not any(n.startswith("robot_") for n in kitchen.names)
    m, d = kitchen.model, kitchen.data
    base = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, "robot_base")
    z0 = float(d.xpos[base][2])
    mujoco.mj_step(m, d, 500)
    assert float(d.xpos[base][2]) == pytest.approx(z0, abs=0.02)  # the weld holds it
    kitchen.reset()


@pytest.mark.parametrize(
    ("path", "exclude"),
    [(LAPTOP, ()), (FAUCET, ()), (WINDOW, ()), (SAFE, ()), (CABINET, ()), (KITCHEN, ("robot_",))],
    ids=IDS,
)
def test_scene_check_and_a_short_explore(path, exclude, tmp_path, capsys):
    ex = [a for p in exclude for a in ("--exclude", p)]
    assert main(["scene", "check", str(path), "--json", *ex]) == 0
    rows = json.loads(capsys.readouterr().out)["objects"]
    assert {r["name"] for r in rows} == set(EXPECTED[path][1])
    out = tmp_path / "run"
    argv = ["explore", str(path), *ex, "--strategy", "eig", "--steps", "2", "--planner",
            "straight", "--seed", "0", "--out", str(out), "--quiet"]  # fmt: skip
    assert main(argv) == 0
    summary = json.loads((out / "summary.json").read_text())
    assert summary


# Bad input: one line naming what is wrong, exit 2.


def _edited(src: Path, tmp_path: Path, old: str, new: str, name: str | None = None) -> Path:
    """A copy of a fixture's folder with one text replaced in one file."""
    import shutil  # noqa: PLC0415

    root = src.parent if src.parent.name != "urdf" else src.parent.parent
    copy = tmp_path / root.name
    shutil.copytree(root, copy)
    target = copy / (name or src.relative_to(root))
    text = target.read_text()
    assert old in text
    target.write_text(text.replace(old, new))
    return copy / src.relative_to(root)


BAD = {
    "urdf-truncated": (LAPTOP, "</robot>", "", None, "not valid URDF XML"),
    "urdf-missing-mesh": (LAPTOP, "original-3.obj", "gone.obj", None, "mesh 'textured_objs/gone"),
    "urdf-lower-above-upper": (
        LAPTOP, 'lower="0.0" upper="1.9198621771937625"', 'lower="1.9" upper="0.1"', None,
        "joint 'joint_0'.*lower < upper",
    ),
    "urdf-nan-pose": (LAPTOP, 'xyz="0 0.02 -0.11"', 'xyz="nan 0.02 -0.11"', None,
                      "body 'link_0'.*not finite"),
    "urdf-inf-rpy": (LAPTOP, 'xyz="0 0.02 -0.11" rpy="0 0 0"', 'xyz="0 0.02 -0.11" rpy="0 inf 0"',
                     None, "body 'link_0'.*not finite"),
    "urdf-unknown-package": (SAFE, "package://safe_description/meshes/dial",
                             "package://safe_parts/meshes/dial", None, "package 'safe_parts'"),
    "urdf-collada": (SAFE, "meshes/dial.stl", "meshes/door.dae", None, "no .dae meshes"),
    "urdf-missing-child": (LAPTOP, '<child link="link_0"/>', '<child link="link_9"/>', None,
                           "parent or child missing.*element 'joint', line"),
    "urdf-link-twice": (LAPTOP, '<link name="link_1">', '<link name="link_0">', None,
                        "link 'link_0' is defined more than once"),
    "mjcf-truncated": (KITCHEN, "</mujoco>", "", None, "not a valid MJCF file"),
    "mjcf-missing-mesh": (KITCHEN, "cabinet_shell.obj", "gone.obj", "assets/kitchen_assets.xml",
                          "mesh 'cabinet_shell': file 'gone.obj' not found"),
    "mjcf-missing-texture": (KITCHEN, "wood.png", "gone.png", "assets/kitchen_assets.xml",
                             "texture 'wood_tex'"),
    "mjcf-missing-include": (KITCHEN, "assets/kitchen_chain.xml", "assets/gone.xml", None,
                             "gone.xml"),
    "mjcf-lower-above-upper": (KITCHEN, 'range="-110 0"', 'range="10 -110"',
                               "assets/kitchen_chain.xml", "range.*'wardrobe_left'"),
    "mjcf-nan-pose": (KITCHEN, 'pos="0 -0.02 0.25"', 'pos="0 nan 0.25"',
                      "assets/kitchen_chain.xml", "body 'drawer'.*not finite"),
}  # fmt: skip


@pytest.mark.parametrize("case", list(BAD))
def test_bad_input_is_one_line_and_exit_2(case, tmp_path, capsys):
    src, old, new, name, message = BAD[case]
    path = _edited(src, tmp_path, old, new, name)
    if case == "urdf-collada":
        (path.parent.parent / "meshes" / "door.dae").write_text("<COLLADA/>")
    assert main(["scene", "check", str(path)]) == 2
    captured = capsys.readouterr()
    errors = [ln for ln in (captured.out + captured.err).splitlines() if "warning" not in ln]
    assert len(errors) == 1, errors
    assert "Traceback" not in captured.err
    import re  # noqa: PLC0415

    assert re.search(message, errors[0]), errors[0]


def test_a_mesh_file_is_split_into_its_disjoint_pieces_only(tmp_path):
    import importlib.util  # noqa: PLC0415

    spec = importlib.util.spec_from_file_location("make_meshes", FOREIGN / "make_meshes.py")
    assert spec is not None and spec.loader is not None
    meshes = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(meshes)
    v, f = meshes.box((0.1, 0.1, 0.1))
    soup = v[f].reshape(-1, 3)  # every triangle its own corners: one piece once welded
    two = [("a", (v, f)), ("b", meshes.box((0.1, 0.1, 0.1), (0.5, 0, 0)))]
    meshes.write_obj(tmp_path / "soup.obj", [("soup", (soup, np.arange(36).reshape(12, 3)))])
    meshes.write_obj(tmp_path / "two.obj", two)
    urdf = tmp_path / "part.urdf"
    urdf.write_text(
        '<robot name="p"><link name="base"/>'
        '<link name="l"><collision><geometry><mesh filename="soup.obj"/></geometry></collision>'
        '<collision><origin xyz="0 0 1"/><geometry><mesh filename="two.obj"/></geometry>'
        "</collision></link>"
        '<joint name="j" type="prismatic"><parent link="base"/><child link="l"/>'
        '<axis xyz="1 0 0"/><limit lower="0" upper="0.3"/><dynamics damping="1"/></joint></robot>'
    )
    world = _load(urdf)
    geoms = world.object("l").geoms
    assert len(geoms) == 3  # the soup whole, the two boxes apart
    sizes = sorted(float(np.prod(world.model.geom_aabb[g, 3:])) for g in geoms)
    assert sizes == pytest.approx([0.001] * 3, rel=1e-6)


def test_limits_that_look_like_degrees_are_warned_of(tmp_path):
    urdf = _edited(LAPTOP, tmp_path, 'upper="1.9198621771937625"', 'upper="110"')
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always", DofscoutWarning)
        world = load_world(urdf)
    assert world.truth["link_0"].upper == 110.0  # read as given: radians
    said = [str(w.message) for w in caught if "more than a turn" in str(w.message)]
    assert len(said) == 1 and "link_0 (0 to 110)" in said[0]


def _warned(path, text, exclude=(), *, keep_robots=False):
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always", DofscoutWarning)
        world = load_world(path, exclude=list(exclude), keep_robots=keep_robots)
    return world, [str(w.message) for w in caught if text in str(w.message)]


def test_radians_written_in_an_mjcf_read_in_degrees_are_warned_of(tmp_path):
    # MJCF's default unit is degrees: a door written in radians turns 1.92°.
    xml = _edited(
        KITCHEN, tmp_path, 'range="-110 0"', 'range="-1.92 0"', "assets/kitchen_chain.xml"
    )
    world, said = _warned(xml, "read in degrees", ("robot_",))
    assert world.truth["wardrobe_door_l"].lower == pytest.approx(math.radians(-1.92))
    assert len(said) == 1 and "wardrobe_left (-1.92 to 0)" in said[0]
    assert "wardrobe_right" not in said[0] and "knob_joint" not in said[0]
    # The fixture as written (degrees throughout) is not warned of.
    assert _warned(KITCHEN, "read in degrees", ("robot_",))[1] == []


def test_a_standalone_mjcf_door_in_radians_read_as_degrees_is_warned_of(tmp_path):
    door = (
        '<mujoco><worldbody><body name="frame"><geom type="box" size=".05 .5 1"/>'
        '<body name="door"><joint name="hinge" axis="0 0 1" range="0 1.57"/>'
        '<geom type="box" size=".02 .5 1" pos=".1 0 0"/></body></body></worldbody></mujoco>'
    )
    (tmp_path / "door.xml").write_text(door)
    (tmp_path / "door_rad.xml").write_text(
        door.replace("<mujoco>", '<mujoco><compiler angle="radian"/>')
    )
    assert len(_warned(tmp_path / "door.xml", "read in degrees")[1]) == 1
    assert _warned(tmp_path / "door_rad.xml", "read in degrees")[1] == []


def test_a_slide_in_millimetres_is_warned_of(tmp_path):
    urdf = _edited(WINDOW, tmp_path, 'lower="0.0" upper="0.5"', 'lower="0.0" upper="500"')
    world, said = _warned(urdf, "millimetres where metres")
    assert world.truth["sash_low"].upper == 500.0  # read as given: metres
    assert len(said) == 1 and "sash_low (0 to 500)" in said[0] and "sash_high" not in said[0]
    for path, exclude in ((WINDOW, ()), (KITCHEN, ("robot_",))):
        assert _warned(path, "millimetres where metres", exclude)[1] == []


def test_a_urdf_named_xml_is_read_as_the_urdf(tmp_path):
    # Description packages also ship URDFs as .xml; read as MJCF, the ROS
    # cabinet's visual-only door and massless lever did not compile.
    xml = tmp_path / "ros_cabinet.xml"
    xml.write_text(CABINET.read_text())
    urdf, as_xml = _load(CABINET), _load(xml)
    assert as_xml.names == urdf.names
    for name, gt in urdf.truth.items():
        other = as_xml.truth[name]
        assert (other.kind, other.lower, other.upper) == (gt.kind, gt.lower, gt.upper)
    np.testing.assert_allclose(
        [o.aabb_world for o in as_xml.objects], [o.aabb_world for o in urdf.objects], atol=1e-9
    )
    scene = tmp_path / "room.toml"
    scene.write_text(
        '[scene]\nname = "room"\n[[include]]\npath = "ros_cabinet.xml"\npos = [1, 0, 0]\n'
    )
    assert "door" in _load(scene).truth


def test_a_package_mesh_that_is_missing_names_the_package_folder_once(tmp_path):
    urdf = _edited(SAFE, tmp_path, "meshes/dial.stl", "meshes/gone.stl", "urdf/safe.urdf")
    with pytest.raises(SceneError) as caught:
        _load(urdf)
    folder = str(urdf.parent.parent.resolve())
    assert f"looked for 'meshes/gone.stl' in {folder})" in str(caught.value)
    assert str(caught.value).split("looked for")[1].count(folder) == 1


def test_an_exclude_prefix_that_matches_no_body_is_warned_of():
    kitchen = Path(__file__).parent / "fixtures" / "kitchen.xml"
    # The Panda is kept: the prefix alone would leave nothing out.
    world, said = _warned(kitchen, "no body's name starts with", ("panda_",), keep_robots=True)
    assert "panda0_link1" in world.names  # nothing was left out
    assert len(said) == 1 and "'panda_'" in said[0] and "panda0_stand" in said[0]
    assert _warned(kitchen, "no body's name starts with", ("panda0_",))[1] == []


def test_a_room_composed_of_other_packages_parts_keeps_each_as_its_file_gives_it():
    fixtures = Path(__file__).parent / "fixtures"
    room = _load(fixtures / "composed.toml")
    parts = {
        "safe_": SAFE, "lap_": LAPTOP, "cab_": CABINET, "fau_": FAUCET, "win_": WINDOW,
        "mw_": fixtures / "partnet" / "microwave.urdf",
    }  # fmt: skip
    for prefix, path in parts.items():
        for name, gt in _load(path).truth.items():
            other = room.truth[prefix + name]
            np.testing.assert_equal(
                (other.kind, other.lower, other.upper, other.q0),
                (gt.kind, gt.lower, gt.upper, gt.q0),
            )
    ball = FlyingBall(room)
    movable = [n for n, gt in room.truth.items() if gt.kind in ("revolute", "prismatic")]
    assert len(movable) == 10
    for name in movable:  # every part has room for the ball, from where it waits
        assert candidate_contacts(room, name, np.random.default_rng(0), 6, ball=ball)


def test_a_keyframe_places_the_mocap_that_holds_the_robot(tmp_path):
    key = (
        '<keyframe><key name="home" mpos="0.3 -1.2 1.5" mquat="1 0 0 0" ctrl="0.3 0.2 0"/>'
        "</keyframe>\\n</mujoco>"
    )
    path = _edited(KITCHEN, tmp_path, "</mujoco>", key)
    world = _load(path, ("robot_",))
    m, d = world.model, world.data
    mocap = m.body_mocapid[mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, "robot_mocap")]
    for _ in range(2):  # at load and after a reset
        np.testing.assert_allclose(d.mocap_pos[mocap], [0.3, -1.2, 1.5])
        np.testing.assert_allclose(d.mocap_pos[world.effector_mocap], world.ball_home)
        mujoco.mj_step(m, d, 300)
        base = d.xpos[mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, "robot_base")]
        np.testing.assert_allclose(base, [0.3, -1.2, 1.5], atol=0.02)  # the weld holds it there
        world.reset()


def test_a_free_part_too_light_to_simulate_gets_a_least_inertia():
    from dofscout.agents import StraightMover, act  # noqa: PLC0415
    from dofscout.worlds.world import MIN_FREE_INERTIA  # noqa: PLC0415

    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always", DofscoutWarning)
        kitchen = load_world(KITCHEN, exclude=["robot_"])
    said = [str(w.message) for w in caught if "principal inertia below" in str(w.message)]
    assert len(said) == 1 and "spoon, bottle_cap" in said[0]
    m = kitchen.model
    for name in ("spoon", "bottle_cap"):
        assert m.body_inertia[kitchen.object(name).body].min() == pytest.approx(MIN_FREE_INERTIA)
    assert m.body_inertia[kitchen.object("kettle").body].min() > MIN_FREE_INERTIA  # untouched
    assert kitchen.object("spoon").name in kitchen.truth  # still a free object
    # Pulls on the 5 g spoon went unstable 7 times in 8 before (MuJoCo reset the state).
    ball = FlyingBall(kitchen, mover=StraightMover())
    for seed in range(4):
        kitchen.reset()
        ball.place(kitchen.ball_home)
        rng = np.random.default_rng(seed)
        contact = candidate_contacts(kitchen, "spoon", rng, 3, ball=ball)[0]
        assert act(kitchen, "spoon", rng, kind="pull", contact=contact, ball=ball).moved
    kitchen.reset()
