"""Summaries of step records: curves, area under the entropy curve, shares."""

from __future__ import annotations

from collections import Counter
from collections.abc import Sequence
from typing import Any

import numpy as np

__all__ = ["pushes_to_identify", "summarize_strategies"]


def pushes_to_identify(identified: np.ndarray, total: np.ndarray) -> float | None:
    """The first step from which every object stays identified, or None if never.

    Args:
        identified: shape (steps,), objects identified after each step (step 0 first).
        total: shape (steps,), objects scored.
    """
    ok = identified >= total
    if not ok[-1]:
        return None
    bad = np.flatnonzero(~ok)
    return float(bad[-1] + 1 if bad.size else 0)


def summarize_strategies(
    rows: Sequence[dict[str, Any]], object_names: Sequence[str], strategies: Sequence[str]
) -> dict[str, Any]:
    """Per strategy: mean/sd curves, AUC, final values and object shares.

    ``object_share`` holds the share of the actions that went to each
    object that was acted on at all (objects never chosen are left out, so
    that its size follows the steps, not the objects).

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
        ident = np.array([r.get("dof_identified") or 0 for r in mine], dtype=float)
        ident = ident.reshape(len(runs), len(steps))
        total = np.array([r.get("dof_total") or 0 for r in mine], dtype=float)
        total = total.reshape(len(runs), len(steps))
        per_run = [pushes_to_identify(ident[k], total[k]) for k in range(len(runs))]
        reached = [p for p in per_run if p is not None]
        # The median over runs, counting a run that never got there as
        # infinitely late: None when half or more never did.
        ordered = sorted(reached) + [np.inf] * (len(per_run) - len(reached))
        med = float(np.median(ordered)) if ordered else np.inf
        # The same with the limits as the belief holds them (scenes that take
        # their simulator's soft-limit shift off the scored limits).
        raw_ident = [r.get("dof_identified_raw") for r in mine]
        raw_runs = None
        if all(v is not None for v in raw_ident) and raw_ident:
            raw = np.array(raw_ident, dtype=float).reshape(len(runs), len(steps))
            raw_runs = [pushes_to_identify(raw[k], total[k]) for k in range(len(runs))]
        agent = np.array([r.get("agent_seconds") or 0.0 for r in mine], dtype=float)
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
            "dof_identified_mean": ident.mean(axis=0).tolist(),
            "dof_total": float(total[:, -1].max()) if total.size else 0.0,
            "pushes_to_identify": med if np.isfinite(med) else None,
            "pushes_to_identify_runs": per_run,
            "identified_share": len(reached) / max(len(per_run), 1),
            "pushes_to_identify_runs_raw": raw_runs,
            "agent_seconds_per_run": float(agent.sum() / max(len(runs), 1)),
            "object_share": {o: c / len(chosen) for o, c in sorted(Counter(chosen).items())},
        }
    return out
