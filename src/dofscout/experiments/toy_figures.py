"""Figures of the toy experiment, drawn from its summary only (Figs. 6 and 7)."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402 — the backend is chosen first
import numpy as np  # noqa: E402

__all__ = ["plot_belief_fig6", "plot_entropy_curves"]


def plot_entropy_curves(summary: dict[str, Any], path: Path, *, title: str) -> None:
    """Mean ± sd band of total entropy against interactions, one line per strategy."""
    fig, ax = plt.subplots(figsize=(6.4, 4.0), dpi=110)
    for name, s in summary["strategies"].items():
        steps = np.asarray(s["steps"])
        mean, sd = np.asarray(s["entropy_mean"]), np.asarray(s["entropy_sd"])
        (line,) = ax.plot(steps, mean, label=name, lw=1.6)
        ax.fill_between(steps, mean - sd, mean + sd, color=line.get_color(), alpha=0.15, lw=0)
    ax.set_xlabel("interactions")
    ax.set_ylabel(f"total entropy [nats, {summary['config']['entropy']}]")
    ax.set_title(title, fontsize=10)
    ax.legend(fontsize=8, frameon=False)
    ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)


def plot_belief_fig6(fig6: dict[str, Any], path: Path) -> None:
    """The paper's Fig. 6: distributions, entropies and expected change per object.

    ``fig6`` is the summary's form (:func:`dofscout.experiments.toy.fig6_summary`):
    one bar per object it lists; where it lists only the objects of highest
    entropy, a sixth panel draws its histograms over every object, so that
    the drawing stays readable and its cost does not grow with the objects.
    """
    names = list(fig6["objects"])
    n = int(fig6.get("n_objects", len(names)))
    hist = fig6.get("histograms")
    many = hist is not None

    def col(key: str) -> np.ndarray:
        return np.asarray(fig6[key], dtype=float)

    x = np.arange(len(names))
    fig, axes = plt.subplots(1, 6 if many else 5, figsize=(18 if many else 15, 3.2), dpi=100)
    w = 0.38
    ax = axes[0]
    ax.bar(x - w / 2, col("p_static"), w, label="static")
    ax.bar(x + w / 2, col("p_movable"), w, label="movable")
    ax.set_title("object type P(O)", fontsize=9)
    ax.legend(fontsize=7)
    ax = axes[1]
    for j, key in enumerate(("p_nil", "p_revolute", "p_prismatic")):
        ax.bar(x + (j - 1) * 0.27, col(key), 0.27, label=key[2:])
    ax.set_title("joint type P(J), with nil", fontsize=9)
    ax.legend(fontsize=7)
    ax = axes[2]
    ax.bar(x - w / 2, col("H_O"), w, label="H(O)")
    ax.bar(x + w / 2, col("H_J"), w, label="H(J)")
    ax.set_title("discrete entropies [nats]", fontsize=9)
    ax.legend(fontsize=7)
    ax = axes[3]
    ax.bar(x - w / 2, col("H_theta_revolute"), w, label="H(θ_r)")
    ax.bar(x + w / 2, col("H_theta_prismatic"), w, label="H(θ_p)")
    kind = "differential" if fig6["measure"] == "paper" else "quantized"
    ax.set_title(f"{kind} entropies [nats]", fontsize=9)
    ax.legend(fontsize=7)
    ax = axes[4]
    ax.bar(x, col("eig"), 0.6, color="tab:purple")
    ax.set_title("expected change of entropy", fontsize=9)
    for ax in axes[:5]:
        ax.set_xticks(
            x, names, fontsize=8 if len(names) <= 10 else 6, rotation=20 if not many else 60
        )
        ax.axhline(0.0, color="k", lw=0.5)
    if hist is not None:
        ax = axes[5]
        for key, label in (("total", "H (total)"), ("eig", "expected change")):
            edges, counts = np.asarray(hist[key]["edges"]), np.asarray(hist[key]["counts"])
            ax.stairs(counts, edges, fill=True, alpha=0.5, label=label)
        ax.set_yscale("log")
        ax.set_ylim(bottom=0.5)
        ax.set_title(f"all {n} objects [nats]", fontsize=9)
        ax.set_ylabel("objects", fontsize=8)
        ax.legend(fontsize=7)
    which = f", the {len(names)} of {n} objects of highest entropy" if many else ""
    fig.suptitle(
        f"belief after each object was explored {fig6['times']} times "
        f"(mean over runs, {fig6['measure']} measure{which})",
        fontsize=10,
    )
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)
