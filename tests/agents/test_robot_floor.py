"""Where the robot base may stand: the footprint of the objects, or open floor beside furniture."""

import warnings
from pathlib import Path

import numpy as np
import pytest

from dofscout.agents.robot import RobotConfig, make_robot_pusher
from dofscout.errors import DofscoutWarning
from dofscout.motion.planner import PlannerConfig
from dofscout.worlds import load_world

ROBOSUITE = Path(__file__).parents[1] / "worlds/fixtures/foreign/robosuite_door/door_arena.xml"


@pytest.fixture(scope="module")
def robosuite():
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", DofscoutWarning)
        world = load_world(ROBOSUITE, exclude=("robot0_",))
    # A planner given time under load: a timed-out plan draws another contact.
    config = RobotConfig(planner=PlannerConfig(timeout=10.0))
    pusher, _ = make_robot_pusher(world, rng=np.random.default_rng(0), config=config)
    return world, pusher


def test_a_door_on_a_robosuite_table_is_reached_from_the_floor_beside_the_table(robosuite):
    # The table and the door standing on it fill the objects' footprint: the
    # robot stood in a 17 cm strip beside the table and every action failed
    # (no collision-free arm configuration, no path: 12 of 12 eig steps, then
    # every object unreachable).
    world, pusher = robosuite
    footprint = world.extent()[:, :2]
    space = pusher.agent.robot.space
    assert np.all(space.lower[:2] <= footprint[0] - 0.9)
    assert np.all(space.upper[:2] >= footprint[1] + 0.9)
    # Each action is carried out (none raises); most move the door (a pull
    # where it pulls the door shut against its stop need not).
    moved = [
        pusher("Door_panel_leaf", np.random.default_rng(seed), kind=kind).moved
        for seed in (0, 1)
        for kind in ("push", "pull")
    ]
    assert sum(moved) >= 3


def test_a_room_with_walls_keeps_the_robot_within_them():
    world = load_world("apartment")
    pusher, _ = make_robot_pusher(world, rng=np.random.default_rng(0))
    space = pusher.agent.robot.space
    footprint = world.extent()[:, :2]
    assert pusher.agent.robot.pad == 0.0
    assert np.allclose(space.lower[:2], footprint[0]) and np.allclose(space.upper[:2], footprint[1])
