"""``make demo``: the paper's physical experiment in small (Fig. 8).

A sweep on the shipped ``apartment`` with the flying ball: the four paper
strategies, 3 runs of 15 steps each, on a local process pool. Writes
``runs/demo/`` (records, summary, Fig. 8, report) and prints the report's table.
"""

import sys
from pathlib import Path

from dofscout.experiments.config import SceneWorldConfig
from dofscout.experiments.sweep import SweepConfig, run_sweep
from dofscout.experiments.sweep_report import format_table

__all__ = ["DEMO", "main"]

DEMO = SweepConfig(
    world=SceneWorldConfig(scene="apartment", agent="ball"),
    strategies=("random", "round-robin", "max-entropy", "eig"),
    runs=3,
    steps=15,
    entropy="chain",
    seed=0,
)


def main(out: Path = Path("runs/demo")) -> int:
    """Run the demo sweep (resumes if ``out`` holds a finished or partial one)."""
    summary = run_sweep(DEMO, out)
    print(f"\napartment, flying ball, 3 runs × 15 steps per strategy -> {out}/")
    print(format_table(summary))
    print(f"\nreport: {out / 'report.md'}; figures: {out / 'fig8_entropy.png'}, "
          f"{out / 'fig8_accuracy.png'}, {out / 'fig_identification.png'}")  # fmt: skip
    return 0


if __name__ == "__main__":
    sys.exit(main())
