"""The flying ball and the push: outcomes, geometry of the observed tracks, timing."""

import dataclasses

import numpy as np
import pytest

from dofscout.agents import FlyingBall, Mover, Path, PushConfig, StraightMover, push
from dofscout.agents.motion import sphere_clearance
from dofscout.errors import ConfigError, SceneError
from dofscout.worlds import load_world

SEEDS = range(20)
SIGMA = PushConfig().position_noise


@pytest.fixture(scope="module")
def world():
    return load_world("apartment")


def _pushes(world, name):
    out = []
    for seed in SEEDS:
        world.reset()
        out.append(push(world, name, np.random.default_rng(seed)))
    return out


@pytest.fixture(scope="module")
def joint_pushes(world):
    names = [n for n, gt in world.truth.items() if gt.kind in ("revolute", "prismatic")]
    return {n: _pushes(world, n) for n in names}


def test_static_objects_do_not_move(world):
    for name, gt in world.truth.items():
        if gt.kind != "static":
            continue
        moved = [it.moved for it in _pushes(world, name)]
        assert sum(moved) <= 1, name


def test_every_door_and_drawer_moves(joint_pushes):
    assert len(joint_pushes) == 6
    for name, pushes in joint_pushes.items():
        assert sum(it.moved for it in pushes) >= 19, name


def test_door_positions_lie_on_a_circle_about_the_hinge(world, joint_pushes):
    for name in ("door_left", "door_right", "door_side"):
        gt = world.truth[name]
        radius0 = np.linalg.norm(world.object(name).p_world[:2] - gt.anchor_world[:2])
        swept = 0.0
        for it in joint_pushes[name]:
            r = np.linalg.norm(it.p_world[:, :2] - gt.anchor_world[:2], axis=1)
            # Radial and height errors are pure noise: sd SIGMA each; 5 sigma bound.
            assert np.all(np.abs(r - radius0) < 5 * SIGMA), name
            assert np.all(np.abs(it.p_world[:, 2] - world.object(name).p_world[2]) < 5 * SIGMA)
            assert 0.5 * SIGMA < np.std(r - radius0) < 1.5 * SIGMA
            # The observed angle about the hinge follows the true joint coordinate.
            rel = it.p_world[:, :2] - gt.anchor_world[:2]
            angle = np.unwrap(np.arctan2(rel[:, 1], rel[:, 0]))
            assert np.all(
                np.abs((angle - angle[0]) - (it.q_true - it.q_true[0])) < 5 * SIGMA / radius0 * 2
            )
            swept = max(swept, float(np.ptp(it.q_true)))
        assert swept > 0.3, name  # some push swings it far


def test_drawer_positions_lie_on_a_line_along_the_axis(world, joint_pushes):
    for name in ("drawer_low", "drawer_high", "sliding_door"):
        gt = world.truth[name]
        p0 = world.object(name).p_world
        for it in joint_pushes[name]:
            rel = it.p_world - p0
            along = rel @ gt.axis_world
            off = rel - np.outer(along, gt.axis_world)
            assert np.all(np.linalg.norm(off, axis=1) < 6 * SIGMA), name
            np.testing.assert_allclose(along, it.q_true, atol=5 * SIGMA)


def test_interaction_fields(world, joint_pushes):
    config = PushConfig()
    for pushes in joint_pushes.values():
        for it in pushes:
            n = len(it.t)
            assert it.t[0] == 0.0
            np.testing.assert_allclose(np.diff(it.t), 1 / config.sensor_rate, rtol=1e-9)
            assert it.p_world.shape == (n, 3)
            assert it.quat_world.shape == (n, 4)
            np.testing.assert_allclose(np.linalg.norm(it.quat_world, axis=1), 1.0, atol=1e-12)
            assert np.all(it.quat_world[:, 3] >= 0)
            assert it.q_true is not None and it.q_true.shape == (n,)
            assert it.push_duration == pytest.approx(config.duration)
            assert np.linalg.norm(it.force_world) == pytest.approx(config.force)
            assert it.sim_seconds > it.t[-1]
            assert it.t[-1] <= config.timeout + 1e-9
    it = _pushes(world, "table")[0]
    assert it.q_true is None


