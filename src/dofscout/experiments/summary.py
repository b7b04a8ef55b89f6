"""Summaries of step records: curves, area under the entropy curve, shares."""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np

__all__ = ["summarize_strategies"]


def summarize_strategies(
    rows: Sequence[dict[str, Any]], object_names: Sequence[str], strategies: Sequence[str]
) -> dict[str, Any]:
    """Per strategy: mean/sd curves, AUC, final values and object shares.

    ``rows`` carry run, strategy, step, object, total_entropy, type_accuracy;
    step 0 is the prior. The AUC is the trapezoid area under the mean total
    entropy curve over steps 0..T (one unit per interaction).
    """
    out: dict[str, Any] = {}
    for name in strategies:
        mine = sorted(
            (r for r in rows if r["strategy"] == name), key=lambda r: (r["run"], r["step"])
        )
        runs = sorted({r["run"] for r in mine})
        steps = sorted({r["step"] for r in mine})
        h = np.array([r["total_entropy"] for r in mine]).reshape(len(runs), len(steps))
        acc = np.array([r["type_accuracy"] for r in mine]).reshape(len(runs), len(steps))
        chosen = [r["object"] for r in mine if r["step"] > 0]
        mean = h.mean(axis=0)
        out[name] = {
            "steps": steps,
            "entropy_mean": mean.tolist(),
            "entropy_sd": h.std(axis=0, ddof=1).tolist() if len(runs) > 1 else [0.0] * len(steps),
            "type_accuracy_mean": acc.mean(axis=0).tolist(),
            "auc": float(np.trapezoid(mean, steps)),
            "final_entropy": float(mean[-1]),
            "final_type_accuracy": float(acc.mean(axis=0)[-1]),
            "object_share": {o: chosen.count(o) / max(len(chosen), 1) for o in object_names},
        }
    return out
