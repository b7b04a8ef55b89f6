"""Motion-planning benchmark: random reachable pre-contact queries in `apartment`.

Prints one JSON line per agent with ``--json``: success rate, planning and
optimisation times (median, p95) and the optimised-over-raw path length ratio.
The robot (Fetch) plans from each pre-contact pose to the next one; its line
adds the median wall time of finding a reachable contact (``ik_ms_median``:
ray casts, mink IK and collision checks).
"""

import argparse
import json
import time

import numpy as np

from dofscout.agents import FlyingBall, PushConfig, sample_contact
from dofscout.errors import PlanningError
from dofscout.motion import OmplMover
from dofscout.worlds import load_world


def _row(
    agent: str,
    *,
    queries: int,
    ok: int,
    plan_ms: list[float],
    opt_ms: list[float],
    ratios: list[float],
) -> dict[str, object]:
    """The benchmark's JSON line for one agent."""
    return {
        "agent": agent,
        "queries": queries,
        "success_rate": ok / queries,
        "plan_ms_median": float(np.median(plan_ms)),
        "plan_ms_p95": float(np.percentile(plan_ms, 95)),
        "optimise_ms_median": float(np.median(opt_ms)) if opt_ms else None,
        "path_length_ratio": float(np.mean(ratios)) if ratios else None,
    }  # fmt: skip


def _timed_row(agent: str, goals: list, plan_to) -> dict[str, object]:
    """Plan to each goal in turn (``plan_to`` moves on after a success) and time it."""
    plan_ms, opt_ms, ratios, ok = [], [], [], 0
    for goal in goals:
        t0 = time.perf_counter()
        try:
            plan = plan_to(goal)
        except PlanningError:
            plan_ms.append(1e3 * (time.perf_counter() - t0))
            continue
        ok += 1
        plan_ms.append(1e3 * plan.plan_seconds)
        opt_ms.append(1e3 * plan.optimise_seconds)
        ratios.append(plan.optimised_length / max(plan.raw_length, 1e-12))
    return _row(agent, queries=len(goals), ok=ok, plan_ms=plan_ms, opt_ms=opt_ms, ratios=ratios)


def bench_ball(queries: int, seed: int) -> dict[str, object]:
    world = load_world("apartment")
    rng = np.random.default_rng(seed)
    ball, config = FlyingBall(world), PushConfig()
    goals = [
        sample_contact(
            world, world.names[int(rng.integers(len(world.names)))], rng, ball, config
        ).route[-1]
        for _ in range(queries)
    ]
    mover = OmplMover(np.random.default_rng(seed + 1))
    # Warm-up: compiled kernels and lazy imports load on the first plan.
    mover.plan_motion(world, world.ball_home, goals[0])
    start = [world.ball_home.copy()]

    def plan_from_last(goal):
        plan = mover.plan_motion(world, start[0], goal)
        start[0] = goal
        return plan

    return _timed_row("ball", goals, plan_from_last)


def bench_robot(queries: int, seed: int) -> dict[str, object]:
    from dofscout.agents.robot import RobotPusherAgent  # noqa: PLC0415  (loads mink)
    from dofscout.errors import SceneError  # noqa: PLC0415
    from dofscout.motion.fetch_robot import load_fetch_world  # noqa: PLC0415

    world = load_fetch_world("apartment")
    agent = RobotPusherAgent(world, np.random.default_rng(seed + 1))
    rng = np.random.default_rng(seed)
    goals, ik_ms = [], []
    while len(goals) < queries:
        name = world.names[int(rng.integers(len(world.names)))]
        t0 = time.perf_counter()
        try:
            goals.append(agent.sample_contact(name, rng).q_pre)
        except SceneError:
            continue  # no face of this object is reachable from inside the room
        ik_ms.append(1e3 * (time.perf_counter() - t0))
    robot = agent.robot
    start = robot.stow(np.zeros(3))
    robot.place(start)
    agent.plan_to(goals[0])  # warm-up: lazy imports
    robot.place(start)

    def plan_and_move(goal):
        plan = agent.plan_to(goal)
        robot.place(goal)
        return plan

    return {
        **_timed_row("robot", goals, plan_and_move),
        "ik_ms_median": float(np.median(ik_ms)),
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--json", action="store_true", help="print JSON lines")
    parser.add_argument("--queries", type=int, default=100, help="queries per agent")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--agent", choices=("ball", "robot", "both"), default="both")
    args = parser.parse_args()
    rows = []
    if args.agent in ("ball", "both"):
        rows.append(bench_ball(args.queries, args.seed))
    if args.agent in ("robot", "both"):
        rows.append(bench_robot(args.queries, args.seed))
    for row in rows:
        print(json.dumps(row) if args.json else row)


if __name__ == "__main__":
    main()
