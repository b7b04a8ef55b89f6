"""The ball's planning space holds the scene as it is now: a door swung past its load-time box."""

import importlib

import numpy as np
import pytest
from safe_world import swing_door

from dofscout.agents import FlyingBall, PushConfig, candidate_contacts
from dofscout.motion import OmplMover, ball_space

_push = importlib.import_module("dofscout.agents.push")


def _entries(world, contacts, config):
    """Where each contact's straight approach starts: what the planner must reach."""
    out = []
    for c in contacts:
        goal = _push._precontact(world, c.point_world, c.normal_world, config)
        out.append(goal + c.approach_length(config) * c.normal_world)
    return out


def test_the_extent_holds_the_load_box_and_the_swung_door(safe):
    load = ball_space(safe)
    swing_door(safe, -1.75)
    lo, hi = safe.extent()
    door = safe.object("door")
    # The swung door reaches 0.3 m out of the load-time box on -x; the extent follows it.
    assert lo[0] < door.aabb_world[0, 0] - 0.3
    assert ball_space(safe).lower[0] < load.lower[0] - 0.3
    for o in safe.objects:
        assert np.all(lo <= o.aabb_world[0]) and np.all(hi >= o.aabb_world[1])
    safe.reset()
    np.testing.assert_allclose(ball_space(safe).lower, load.lower)
    np.testing.assert_allclose(ball_space(safe).upper, load.upper)


@pytest.mark.parametrize("q", [-1.75, -1.5, -1.0])
def test_every_contact_of_the_swung_door_is_inside_the_ball_space(safe, q):
    """The reproducer: 2 of 6 handle contacts at q = -1.75 lay outside the load-time space."""
    swing_door(safe, q)
    config = PushConfig()
    ball = FlyingBall(safe)
    contacts = candidate_contacts(safe, "door", np.random.default_rng(0), 6, ball=ball)
    space = ball_space(safe)
    assert all(space.contains(e) for e in _entries(safe, contacts, config))


def test_the_planner_reaches_a_handle_contact_beyond_the_load_box(safe):
    load = ball_space(safe)
    swing_door(safe, -1.75)
    config = PushConfig()
    ball = FlyingBall(safe, mover=OmplMover(np.random.default_rng(1)))
    contacts = candidate_contacts(safe, "door", np.random.default_rng(0), 6, ball=ball)
    beyond = [
        c for c, e in zip(contacts, _entries(safe, contacts, config), strict=True)
        if not load.contains(e)
    ]  # fmt: skip
    assert beyond, "the door at -1.75 rad should reach out of the load-time space"
    c = beyond[0]
    goal = _push._precontact(safe, c.point_world, c.normal_world, config)
    assert ball.route(goal, c.normal_world, config.approach) is not None
