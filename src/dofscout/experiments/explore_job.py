"""``dofscout explore`` as a job: run one episode and write its records and figures."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from dofscout.experiments.config import EpisodeConfig
from dofscout.experiments.episode import Episode, run_episode
from dofscout.experiments.predictive import friction_predictive_check
from dofscout.experiments.records import write_json_atomic, write_parquet_atomic
from dofscout.experiments.summary import pushes_to_identify
from dofscout.export.model import learned_model

__all__ = ["STAGES", "run_explore_job", "stage_seconds"]

STAGES = ("plan", "push", "fit", "infer", "update")
#: Most per-object curves drawn in the entropy figure.
PLOTTED_OBJECTS = 24


def stage_seconds(rows: list[dict[str, Any]]) -> dict[str, Any]:
    """Median wall seconds of each stage and of a whole step, over the steps with a push."""
    steps = [r for r in rows if r["step"] > 0 and r["wall_push"] is not None]
    if not steps:
        return {"steps": 0, "seconds_per_step_median": None, "stage_seconds": {}}
    per = {s: np.array([r[f"wall_{s}"] or 0.0 for r in steps]) for s in STAGES}
    total = sum(per.values())
    return {
        "steps": len(steps),
        "seconds_per_step_median": float(np.median(total)),
        "stage_seconds": {s: float(np.median(v)) for s, v in per.items()},
        "stage_seconds_mean": {s: float(np.mean(v)) for s, v in per.items()},
    }


def _plot(episode: Episode, out: Path) -> None:
    import matplotlib  # noqa: PLC0415

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt  # noqa: PLC0415

    rows = episode.rows
    steps = [r["step"] for r in rows]
    fig, ax = plt.subplots(figsize=(6.4, 4.0), dpi=110)
    ax.plot(steps, [r["total_entropy"] for r in rows], color="k", lw=2, label="total")
    h = np.array([r["object_entropy"] for r in rows])
    # The objects a reader can tell apart: those that lost the most entropy.
    shown = np.argsort(h[-1] - h[0])[:PLOTTED_OBJECTS]
    for j in shown:
        ax.plot(steps, h[:, j], lw=0.8, alpha=0.7, label=episode.belief.names[j])
    ax.set_xlabel("interactions")
    ax.set_ylabel(f"entropy [nats, {episode.belief.config.measure}]")
    ax.legend(fontsize=5, ncol=3, frameon=False)
    ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(out / "fig_entropy.png")
    plt.close(fig)

    fig, axes = plt.subplots(1, 3, figsize=(12, 3.6), dpi=100)
    for ax, key, label in zip(
        axes,
        ("type_accuracy", "limit_error", "axis_error_deg"),
        ("type accuracy", "error of reached limits [fraction of range]", "axis error [deg]"),
        strict=True,
    ):
        vals = [np.nan if r[key] is None else r[key] for r in rows]
        ax.plot(steps, vals, marker=".", lw=1.2)
        ax.set_xlabel("interactions")
        ax.set_ylabel(label)
        ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(out / "fig_accuracy.png")
    plt.close(fig)


def run_explore_job(
    config: EpisodeConfig,
    out: Path,
    *,
    quiet: bool = False,
    video: Path | None = None,
    loaded: Any = None,
) -> dict[str, Any]:
    """Explore and write steps.parquet, summary.json, belief.json, model.json and the figures.

    ``loaded`` is the scene's world if the caller has loaded it already.
    """
    from dofscout.viz import render_scene  # noqa: PLC0415

    recorder = None
    if video is not None:
        from dofscout.experiments.video import FrameRecorder  # noqa: PLC0415

        recorder = FrameRecorder(video)
    episode = run_episode(config, quiet=quiet, on_sample=recorder, loaded=loaded)
    if recorder is not None:
        recorder.close()
    friction = friction_predictive_check(episode, seed=config.seed, run=config.run)
    rows = episode.rows
    h = [r["total_entropy"] for r in rows]
    final = episode.final_score
    ident = np.array([r["dof_identified"] for r in rows], dtype=float)
    total = np.array([r["dof_total"] for r in rows], dtype=float)
    summary = {
        "config": config.to_dict(),
        "seed": config.seed,
        "objects": list(episode.belief.names),
        "auc": float(np.trapezoid(h, [r["step"] for r in rows])),
        "final_entropy": h[-1],
        "final_type_accuracy": final.type_accuracy,
        "final_limit_error": final.limit_error,
        "final_axis_error_deg": final.axis_error_deg,
        "final_dof_identified": final.dof_identified,
        "dof_total": final.dof_total,
        "pushes_to_identify": pushes_to_identify(ident, total),
        "agent_seconds": float(sum(r["agent_seconds"] or 0.0 for r in rows)),
        "unreachable": dict(episode.env.reasons) if hasattr(episode.env, "reasons") else {},
        "accuracy": list(final.objects),
        "friction_check": friction,
        "object_share": {
            n: sum(r["object"] == n for r in episode.rows[1:]) / max(len(episode.rows) - 1, 1)
            for n in episode.belief.names
        },
        "speed": stage_seconds(episode.rows),
    }
    out.mkdir(parents=True, exist_ok=True)
    write_parquet_atomic(episode.rows, out / "steps.parquet")
    write_json_atomic(summary, out / "summary.json")
    write_json_atomic(episode.belief.to_dict(), out / "belief.json")
    write_json_atomic(learned_model(episode, scene=config.world.target), out / "model.json")
    _plot(episode, out)
    render_scene(episode.world, episode.belief.to_dict(), out / "scene_belief.png")
    return summary
