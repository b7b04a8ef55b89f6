"""The robot acts at the contact the strategy chose, as the ball does, or says why it did not."""

import warnings
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from dofscout.belief import SceneBelief
from dofscout.errors import DofscoutWarning, SceneError
from dofscout.experiments.config import EpisodeConfig, SceneWorldConfig
from dofscout.experiments.environment import make_environment

ROBOSUITE = Path(__file__).parents[1] / "worlds/fixtures/foreign/robosuite_door/door_arena.xml"
DOOR = "Door_panel_leaf"


class _Spy:
    """The loop's robot pusher, remembering each contact it was given and what it observed."""

    def __init__(self, inner):
        self.inner, self.agent, self.config = inner, inner.agent, inner.config
        self.calls = []

    def __call__(self, name, rng, **options):
        interaction = self.inner(name, rng, **options)
        self.calls.append((options.get("contact"), interaction))
        return interaction


@pytest.fixture(scope="module")
def env():
    config = SceneWorldConfig(scene=str(ROBOSUITE), exclude=("robot0_",), agent="robot")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", DofscoutWarning)
        env = make_environment(config, seed=0, run=0)
    env.robot = _Spy(env.robot)
    return env


def _belief(env):
    return SceneBelief(env.names, EpisodeConfig(world=env.config).belief_config())


def _impulse_at_last_contact(env, belief, i):
    """The candidate actions, and an impulse on object i at its last contact (not its first)."""
    actions = env.candidate_actions(belief)
    last = len(env._object_contacts(i)) - 1
    rows = [
        a for a in range(len(actions.object))
        if actions.object[a] == i and int(env._contact_index[a]) == last and not env._stroke[a]
    ]  # fmt: skip
    return actions, rows[0]


def test_the_robot_acts_at_the_contact_the_strategy_chose(env):
    belief = _belief(env)
    i = env.names.index(DOOR)
    actions, a = _impulse_at_last_contact(env, belief, i)
    contacts = env._object_contacts(i)
    # The door offers the strategy several places to act, each one the arm reaches.
    assert len(contacts) >= 2 and all(c is not None for c in contacts)
    chosen = contacts[int(env._contact_index[a])]
    outcome = env.act(actions, a, belief)
    given, interaction = env.robot.calls[-1]
    assert given is chosen
    np.testing.assert_allclose(interaction.contact_world, chosen.point_world)
    assert env.robot.agent.fallback is None
    assert "could not reach" not in outcome.record.get("note", "")
    assert outcome.record["handle"] == chosen.handle


def test_a_chosen_contact_the_arm_cannot_reach_is_said_and_another_point_acted_at(env):
    belief = _belief(env)
    i = env.names.index(DOOR)
    actions, a = _impulse_at_last_contact(env, belief, i)
    c = int(env._contact_index[a])
    # The same point 3 m up: no arm configuration reaches it.
    far = env._object_contacts(i)[c]
    far = replace(far, point_world=far.point_world + np.array([0.0, 0.0, 3.0]))
    env._contacts[i][c] = far
    agent = env.robot.agent
    with pytest.raises(SceneError, match="no collision-free pose"):
        env.robot.inner(DOOR, np.random.default_rng(0), contact=far)
    outcome = env.act(actions, a, belief)
    given, interaction = env.robot.calls[-1]
    assert given is far and "error" not in outcome.record
    assert not np.allclose(interaction.contact_world, far.point_world)
    assert agent.fallback is not None and "no collision-free pose" in agent.fallback
    note = outcome.record["note"]
    assert "could not reach the chosen contact" in note and "a point of its own" in note
