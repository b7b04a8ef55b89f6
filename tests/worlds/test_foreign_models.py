"""Models written the way recent packages write them: ``fixtures/foreign/`` (sixth session).

A robosuite task model (``robosuite_door/door_arena.xml``: radians, quats,
per-model name prefixes, a door whose panel sits two bodies below its
hinge, a sprung latch on it, the grasp point a site), a MuJoCo 3 style
sideboard (``mjcabinet/cabinet.xml``: ``<frame>``, ``<replicate>``,
``eulerseq``, ``xyaxes``/``zaxis``/``axisangle``, a tendon equality
coupling two doors, a self-closing flap on a spring posed at its ``ref``, a
site-marked mushroom pull, an endless knob, a ball joint, a body with two
joints, a free cup in a drawer), a ROS work cell URDF
(``ros_workcell/urdf/workcell.urdf``: continuous joints, ``<mimic>`` with a
multiplier and an offset, an arm to exclude, an inertia breaking A + B >=
C) and a TOML room attaching the two MJCF models.
"""

import json
import math
import re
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
DOOR = FOREIGN / "robosuite_door" / "door_arena.xml"
SIDEBOARD = FOREIGN / "mjcabinet" / "cabinet.xml"
WORKCELL = FOREIGN / "ros_workcell" / "urdf" / "workcell.urdf"
ROOM = FOREIGN / "room_of_mjcf.toml"

#: fixture -> (exclude, {object: kind}) of what a person would see.
EXPECTED = {
    DOOR: (("robot0_",), {
        "table": "static", "Door_frame": "static", "Door_panel_leaf": "revolute",
        "Door_latch": "compound",
    }),
    SIDEBOARD: ((), {
        "sideboard": "static", "door_a": "revolute", "door_b": "revolute",
        "drawer_box_inner": "prismatic", "flap_leaf": "revolute", "volume_knob": "revolute",
        "stove_knob0": "revolute", "stove_knob1": "revolute", "stove_knob2": "revolute",
        "pocket_door": "compound", "cup": "free", "lamp_stand": "static", "lamp_head": "compound",
    }),
    WORKCELL: (("ur_",), {
        "table": "static", "handwheel": "revolute", "output_shaft": "revolute",
        "door_left": "revolute", "door_right": "revolute",
    }),
    ROOM: (("rs_robot0_",), {}),
}  # fmt: skip
IDS = ["robosuite-door", "sideboard", "ros-workcell", "room-of-mjcf"]


def _load(path, exclude=()):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", DofscoutWarning)
        return load_world(path, exclude=list(exclude))


def _warned(path, text, exclude=()):
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always", DofscoutWarning)
        world = load_world(path, exclude=list(exclude))
    return world, [str(w.message) for w in caught if text in str(w.message)]


@pytest.fixture(scope="module", params=list(EXPECTED), ids=IDS)
def loaded(request):
    exclude, _ = EXPECTED[request.param]
    return request.param, _load(request.param, exclude)


def _kinds(path):
    if path != ROOM:
        return EXPECTED[path][1]
    room = {f"sb_{n}": k for n, k in EXPECTED[SIDEBOARD][1].items()}
    room.update({f"rs_{n}": k for n, k in EXPECTED[DOOR][1].items()})
    return room


def test_objects_are_the_rigid_parts_a_person_sees(loaded):
    path, world = loaded
    assert {name: gt.kind for name, gt in world.truth.items()} == _kinds(path)


