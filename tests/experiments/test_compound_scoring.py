"""A part of several joints is scored: as free (it moves; no one-DOF joint explains it)."""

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


def test_a_part_of_two_joints_counts_and_is_right_when_believed_free(tmp_path):
    scene = tmp_path / "pocket.xml"
    scene.write_text(textwrap.dedent(SCENE))
    world = load_world(str(scene))
    assert world.truth["pocket_door"].kind == "compound"
    config = EpisodeConfig(world=SceneWorldConfig(scene=str(scene))).belief_config()
    belief = SceneBelief(world.names, config)
    tracks = [ObjectTrack() for _ in world.names]
    i = world.names.index("pocket_door")
    untouched = evaluate(belief, world.truth, tracks)
    rows = {r["name"]: r for r in untouched["objects"]}
    # Scored (before, only static, revolute, prismatic and free truths were).
    assert rows["pocket_door"]["scored_as"] == "free"
    assert not rows["pocket_door"]["identified"]  # believed static: its prior
    # Seen moving, along no one-DOF joint: free, as a kettle would be.
    belief.object_counts[i] = (0.0, 5.0)
    belief.joint_counts[i] = (0.0, 0.0, 5.0)
    free = {r["name"]: r for r in evaluate(belief, world.truth, tracks)["objects"]}
    assert free["pocket_door"]["type_right"] and free["pocket_door"]["identified"]
    assert np.isclose(evaluate(belief, world.truth, tracks)["type_accuracy"], 0.5)
    assert (
        evaluate(belief, world.truth, tracks)["dof_identified"] == untouched["dof_identified"] + 1
    )
    belief.joint_counts[i] = (5.0, 0.0, 0.0)  # read as one hinge: wrong
    assert not {r["name"]: r for r in evaluate(belief, world.truth, tracks)["objects"]}[
        "pocket_door"
    ]["identified"]
    assert evaluate(belief, world.truth, tracks)["type_accuracy"] == 0.0  # the drawer: static
