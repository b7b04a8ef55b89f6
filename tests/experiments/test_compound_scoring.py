"""A part of several joints is scored: as its dominant joint where one carries it, else as free."""

import textwrap

import numpy as np

from dofscout.belief import SceneBelief
from dofscout.experiments.accuracy import evaluate
from dofscout.experiments.config import EpisodeConfig, SceneWorldConfig
from dofscout.experiments.interpret import ObjectTrack
from dofscout.worlds import load_world

#: A pocket door (slides and swings on one body) beside a plain drawer.
SCENE = """\
<mujoco>
  <compiler angle="radian"/>
  <worldbody>
    <geom name="floor" type="plane" size="3 3 0.1"/>
    <body name="pocket_door" pos="0 0 0.5">
      <joint name="slide" type="slide" axis="1 0 0" range="0 0.15"/>
      <joint name="swing" type="hinge" axis="0 0 1" range="0 1.2"/>
      <geom type="box" size="0.01 0.2 0.4" pos="0 0.2 0"/>
    </body>
    <body name="drawer" pos="1 0 0.5">
      <joint type="slide" axis="0 -1 0" range="0 0.3"/>
      <geom type="box" size="0.2 0.2 0.05"/>
    </body>
  </worldbody>
</mujoco>
"""


def _scene(tmp_path, name, text):
    """The world of an MJCF ``text`` written as ``name``, its fresh belief and empty tracks."""
    scene = tmp_path / name
    scene.write_text(textwrap.dedent(text))
    world = load_world(str(scene))
    config = EpisodeConfig(world=SceneWorldConfig(scene=str(scene))).belief_config()
    return world, SceneBelief(world.names, config), [ObjectTrack() for _ in world.names]


def _rows(belief, world, tracks):
    """Each object's scoring row, by name."""
    return {r["name"]: r for r in evaluate(belief, world.truth, tracks)["objects"]}


def test_a_part_of_two_joints_counts_and_is_right_when_believed_free(tmp_path):
    world, belief, tracks = _scene(tmp_path, "pocket.xml", SCENE)
    assert world.truth["pocket_door"].kind == "compound"
    i = world.names.index("pocket_door")
    untouched = evaluate(belief, world.truth, tracks)
    rows = _rows(belief, world, tracks)
    # Scored (before, only static, revolute, prismatic and free truths were).
    assert rows["pocket_door"]["scored_as"] == "free"
    assert not rows["pocket_door"]["identified"]  # believed static: its prior
    # Seen moving, along no one-DOF joint: free, as a kettle would be.
    belief.object_counts[i] = (0.0, 5.0)
    belief.joint_counts[i] = (0.0, 0.0, 5.0)
    free = _rows(belief, world, tracks)
    assert free["pocket_door"]["type_right"] and free["pocket_door"]["identified"]
    assert np.isclose(evaluate(belief, world.truth, tracks)["type_accuracy"], 0.5)
    assert (
        evaluate(belief, world.truth, tracks)["dof_identified"] == untouched["dof_identified"] + 1
    )
    belief.joint_counts[i] = (5.0, 0.0, 0.0)  # read as one hinge: wrong
    assert not _rows(belief, world, tracks)["pocket_door"]["identified"]
    assert evaluate(belief, world.truth, tracks)["type_accuracy"] == 0.0  # the drawer: static


#: A door with a latch and a dial on it. The door's swing carries the latch
#: 0.30 m at its far end, the latch's own turn 0.10 m (its centre of mass
#: only 0.014 m: it turns about a pivot near it); the door carries the dial
#: 0.27 m, the dial's spin turns its rim 0.04 m.
LATCHED = """\
<mujoco>
  <compiler angle="radian"/>
  <worldbody>
    <geom name="floor" type="plane" size="3 3 0.1"/>
    <body name="door" pos="0 0 0.5">
      <joint name="door_hinge" axis="0 0 1" range="0 0.6" damping="1"/>
      <geom type="box" size="0.25 0.02 0.3" pos="0.25 0 0"/>
      <body name="latch" pos="0.45 -0.03 0">
        <joint name="latch_turn" axis="0 1 0" range="0 1.57" stiffness="1"/>
        <geom type="box" size="0.06 0.01 0.015" pos="-0.01 -0.02 0" mass="0.1"/>
      </body>
      <body name="dial" pos="0.45 -0.03 0.15">
        <joint name="dial_spin" axis="0 1 0" damping="0.01"/>
        <geom type="cylinder" size="0.02 0.005" quat="0.7071068 0.7071068 0 0" mass="0.05"/>
      </body>
    </body>
  </worldbody>
</mujoco>
"""