def test_every_moving_part_is_reachable_and_free_to_reach_its_limits(loaded):
    """Each one-DOF part has contacts for the ball and, driven on its joint alone, reaches both
    limits (an unlimited one turns a full turn either way): no other body blocks it."""
    _, world = loaded
    m, d = world.model, world.data
    ball = FlyingBall(world)
    for name, gt in world.truth.items():
        if gt.kind == "static":
            continue
        world.reset()
        if name.endswith("cup"):  # in the closed drawer: see the test below
            continue
        assert candidate_contacts(world, name, np.random.default_rng(0), 4, ball=ball), name
        if gt.kind not in ("revolute", "prismatic"):
            continue
        dof, adr = m.jnt_dofadr[gt.joint], m.jnt_qposadr[gt.joint]
        push = 5 * gt.frictionloss + 200 * max(gt.inertia, 1e-4)
        push += 1.0 if gt.kind == "prismatic" else 0.05  # gravity
        if gt.stiffness > 0:  # and the spring at the far end of the range
            push += (
                1.5 * gt.stiffness * max(abs(gt.lower - gt.springref), abs(gt.upper - gt.springref))
            )
        for sign, limit in ((-1.0, gt.lower), (1.0, gt.upper)):
            world.reset()
            reached = -math.inf  # the farthest it got (a built scene's limits bounce)
            for _ in range(1500):
                d.qfrc_applied[:] = 0.0
                d.qfrc_applied[dof] = sign * push
                mujoco.mj_step(m, d)
                reached = max(reached, sign * float(d.qpos[adr]))
            if math.isinf(limit):
                assert reached - sign * gt.q0 > 2 * math.pi, name
            else:
                short = sign * limit - reached
                assert short < 0.05 * (gt.upper - gt.lower), (name, limit, sign * reached)
    world.reset()


def test_the_world_rests_at_its_initial_state_but_for_the_sprung_flap(loaded):
    """Nothing moves by itself in the first 0.2 s, but the flap its spring shuts (and what
    lies loose: the cup settles by a millimetre)."""
    path, world = loaded
    world.reset()
    m, d = world.model, world.data
    q0 = {n: gt.q0 for n, gt in world.truth.items() if gt.kind in ("revolute", "prismatic")}
    mujoco.mj_step(m, d, 100)
    moved = {n for n, q in q0.items() if abs(world.joint_q(n) - q) > 1e-3}
    assert moved == ({"sb_flap_leaf"} if path == ROOM else {"flap_leaf"} & set(q0))
    world.reset()


def test_a_cup_in_a_closed_drawer_is_out_of_reach_until_the_drawer_opens():
    board = _load(SIDEBOARD)
    m, d = board.model, board.data
    ball = FlyingBall(board)
    with pytest.raises(SceneError, match="object 'cup': no ray"):
        candidate_contacts(board, "cup", np.random.default_rng(0), 4, ball=ball)
    dof = m.jnt_dofadr[board.truth["drawer_box_inner"].joint]
    for _ in range(1500):  # drawn out gently, the cup rides in it
        d.qfrc_applied[:] = 0.0
        d.qfrc_applied[dof] = 3.0
        mujoco.mj_step(m, d)
    assert board.joint_q("drawer_box_inner") == pytest.approx(0.3, abs=0.01)
    assert board.pose("cup")[0][1] == pytest.approx(-0.32, abs=0.02)
    assert candidate_contacts(board, "cup", np.random.default_rng(0), 4, ball=ball)
    board.reset()


def test_positions_and_axes_through_frames_quats_and_euler_sequences():
    door = _load(DOOR, ("robot0_",)).truth
    # Two quats of -90 degrees about z: the door's hinge 0.255 m along -x of its frame.
    np.testing.assert_allclose(door["Door_panel_leaf"].anchor_world, [-0.235, -0.2, 1.15],
                               atol=2e-3)  # fmt: skip
    np.testing.assert_allclose(door["Door_panel_leaf"].axis_world, [0, 0, 1], atol=1e-6)
    board = _load(SIDEBOARD)
    gt = board.truth
    np.testing.assert_allclose(gt["door_a"].anchor_world, [-0.56, -0.27, 0.45], atol=1e-9)
    np.testing.assert_allclose(gt["drawer_box_inner"].axis_world, [0, -1, 0], atol=1e-9)
    # replicate: three knobs 0.12 m apart, named 0, 1, 2.
    xs = [gt[f"stove_knob{i}"].anchor_world[0] for i in range(3)]
    np.testing.assert_allclose(xs, [-0.45, -0.33, -0.21], atol=1e-9)
    # eulerseq="ZYX": euler="0 0 0.1" on the flap's leaf is 0.1 rad about x, the flap's ref:
    # the panel, written 0.1 rad open, stands upright at q = 0.
    flap = gt["flap_leaf"]
    assert (flap.q0, flap.lower, flap.upper) == pytest.approx((0.1, 0.0, 1.4))
    m, d = board.model, board.data
    d.qpos[m.jnt_qposadr[flap.joint]] = 0.0
    mujoco.mj_kinematics(m, d)
    panel = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_GEOM, "flap_panel")
    np.testing.assert_allclose(d.geom_xmat[panel].reshape(3, 3), np.eye(3), atol=1e-6)
    board.reset()


