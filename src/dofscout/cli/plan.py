"""``dofscout plan SCENE --agent ball|robot --to OBJECT``: plan a motion to a pre-contact pose."""

import argparse
import json
import sys
from pathlib import Path
from typing import Any

from dofscout.cli.arguments import seed

__all__ = ["register"]


def register(subparsers: "argparse._SubParsersAction[argparse.ArgumentParser]") -> None:
    """Add ``plan``."""
    p = subparsers.add_parser(
        "plan",
        help="plan a collision-free motion of the agent to a pre-contact pose of an object",
        description="Draw a random reachable contact point on OBJECT, plan the agent's motion "
        "there (RRT-Connect, shortcutting, optimisation, time parametrisation) and print the "
        "plan statistics: planning and optimisation time, path length before and after "
        "optimisation, minimum clearance, success.",
    )
    p.add_argument("scene", metavar="SCENE", help="shipped scene name, .toml or .xml file")
    p.add_argument("--agent", choices=("ball", "robot"), default="ball", help="the agent")
    p.add_argument("--to", required=True, metavar="OBJECT", help="object to approach")
    p.add_argument("--seed", type=seed, default=0, help="random seed (default 0)")
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.add_argument("--video", type=Path, default=None, help="video of the motion (.mp4, .gif)")
    p.set_defaults(func=_plan)


def _plan(args: argparse.Namespace) -> int:
    import numpy as np  # noqa: PLC0415  (heavy imports only when the command runs)

    from dofscout.cli.preflight import check_output_file  # noqa: PLC0415
    from dofscout.errors import ConfigError  # noqa: PLC0415

    if args.video is not None and args.video.suffix.lower() not in (".mp4", ".gif"):
        raise ConfigError(f"{args.video}: video format must be .mp4 or .gif")
    if args.video is not None:
        check_output_file(args.video, "--video")
    rng = np.random.default_rng(args.seed)
    if args.agent == "ball":
        stats, frames_of = _plan_ball(args, rng)
    else:
        stats, frames_of = _plan_robot(args, rng)
    if args.video is not None:
        frames_of(args.video)
        stats["video"] = str(args.video)
    if args.json:
        print(json.dumps(stats))
    else:
        for key, value in stats.items():
            shown = f"{value:.4g}" if isinstance(value, float) else value
            print(f"{key:18s} {shown}")
    return 0


def _plan_ball(args: argparse.Namespace, rng: Any) -> tuple[dict[str, Any], Any]:
    from dofscout.agents import FlyingBall, PushConfig, sample_contact  # noqa: PLC0415
    from dofscout.motion import OmplMover  # noqa: PLC0415
    from dofscout.worlds import load_world  # noqa: PLC0415

    world = load_world(args.scene)
    obj = world.object(args.to)
    contact = sample_contact(world, obj.name, rng, FlyingBall(world), PushConfig())
    assert contact.route is not None  # sample_contact draws only contacts with a route
    goal = contact.route[-1]
    mover = OmplMover(rng, strict=True)
    plan = mover.plan_motion(world, world.ball_home, goal)
    stats: dict[str, Any] = {"scene": world.name, "agent": "ball", "object": obj.name}
    stats.update(plan.stats())
    stats["goal"] = [round(float(x), 4) for x in goal]

    def write_video(path: Path) -> None:
        from dofscout.motion.video import write_motion_video  # noqa: PLC0415

        ball = FlyingBall(world)
        write_motion_video(world, plan.trajectory, ball.place, path)
        print(f"{path}: {plan.trajectory.duration:.2f} s of motion", file=sys.stderr)

    return stats, write_video


def _plan_robot(args: argparse.Namespace, rng: Any) -> tuple[dict[str, Any], Any]:
    import time  # noqa: PLC0415

    import numpy as np  # noqa: PLC0415

    from dofscout.agents.robot import RobotPusherAgent  # noqa: PLC0415
    from dofscout.motion.fetch_robot import load_fetch_world  # noqa: PLC0415

    world = load_fetch_world(args.scene)
    obj = world.object(args.to)
    agent = RobotPusherAgent(world, np.random.default_rng([args.seed, 1]))
    start = agent.robot.q
    t0 = time.perf_counter()
    contact = agent.sample_contact(obj.name, rng)
    ik_seconds = time.perf_counter() - t0
    plan = agent.plan_to(contact.q_pre)
    stats: dict[str, Any] = {"scene": world.name, "agent": "robot", "object": obj.name}
    stats.update(plan.stats())
    stats["ik_ms"] = 1e3 * ik_seconds
    stats["contact"] = [round(float(x), 4) for x in contact.point_world]
    stats["goal"] = [round(float(x), 4) for x in contact.q_pre]

    def write_video(path: Path) -> None:
        from dofscout.motion.video import write_motion_video  # noqa: PLC0415

        agent.robot.place(start)
        write_motion_video(world, plan.trajectory, agent.robot.place, path)
        print(f"{path}: {plan.trajectory.duration:.2f} s of motion", file=sys.stderr)

    return stats, write_video
