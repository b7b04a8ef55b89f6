"""A robot standing in an imported scene is left out of the objects, with a way to keep it."""

import json
import textwrap
import warnings
from pathlib import Path

from dofscout.cli import main
from dofscout.errors import DofscoutWarning
from dofscout.worlds import load_world

FIXTURES = Path(__file__).parent / "fixtures"
ROOM = FIXTURES / "foreign" / "room_of_mjcf.toml"
MJKITCHEN = FIXTURES / "foreign" / "mjkitchen" / "kitchen.xml"
KITCHEN = FIXTURES / "kitchen.xml"
WORKCELL = FIXTURES / "foreign" / "ros_workcell" / "urdf" / "workcell.urdf"


def _load(path, **options):
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always", DofscoutWarning)
        world = load_world(path, **options)
    return world, [str(w.message) for w in caught if "as a robot" in str(w.message)]


def test_the_robosuite_panda_in_a_room_is_left_out_and_kept_on_request():
    world, said = _load(ROOM)
    assert world.robots == ("rs_robot0_base",)
    assert not [
        n for n in world.names if n.startswith(("rs_robot0_", "rs_gripper0_", "rs_mount0_"))
    ]
    # The furniture around it stays: the robosuite door and its latch, its table, the sideboard.
    for name in ("rs_table", "rs_Door_panel_leaf", "rs_Door_latch", "sb_door_a", "sb_pocket_door"):
        assert name in world.names
    assert len(said) == 1
    assert "rs_robot0_base and the 7 bodies below" in said[0] and "--keep-robots" in said[0]
    kept, said = _load(ROOM, keep_robots=True)
    assert said == [] and kept.robots == ()
    assert {"rs_robot0_link1", "rs_gripper0_finger_left"} <= set(kept.names)
    assert len(kept.names) == len(world.names) + 5


def test_a_robot_excluded_by_name_is_not_warned_of_again():
    world, said = _load(ROOM, exclude=["rs_robot0_"])
    assert said == [] and world.robots == ()
    assert "rs_robot0_link1" not in world.names


def test_the_stand_an_arm_is_mounted_on_and_the_mocap_body_holding_an_arm_go_with_it():
    panda, _ = _load(KITCHEN)
    assert panda.robots == ("panda0_stand",)
    assert not [n for n in panda.names if n.startswith("panda0_")]
    assert "microdoorroot" in panda.names and "kettleroot" in panda.names
    floating, _ = _load(MJKITCHEN)
    assert set(floating.robots) == {"robot_base", "robot_mocap"}
    # The toaster's lever has a motor of its own: one actuated joint is no robot.
    assert "toaster_lever_body" in floating.names


def _scene(tmp_path, bodies, actuators):
    xml = tmp_path / "scene.xml"
    xml.write_text(
        textwrap.dedent(
            f"""\
            <mujoco>
              <worldbody>
                <geom type="plane" size="3 3 0.1"/>
                {bodies}
              </worldbody>
              <actuator>{actuators}</actuator>
            </mujoco>
            """
        )
    )
    return xml


_DOOR = """
<body name="{name}" pos="{x} 0 0.5">
  <joint name="{name}_hinge" axis="0 0 1" range="0 1.5"/>
  <geom type="box" size="0.2 0.02 0.4" pos="0.2 0 0"/>
  {inner}
</body>"""


def test_motorised_doors_side_by_side_are_no_robot_but_a_chain_of_two_motors_is(tmp_path):
    doors = _DOOR.format(name="door_a", x=0, inner="") + _DOOR.format(name="door_b", x=1, inner="")
    motors = '<motor joint="door_a_hinge"/><motor joint="door_b_hinge"/>'
    world, said = _load(_scene(tmp_path, doors, motors))
    assert said == [] and {"door_a", "door_b"} <= set(world.names)
    # An arm on a table that holds more than the arm (a turntable): the table stays an object.
    arm = """
    <body name="table" pos="0 0 0.4">
      <geom type="box" size="0.5 0.5 0.02"/>
      <body name="vase" pos="0.3 0 0.1">
        <joint name="vase_hinge" axis="0 0 1"/><geom type="cylinder" size="0.03 0.08"/>
      </body>
      <body name="arm_base" pos="-0.3 0 0.05">
        <geom type="cylinder" size="0.05 0.03"/>
        <body name="arm_link1" pos="0 0 0.05">
          <joint name="shoulder" axis="0 0 1"/>
          <geom type="capsule" fromto="0 0 0 0 0 0.3" size="0.03"/>
          <body name="arm_link2" pos="0 0 0.3">
            <joint name="elbow" axis="0 1 0"/>
            <geom type="capsule" fromto="0 0 0 0.3 0 0" size="0.03"/>
          </body>
        </body>
      </body>
    </body>"""
    motors = '<motor joint="shoulder"/><position joint="elbow" kp="10"/>'
    world, said = _load(_scene(tmp_path, arm, motors))
    assert world.robots == ("arm_base",) and len(said) == 1
    assert "table" in world.names and "vase" in world.names
    assert "arm_link1" not in world.names and "arm_link2" not in world.names