def test_force_points_at_the_centre_of_mass(world):
    world.reset()
    it = push(world, "drawer_low", np.random.default_rng(3))
    com = world.object("drawer_low").p_world  # a uniform box: frame at the centre of mass
    to_com = com - it.contact_world
    np.testing.assert_allclose(
        it.force_world / np.linalg.norm(it.force_world), to_com / np.linalg.norm(to_com), atol=1e-9
    )


def test_after_the_push_the_object_is_free(world):
    world.reset()
    it = push(world, "door_left", np.random.default_rng(5))
    assert it.moved
    assert np.all(world.data.xfrc_applied == 0.0)
    # The ball waits away from every geom: no contact lingers.
    assert sphere_clearance(world, FlyingBall(world).position) > 0.0
    assert world.data.ncon == 0 or all(
        world.effector_body
        not in (world.model.geom_bodyid[c.geom1], world.model.geom_bodyid[c.geom2])
        for c in world.data.contact
    )


def test_state_persists_across_pushes(world):
    world.reset()
    push(world, "door_left", np.random.default_rng(1))
    q = world.joint_q("door_left")
    assert q is not None and abs(q) > 1e-3
    it = push(world, "drawer_low", np.random.default_rng(2))
    assert world.joint_q("door_left") == pytest.approx(q, abs=1e-6)  # soft friction: creep only
    assert it.q_true is not None


def test_same_seed_same_interaction(world):
    runs = []
    for _ in range(2):
        world.reset()
        runs.append(push(world, "sliding_door", np.random.default_rng(11)))
    a, b = runs
    np.testing.assert_array_equal(a.p_world, b.p_world)
    np.testing.assert_array_equal(a.quat_world, b.quat_world)
    assert a.sim_seconds == b.sim_seconds


def test_config_and_names_are_checked(world):
    with pytest.raises(ConfigError, match="PushConfig.force"):
        PushConfig(force=0.0)
    with pytest.raises(ConfigError, match="moved_alpha"):
        PushConfig(moved_alpha=1.5)
    with pytest.raises(SceneError, match="unknown object 'fridge'"):
        push(world, "fridge", np.random.default_rng(0))


def test_a_weak_push_does_not_move_a_door(world):
    weak = dataclasses.replace(PushConfig(), force=1.0)
    moved = []
    for seed in range(5):
        world.reset()
        moved.append(push(world, "door_right", np.random.default_rng(seed), weak).moved)
    assert not any(moved)  # 1 N at < 0.5 m cannot beat 1 N m of friction


def test_straight_mover_stops_before_a_wall(world):
    world.reset()
    ball = FlyingBall(world)
    start = np.array([-0.35, 1.5, 1.0])  # in front of the back wall's middle
    ball.place(start)
    seconds = ball.move_to([-0.35, 3.5, 1.0])  # through the wall
    stop = ball.position
    assert stop[1] < 2.45 - world.ball_radius + 1e-9  # the wall's face
    assert stop[1] > 2.45 - world.ball_radius - 0.02  # but close to it
    assert 0.0 <= sphere_clearance(world, stop) < 0.02
    assert seconds == pytest.approx(np.linalg.norm(stop - start) / ball.speed)
    seconds = ball.move_to([-0.35, 0.5, 1.0])  # open space: all the way
    np.testing.assert_allclose(ball.position, [-0.35, 0.5, 1.0])


class _Recorder(Mover):
    """A mover that flies straight through everything and records each request."""

    def __init__(self):
        self.calls = 0

    def plan(self, world, start, goal):
        self.calls += 1
        return Path(np.stack([start, goal]), True)


def test_the_mover_is_replaceable(world):
    world.reset()
    mover = _Recorder()
    ball = FlyingBall(world, mover=mover)
    push(world, "box", np.random.default_rng(0), ball=ball)
    assert mover.calls >= 4  # lift, over, down, in
    assert isinstance(FlyingBall(world).mover, StraightMover)


def test_wall_and_door():
    small = load_world("wall-and-door")
    assert sum(it.moved for it in _pushes(small, "door")) >= 19
    assert sum(it.moved for it in _pushes(small, "wall")) <= 1
