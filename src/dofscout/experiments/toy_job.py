"""The toy experiment as a job: run it and write records, summary and figures."""

from __future__ import annotations

from pathlib import Path
from typing import Any

from dofscout.experiments.records import write_json_atomic, write_parquet_atomic
from dofscout.experiments.summary import summarize_strategies
from dofscout.experiments.toy import (
    ToyExperimentConfig,
    belief_after_each_explored,
    run_toy_experiment,
)
from dofscout.experiments.toy_figures import plot_belief_fig6, plot_entropy_curves

__all__ = ["run_toy_job"]


def run_toy_job(config: ToyExperimentConfig, out: Path, *, quiet: bool = False) -> dict[str, Any]:
    """Run the experiment and write steps.parquet, summary.json and Figs. 6–7 into ``out``.

    Returns:
        The summary written to ``summary.json``.
    """
    rows = run_toy_experiment(config, quiet=quiet)
    names = sorted({r["object"] for r in rows if r["object"] is not None})
    fig6 = belief_after_each_explored(config)
    summary = {
        "config": config.to_dict(),
        "seed": config.seed,
        "objects": fig6["objects"] or names,
        "strategies": summarize_strategies(rows, fig6["objects"], config.strategies),
        "fig6": fig6,
    }
    out.mkdir(parents=True, exist_ok=True)
    write_parquet_atomic(rows, out / "steps.parquet")
    write_json_atomic(summary, out / "summary.json")
    title = f"toy world {config.world}, noise {config.noise:g}, {config.runs} runs"
    plot_entropy_curves(summary, out / "fig7_entropy.png", title=title)
    plot_belief_fig6(fig6, out / "fig6_belief.png")
    return summary
