"""``dofscout explore``: the integrated physical exploration loop on one scene."""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

from dofscout.cli.arguments import add_keep_robots, csv_list, seed
from dofscout.errors import ConfigError

__all__ = ["register"]


def register(sub: Any) -> None:
    """Add the ``explore`` sub-command."""
    p = sub.add_parser("explore", help="explore a scene: strategy, push, fit, infer, update")
    p.add_argument("scene", help="a shipped scene name, a TOML scene or an MJCF file")
    p.add_argument("--exclude", action="append", default=[], metavar="PREFIX")
    add_keep_robots(p)
    p.add_argument("--agent", default="ball", help="ball or robot")
    p.add_argument("--planner", default="ompl", help="ompl or straight (ball only)")
    p.add_argument("--strategy", default="eig")
    p.add_argument(
        "--actions", type=csv_list, default=("push", "pull"),
        help="kinds of action: push or push,pull (default; push alone is the paper's)",
    )  # fmt: skip
    p.add_argument(
        "--no-motion", default="weighted",
        help="a no-motion counts as 'weighted' evidence of static (default) or one 'count' "
        "(the paper's)",
    )  # fmt: skip
    p.add_argument(
        "--no-strokes", action="store_true",
        help="impulses only: no action held until the part stalls at a stop",
    )  # fmt: skip
    p.add_argument("--steps", type=int, default=30)
    p.add_argument("--entropy", default="chain", help="chain or paper")
    p.add_argument("--seed", type=seed, default=0)
    p.add_argument("--out", type=Path, required=True)
    p.add_argument("--video", type=Path, default=None, help="a video of every push (.mp4)")
    p.add_argument("--quiet", action="store_true")
    p.set_defaults(func=_run)


def _run(args: argparse.Namespace) -> int:
    from dofscout.cli.preflight import (  # noqa: PLC0415
        VIDEO_SUFFIXES,
        check_output_dir,
        check_output_file,
    )

    # Outputs first: a bad path fails before the heavy imports and the work.
    check_output_dir(args.out, "--out")
    if args.video is not None:
        check_output_file(args.video, "--video", suffixes=VIDEO_SUFFIXES)

    from dofscout.experiments.config import EpisodeConfig, SceneWorldConfig  # noqa: PLC0415
    from dofscout.experiments.explore_job import run_explore_job  # noqa: PLC0415
    from dofscout.worlds import load_world  # noqa: PLC0415

    world = SceneWorldConfig(
        scene=args.scene,
        exclude=tuple(args.exclude),
        keep_robots=args.keep_robots,
        agent=args.agent,
        planner=args.planner,
        actions=args.actions,
        no_motion=args.no_motion,
        strokes=not args.no_strokes,
    )
    config = EpisodeConfig(
        world=world, strategy=args.strategy, steps=args.steps, entropy=args.entropy,
        seed=args.seed,
    )  # fmt: skip
    # A bad scene fails first.
    loaded = load_world(world.scene, exclude=world.exclude, keep_robots=world.keep_robots)
    if not loaded.names:
        raise ConfigError(f"scene {args.scene!r}: no objects to explore")
    s = run_explore_job(config, args.out, quiet=args.quiet, video=args.video, loaded=loaded)
    if not args.quiet:
        median = s["speed"]["seconds_per_step_median"]
        step = "no step succeeded" if median is None else f"median step {median:.2f} s"
        first = s["pushes_to_identify"]
        since = "not all at once" if first is None else f"all from step {first}"
        print(
            f"{args.scene}: {args.steps} steps of {args.strategy}: final entropy "
            f"{s['final_entropy']:.2f}, type accuracy {s['final_type_accuracy']:.2f}, "
            f"identified {s['final_dof_identified']} of {s['dof_total']} ({since}), "
            f"{step} -> {args.out}/"
        )
    return 0
