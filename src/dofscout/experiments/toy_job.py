"""The toy experiment as a job: a toy sweep plus the paper's Figs. 6 and 7."""

from __future__ import annotations

from pathlib import Path
from typing import Any

from dofscout.belief import BeliefConfig
from dofscout.errors import ConfigError
from dofscout.experiments.config import ToyWorldConfig
from dofscout.experiments.sweep import SweepConfig, run_sweep
from dofscout.experiments.sweep_report import write_sweep_outputs
from dofscout.experiments.toy import belief_after_each_explored, fig6_summary
from dofscout.experiments.toy_figures import plot_belief_fig6, plot_entropy_curves

__all__ = ["run_toy_job"]


def run_toy_job(
    config: SweepConfig, out: Path, *, quiet: bool = False, workers: int = 1
) -> dict[str, Any]:
    """Run the toy sweep into ``out``; also write Fig. 6 (data in the summary) and Fig. 7.

    Returns:
        The summary written to ``summary.json`` (that of the sweep, plus ``fig6``).
    """
    world = config.world
    if not isinstance(world, ToyWorldConfig):
        raise ConfigError(f"the toy experiment needs a toy: world, got {config.target!r}")

    def finalize(sweep: SweepConfig, target: Path, rows: list[dict[str, Any]]) -> dict[str, Any]:
        fig6 = belief_after_each_explored(
            world, runs=sweep.runs, seed=sweep.seed,
            belief_config=BeliefConfig(measure=sweep.entropy),  # type: ignore[arg-type]
        )  # fmt: skip
        fig6 = fig6_summary(fig6)
        summary = write_sweep_outputs(sweep, target, rows, extra={"fig6": fig6})
        title = f"toy world {world.world}, noise {world.noise:g}, {sweep.runs} runs"
        plot_entropy_curves(summary, target / "fig7_entropy.png", title=title)
        plot_belief_fig6(fig6, target / "fig6_belief.png")
        return summary

    return run_sweep(config, out, workers=workers, quiet=quiet, finalize=finalize)
