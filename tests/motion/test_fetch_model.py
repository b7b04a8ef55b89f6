"""The Fetch model from the installed gymnasium-robotics package, and its collision checker."""

import numpy as np
import pytest

from dofscout.motion import ConfigSpace
from dofscout.motion.fetch import ARM_TUCK, CONFIG_JOINTS, FETCH_PREFIX, attach_fetch
from dofscout.motion.robot_checker import RobotChecker
from dofscout.worlds._mj import mujoco
from dofscout.worlds.build import mjspec_from_scene
from dofscout.worlds.spec import load_scene_spec
from dofscout.worlds.world import World, scene_path


@pytest.fixture(scope="module")
def fetch_world():
    spec = mjspec_from_scene(load_scene_spec(scene_path("apartment")))
    attach_fetch(spec)
    world = World(spec, name="apartment", source=scene_path("apartment"))
    m = world.model
    adr = [int(m.jnt_qposadr[mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, FETCH_PREFIX + j)])
           for j in CONFIG_JOINTS]  # fmt: skip
    body = [mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_BODY, int(b)) or "" for b in m.geom_bodyid]
    robot = [g for g in range(m.ngeom) if body[g].startswith(FETCH_PREFIX)]
    base = [g for g in robot if body[g] == FETCH_PREFIX + "robot0:base_link"]
    lo = np.array([-3.5, -3.0, -np.pi, 0.0386, -1.6056, -1.221, -np.pi, -2.251, -np.pi, -2.16,
                   -np.pi])  # fmt: skip
    hi = np.array([3.5, 3.0, np.pi, 0.3861, 1.6056, 1.518, np.pi, 2.251, np.pi, 2.16, np.pi])
    space = ConfigSpace(CONFIG_JOINTS, lo, hi, np.full(11, 0.01))
    return world, RobotChecker(world, space, adr, robot, base)


def test_robot_is_not_an_object_and_tuck_in_free_space_is_valid(fetch_world):
    world, checker = fetch_world
    assert not any(n.startswith(FETCH_PREFIX) for n in world.names)
    assert len(world.names) == 16
    q = np.array([0.0, -1.8, 0.0, 0.05, *ARM_TUCK])
    assert checker.valid(q)
    # Base inside the table: in collision.
    q_table = q.copy()
    q_table[:2] = [-1.2, -0.6]
    assert not checker.valid(q_table)


def test_clearance_gradient_matches_finite_differences(fetch_world):
    _, checker = fetch_world
    rng = np.random.default_rng(0)
    checked = 0
    for _ in range(200):
        q = rng.uniform(checker.space.lower, checker.space.upper)
        q[:3] = [0.0, -1.8, 0.0]
        c, g = checker.clearance_gradient(q, 0.1)
        if not 0.01 < c < 0.09:
            continue
        h = 1e-6
        fd = np.array([(checker.clearance(q + h * e, 0.1) - checker.clearance(q - h * e, 0.1))
                       / (2 * h) for e in np.eye(11)])  # fmt: skip
        # The nearest pair can switch within the step; most points agree closely.
        checked += int(np.abs(fd - g).max() < 0.02 * max(1.0, np.abs(fd).max()))
        if checked >= 5:
            break
    assert checked >= 5