def test_the_work_cells_arm_without_actuators_is_left_out_as_exclude_ur_would():
    world, said = _load(WORKCELL)
    assert world.model.nu == 0  # a URDF arm without transmissions: found by its shape
    assert world.robots == ("ur_base_link",) and len(said) == 1
    assert "ur_base_link and the 5 bodies below" in said[0]
    by_name, _ = _load(WORKCELL, exclude=["ur_"])
    assert world.names == by_name.names == (
        "table", "handwheel", "output_shaft", "door_left", "door_right"
    )  # fmt: skip
    assert set(world.truth) == set(by_name.truth)
    kept, said = _load(WORKCELL, keep_robots=True)
    assert said == [] and {"ur_shoulder_link", "ur_tool0", "ur_finger_left"} <= set(kept.names)


def _links(n, axes, finger=False):
    """``n`` hinged links one below the other, each turning about its axis from ``axes``."""
    inner = '<body name="finger" pos="0 0 0.3"><joint name="finger_slide" type="slide"/>'
    inner = inner + '<geom type="box" size="0.01 0.01 0.03"/></body>' if finger else ""
    for i in reversed(range(n)):
        inner = f"""<body name="link{i}" pos="0 0 {0.3 if i else 0.05}">
          <joint name="joint{i}" axis="{axes[i % len(axes)]}"/>
          <geom type="capsule" fromto="0 0 0 0 0 0.3" size="0.03"/>{inner}</body>"""
    return f'<body name="mount" pos="0 0 0.4"><geom type="box" size="0.1 0.1 0.02"/>{inner}</body>'


def test_three_hinged_links_turning_about_different_axes_are_an_arm_without_actuators(tmp_path):
    world, said = _load(_scene(tmp_path, _links(3, ("0 0 1", "0 1 0"), finger=True), ""))
    assert world.robots == ("mount",) and len(said) == 1
    assert not {"link0", "link1", "link2", "finger"} & set(world.names)


def test_furniture_hinged_two_deep_or_about_parallel_axes_is_no_arm(tmp_path):
    # A door with a latch on it, a safe's door with its dial: two hinges.
    two, said = _load(_scene(tmp_path, _links(2, ("0 0 1", "0 1 0")), ""))
    assert said == [] and {"link0", "link1"} <= set(two.names)
    # A folding screen's panels: four hinges one below the other, all about the vertical.
    screen, said = _load(_scene(tmp_path, _links(4, ("0 0 1",)), ""))
    assert said == [] and {"link0", "link3"} <= set(screen.names)
    # A cabinet with three doors (each the only moving part below the carcass but not one
    # below the other) and a door whose two knobs hang side by side.
    doors = "".join(_DOOR.format(name=f"door{i}", x=i, inner="") for i in range(3))
    knob = '<body name="{n}" pos="0.3 {y} 0"><joint axis="0 1 0"/>'
    knob += '<geom type="sphere" size="0.02"/></body>'
    knobs = knob.format(n="knob_a", y=0.03) + knob.format(n="knob_b", y=-0.03)
    doors += _DOOR.format(name="door3", x=3, inner=knobs)
    cabinet, said = _load(_scene(tmp_path, doors, ""))
    assert said == [] and {"door0", "door3", "knob_a", "knob_b"} <= set(cabinet.names)


def test_scene_check_keeps_the_robot_with_keep_robots(capsys):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", DofscoutWarning)
        assert main(["scene", "check", str(ROOM), "--json"]) == 0
        left = {r["name"] for r in json.loads(capsys.readouterr().out)["objects"]}
        assert main(["scene", "check", str(ROOM), "--keep-robots", "--json"]) == 0
        kept = {r["name"] for r in json.loads(capsys.readouterr().out)["objects"]}
    assert "rs_robot0_link1" in kept - left