def test_a_handle_marked_by_a_site_is_a_handle():
    """robosuite marks the grasp point with a site; the geom under it is the handle."""
    board = _load(SIDEBOARD)
    m = board.model
    flap = board.object("flap_leaf")
    # The mushroom pull and its stem, unnamed and no bar; not the panel.
    assert len(flap.handle_geoms) == 2
    panel = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_GEOM, "flap_panel")
    assert panel not in flap.handle_geoms
    contact = candidate_contacts(board, "flap_leaf", np.random.default_rng(0), 4,
                                 ball=FlyingBall(board))[0]  # fmt: skip
    assert contact.handle
    door = _load(DOOR, ("robot0_",))
    names = [mujoco.mj_id2name(door.model, mujoco.mjtObj.mjOBJ_GEOM, g)
             for g in door.object("Door_latch").handle_geoms]  # fmt: skip
    assert "Door_grip" in names  # under the site 'Door_handle'; named neither
    assert not door.object("Door_panel_leaf").handle_geoms


def test_a_sprung_part_reports_its_spring_and_is_warned_of(capsys):
    world, said = _warned(SIDEBOARD, "on a spring")
    flap = world.truth["flap_leaf"]
    assert (flap.stiffness, flap.springref) == pytest.approx((4.0, 0.0))
    assert math.isnan(world.truth["door_a"].springref) and world.truth["door_a"].stiffness == 0
    assert len(said) == 1 and "flap_leaf (stiffness 4, rest 0)" in said[0]
    assert said[0].startswith(f"{SIDEBOARD}: ")  # which file, as the other warnings say
    assert "moves by itself from its initial position: flap_leaf" in said[0]
    assert main(["scene", "check", str(SIDEBOARD), "--json"]) == 0
    rows = {r["name"]: r for r in json.loads(capsys.readouterr().out)["objects"]}
    assert (rows["flap_leaf"]["stiffness"], rows["flap_leaf"]["springref"]) == (4.0, 0.0)
    assert rows["door_a"]["springref"] is None
    # The flap swings towards shut by itself (until its friction holds it).
    mujoco.mj_step(world.model, world.data, 1000)
    assert world.joint_q("flap_leaf") < flap.q0 - 0.01
    world.reset()


def test_couplings_hold_and_a_mimic_with_an_offset_starts_where_it_says():
    board = _load(SIDEBOARD)
    m, d = board.model, board.data
    # The tendon equality: door_b = -door_a.
    d.qpos[m.jnt_qposadr[board.truth["door_a"].joint]] = -0.6
    mujoco.mj_step(m, d, 300)
    assert board.joint_q("door_b") == pytest.approx(-board.joint_q("door_a"), abs=0.02)
    board.reset()
    cell = _load(WORKCELL, ("ur_",))
    # <mimic multiplier="-2" offset="0.5"/>: the shaft starts at 0.5 (it snapped there, and
    # dragged the handwheel, in the first steps before).
    assert cell.truth["output_shaft"].q0 == pytest.approx(0.5)
    assert cell.truth["handwheel"].q0 == 0.0
    m, d = cell.model, cell.data
    d.qpos[m.jnt_qposadr[cell.truth["handwheel"].joint]] = 0.3
    mujoco.mj_step(m, d, 300)
    assert cell.joint_q("output_shaft") == pytest.approx(
        0.5 - 2 * cell.joint_q("handwheel"), abs=0.02
    )
    cell.reset()
    assert cell.joint_q("output_shaft") == pytest.approx(0.5)