def test_a_dial_carried_by_its_door_is_scored_as_the_doors_hinge(tmp_path):
    world, belief, tracks = _scene(tmp_path, "latched.xml", LATCHED)
    dial = world.truth["dial"]
    # Still compound (two joints), its motion in the world the door's swing.
    assert dial.kind == "compound" and dial.dominant == "revolute"
    assert (dial.joint_name, dial.lower, dial.upper) == ("door_hinge", 0.0, 0.6)
    assert np.allclose(dial.axis_world, [0.0, 0.0, 1.0])
    i = world.names.index("dial")
    belief.object_counts[i] = (0.0, 5.0)
    belief.joint_counts[i] = (5.0, 0.0, 0.0)  # read as one hinge: right
    row = _rows(belief, world, tracks)["dial"]
    assert row["scored_as"] == "revolute" and row["type_right"]
    belief.joint_counts[i] = (0.0, 0.0, 5.0)  # free: wrong now
    row = _rows(belief, world, tracks)["dial"]
    assert not row["type_right"] and not row["identified"]
    # An action on the dial records the door hinge's true coordinate, to score its limits.
    from dofscout.agents import FlyingBall, StraightMover, act  # noqa: PLC0415

    ball = FlyingBall(world, mover=StraightMover())
    interaction = act(world, "dial", np.random.default_rng(0), ball=ball, kind="pull")
    assert interaction.q_true is not None and interaction.q_true.shape == interaction.t.shape
    assert np.isclose(interaction.q_true[-1], world.joint_q("door"))


def test_a_latch_its_own_turn_moves_a_third_as_far_as_its_door_is_scored_as_free(tmp_path):
    # Measured by its centre of mass alone (0.014 m against 0.26 m) the door's
    # swing dominated it, though the latch's far end turns 0.10 m on its own.
    world, belief, tracks = _scene(tmp_path, "latched.xml", LATCHED)
    latch = world.truth["latch"]
    assert latch.kind == "compound" and latch.dominant == "" and latch.scored_joint is None
    i = world.names.index("latch")
    belief.object_counts[i] = (0.0, 5.0)
    belief.joint_counts[i] = (0.0, 0.0, 5.0)  # seen moving along no one joint: right
    row = _rows(belief, world, tracks)["latch"]
    assert row["scored_as"] == "free" and row["type_right"] and row["identified"]
    belief.joint_counts[i] = (5.0, 0.0, 0.0)  # read as the door's hinge: wrong
    assert not _rows(belief, world, tracks)["latch"]["type_right"]


def test_a_pocket_door_has_no_dominant_joint(tmp_path):
    scene = tmp_path / "pocket.xml"
    scene.write_text(textwrap.dedent(SCENE))
    # Its swing moves its far edge 0.45 m (its centre of mass 0.23 m), its slide 0.15 m: both count.
    pocket = load_world(str(scene)).truth["pocket_door"]
    assert pocket.dominant == "" and pocket.joint is None and pocket.scored_joint is None


def test_scene_check_says_which_joint_a_compound_part_is_scored_as(tmp_path, capsys):
    import json  # noqa: PLC0415

    from dofscout.cli import main  # noqa: PLC0415

    scene = tmp_path / "latched.xml"
    scene.write_text(textwrap.dedent(LATCHED))
    assert main(["scene", "check", str(scene), "--json"]) == 0
    rows = {r["name"]: r for r in json.loads(capsys.readouterr().out)["objects"]}
    assert (rows["dial"]["kind"], rows["dial"]["dominant"]) == ("compound", "revolute")
    assert (rows["dial"]["joint"], rows["dial"]["upper"]) == ("door_hinge", 0.6)
    assert rows["door"]["dominant"] is None and rows["latch"]["dominant"] is None
    assert main(["scene", "check", str(scene)]) == 0
    said = capsys.readouterr().out
    assert "dial moves in the world with door_hinge" in said
    assert "latch moves in the world with" not in said
