"""Figures of a sweep, drawn from its summary only (the paper's Fig. 8)."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402 — the backend is chosen first
import numpy as np  # noqa: E402

from dofscout.experiments.toy_figures import plot_entropy_curves  # noqa: E402

__all__ = ["plot_accuracy_curves", "plot_entropy_band", "plot_identification"]

_LABELS = {
    "type_accuracy": "type accuracy",
    "limit_error": "limit error [fraction of range]",
    "axis_error_deg": "axis error [deg]",
}


def plot_entropy_band(summary: dict[str, Any], path: Path, *, title: str) -> None:
    """Mean ± sd band of total entropy per strategy (Fig. 8)."""
    plot_entropy_curves(summary, path, title=title)


def plot_accuracy_curves(summary: dict[str, Any], path: Path, *, title: str) -> None:
    """One panel per accuracy figure the rows carry, one line per strategy."""
    metrics = sorted({m for s in summary["accuracy"].values() for m in s})
    fig, axes = plt.subplots(1, max(len(metrics), 1), figsize=(4.2 * max(len(metrics), 1), 3.6))
    axes = np.atleast_1d(axes)
    for ax, metric in zip(axes, metrics, strict=False):
        for name, s in summary["accuracy"].items():
            if metric not in s:
                continue
            mean = np.array([np.nan if v is None else v for v in s[metric]["mean"]], dtype=float)
            ax.plot(np.arange(mean.size), mean, label=name, lw=1.5)
        ax.set_xlabel("interactions")
        ax.set_ylabel(_LABELS.get(metric, metric))
        ax.grid(alpha=0.3)
    axes[0].legend(fontsize=8, frameon=False)
    fig.suptitle(title, fontsize=10)
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)


def plot_identification(summary: dict[str, Any], path: Path, *, title: str) -> None:
    """Identification curves beside the entropy curves, one line per strategy.

    Left: mean total entropy. Right: mean share of objects identified (type
    right, a joint's limits within 5 % of its range), with each strategy's
    median pushes to identify marked.
    """
    fig, (ax_h, ax_i) = plt.subplots(1, 2, figsize=(10.5, 3.8))
    for name, s in summary["strategies"].items():
        steps = np.asarray(s["steps"], dtype=float)
        (line,) = ax_h.plot(steps, s["entropy_mean"], lw=1.5, label=name)
        total = max(float(s.get("dof_total") or 0.0), 1.0)
        share = np.asarray(s.get("dof_identified_mean", [0.0] * steps.size), dtype=float) / total
        ax_i.plot(steps, share, lw=1.5, color=line.get_color(), label=name)
        ptl = s.get("pushes_to_identify")
        if ptl is not None:
            ax_i.axvline(ptl, color=line.get_color(), lw=0.8, ls="--")
    ax_h.set_xlabel("interactions")
    ax_h.set_ylabel("total entropy [nats]")
    ax_i.set_xlabel("interactions")
    ax_i.set_ylabel("objects identified [share]")
    ax_i.set_ylim(-0.02, 1.02)
    for ax in (ax_h, ax_i):
        ax.grid(alpha=0.3)
    ax_i.legend(fontsize=7, frameon=False)
    fig.suptitle(f"{title} (dashed: median pushes to identify)", fontsize=9)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