def test_continuous_joints_are_unlimited_and_an_inertia_cad_rounded_is_mended():
    cell, said = _warned(WORKCELL, "A + B >= C", ("ur_",))
    for name in ("handwheel", "output_shaft"):
        gt = cell.truth[name]
        assert (gt.lower, gt.upper) == (-math.inf, math.inf)
    assert len(said) == 1 and "link 'handwheel'" in said[0]
    inertia = cell.model.body_inertia[cell.object("handwheel").body]
    np.testing.assert_allclose(inertia, (0.0006 + 0.0006 + 0.0013) / 3)  # their mean


def test_an_attached_model_whose_options_differ_is_said_on_one_line(capsys):
    assert main(["scene", "check", str(ROOM), "--json", "--exclude", "rs_robot0_"]) == 0
    captured = capsys.readouterr()
    json.loads(captured.out)
    lines = captured.err.splitlines()
    assert all(line.startswith("dofscout: warning: ") for line in lines), lines
    said = [line for line in lines if "settings replace its own" in line]
    assert len(said) == 2
    assert "model 'base'" in said[1] and "impratio 20 (scene 1)" in said[1]
    assert "integrator implicitfast (scene Euler), cone elliptic (scene pyramidal)" in said[1]


def test_a_ball_home_inside_a_scene_geom_is_moved_to_free_space(tmp_path):
    """A worldbody slab (a range hood) over the scene's one drawer: the ball waited inside
    it and explore ended "no object can be acted on"."""
    path = tmp_path / "hood.xml"
    path.write_text(
        '<mujoco><worldbody><geom type="plane" size="3 3 .1"/>'
        '<geom name="hood" type="box" size="1.5 1.5 .1" pos="0 0 0.9"/>'
        '<body name="drawer" pos="0 0 0.3"><joint name="s" type="slide" axis="1 0 0" '
        'range="0 0.2"/><geom type="box" size=".1 .1 .1" mass="1"/></body>'
        "</worldbody></mujoco>"
    )
    world = _load(path)
    z = float(world.ball_home[2])
    assert z + world.ball_radius <= 0.8 and z - world.ball_radius >= 0.4
    ball = FlyingBall(world)
    assert candidate_contacts(world, "drawer", np.random.default_rng(0), 4, ball=ball)


@pytest.mark.parametrize(("path", "exclude"), [(p, e) for p, (e, _) in EXPECTED.items()], ids=IDS)
def test_scene_check_and_a_short_explore(path, exclude, tmp_path, capsys):
    ex = [a for p in exclude for a in ("--exclude", p)]
    assert main(["scene", "check", str(path), "--json", *ex]) == 0
    rows = json.loads(capsys.readouterr().out)["objects"]
    assert {r["name"] for r in rows} == set(_kinds(path))
    out = tmp_path / "run"
    argv = ["explore", str(path), *ex, "--strategy", "eig", "--steps", "2", "--planner",
            "straight", "--seed", "0", "--out", str(out), "--quiet"]  # fmt: skip
    assert main(argv) == 0
    assert json.loads((out / "summary.json").read_text())["objects"]


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ('<mujoco>\n<worldbody>\n<body name="a">\n</worldbody></mujoco>',
         r"not well-formed XML: an element left open .* at line 3 \(element 'body'\)"),
        ('<mujoco><worldbody><body name="a"><geom type="box" size=".1 .1 .1"/>',
         r"unclosed elements .* \(a truncated file\?\) at line 1"),
        ('<mujoco><worldbody><body pos="0 0 "1"/></worldbody></mujoco>',
         "a malformed element"),
    ],
    ids=["mismatched", "truncated", "stray-quote"],
)  # fmt: skip
def test_malformed_mjcf_names_the_fault_and_its_line(text, message, tmp_path, capsys):
    err = _scene_check_error(text, tmp_path, capsys)
    assert "not a valid MJCF file" in err
    assert re.search(message, err), err
    with pytest.raises(SceneError):
        load_world(tmp_path / "scene.xml")


