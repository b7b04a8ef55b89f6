"""``dofscout push SCENE OBJECT``: push or pull one object once, write its observed trajectory."""

import argparse
import sys
from pathlib import Path

from dofscout.cli.arguments import add_keep_robots, seed

__all__ = ["register"]


def register(subparsers: "argparse._SubParsersAction[argparse.ArgumentParser]") -> None:
    """Add ``push``."""
    p = subparsers.add_parser(
        "push",
        help="push or pull one object (flying ball or robot) and write the observed trajectory",
        description="Act on OBJECT of SCENE once at a random reachable surface point: push "
        "(a fixed force towards its centre of mass) or pull (grip the surface by suction "
        "and pull out along its normal) for the action's duration, and write the noisy "
        "pose trajectory as text: 't x y z qx qy qz qw' per line after '#' header lines.",
    )
    p.add_argument("scene", metavar="SCENE", help="shipped scene name, .toml or .xml file")
    p.add_argument("object", metavar="OBJECT", help="object name (see `dofscout scene check`)")
    p.add_argument("--agent", choices=("ball", "robot"), default="ball",
                   help="who pushes: the flying ball or the Fetch robot")  # fmt: skip
    p.add_argument("--kind", default="push", metavar="push|pull",
                   help="the action: push (default, the paper's) or pull")  # fmt: skip
    p.add_argument("--seed", type=seed, default=0, help="random seed (default 0)")
    p.add_argument("--force", type=float, default=None, help="action force [N] (default 150)")
    p.add_argument("--duration", type=float, default=None,
                   help="action duration [s] (default 0.1)")  # fmt: skip
    p.add_argument("--out", type=Path, default=None, help="output file (default: stdout)")
    p.add_argument("--exclude", action="append", default=[], metavar="PREFIX",
                   help="drop bodies by name prefix (repeatable)")  # fmt: skip
    add_keep_robots(p)
    p.set_defaults(func=_push)


def _push(args: argparse.Namespace) -> int:
    # Heavy imports only when the command runs.
    import dataclasses  # noqa: PLC0415

    import numpy as np  # noqa: PLC0415

    from dofscout.agents import ACTION_KINDS, PushConfig, act, check_action  # noqa: PLC0415
    from dofscout.agents.trajectory_text import interaction_to_text  # noqa: PLC0415
    from dofscout.cli.preflight import check_output_file  # noqa: PLC0415
    from dofscout.errors import ConfigError  # noqa: PLC0415
    from dofscout.worlds import load_world  # noqa: PLC0415

    if args.out is not None:
        check_output_file(args.out, "--out")
    config = PushConfig()
    changes = {
        k: v for k, v in (("force", args.force), ("duration", args.duration)) if v is not None
    }
    config = dataclasses.replace(config, **changes)
    if args.kind not in ACTION_KINDS:
        raise ConfigError(f"--kind {args.kind!r} unknown; allowed: {', '.join(ACTION_KINDS)}")
    if args.agent == "robot":
        from dofscout.agents.robot import make_robot_pusher  # noqa: PLC0415
        from dofscout.motion.fetch_robot import load_fetch_world  # noqa: PLC0415

        world = load_fetch_world(
            args.scene, exclude=tuple(args.exclude), keep_robots=args.keep_robots
        )
        check_action(world, args.object, args.kind)
        pusher, _ = make_robot_pusher(
            world, rng=np.random.default_rng([args.seed, 1]), push_config=config
        )
        interaction = pusher(args.object, np.random.default_rng(args.seed), kind=args.kind)
    else:
        world = load_world(args.scene, exclude=args.exclude, keep_robots=args.keep_robots)
        check_action(world, args.object, args.kind)  # bad names fail before anything runs
        interaction = act(
            world, args.object, np.random.default_rng(args.seed), config, kind=args.kind
        )
    text = interaction_to_text(interaction, {"scene": world.name, "seed": args.seed})
    if args.out is None:
        sys.stdout.write(text)
    else:
        try:
            args.out.write_text(text, encoding="utf-8")
        except OSError as exc:
            raise ConfigError(f"{args.out}: cannot write ({exc.strerror})") from None
        print(f"{args.out}: {len(interaction.t)} poses, moved={str(interaction.moved).lower()}",
              file=sys.stderr)  # fmt: skip
    return 0
