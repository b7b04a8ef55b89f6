"""Fetch's base space holds the objects where they are now, not only where they were loaded."""

import warnings
from pathlib import Path

import numpy as np
import pytest

from dofscout.errors import DofscoutWarning
from dofscout.motion.fetch_robot import FetchRobot, load_fetch_world
from dofscout.worlds._mj import mujoco

SAFE = Path(__file__).parents[1] / "worlds/fixtures/foreign/safe_description/urdf/safe.urdf"


@pytest.fixture(scope="module")
def safe():
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", DofscoutWarning)
        return load_fetch_world(str(SAFE))


def _swing(world, q):
    m = world.model
    j = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, "door_hinge")
    world.data.qpos[m.jnt_qposadr[j]] = q
    mujoco.mj_forward(m, world.data)


def _box_now(world, name):
    """Shape (2, 3): the object's geoms' world box in the current state."""
    m, d = world.model, world.data
    boxes = []
    for g in world.object(name).geoms:
        rot = d.geom_xmat[g].reshape(3, 3)
        c = d.geom_xpos[g] + rot @ m.geom_aabb[g, :3]
        h = np.abs(rot) @ m.geom_aabb[g, 3:]
        boxes.append((c - h, c + h))
    return np.array([np.min([b[0] for b in boxes], 0), np.max([b[1] for b in boxes], 0)])


def test_at_load_the_base_box_is_the_objects_footprint(safe):
    _swing(safe, 0.0)
    robot = FetchRobot(safe, pad=0.25)
    lo = np.min([o.aabb_world[0, :2] for o in safe.objects], axis=0) - 0.25
    hi = np.max([o.aabb_world[1, :2] for o in safe.objects], axis=0) + 0.25
    np.testing.assert_allclose(robot.space.lower[:2], lo, atol=1e-9)
    np.testing.assert_allclose(robot.space.upper[:2], hi, atol=1e-9)


@pytest.mark.parametrize("q", [-1.75, -1.0])
def test_a_door_swung_beyond_the_footprint_is_within_the_planned_space(safe, q):
    _swing(safe, 0.0)
    robot = FetchRobot(safe, pad=0.0)
    before = robot.checker()
    _swing(safe, q)
    door = _box_now(safe, "door")
    # The swung door reaches beyond where the scene was loaded ...
    assert door[0, 0] < robot.space.lower[0] - 0.1
    checker = robot.checker()
    # ... and the space the planner searches now holds it, in the checker too.
    assert checker is before and checker.space is robot.space
    assert np.all(robot.space.lower[:2] <= door[0, :2] + 1e-9)
    assert np.all(robot.space.upper[:2] >= door[1, :2] - 1e-9)
    stand = robot.stow(np.array([door[0, 0], 0.5 * (door[0, 1] + door[1, 1]), 0.0]))
    assert robot.space.contains(stand)
    # Closing the door again keeps the room: where the robot stood stays in the space.
    _swing(safe, 0.0)
    robot.checker()
    assert robot.space.contains(stand)
    _swing(safe, 0.0)
