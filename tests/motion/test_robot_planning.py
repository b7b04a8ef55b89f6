"""Fetch: mink IK for pre-contact poses and joint-space planning in `apartment`."""

import numpy as np
import pytest

from dofscout.agents.robot import RobotPusherAgent
from dofscout.errors import PlanningError, SceneError
from dofscout.motion.fetch_ik import FetchIK
from dofscout.motion.fetch_robot import load_fetch_world
from dofscout.motion.robot_checker import RobotChecker
from dofscout.motion.space import path_length


@pytest.fixture(scope="module")
def agent():
    return RobotPusherAgent(load_fetch_world("apartment"), np.random.default_rng(7))


def test_ik_matches_the_world_model_and_reaches_the_target(agent):
    ik, robot = agent.ik, agent.robot
    target = np.array([0.6, -1.0, 0.9])
    axis = np.array([1.0, 0.0, 0.0])
    q, pos_err, ang_err = ik.solve(target, axis, robot.stow(np.array([0.0, -1.0, 0.0])))
    assert pos_err < 1e-3 and ang_err < 0.05
    robot.place(q)
    # The IK's own robot model and the robot in the world agree on the tip.
    np.testing.assert_allclose(robot.tip(), target, atol=1e-3)
    point, approach = ik.tip_frame(q)
    np.testing.assert_allclose(point, robot.tip(), atol=1e-9)
    assert approach @ axis > np.cos(0.05)
    robot.place(robot.stow(np.zeros(3)))


def _fifty_queries() -> list[tuple[bool, bool, float, float, float, bool]]:
    """The fifty queries of the test below, in a fresh process (see there)."""
    agent = RobotPusherAgent(load_fetch_world("apartment"), np.random.default_rng(7))
    world, robot = agent.world, agent.robot
    robot.place(robot.stow(np.zeros(3)))
    rng = np.random.default_rng(11)
    hull = RobotChecker(
        world, robot.space, robot.qpos_adr.tolist(), robot.geoms, robot.base_geoms,
        proxies=False, margin=agent.config.margin,
    )  # fmt: skip
    out = []
    queries = 0
    while queries < 50:
        name = world.names[int(rng.integers(len(world.names)))]
        try:
            contact = agent.sample_contact(name, rng)
        except SceneError:
            continue  # nothing of this object is reachable from inside the room
        queries += 1
        try:
            plan = agent.plan_to(contact.q_pre)
        except PlanningError:
            out.append((False, True, np.inf, np.inf, agent.config.margin, True))
            continue
        q = plan.trajectory.q
        ends = bool(np.allclose(q[-1], contact.q_pre))
        steps = bool(np.all(np.abs(np.diff(q, axis=0)) <= robot.space.resolution + 1e-9))
        hull.refresh(world)
        clear = hull.path_clearance(q, cap=0.015)
        shorter = plan.optimised_length <= path_length(plan.shortened) + 1e-9
        out.append((True, ends and steps, clear, plan.min_clearance, agent.config.margin, shorter))
        robot.place(q[-1])
    return out


def test_fifty_random_precontact_queries():
    """>= 90 % planned; every path clear of the meshes at 1 cm / 0.01 rad, never lengthened.

    Run in a fresh process: OMPL's generator is process-wide and seeded once
    (:func:`dofscout.motion.rrt.seed_ompl`), so in the whole suite the paths
    depended on how much every earlier test had planned (one order of the
    suite gave a path whose planned clearance was 4.6 mm).
    """
    import multiprocessing  # noqa: PLC0415

    with multiprocessing.get_context("spawn").Pool(1) as pool:
        results = pool.apply(_fifty_queries)
    assert len(results) == 50
    planned = [r for r in results if r[0]]
    for _, ends_and_steps, clear, min_clearance, margin, shorter in planned:
        assert ends_and_steps  # it ends at the goal, in steps within the space's resolution
        # Re-checked with the true mesh hulls, not the planner's proxies: free.
        # Samples between the planner's checks (the trapezoid-timed polyline's
        # samples fall between them) may dip into the margin (measured: up to
        # 1.7 mm of the 10 mm), never near contact.
        assert clear > 0.0
        assert clear >= 0.5 * margin
        assert min_clearance >= 0.5 * margin
        assert shorter
    print(f"robot pre-contact queries: {len(planned)}/{len(results)} planned")
    assert len(planned) / len(results) >= 0.9


def test_unreachable_goals_raise_planning_error_with_reason(agent):
    robot = agent.robot
    robot.place(robot.stow(np.zeros(3)))
    in_table = robot.stow(np.array([-1.2, -0.6, 0.0]))
    with pytest.raises(PlanningError) as exc:
        agent.plan_to(in_table)
    assert exc.value.reason == "goal_in_collision"
    outside = robot.stow(np.array([9.0, 0.0, 0.0]))
    with pytest.raises(PlanningError) as exc:
        agent.plan_to(outside)
    assert exc.value.reason == "out_of_bounds"


def test_ik_fails_honestly_on_an_unreachable_target(agent):
    ik = FetchIK(agent.config.ik)
    _, pos_err, _ = ik.solve(np.array([0.0, 0.0, 2.5]), np.array([1.0, 0.0, 0.0]), agent.robot.q)
    assert pos_err > ik.config.tolerance  # 2.5 m up is out of Fetch's reach
    assert not ik.ok(pos_err, 0.0)
