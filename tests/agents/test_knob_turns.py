"""Knobs are turned, not pulled: a drag round the knob's axis at an off-axis point.

On the Franka-style kitchen fixture, three of the four stove knobs never moved
in 40 ``eig`` steps: each was first pulled out of its face, which cannot turn
a knob, and then looked static.
"""

import importlib
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from dofscout.agents import (
    Contact,
    FlyingBall,
    PushConfig,
    StraightMover,
    act,
    candidate_contacts,
)
from dofscout.belief import SceneBelief
from dofscout.experiments.config import EpisodeConfig, SceneWorldConfig
from dofscout.experiments.environment import make_environment
from dofscout.experiments.physical import with_handle_pulls
from dofscout.observation import ACTION_KINDS
from dofscout.worlds import load_world

KITCHEN = Path(__file__).parents[1] / "worlds/fixtures/kitchen.xml"
KNOBS = ("knob 1", "knob 2", "knob 3", "knob 4")
_push = importlib.import_module("dofscout.agents.push")


@pytest.fixture(scope="module")
def kitchen():
    return load_world(KITCHEN, exclude=("panda0_",))


def test_the_stove_knobs_and_nothing_else_are_knobs(kitchen):
    knobs = {n for n in kitchen.names if _push.knob_axis(kitchen, n) is not None}
    assert knobs == set(KNOBS)
    for name in KNOBS:
        centre, axis = _push.knob_axis(kitchen, name)
        # The knobs' hinges are horizontal, out of the stove's front (-y).
        np.testing.assert_allclose(np.abs(axis), [0.0, 1.0, 0.0], atol=1e-5)  # euler 1.5708
        assert np.linalg.norm(centre - kitchen.data.xpos[kitchen.object(name).body]) < 0.03


def test_a_knob_contact_turns_round_the_axis(kitchen):
    ball = FlyingBall(kitchen, mover=StraightMover())
    contacts = candidate_contacts(kitchen, "knob 2", np.random.default_rng(0), 6, ball=ball)
    centre, axis = _push.knob_axis(kitchen, "knob 2")
    turned = [c for c in contacts if c.turns]
    assert len(turned) >= 4
    for c in turned:
        r = c.point_world - centre
        r -= (r @ axis) * axis
        a, b = c.turns
        np.testing.assert_allclose(a, -b)
        assert abs(np.linalg.norm(a) - 1.0) < 1e-9
        assert abs(a @ axis) < 1e-9 and abs(a @ r) < 1e-9  # tangent to the circle
    doors = candidate_contacts(kitchen, "hingeleftdoor", np.random.default_rng(0), 4, ball=ball)
    assert all(not c.turns for c in doors)


@pytest.mark.parametrize("name", KNOBS[:3])
def test_a_turn_moves_a_knob_within_its_stops_where_a_pull_out_of_its_face_does_not(name):
    world = load_world(KITCHEN, exclude=("panda0_",))
    m = world.model
    ball = FlyingBall(world, mover=StraightMover())
    joint = world.truth[name].joint
    lower, upper = m.jnt_range[joint]
    contacts = [
        c for c in candidate_contacts(world, name, np.random.default_rng(0), 6, ball=ball)
        if c.turns
    ][:2]  # fmt: skip
    assert contacts
    centre, axis = _push.knob_axis(world, name)

    def turn(contact, direction):
        world.reset()
        ball.place(np.asarray(world.ball_home, dtype=float))
        return act(world, name, np.random.default_rng(1), ball=ball, kind="pull",
                   contact=replace(contact, pull_world=direction))  # fmt: skip

    for c in contacts:
        out = turn(c, c.normal_world)
        assert np.ptp(out.q_true) < 0.01 and not out.moved  # out of the face: nothing turns
        tracks = [turn(c, t) for t in c.turns]
        # One sense turns the knob from its upper stop (0) a good part of its 1.57 rad ...
        assert min(t.q_true.min() for t in tracks) < upper - 0.4 * (upper - lower)
        for t in tracks:
            # ... neither throws it through a stop (150 N did, by up to 1.5 rad) ...
            assert lower - 0.1 < t.q_true.min() and t.q_true.max() < upper + 0.1
            # ... and the force is a finger's: turn_torque at the contact's arm.
            r = c.point_world - centre
            arm = np.linalg.norm(r - (r @ axis) * axis)
            assert np.linalg.norm(t.force_world) == pytest.approx(PushConfig().turn_torque / arm)


