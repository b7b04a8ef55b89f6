"""The Fetch model from the installed gymnasium-robotics package, its proxies and its checker."""

import numpy as np
import pytest

from dofscout.errors import ConfigError
from dofscout.motion.fetch import FETCH_PREFIX
from dofscout.motion.fetch_robot import FetchRobot, has_fetch, load_fetch_world, wrap_angles
from dofscout.motion.proxies import fit_proxy
from dofscout.motion.robot_checker import RobotChecker
from dofscout.worlds import load_world
from dofscout.worlds._mj import mujoco

_CAPSULE = int(mujoco.mjtGeom.mjGEOM_CAPSULE)


@pytest.fixture(scope="module")
def fetch():
    world = load_fetch_world("apartment")
    robot = FetchRobot(world)
    hull = RobotChecker(
        world, robot.space, robot.qpos_adr.tolist(), robot.geoms, robot.base_geoms, proxies=False
    )
    return world, robot, robot.checker(), hull


def _free_postures(robot, rng, n):
    """Random arm postures with the base in the open middle of the room."""
    q = rng.uniform(robot.space.lower, robot.space.upper, size=(n, robot.space.dim))
    q[:, :2] = [0.0, -1.8]
    return q


def test_robot_is_not_an_object_and_stow_in_free_space_is_valid(fetch):
    world, robot, checker, _ = fetch
    assert has_fetch(world)
    assert not any(n.startswith(FETCH_PREFIX) for n in world.names)
    assert len(world.names) == 16
    q = robot.stow(np.array([0.0, -1.8, 0.3]))
    assert checker.valid(q)
    q_table = q.copy()
    q_table[:2] = [-1.2, -0.6]  # the base inside the table
    assert not checker.valid(q_table)
    # The base's footprint is the objects' box.
    assert robot.space.lower[0] == pytest.approx(-3.05) and robot.space.upper[1] == pytest.approx(
        2.55
    )


def test_world_without_robot_is_unchanged_and_refused():
    world = load_world("apartment")
    assert not has_fetch(world)
    assert world.model.nq == 6  # the six doors and drawers only
    with pytest.raises(ConfigError, match="no Fetch robot"):
        FetchRobot(world)


def test_place_sets_the_configuration_and_moves_the_tip(fetch):
    world, robot, _, _ = fetch
    q = robot.stow(np.array([0.5, -1.0, 0.0]))
    robot.place(q)
    np.testing.assert_allclose(robot.q, q)
    tip = robot.tip()
    q2 = q.copy()
    q2[0] += 0.3
    robot.place(q2)
    np.testing.assert_allclose(robot.tip() - tip, [0.3, 0.0, 0.0], atol=1e-9)


def test_wrap_angles_only_touches_continuous_joints():
    q = np.full(11, 4.0)
    w = wrap_angles(q)
    assert np.all(w[[2, 6, 8, 10]] == pytest.approx(4.0 - 2 * np.pi))
    assert np.all(w[[0, 1, 3, 4, 5, 7, 9]] == 4.0)


def test_fit_proxy_encloses_every_vertex():
    rng = np.random.default_rng(3)
    for _ in range(20):
        v = rng.normal(size=(200, 3)) * rng.uniform(0.01, 0.3, size=3)
        p = fit_proxy(v)
        rot = np.zeros(9)
        mujoco.mju_quat2Mat(rot, p.quat)
        local = (v - p.pos) @ rot.reshape(3, 3)  # into the proxy's frame
        if p.type == _CAPSULE:
            r, h = p.size[0], p.size[1]
            z = np.clip(local[:, 2], -h, h)
            inside = np.linalg.norm(local - np.stack([0 * z, 0 * z, z], 1), axis=1) <= r + 1e-9
        else:
            inside = np.all(np.abs(local) <= p.size + 1e-9, axis=1)
        assert inside.all()
        assert p.volume <= 8 * np.prod(0.5 * np.ptp(v, axis=0)) + 1e-12


def test_proxies_are_conservative(fetch):
    _, robot, checker, hull = fetch
    rng = np.random.default_rng(0)
    qs = _free_postures(robot, rng, 300)
    proxy_c = np.array([checker.clearance(q, 0.05) for q in qs])
    hull_c = np.array([hull.clearance(q, 0.05) for q in qs])
    # Proxies enclose the meshes: never farther from anything than the meshes.
    assert np.all(proxy_c <= hull_c + 1e-6)
    assert np.mean(proxy_c >= 0.01) > 0.3  # and not so fat that nothing is free


def test_clearance_gradient_matches_finite_differences(fetch):
    _, robot, checker, _ = fetch
    rng = np.random.default_rng(0)
    checked = 0
    for q in _free_postures(robot, rng, 300):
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


def test_checker_refresh_follows_the_world(fetch):
    world, robot, _, _ = fetch
    door = world.model.jnt_qposadr[world.truth["door_left"].joint]
    # Tip right in front of the closed door_left, then the door swings into the room.
    q = robot.stow(np.array([-1.4, 1.95, np.pi / 2]))
    c_closed = robot.checker().clearance(q, 0.1)
    saved = world.data.qpos[door]
    world.data.qpos[door] = -0.5
    mujoco.mj_kinematics(world.model, world.data)
    c_open = robot.checker().clearance(q, 0.1)
    world.data.qpos[door] = saved
    mujoco.mj_kinematics(world.model, world.data)
    assert c_open < c_closed
