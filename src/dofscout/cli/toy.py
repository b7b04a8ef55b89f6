"""``dofscout toy``: the paper's toy-world experiment (Figs. 6–7)."""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

from dofscout.cli.arguments import csv_list, seed

__all__ = ["register"]


def register(sub: Any) -> None:
    """Add the ``toy`` sub-command."""
    p = sub.add_parser("toy", help="run the toy-world experiment (paper Figs. 6-7)")
    p.add_argument("--world", default="wall-and-door", help="wall-and-door, five or random:N")
    p.add_argument("--noise", type=float, default=0.0, help="observation noise in [0, 1]")
    p.add_argument("--runs", type=int, default=20)
    p.add_argument("--steps", type=int, default=30)
    p.add_argument(
        "--strategies",
        type=csv_list,
        default=("random", "round-robin", "max-entropy", "eig", "oracle"),
    )
    p.add_argument("--entropy", default="paper", help="paper or chain")
    p.add_argument("--theta-sd", type=float, default=1.0, help="parameter measurement noise sd")
    p.add_argument("--seed", type=seed, default=0)
    p.add_argument("--out", type=Path, required=True)
    p.add_argument("--quiet", action="store_true", help="no progress bar, no table")
    p.set_defaults(func=_run)


def _run(args: argparse.Namespace) -> int:
    from dofscout.cli.preflight import check_output_dir  # noqa: PLC0415

    # Outputs first: a bad path fails before the heavy imports and the work.
    check_output_dir(args.out, "--out")

    from dofscout.experiments.config import world_config  # noqa: PLC0415
    from dofscout.experiments.sweep import SweepConfig  # noqa: PLC0415
    from dofscout.experiments.sweep_report import format_table  # noqa: PLC0415
    from dofscout.experiments.toy_job import run_toy_job  # noqa: PLC0415

    config = SweepConfig(
        world=world_config(f"toy:{args.world}", noise=args.noise, theta_sd=args.theta_sd),
        strategies=args.strategies,
        runs=args.runs,
        steps=args.steps,
        entropy=args.entropy,
        seed=args.seed,
    )
    summary = run_toy_job(config, args.out, quiet=args.quiet)
    if not args.quiet:
        print(format_table(summary))
    return 0