def test_scene_check_names_a_part_that_moves_by_itself_at_rest(capsys):
    """A lid written ajar (its keyframe, 0.3 rad) falls shut under gravity when left alone."""
    lidbox = Path(__file__).parent / "assets" / "lidbox.xml"
    assert main(["scene", "check", str(lidbox), "--json"]) == 0
    captured = capsys.readouterr()
    rows = {r["name"]: r for r in json.loads(captured.out)["objects"]}
    assert rows["lid"]["q0"] == pytest.approx(0.3)
    assert rows["lid"]["q_at_rest"] < 0.2
    assert rows["box"]["q_at_rest"] is None
    said = [ln for ln in captured.err.splitlines() if "move by themselves" in ln]
    assert len(said) == 1 and "lid (0.3 -> " in said[0]
    world = _load(lidbox)
    assert world.motion_at_rest().keys() == {"lid"}
    assert world.joint_q("lid") == pytest.approx(0.3)  # the check stepped a copy
    for path, (exclude, _) in EXPECTED.items():
        assert _load(path, exclude).motion_at_rest() == {}, path


LOCKED = """
<mujoco model="locked"><compiler angle="radian"/><worldbody><geom type="plane" size="3 3 .1"/>
<body name="frame"><geom type="box" size=".05 .5 1" pos="0 0 1"/>
  <body name="leaf" pos="0.1 -0.45 1"><joint name="hinge" axis="0 0 1" range="0 1.5" damping="1"/>
    <geom type="box" size=".02 .45 .95" pos="0 .45 0" mass="5"/>
    <body name="latch" pos="0.04 0.8 0"><joint name="latch_joint" axis="1 0 0" range="0 1"/>
      <geom type="box" size=".01 .01 .06" pos="0 0 -0.05" mass="0.1"/></body></body></body>
<body name="drawer" pos="2 0 0.5"><joint name="slide" type="slide" axis="1 0 0" range="0 0.3"/>
  <geom type="box" size=".2 .2 .1" mass="2"/></body>
<body name="lid" pos="-2 0 0.5"><joint name="lid_hinge" axis="1 0 0" range="0 1.5"/>
  <geom type="box" size=".2 .2 .01" mass="1"/></body>
</worldbody>
<equality><joint name="lock" joint1="hinge"/><weld name="glue" body1="drawer"/>
  <joint name="spare_lock" joint1="lid_hinge" active="false"/></equality></mujoco>
"""


def test_a_part_held_by_an_equality_is_static_and_says_which(tmp_path, capsys):
    """A door locked by a joint equality, a drawer welded to the world: nothing moves them."""
    path = tmp_path / "locked.xml"
    path.write_text(LOCKED)
    world = _load(path)
    gt = world.truth
    assert (gt["leaf"].kind, gt["leaf"].locked_by) == ("static", ("lock",))
    assert (gt["drawer"].kind, gt["drawer"].locked_by) == ("static", ("glue",))
    assert len(gt["drawer"].joints) == 1  # the joint is still there
    # The latch on the locked door still turns: one joint of its chain held, one free.
    assert (gt["latch"].kind, gt["latch"].locked_by) == ("compound", ())
    # It moves as its own hinge: scored as that one (the dominant joint of what is free).
    assert (gt["latch"].dominant, gt["latch"].joint_name) == ("revolute", "latch_joint")
    # An inactive equality holds nothing.
    assert (gt["lid"].kind, gt["lid"].locked_by) == ("revolute", ())
    m, d = world.model, world.data
    for name in ("leaf", "drawer"):
        world.reset()
        dof = m.jnt_dofadr[gt[name].joints[0]]
        for _ in range(500):
            d.qfrc_applied[:] = 0.0
            d.qfrc_applied[dof] = 50.0
            mujoco.mj_step(m, d)
        assert abs(d.qpos[m.jnt_qposadr[gt[name].joints[0]]]) < 0.01, name
    world.reset()
    assert main(["scene", "check", str(path), "--json"]) == 0
    rows = {r["name"]: r for r in json.loads(capsys.readouterr().out)["objects"]}
    assert rows["leaf"]["locked_by"] == ["lock"] and rows["lid"]["locked_by"] is None


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("<mujocoinclude><body name='a'/></mujocoinclude>",
         "a <mujocoinclude> fragment, not a model: give the MJCF file that <include>s it"),
        ('<sdf version="1.6"><model name="m"><link name="l"/></model></sdf>',
         r"an SDF file \(Gazebo\), not MJCF or URDF"),
        ("<world><body/></world>", "the root element is <world>; an MJCF model's is <mujoco>"),
    ],
    ids=["include-fragment", "sdf", "other-root"],
)  # fmt: skip
def test_an_xml_file_that_is_no_model_says_what_it_is(text, message, tmp_path, capsys):
    err = _scene_check_error(text, tmp_path, capsys)
    assert re.search(message, err), err


