"""Articulation estimator accuracy and speed on synthetic doors and drawers.

One JSON line per condition (kind × noise × outliers × orientation) and
parameter-count scheme (``--complexity``, repeatable; "complexity" in each
line) with ``--json``; ms_per_fit is normalised to 100 poses (CPU time, one
thread). Every scheme sees the same trajectories (same seed).

Identifiability: no selection by BIC can pick a model whose data say less
than its extra parameters cost. For each trial the benchmark computes the
evidence the noise-free path offers against the next simpler model — a door
against the best straight line through its path (plus, with orientations, its
rotation against a constant orientation), a drawer against a fixed point —
as the expected gain 2ΔLL = Σ residual² / σ², and calls the trial
*identifiable* when that exceeds 2·log n, the BIC charge of the two extra
parameters. Each line adds ``identifiable_share`` and
``type_accuracy_identifiable`` (accuracy over the identifiable trials);
``type_accuracy`` is over all trials, as the targets are stated.
"""

import argparse
import json
import os
import time

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")  # tiny matrices: threads only cost

import numpy as np  # noqa: E402 - after the thread setting

from dofscout.perception import FitConfig, fit  # noqa: E402
from dofscout.perception.likelihood import COMPLEXITY_SCHEMES  # noqa: E402
from dofscout.perception.synthetic import synthetic_trajectory  # noqa: E402


def expected_evidence(tr, noise, noise_ori, orientation):
    """2ΔLL the noise-free path offers against the next simpler model (inf if rigid)."""
    if tr.joint_type == "rigid":
        return float("inf")
    centred = tr.p_true - tr.p_true.mean(axis=0)
    if tr.joint_type == "prismatic":
        return float((centred**2).sum()) / noise**2
    s = np.linalg.svd(centred, compute_uv=False)  # residual of the best line: all but s[0]
    gain = float((s[1:] ** 2).sum()) / noise**2
    if orientation:  # a door turns by q about a fixed axis; a drawer keeps one orientation
        gain += float(((tr.q_true - tr.q_true.mean()) ** 2).sum()) / noise_ori**2
    return gain


def run_condition(kind, noise, outliers, orientation, *, trials, rng, config):
    hits, axis_err, line_err, range_err, cpu, poses = 0, [], [], [], 0.0, 0
    ident, ident_hits = 0, 0
    for _ in range(trials):
        n = int(rng.integers(30, 301))
        tr = synthetic_trajectory(kind, rng=rng, n=n, noise_pos=noise, noise_ori=0.02,
                                  outlier_ratio=outliers)  # fmt: skip
        t0 = time.process_time()
        f = fit(tr.p_world, tr.quat_world if orientation else None, sigma_pos=noise,
                sigma_ori=0.02, rng=rng, config=config)  # fmt: skip
        cpu += time.process_time() - t0
        poses += n
        hits += f.joint_type == kind
        if expected_evidence(tr, noise, 0.02, orientation) > 2.0 * np.log(n):
            ident += 1
            ident_hits += f.joint_type == kind
        if f.joint_type != kind or f.axis is None:
            continue
        axis_err.append(np.degrees(np.arccos(min(1.0, abs(float(f.axis @ tr.axis))))))
        m = f.model
        point = m.center if kind == "revolute" else m.origin
        d = point - tr.point  # distance between the fitted and true axis lines
        line_err.append(float(np.linalg.norm(d - (d @ tr.axis) * tr.axis)))
        range_err.append(abs((f.q_range[1] - f.q_range[0]) - np.ptp(tr.q_true)))
    med = lambda x: float(np.median(x)) if x else None  # noqa: E731
    return {
        "complexity": config.complexity,
        "kind": kind,
        "noise_mm": noise * 1e3,
        "outliers": outliers,
        "orientation": orientation,
        "trials": trials,
        "type_accuracy": hits / trials,
        "identifiable_share": ident / trials,
        "type_accuracy_identifiable": ident_hits / ident if ident else None,
        "axis_err_deg_median": med(axis_err),
        "line_err_m_median": med(line_err),
        "range_err_median": med(range_err),
        "ms_per_fit": 1e3 * cpu / poses * 100,
    }


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--json", action="store_true", help="print JSON lines")
    ap.add_argument("--trials", type=int, default=50, help="trajectories per condition (50)")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument(
        "--complexity", action="append", choices=COMPLEXITY_SCHEMES,
        help="BIC parameter counts (repeat to compare; default the estimator's)",
    )  # fmt: skip
    args = ap.parse_args()
    warm = synthetic_trajectory("revolute", rng=np.random.default_rng(0), n=50)
    for quat in (None, warm.quat_world):  # compile (or load) the numba kernels untimed
        fit(warm.p_world, quat, rng=np.random.default_rng(0))
    for scheme in args.complexity or [FitConfig().complexity]:
        run_scheme(args, FitConfig(complexity=scheme))


def run_scheme(args, config):
    rng = np.random.default_rng(args.seed)
    for kind in ("revolute", "prismatic", "rigid"):
        for noise in (0.001, 0.005, 0.01):
            for outliers in (0.0, 0.1):
                for orientation in (False, True):
                    row = run_condition(
                        kind, noise, outliers, orientation, trials=args.trials, rng=rng,
                        config=config,
                    )  # fmt: skip
                    if args.json:
                        print(json.dumps(row), flush=True)
                    else:
                        print(
                            f"{config.complexity:5s} {kind:9s} {row['noise_mm']:4.1f} mm "
                            f"out {outliers:.1f} "
                            f"ori {orientation!s:5s} acc {row['type_accuracy']:.3f} "
                            f"ident {row['identifiable_share']:.3f} "
                            f"acc_ident {row['type_accuracy_identifiable']} "
                            f"axis {row['axis_err_deg_median']} ms {row['ms_per_fit']:.1f}",
                            flush=True,
                        )


if __name__ == "__main__":
    main()
