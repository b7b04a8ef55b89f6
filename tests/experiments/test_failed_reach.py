"""An action the agent failed to carry out is predicted to fail again: its value drops."""

import textwrap

import numpy as np

from dofscout.belief import SceneBelief
from dofscout.errors import SceneError
from dofscout.experiments.config import EpisodeConfig, SceneWorldConfig
from dofscout.experiments.environment import make_environment
from dofscout.experiments.episode import Exploration, strategy_rng
from dofscout.experiments.physical import reach_odds
from dofscout.strategies import make_strategy

SCENE = """\
<mujoco>
  <worldbody>
    <geom name="floor" type="plane" size="3 3 0.1"/>
    <body name="crate" pos="0 0 0.3"><geom type="box" size="0.3 0.3 0.3"/></body>
    <body name="drawer" pos="1.2 0 0.3">
      <joint type="slide" axis="0 -1 0" range="0 0.3"/>
      <geom type="box" size="0.2 0.2 0.1"/>
      <geom name="drawer_handle" type="capsule" fromto="-0.08 -0.23 0 0.08 -0.23 0" size="0.01"/>
    </body>
  </worldbody>
</mujoco>
"""


def test_eig_turns_to_another_object_after_failing_to_reach_one(tmp_path, monkeypatch):
    scene = tmp_path / "two.xml"
    scene.write_text(textwrap.dedent(SCENE))
    world = SceneWorldConfig(scene=str(scene), planner="straight")
    env = make_environment(world, seed=0, run=0)
    ex = Exploration(env, SceneBelief(env.names, EpisodeConfig(world=world).belief_config()))
    eig, rng = make_strategy("eig"), strategy_rng(0, 0, "eig")
    drawer = env.names.index("drawer")
    ctx, _ = ex.context(eig)
    a = eig.select_action(ex.belief, rng, ctx)
    assert int(ex.actions.object[a]) == drawer  # the handle makes it the likeliest to move
    before = ex.actions.subset(np.flatnonzero(ex.actions.object == drawer))

    def fail(*args, **kwargs):
        raise SceneError("object 'drawer': no surface point the robot can reach")

    monkeypatch.setattr(env, "_do_or_return_home", fail)
    record = ex.step(a)
    assert record.error and record.object == "drawer"
    after = ex.actions.subset(np.flatnonzero(ex.actions.object == drawer))
    # Its actions' odds of moving it and of reading "static" are halved ...
    assert np.isclose(np.max(after.p_move), 0.5 * np.max(before.p_move))
    assert np.isclose(np.max(after.static_weight), 0.5 * np.max(before.static_weight))
    # ... and eig turns to the crate, where it chose the drawer again before.
    ctx, _ = ex.context(eig)
    assert int(ex.actions.object[eig.select_action(ex.belief, rng, ctx)]) != drawer
    assert list(reach_odds(np.array([0, 1, 3]))) == [1.0, 0.5, 0.25]
