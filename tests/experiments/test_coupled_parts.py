"""The loop on parts that move together: an action's observation is every object that moved."""

from pathlib import Path

import numpy as np
import pytest

from dofscout.belief import SceneBelief
from dofscout.experiments.config import EpisodeConfig, SceneWorldConfig
from dofscout.experiments.environment import make_environment
from dofscout.experiments.episode import Exploration
from dofscout.observation import ACTION_KINDS

FOREIGN = Path(__file__).resolve().parents[1] / "worlds" / "fixtures" / "foreign"


def _handle_pull(ex: Exploration, name: str) -> int:
    """An impulse pull at one of ``name``'s handles out of the part (no drag, no stroke)."""
    env, actions = ex.env, ex.actions
    i = env.names.index(name)
    for a in np.flatnonzero(actions.object == i):
        contact = env._object_contacts(i)[int(env._contact_index[a])]
        if (
            ACTION_KINDS[int(actions.kind[a])] == "pull"
            and contact.handle
            and not env._contact_drags[i][int(env._contact_index[a])]
            and not env._stroke[a]
        ):
            return int(a)
    raise AssertionError(f"no handle pull of {name}")


def env_prior_theta(ex: Exploration) -> list[float]:
    """The belief's prior θ of a revolute joint (what an unmeasured door keeps)."""
    return [float(x) for x in ex.belief.config.theta_mean]


@pytest.mark.filterwarnings("ignore:.*parts on a spring:dofscout.errors.DofscoutWarning")
def test_a_door_on_a_tendon_with_the_pulled_one_gains_the_motion():
    world = SceneWorldConfig(scene=str(FOREIGN / "mjcabinet" / "cabinet.xml"), planner="straight")
    env = make_environment(world, seed=0, run=0)
    ex = Exploration(env, SceneBelief(env.names, EpisodeConfig(world=world).belief_config()))
    a, b = env.names.index("door_a"), env.names.index("door_b")
    movable_before = float(ex.belief.object_counts[a, 1])
    record = ex.step(_handle_pull(ex, "door_b"))
    assert record.object == "door_b" and record.moved
    # door_a swung with door_b (the tendon holds q_a = -q_b): its track and
    # its belief have that motion, as door_b's have theirs.
    assert record.also_moved is not None and "door_a" in record.also_moved
    track_a, track_b = env.tracks[a], env.tracks[b]
    assert len(track_a.moving) == 1 and len(track_b.moving) == 1
    q_a, q_b = track_a.moving[0].q_true, track_b.moving[0].q_true
    assert abs(q_b[-1] - q_b[0]) > 0.3 and np.allclose(q_a - q_a[0], -(q_b - q_b[0]), atol=0.02)
    assert ex.belief.object_counts[a, 1] == movable_before + 1.0
    assert np.argmax(ex.belief.joint_counts[a]) == 0  # revolute, as door_b
    # It was not acted on: no action of its own is remembered, and its motion,
    # the coupled pair's, is no free motion of its own: no dynamics measured.
    assert not track_a.tried and not track_a.stuck
    assert track_a.moving[0].passive and not track_b.moving[0].passive
    assert ex.belief.theta_mean[a, 0].tolist() == env_prior_theta(ex)
