"""``make demo``: the paper's toy-world experiment at both noise levels.

Writes ``runs/demo/noise-0/`` and ``runs/demo/noise-0.05/`` (records, summary,
Figs. 6–7) and prints a table per strategy.
"""

import sys
from pathlib import Path

from dofscout.cli.toy import format_table
from dofscout.experiments.toy import ToyExperimentConfig
from dofscout.experiments.toy_job import run_toy_job

__all__ = ["main"]


def main(out: Path = Path("runs/demo")) -> int:
    """Run the demo; returns an exit code."""
    for noise in (0.0, 0.05):
        config = ToyExperimentConfig(world="wall-and-door", noise=noise, runs=20, steps=30)
        target = out / f"noise-{noise:g}"
        summary = run_toy_job(config, target)
        print(f"\nwall-and-door, noise {noise:g}, 20 runs × 30 steps -> {target}/")
        print(format_table(summary))
    return 0


if __name__ == "__main__":
    sys.exit(main())
