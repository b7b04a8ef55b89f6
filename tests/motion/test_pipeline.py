"""The planning pipeline on an analytic world: reasons, optimisation guarantees, timing limits."""

import numpy as np
import pytest

from dofscout.errors import PlanningError
from dofscout.motion import (
    PlannerConfig,
    optimise_path,
    path_length,
    plan_motion,
    resample,
    rrt_connect,
    shortcut,
    time_polyline,
    time_spline,
)

V = np.array([1.0, 0.5])
A = np.array([2.0, 1.0])


def _dense_ok(checker, q, margin):
    steps = np.abs(np.diff(q, axis=0)).max(axis=1)
    clear = min(checker.clearance(p, 1.0) for p in q)
    return steps.max() <= 0.01 + 1e-12, clear >= margin - 1e-12


def test_plan_goes_around_the_disc_and_keeps_every_guarantee(spheres_checker):
    rng = np.random.default_rng(1)
    start, goal = np.array([-1.2, 0.05]), np.array([1.2, -0.05])
    plan = plan_motion(spheres_checker, start, goal, rng, vmax=V, amax=A)
    q = plan.trajectory.q
    np.testing.assert_allclose(q[0], start)
    np.testing.assert_allclose(q[-1], goal)
    fine, clear = _dense_ok(spheres_checker, q, spheres_checker.margin)
    assert fine and clear
    # Around the disc: longer than the straight line, shorter than the raw RRT.
    assert path_length(plan.optimised) > 2.4
    assert plan.optimised_length <= path_length(plan.shortened) + 1e-9
    assert plan.min_clearance >= spheres_checker.margin


def test_optimisation_never_lengthens_and_keeps_the_margin(spheres_checker):
    rng = np.random.default_rng(2)
    for _ in range(8):
        start = np.array([-1.3, rng.uniform(-1.3, 1.3)])
        goal = np.array([1.3, rng.uniform(-1.3, 1.3)])
        raw = rrt_connect(spheres_checker, start, goal, rng)
        short = shortcut(spheres_checker, raw, rng)
        assert path_length(short) <= path_length(raw) + 1e-9
        opt = optimise_path(spheres_checker, short)
        assert path_length(opt) <= path_length(short) + 1e-9
        assert spheres_checker.path_clearance(opt) >= spheres_checker.margin


def test_optimisation_of_a_path_near_the_disc_keeps_the_guarantees(make_spheres):
    checker = make_spheres([[0.0, 0.0]], [0.5], [-2, -2], [2, 2])
    path = np.array([[-1.0, 0.0], [-0.6, 0.4], [-0.36, 0.4], [0.0, 0.51], [0.36, 0.4], [0.6, 0.4],
                     [1.0, 0.0]])  # fmt: skip
    path[:, 1] += 0.1
    assert checker.path_clearance(path) > checker.margin
    opt = optimise_path(checker, path)
    assert path_length(opt) <= path_length(path) + 1e-9
    assert checker.path_clearance(opt) >= checker.margin


def test_resample_keeps_the_polyline():
    path = np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 2.0]])
    r = resample(path, 0.1, 100)
    assert path_length(r) == pytest.approx(3.0)
    assert np.abs(np.diff(r, axis=0)).max() <= 0.1 + 1e-12
    for v in path:
        assert np.min(np.linalg.norm(r - v, axis=1)) < 1e-12


@pytest.mark.parametrize("timer", [time_spline, time_polyline])
def test_timing_respects_velocity_and_acceleration_limits(spheres_checker, timer):
    path = np.array([[-1.2, 0.0], [-0.5, 0.9], [0.5, 1.0], [1.2, 0.2]])
    path = resample(path, 0.1, 60) if timer is time_spline else path
    traj = timer(path, spheres_checker.space, V, A)
    assert traj is not None
    t, q = traj.t, traj.q
    assert np.all(np.diff(t) > 0)
    np.testing.assert_allclose(q[0], path[0])
    np.testing.assert_allclose(q[-1], path[-1], atol=1e-9)
    v = np.diff(q, axis=0) / np.diff(t)[:, None]
    # Finite differences of a limit-respecting motion: within a few percent.
    assert np.all(np.abs(v).max(axis=0) <= V * 1.05)
    assert np.abs(np.diff(q, axis=0)).max() <= 0.01 + 1e-9
    if timer is time_polyline:
        # Exact profile: the samples lie on the polyline and the time is the
        # sum of the trapezoids'.
        acc = np.diff(v, axis=0) / np.diff(t)[1:, None]
        assert np.all(np.abs(acc).max(axis=0) <= A * 1.05)


def test_unreachable_goals_give_reasons(spheres_checker):
    rng = np.random.default_rng(3)
    start = np.array([-1.2, 0.0])
    with pytest.raises(PlanningError) as exc:
        plan_motion(spheres_checker, start, np.array([0.0, 0.1]), rng, vmax=V, amax=A)
    assert exc.value.reason == "goal_in_collision"
    with pytest.raises(PlanningError) as exc:
        plan_motion(spheres_checker, start, np.array([3.0, 0.0]), rng, vmax=V, amax=A)
    assert exc.value.reason == "out_of_bounds"
    assert "q0=3.000" in str(exc.value)
    with pytest.raises(PlanningError) as exc:
        plan_motion(spheres_checker, np.array([0.0, 0.0]), start, rng, vmax=V, amax=A)
    assert exc.value.reason == "start_in_collision"


def test_an_enclosed_goal_times_out(make_spheres):
    # A ring of discs around the goal: no way in.
    angles = np.linspace(0.0, 2 * np.pi, 24, endpoint=False)
    ring = 0.6 * np.stack([np.cos(angles), np.sin(angles)], axis=1)
    checker = make_spheres(ring, np.full(24, 0.12), [-1.5, -1.5], [1.5, 1.5])
    rng = np.random.default_rng(4)
    with pytest.raises(PlanningError) as exc:
        plan_motion(checker, np.array([-1.3, -1.3]), np.zeros(2), rng, vmax=V, amax=A,
                    config=PlannerConfig(timeout=0.2))  # fmt: skip
    assert exc.value.reason == "timeout"


def test_a_start_slightly_in_collision_backs_out(spheres_checker):
    rng = np.random.default_rng(5)
    start = np.array([0.0, 0.498])  # 2 mm inside the disc
    plan = plan_motion(spheres_checker, start, np.array([1.2, -1.2]), rng, vmax=V, amax=A)
    np.testing.assert_allclose(plan.trajectory.q[0], start)
    assert min(spheres_checker.clearance(q, 1.0) for q in plan.trajectory.q[1:]) > -0.002
    assert spheres_checker.clearance(plan.trajectory.q[-1], 1.0) >= spheres_checker.margin
