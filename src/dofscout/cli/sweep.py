"""``dofscout sweep``: strategies × runs on a toy world or a scene, resumable."""

from __future__ import annotations

import argparse
import os
from pathlib import Path
from typing import Any

from dofscout.cli.arguments import KEEP_ROBOTS_HELP, csv_list, seed

__all__ = ["register"]


def register(sub: Any) -> None:
    """Add the ``sweep`` sub-command."""
    p = sub.add_parser("sweep", help="paired sweep over strategies x runs (paper Fig. 8)")
    p.add_argument("target", help="toy:WORLD, a shipped scene name, a TOML scene or an MJCF file")
    p.add_argument(
        "--strategies", type=csv_list, default=("random", "round-robin", "max-entropy", "eig")
    )
    p.add_argument("--runs", type=int, default=19)
    p.add_argument("--steps", type=int, default=30)
    p.add_argument("--agent", default=None, help="ball or robot (scenes only; default ball)")
    p.add_argument(
        "--planner", default=None, help="ompl or straight (scenes, ball only; default ompl)"
    )
    p.add_argument("--exclude", action="append", default=None, metavar="PREFIX")
    p.add_argument("--keep-robots", action="store_true", help="scenes only: " + KEEP_ROBOTS_HELP)
    p.add_argument(
        "--entropy", default=None, help="paper or chain (default: paper for toy:, chain for scenes)"
    )
    p.add_argument("--noise", type=float, default=None, help="toy only: observation noise")
    p.add_argument(
        "--actions", type=csv_list, default=None,
        help="scenes only: kinds of action, push or push,pull (default push,pull; "
        "push: the paper's)",
    )  # fmt: skip
    p.add_argument(
        "--no-motion", default=None,
        help="scenes only: a no-motion counts as 'weighted' evidence of static (default) or one "
        "'count' (the paper's)",
    )  # fmt: skip
    p.add_argument(
        "--no-strokes", action="store_true",
        help="scenes only: impulses only, no action held until the part stalls at a stop",
    )  # fmt: skip
    p.add_argument("--seed", type=seed, default=0)
    p.add_argument("--out", type=Path, required=True)
    p.add_argument("--workers", type=int, default=None, help="default: number of cores")
    p.add_argument("--backend", default="local", help="local or ray")
    p.add_argument("--ray-address", default=None)
    p.add_argument("--quiet", action="store_true")
    p.set_defaults(func=_run)


def _run(args: argparse.Namespace) -> int:
    from dofscout.cli.preflight import check_output_dir, check_ray_address  # noqa: PLC0415
    from dofscout.errors import ConfigError  # noqa: PLC0415

    # Outputs first: a bad path fails before the heavy imports and the work.
    check_output_dir(args.out, "--out")
    if args.ray_address is not None:
        if args.backend != "ray":
            raise ConfigError("--ray-address: only with --backend ray")
        check_ray_address(args.ray_address, "--ray-address")
    elif args.backend == "ray" and os.environ.get("RAY_ADDRESS"):  # what ray.init() would join
        check_ray_address(os.environ["RAY_ADDRESS"], "RAY_ADDRESS")

    from dofscout.experiments.config import world_config  # noqa: PLC0415
    from dofscout.experiments.sweep import SweepConfig, run_sweep  # noqa: PLC0415
    from dofscout.experiments.sweep_report import format_table  # noqa: PLC0415

    world = world_config(
        args.target, noise=args.noise, agent=args.agent, planner=args.planner,
        exclude=None if args.exclude is None else tuple(args.exclude),
        keep_robots=True if args.keep_robots else None,
        actions=args.actions, no_motion=args.no_motion,
        strokes=False if args.no_strokes else None,
    )  # fmt: skip
    config = SweepConfig(
        world=world,
        strategies=args.strategies,
        runs=args.runs,
        steps=args.steps,
        entropy=args.entropy or ("paper" if args.target.startswith("toy:") else "chain"),
        seed=args.seed,
    )
    summary = run_sweep(
        config,
        args.out,
        workers=args.workers,
        backend=args.backend,
        ray_address=args.ray_address,
        quiet=args.quiet,
    )
    if not args.quiet:
        print(format_table(summary))
    return 0
