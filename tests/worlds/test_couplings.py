"""Parts coupled by an equality (a tendon, a URDF mimic, a joint equality) say so in their truth."""

import json
import textwrap
import warnings
from pathlib import Path

from dofscout.cli import main
from dofscout.errors import DofscoutWarning
from dofscout.worlds import load_world

FOREIGN = Path(__file__).parent / "fixtures" / "foreign"
SIDEBOARD = FOREIGN / "mjcabinet" / "cabinet.xml"
WORKCELL = FOREIGN / "ros_workcell" / "urdf" / "workcell.urdf"


def _load(path, exclude=()):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", DofscoutWarning)
        return load_world(path, exclude=list(exclude))


def test_doors_on_one_tendon_and_mimic_joints_are_coupled_in_their_truth():
    board = _load(SIDEBOARD)
    a, b = board.truth["door_a"], board.truth["door_b"]
    assert (a.coupled_with, a.coupled_by) == (("door_b_hinge",), ("doors_together",))
    assert (b.coupled_with, b.coupled_by) == (("door_a_hinge",), ("doors_together",))
    # Each is still its own joint, scored with its own limits.
    assert (a.kind, a.lower, a.upper) == ("revolute", -2.0, 0.0)
    assert board.truth["drawer_box_inner"].coupled_with == ()
    cell = _load(WORKCELL, ("ur_",))
    assert cell.truth["output_shaft"].coupled_with == (cell.truth["handwheel"].joint_name,)
    assert cell.truth["door_left"].coupled_with == (cell.truth["door_right"].joint_name,)
    # A URDF mimic is an unnamed equality: named by the joints it ties (was "equality1").
    assert cell.truth["output_shaft"].coupled_by == ("output_shaft_joint mimics handwheel_joint",)
    assert cell.truth["door_left"].coupled_by == ("door_right_joint mimics door_left_joint",)


def test_a_joint_equality_that_locks_a_door_is_no_coupling(tmp_path):
    scene = tmp_path / "locked.xml"
    scene.write_text(
        textwrap.dedent(
            """\
            <mujoco>
              <worldbody>
                <body name="door" pos="0 0 0.5">
                  <joint name="hinge" type="hinge" axis="0 0 1" range="0 1.5"/>
                  <geom type="box" size="0.2 0.01 0.4" pos="0.2 0 0"/>
                </body>
                <body name="flap" pos="1 0 0.5">
                  <joint name="flap_hinge" type="hinge" axis="1 0 0" range="0 1"/>
                  <geom type="box" size="0.2 0.01 0.2" pos="0 0 0.2"/>
                </body>
                <body name="lid" pos="2 0 0.5">
                  <joint name="lid_hinge" type="hinge" axis="1 0 0" range="0 1"/>
                  <geom type="box" size="0.2 0.01 0.2" pos="0 0 0.2"/>
                </body>
              </worldbody>
              <equality>
                <joint name="lock" joint1="hinge"/>
                <joint name="gear" joint1="flap_hinge" joint2="lid_hinge" polycoef="0 0.5 0 0 0"/>
                <joint name="off" joint1="hinge" joint2="lid_hinge" active="false"/>
              </equality>
            </mujoco>
            """
        )
    )
    world = _load(scene)
    assert world.truth["door"].kind == "static" and world.truth["door"].coupled_with == ()
    assert world.truth["flap"].coupled_with == ("lid_hinge",)
    assert world.truth["lid"].coupled_with == ("flap_hinge",)
    assert world.truth["lid"].coupled_by == ("gear",)  # not the inactive one


def test_scene_check_names_the_objects_a_part_is_coupled_to(capsys):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", DofscoutWarning)
        assert main(["scene", "check", str(SIDEBOARD), "--json"]) == 0
        rows = {r["name"]: r for r in json.loads(capsys.readouterr().out)["objects"]}
        assert rows["door_a"]["coupled_with"] == ["door_b"]
        assert rows["door_a"]["coupled_by"] == ["doors_together"]
        assert rows["drawer_box_inner"]["coupled_with"] is None
        assert main(["scene", "check", str(SIDEBOARD)]) == 0
    out = capsys.readouterr().out
    assert "door_a is coupled to door_b (doors_together): moving one moves the others" in out
