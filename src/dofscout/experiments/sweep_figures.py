"""Figures of a sweep, drawn from its summary only (the paper's Fig. 8)."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402 — the backend is chosen first
import numpy as np  # noqa: E402

from dofscout.experiments.toy_figures import plot_entropy_curves  # noqa: E402

__all__ = ["plot_accuracy_curves", "plot_entropy_band"]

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
