"""What a sweep writes from its rows: summary.json, Fig. 8 and report.md."""

from __future__ import annotations

import warnings
from pathlib import Path
from typing import Any

import numpy as np
from scipy import stats

from dofscout.experiments.environment import object_names
from dofscout.experiments.records import write_json_atomic
from dofscout.experiments.summary import summarize_strategies
from dofscout.experiments.sweep import SweepConfig, iter_strategy_runs

__all__ = ["paired_differences", "write_report", "write_sweep_outputs"]

#: Per-step accuracy columns summarised when the rows carry them.
ACCURACY_COLUMNS = ("type_accuracy", "limit_error", "axis_error_deg")


def _per_run(rows: list[dict[str, Any]], strategy: str) -> dict[str, np.ndarray]:
    mine = iter_strategy_runs(rows, strategy)
    runs = sorted({r["run"] for r in mine})
    steps = sorted({r["step"] for r in mine})
    h = np.array([r["total_entropy"] for r in mine]).reshape(len(runs), len(steps))
    acc = np.array([r["type_accuracy"] for r in mine]).reshape(len(runs), len(steps))
    return {
        "auc": np.trapezoid(h, steps, axis=1),
        "final_entropy": h[:, -1],
        "final_type_accuracy": acc[:, -1],
    }


def paired_differences(
    rows: list[dict[str, Any]], strategies: tuple[str, ...], baseline: str = "round-robin"
) -> dict[str, Any]:
    """Per strategy: mean difference to ``baseline`` over paired runs, with a 95 % t-interval."""
    if baseline not in strategies:
        return {}
    base = _per_run(rows, baseline)
    out: dict[str, Any] = {}
    for name in strategies:
        if name == baseline:
            continue
        mine = _per_run(rows, name)
        entry = {}
        for metric, values in mine.items():
            d = values - base[metric]
            n = d.size
            half = float(stats.t.ppf(0.975, n - 1) * d.std(ddof=1) / np.sqrt(n)) if n > 1 else None
            mean = float(d.mean())
            entry[metric] = {
                "mean": mean,
                "ci95": [mean - half, mean + half] if half is not None else None,
                "runs": n,
            }
        out[name] = entry
    return out


def _accuracy_curves(rows: list[dict[str, Any]], strategies: tuple[str, ...]) -> dict[str, Any]:
    out: dict[str, Any] = {}
    for name in strategies:
        mine = iter_strategy_runs(rows, name)
        steps = sorted({r["step"] for r in mine})
        entry: dict[str, Any] = {}
        for col in ACCURACY_COLUMNS:
            if not mine or col not in mine[0]:
                continue
            vals = np.array([np.nan if r[col] is None else r[col] for r in mine], dtype=float)
            vals = vals.reshape(-1, len(steps))
            with warnings.catch_warnings():  # all-NaN steps (nothing to score yet) stay NaN
                warnings.simplefilter("ignore", RuntimeWarning)
                mean = np.nanmean(vals, axis=0)
                sd = np.nanstd(vals, axis=0)
            entry[col] = {
                "mean": [None if not np.isfinite(v) else float(v) for v in mean],
                "sd": [None if not np.isfinite(v) else float(v) for v in sd],
            }
        out[name] = entry
    return out


def write_sweep_outputs(
    config: SweepConfig,
    out: Path,
    rows: list[dict[str, Any]],
    extra: dict[str, Any] | None = None,
) -> dict[str, Any]:
    """Write summary.json (with ``extra`` merged in), Fig. 8 and report.md."""
    from dofscout.experiments.sweep_figures import (  # noqa: PLC0415
        plot_accuracy_curves,
        plot_entropy_band,
        plot_identification,
    )

    names = object_names(config.world)
    summary: dict[str, Any] = {
        "config": config.to_dict(),
        "target": config.target,
        "seed": config.seed,
        "objects": list(names),
        "strategies": summarize_strategies(rows, names, config.strategies),
        "paired_vs_round_robin": paired_differences(rows, config.strategies),
        "accuracy": _accuracy_curves(rows, config.strategies),
        **(extra or {}),
    }
    write_json_atomic(summary, out / "summary.json")
    title = f"{config.target}: {config.runs} runs × {config.steps} steps"
    plot_entropy_band(summary, out / "fig8_entropy.png", title=title)
    plot_accuracy_curves(summary, out / "fig8_accuracy.png", title=title)
    plot_identification(summary, out / "fig_identification.png", title=title)
    write_report(summary, out / "report.md")
    return summary


def format_table(summary: dict[str, Any]) -> str:
    """The per-strategy table of the report (Markdown)."""
    paired = summary.get("paired_vs_round_robin", {})
    lines = [
        "| strategy | AUC (mean) | final entropy | final type accuracy "
        "| pushes to identify (median) | runs identified "
        "| ΔAUC vs round robin [95 % CI] |",
        "|---|---:|---:|---:|---:|---:|---|",
    ]
    for name, s in summary["strategies"].items():
        d = paired.get(name, {}).get("auc")
        if d and d["ci95"]:
            diff = f"{d['mean']:+.2f} [{d['ci95'][0]:+.2f}, {d['ci95'][1]:+.2f}]"
        elif d:
            diff = f"{d['mean']:+.2f}"
        else:
            diff = "—"
        ptl = s.get("pushes_to_identify")
        ptl_text = "never" if ptl is None else f"{ptl:.0f}"
        lines.append(
            f"| {name} | {s['auc']:.2f} | {s['final_entropy']:.3f} | "
            f"{s['final_type_accuracy']:.2f} | {ptl_text} | {s.get('identified_share', 0):.0%} "
            f"| {diff} |"
        )
    return "\n".join(lines)


def write_report(summary: dict[str, Any], path: Path) -> None:
    """A short human-readable report with the table and the figures."""
    c = summary["config"]
    text = (
        f"# Sweep on `{summary['target']}`\n\n"
        f"{c['runs']} runs × {c['steps']} steps per strategy, entropy measure `{c['entropy']}`, "
        f"seed {c['seed']}. Strategies within a run meet the same world randomness, so the "
        "differences to round robin are paired.\n\n"
        f"{format_table(summary)}\n\n"
        "AUC: area under the mean total-entropy curve (nats × interactions); lower is better. "
        "Pushes to identify: the first step from which every object stays identified (type "
        "right; a joint's two learned limits within 5 % of its range), median over runs "
        "(never: half the runs or more did not get there).\n\n"
        "![entropy](fig8_entropy.png)\n\n![accuracy](fig8_accuracy.png)\n\n"
        "![identification](fig_identification.png)\n"
    )
    tmp = path.with_suffix(".md.tmp")
    tmp.write_text(text)
    tmp.replace(path)
