"""The flying ball's planner in `apartment`: 50 pre-contact queries, unreachable goals."""

import numpy as np
import pytest

from dofscout.agents import FlyingBall, PushConfig, sample_contact, sphere_clearance
from dofscout.errors import PlanningError
from dofscout.motion import BallChecker, OmplMover, path_length
from dofscout.worlds import load_world


@pytest.fixture(scope="module")
def apartment():
    return load_world("apartment")


def _queries(world, rng, n):
    """Reachable pre-contact points: the push's own contact sampling (straight legs free)."""
    ball = FlyingBall(world)
    config = PushConfig()
    names = world.names
    goals = []
    for _ in range(n):
        contact = sample_contact(world, names[int(rng.integers(len(names)))], rng, ball, config)
        goals.append(contact.route[-1])
    return goals


def test_fifty_pre_contact_queries_succeed_collision_free(apartment):
    rng = np.random.default_rng(11)
    goals = _queries(apartment, rng, 50)
    mover = OmplMover(np.random.default_rng(12))
    start = apartment.ball_home.copy()
    ok = 0
    for goal in goals:
        try:
            plan = mover.plan_motion(apartment, start, goal)
        except PlanningError:
            continue
        ok += 1
        q = plan.trajectory.q
        np.testing.assert_allclose(q[[0, -1]], [start, goal], atol=1e-9)
        # Fine re-check: steps of at most 1 cm, each sample free by the
        # world's own distance query (independent of the planner's checker).
        assert np.abs(np.diff(q, axis=0)).max() <= 0.01 + 1e-9
        clear = min(sphere_clearance(apartment, p, cap=0.05) for p in q)
        assert clear >= mover.margin - 1e-9
        assert plan.min_clearance >= mover.margin - 1e-9
        assert plan.optimised_length <= path_length(plan.shortened) + 1e-9
        assert path_length(plan.shortened) <= plan.raw_length + 1e-9
        start = goal
    assert ok >= 48  # >= 95 % of 50


def test_mover_drives_the_ball_and_reports_travel_time(apartment):
    apartment.reset()
    ball = FlyingBall(apartment, mover=OmplMover(np.random.default_rng(0)))
    # Beside the table, low down.
    goal = np.array([-1.2, -1.1, 0.3])
    path = ball.plan(goal)
    assert path.reached
    # Limits are per axis: the speed is at most sqrt(3) times the limit.
    assert path.duration >= path.length / (np.sqrt(3) * ball.mover.max_speed) - 1e-9
    ball.move_to(goal)
    np.testing.assert_allclose(ball.position, goal, atol=1e-9)
    apartment.reset()


def test_unreachable_goals_raise_with_reason(apartment):
    mover = OmplMover(np.random.default_rng(0), strict=True)
    home = apartment.ball_home
    cases = {
        "goal_in_collision": [-0.35, 2.5, 1.2],  # inside the back wall
        "out_of_bounds": [0.0, 0.0, 10.0],  # above the scene
    }
    for reason, goal in cases.items():
        with pytest.raises(PlanningError) as exc:
            mover.plan(apartment, home, np.array(goal))
        assert exc.value.reason == reason
    with pytest.raises(PlanningError) as exc:
        mover.plan(apartment, np.array([-1.2, -0.6, 0.375]), home)  # in the table's middle
    assert exc.value.reason == "start_in_collision"
    lenient = OmplMover(np.random.default_rng(0))
    path = lenient.plan(apartment, home, np.array([-0.35, 2.5, 1.2]))
    assert not path.reached and path.error.reason == "goal_in_collision"


def test_checker_matches_the_worlds_distance_query(apartment):
    checker = BallChecker(apartment)
    rng = np.random.default_rng(3)
    pts = rng.uniform(checker.space.lower, checker.space.upper, size=(300, 3))
    mine = np.array([checker.clearance(p, 0.3) for p in pts])
    ref = np.array([min(sphere_clearance(apartment, p, cap=0.3), 0.3) for p in pts])
    np.testing.assert_allclose(mine, ref, atol=1e-9)
    # Gradients against central differences where the distance is smooth.
    for p in pts[(mine > 0.01) & (mine < 0.29)][:30]:
        c, g = checker.clearance_gradient(p, 0.3)
        fd = [(checker.clearance(p + h, 0.3) - checker.clearance(p - h, 0.3)) / 2e-6
              for h in np.eye(3) * 1e-6]  # fmt: skip
        np.testing.assert_allclose(g, fd, atol=1e-4)
