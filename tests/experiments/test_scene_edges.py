"""The loop on scenes nobody here wrote: visual-only bodies, unlimited joints."""

import json
import math
import subprocess
import sys
import textwrap
from pathlib import Path

import numpy as np
import pytest

from dofscout.belief import BeliefConfig, SceneBelief
from dofscout.errors import ConfigError
from dofscout.experiments.config import (
    EpisodeConfig,
    SceneWorldConfig,
    world_config,
    world_config_from_dict,
)
from dofscout.experiments.environment import make_environment
from dofscout.observation import ACTION_KINDS

FIXTURES = Path(__file__).resolve().parents[1] / "worlds" / "fixtures"


def test_a_body_that_cannot_be_gripped_is_offered_pushes_only(tmp_path):
    scene = tmp_path / "lamp.xml"
    scene.write_text(
        textwrap.dedent(
            """\
            <mujoco>
              <worldbody>
                <geom name="floor" type="plane" size="3 3 0.1"/>
                <body name="crate" pos="0 0 0.3"><geom type="box" size="0.3 0.3 0.3"/></body>
                <body name="lamp" pos="1 0 0.3">
                  <joint type="slide" axis="1 0 0" range="-0.1 0.1"/>
                  <geom type="box" size="0.1 0.1 0.1" contype="0" conaffinity="0"/>
                </body>
              </worldbody>
            </mujoco>
            """
        )
    )
    world = SceneWorldConfig(scene=str(scene), planner="straight")
    env = make_environment(world, seed=0, run=0)
    belief = SceneBelief(env.names, EpisodeConfig(world=world).belief_config())
    actions = env.candidate_actions(belief)
    lamp, crate = env.names.index("lamp"), env.names.index("crate")
    kinds_of = {
        i: {ACTION_KINDS[k] for k in actions.kind[actions.object == i]} for i in (lamp, crate)
    }
    assert kinds_of[crate] == {"push", "pull"}
    assert kinds_of[lamp] == {"push"}  # a pull would be refused: it cannot be gripped


def test_an_unlimited_joint_is_scored_without_limits_and_summary_is_strict_json(tmp_path):
    out = tmp_path / "run"
    proc = subprocess.run(
        [sys.executable, "-m", "dofscout", "explore", str(FIXTURES / "partnet" / "microwave.urdf"),
         "--strategy", "eig", "--steps", "6", "--planner", "straight", "--quiet",
         "--out", str(out)],
        capture_output=True, text=True, check=False,
    )  # fmt: skip
    assert proc.returncode == 0, proc.stderr
    text = (out / "summary.json").read_text()
    summary = json.loads(text, parse_constant=lambda c: math.nan if c else None)
    assert "NaN" not in text and "Infinity" not in text
    for row in summary["accuracy"]:
        for v in row.values():
            assert not (isinstance(v, float) and not np.isfinite(v)), row
    # The continuous timer dial (link_1) moved, and is scored on its type alone.
    dial = next(r for r in summary["accuracy"] if r["name"] == "link_1")
    assert dial["type_right"] and dial["limits"] == "none (unlimited joint)"


def test_a_scene_belief_takes_the_scenes_friction_prior_unless_it_sets_its_own():
    world = SceneWorldConfig(scene="apartment", friction_prior=(2.0, 4.0))
    c = EpisodeConfig(world=world).belief_config()
    assert c.theta_mean[2] == 2.0 and c.theta_sd[2] == 4.0
    assert c.theta_mean[:2] == BeliefConfig().theta_mean[:2]  # the limits' prior as before
    own = BeliefConfig(theta_mean=(0.0, 1.0, 0.5), theta_sd=(1.0, 1.0, 1.0))
    assert EpisodeConfig(world=world, belief=own).belief_config().theta_mean == (0.0, 1.0, 0.5)
    toy = EpisodeConfig(world=world_config("toy:five")).belief_config()
    assert toy.theta_mean == BeliefConfig().theta_mean  # the paper's toy world: unchanged
    round_trip = world_config_from_dict(world.to_dict())
    assert round_trip == world
    with pytest.raises(ConfigError, match="friction_prior"):
        SceneWorldConfig(scene="apartment", friction_prior=(3.0, 0.0))


def test_the_score_takes_the_scenes_soft_limit_shift_off_the_learned_limits(tmp_path):
    from dofscout.experiments.config import world_config  # noqa: PLC0415
    from dofscout.experiments.episode import run_episode  # noqa: PLC0415
    from dofscout.experiments.physical import scene_limit_law  # noqa: PLC0415
    from dofscout.worlds.world import load_world  # noqa: PLC0415

    built = scene_limit_law(load_world("wall-and-door").model)
    assert 0.004 < built.shift_per_speed < 0.0055  # the builder's stiff limits
    soft = tmp_path / "soft.xml"
    soft.write_text(
        "<mujoco><compiler angle='radian'/><worldbody><body name='flap' pos='0 0 1'>"
        "<joint name='h' type='hinge' axis='0 0 1' range='0 1.5' limited='true'/>"
        "<geom type='box' size='0.3 0.02 0.3' pos='0.3 0 0' mass='2'/>"
        "</body></worldbody></mujoco>"
    )
    # MuJoCo's default limit (0.02 s, critically damped) holds the joint: nothing to take off.
    assert scene_limit_law(load_world(str(soft)).model) is None
    cfg = EpisodeConfig(world=world_config("wall-and-door", planner="straight"), steps=4, seed=0)
    ep = run_episode(cfg)
    rows = [o for o in ep.final_score.objects if "lower_learned_raw" in o]
    assert rows, "the door was not measured in 4 steps"
    for o in rows:  # the shift moves each limit inwards, never out
        assert o["lower_learned"] >= o["lower_learned_raw"] - 1e-12
        assert o["upper_learned"] <= o["upper_learned_raw"] + 1e-12
    assert ep.records[-1].dof_identified_raw is not None


def test_an_action_leaves_fresh_contacts_for_every_object_it_moved():
    import mujoco  # noqa: PLC0415

    world = SceneWorldConfig(scene="apartment", planner="straight")
    env = make_environment(world, seed=0, run=0)
    poses = env._object_poses()
    assert env._moved_since(poses) == []
    door = env.names.index("door_left")
    gt = env.world.truth["door_left"]
    m, d = env.world.model, env.world.data
    d.qpos[m.jnt_qposadr[gt.joint]] += 0.2  # another action swung the door
    mujoco.mj_forward(m, d)
    assert env._moved_since(poses) == [door]