def test_the_turn_torque_leaves_other_actions_as_they_were():
    tracks = []
    for torque in (0.2, 5.0):
        world = load_world(KITCHEN, exclude=("panda0_",))
        ball = FlyingBall(world, mover=StraightMover())
        c = candidate_contacts(world, "hingeleftdoor", np.random.default_rng(0), 2, ball=ball)[0]
        config = PushConfig(turn_torque=torque)
        out = act(world, "hingeleftdoor", np.random.default_rng(1), config, ball=ball,
                  kind="pull", contact=c)  # fmt: skip
        tracks.append(out.q_true)
    assert np.ptp(tracks[0]) > 0.1
    np.testing.assert_array_equal(tracks[0], tracks[1])


def test_the_loop_offers_turns_and_predicts_them_likelier_than_a_pull():
    config = SceneWorldConfig(scene=str(KITCHEN), exclude=("panda0_",), planner="straight")
    env = make_environment(config, seed=0, run=0)
    belief = SceneBelief(env.names, EpisodeConfig(world=config).belief_config())
    actions = env.candidate_actions(belief)
    pull = ACTION_KINDS.index("pull")
    for name in KNOBS:
        i = env.names.index(name)
        rows = np.flatnonzero(actions.object == i)
        contacts = env._object_contacts(i)
        turn = [
            r for r in rows
            if actions.family[r] == 1 and contacts[env._contact_index[r]].turns
        ]  # fmt: skip
        out_of_face = [r for r in rows if actions.kind[r] == pull and actions.family[r] == 0]
        assert turn and out_of_face
        # The turn is the likeliest action on a knob; the pull out of its face is not.
        assert actions.p_move[turn].max() > actions.p_move[out_of_face].max()
        assert actions.p_move[rows].argmax() in [list(rows).index(r) for r in turn]


def test_a_knobs_turns_are_its_only_drags():
    t = np.array([0.0, 0.0, 1.0])
    face = dict(
        point_world=np.zeros(3), normal_world=np.array([0.0, -1.0, 0.0]),
        direction_world=np.array([0.3, 0.95, 0.0]), route=None,
    )  # fmt: skip
    out, _, drags = with_handle_pulls([Contact(**face, turns=(t, -t))])
    np.testing.assert_allclose([c.pull_world for c, dr in zip(out, drags, strict=True) if dr],
                               [t, -t])  # fmt: skip
    # Elsewhere an upright face is dragged along it, across and up and down.
    out, _, drags = with_handle_pulls([Contact(**face)])
    along = [c.pull_world for c, dr in zip(out, drags, strict=True) if dr]
    np.testing.assert_allclose(np.abs(along), [[1.0, 0.0, 0.0]] * 2 + [[0.0, 0.0, 1.0]] * 2,
                               atol=1e-12)  # fmt: skip


def test_a_turns_way_comes_from_the_knobs_axis_and_is_unknown_where_the_fit_is_off_it():
    from types import SimpleNamespace  # noqa: PLC0415

    config = SceneWorldConfig(scene=str(KITCHEN), exclude=("panda0_",), planner="straight")
    env = make_environment(config, seed=0, run=0)
    i = env.names.index("knob 2")
    centre, axis = _push.knob_axis(env.world, "knob 2")
    contact = next(c for c in env._object_contacts(i) if c.turns)
    senses = [replace(contact, pull_world=t) for t in contact.turns]
    revolute = 0

    def fitted(a):
        model = SimpleNamespace(axis=np.asarray(a, float), center=centre)
        env.tracks[i].last_fit = SimpleNamespace(models={"revolute": SimpleNamespace(model=model)})
        return [env._action_direction(i, c, "pull", revolute) for c in senses]

    torque = [np.cross(c.point_world - centre, c.pull_world) @ axis for c in senses]
    ways = fitted(axis)
    assert sorted(ways) == [-1.0, 1.0]
    np.testing.assert_array_equal(ways, np.sign(torque))
    np.testing.assert_array_equal(fitted(-axis), -np.sign(torque))  # the fit's sign is its own
    tilted = np.cos(np.radians(20)) * axis + np.sin(np.radians(20)) * np.cross(axis, [1, 0, 0])
    np.testing.assert_array_equal(fitted(tilted / np.linalg.norm(tilted)), ways)
    # A fit of a mere give into the stop, its axis across the knob's: no way known.
    across = np.cross(axis, [1.0, 0.0, 0.0])
    assert fitted(across / np.linalg.norm(across)) == [0.0, 0.0]
