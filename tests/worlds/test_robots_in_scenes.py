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


def test_scene_check_keeps_the_robot_with_keep_robots(capsys):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", DofscoutWarning)
        assert main(["scene", "check", str(ROOM), "--json"]) == 0
        left = {r["name"] for r in json.loads(capsys.readouterr().out)["objects"]}
        assert main(["scene", "check", str(ROOM), "--keep-robots", "--json"]) == 0
        kept = {r["name"] for r in json.loads(capsys.readouterr().out)["objects"]}
    assert "rs_robot0_link1" in kept - left