def _scene_check_error(text, tmp_path, capsys):
    """``scene check`` of an XML file holding ``text``: exit 2 and its one line of error."""
    path = tmp_path / "scene.xml"
    path.write_text(text)
    assert main(["scene", "check", str(path)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1, err
    return err[0]


def _frame_mesh(folder):
    """A window frame's four rails in one OBJ, as part datasets ship it (no shared corners)."""
    import importlib.util  # noqa: PLC0415

    spec = importlib.util.spec_from_file_location("make_meshes", FOREIGN / "make_meshes.py")
    assert spec is not None and spec.loader is not None
    meshes = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(meshes)
    meshes.write_obj(folder / "meshes" / "frame.obj", [
        ("rail_low", meshes.box((0.5, 0.04, 0.03), (0, 0, -0.47))),
        ("rail_top", meshes.box((0.5, 0.04, 0.03), (0, 0, 0.47))),
        ("stile_l", meshes.box((0.03, 0.04, 0.43), (-0.47, 0, 0))),
        ("stile_r", meshes.box((0.03, 0.04, 0.43), (0.47, 0, 0))),
    ])  # fmt: skip


HATCH = """<mujoco model="hatch"><compiler angle="radian" meshdir="meshes"/>
<asset><mesh name="frame" file="frame.obj"/></asset>
<worldbody><geom type="plane" size="3 3 .1"/>
<geom name="wall" type="box" size="1.5 0.05 1.5" pos="0 0.15 1.5"/>
<body name="frame" pos="0 0 1"><geom type="mesh" mesh="frame" GEOM_POSE/>
 <body name="pane" pos="0 0.06 0"><joint name="pane_slide" type="slide" axis="1 0 0" range="0 0.3"
   damping="2"/><geom type="box" size="0.42 0.01 0.42" mass="2"/></body></body>
</worldbody></mujoco>"""


def test_an_mjcf_mesh_of_disjoint_pieces_collides_piece_by_piece(tmp_path):
    """As for a URDF: MuJoCo collides one mesh as its hull, a block over the opening."""
    _frame_mesh(tmp_path)
    path = tmp_path / "hatch.xml"
    path.write_text(HATCH.replace("GEOM_POSE", ""))
    world = _load(path)
    assert len(world.object("frame").geoms) == 4
    # The pane behind the frame, its front seen only through the opening, has room for the ball.
    assert candidate_contacts(world, "pane", np.random.default_rng(0), 4, ball=FlyingBall(world))
    # Each piece keeps the mesh geom's orientation, given as MJCF euler angles.
    path.write_text(HATCH.replace("GEOM_POSE", 'euler="0 0 0.3"'))
    world = _load(path)
    m, d = world.model, world.data
    centres = sorted(tuple(np.round(d.geom_xpos[g], 6)) for g in world.object("frame").geoms)
    c, s = math.cos(0.3), math.sin(0.3)
    expected = sorted(
        (round(x * c, 6), round(x * s, 6), round(1.0 + z, 6))
        for x, z in ((-0.47, 0.0), (0.47, 0.0), (0.0, -0.47), (0.0, 0.47))
    )
    np.testing.assert_allclose(centres, expected, atol=1e-6)
    assert m.ngeom >= 4
