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

Every line also reports the calibration of the type probabilities over
rigid / prismatic / revolute / free: ``brier`` (mean Σ_k (p_k − y_k)²) and
``log_loss`` (mean −log p_true, p clipped at 1e-12).

The white-noise conditions run at the default settings (noise estimated
from the data), or with the true σ given (``--fixed-sigma``). The
``realistic`` conditions (``--realistic``, on by default) draw doors,
drawers, fixed parts and free bodies (``synthetic_trajectory``) and observe
them with a real recording's errors (``realistic_track``): AR(1) noise of
2.5 mm (ρ 0.9 or 0.95), a smooth warp bowing straight tracks by 3–10 mm,
slow drift, wobble, a marker off the body's origin, gaps, jittered
timestamps, short strokes (5–10 cm, 10–20°), and all at once; ``arm`` names
the selection being measured: "full" (the default), "no_ar" (white noise),
"no_drift", "no_radius_prior", "white_bic" (the white-noise BIC). There a
trial is *identifiable* when the signal that separates its type from the
others exceeds three times the largest error of the same shape the
condition adds: a door's sagitta (positions) or turn (orientations) against
the warp plus the noise, a drawer's stroke against drift, warp and noise
and, against a door, the circle through its bowed track (sagitta warp + 2σ)
implausible (radius over 2 m) or, with orientations, turning by more than
three times wobble plus noise; fixed parts and free bodies always.
"""

import argparse
import json
import os
import time

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")  # tiny matrices: threads only cost

import numpy as np  # noqa: E402 - after the thread setting

from dofscout.perception import MODEL_TYPES, FitConfig, fit  # noqa: E402
from dofscout.perception.likelihood import COMPLEXITY_SCHEMES  # noqa: E402
from dofscout.perception.synthetic import (  # noqa: E402
    RealisticErrors,
    realistic_track,
    synthetic_trajectory,
)


def calibration(probs, kind):
    """(Brier score, log loss) of one fit's type probabilities against the truth."""
    p = np.array([probs[k] for k in MODEL_TYPES])
    y = np.array([k == kind for k in MODEL_TYPES], dtype=float)
    return float(((p - y) ** 2).sum()), float(-np.log(max(p[MODEL_TYPES.index(kind)], 1e-12)))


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


def run_condition(kind, noise, outliers, orientation, *, trials, rng, config, fixed):
    hits, axis_err, line_err, range_err, cpu, poses = 0, [], [], [], 0.0, 0
    ident, ident_hits, brier, logloss = 0, 0, 0.0, 0.0
    for _ in range(trials):
        n = int(rng.integers(30, 301))
        tr = synthetic_trajectory(kind, rng=rng, n=n, noise_pos=noise, noise_ori=0.02,
                                  outlier_ratio=outliers)  # fmt: skip
        t0 = time.process_time()
        sig = (noise, 0.02) if fixed else ("auto", "auto")
        f = fit(tr.p_world, tr.quat_world if orientation else None, sigma_pos=sig[0],
                sigma_ori=sig[1], rng=rng, config=config)  # fmt: skip
        cpu += time.process_time() - t0
        poses += n
        hits += f.joint_type == kind
        b, ll = calibration(f.probabilities, kind)
        brier += b
        logloss += ll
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
        "brier": brier / trials,
        "log_loss": logloss / trials,
        "sigma": "fixed" if fixed else "auto",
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
    ap.add_argument("--fixed-sigma", action="store_true", help="white conditions: give the true σ")
    ap.add_argument("--no-white", action="store_true", help="skip the white-noise conditions")
    ap.add_argument("--no-realistic", action="store_true", help="skip the realistic conditions")
    ap.add_argument(
        "--arm", action="append", choices=sorted(ARMS),
        help="realistic conditions: selection arms to run (repeat; default all)",
    )  # fmt: skip
    args = ap.parse_args()
    warm = synthetic_trajectory("revolute", rng=np.random.default_rng(0), n=50)
    for quat in (None, warm.quat_world):  # compile (or load) the numba kernels untimed
        fit(warm.p_world, quat, rng=np.random.default_rng(0))
    if not args.no_white:
        for scheme in args.complexity or [FitConfig().complexity]:
            run_scheme(args, FitConfig(complexity=scheme))
    if not args.no_realistic:
        for arm in args.arm or list(ARMS):
            for row in run_realistic(arm, trials=args.trials, seed=args.seed):
                print(json.dumps(row) if args.json else _text(row), flush=True)


#: Selection arms of the realistic conditions: what each part of the
#: correlated selection buys.
ARMS = {
    "full": FitConfig(),
    "no_ar": FitConfig(max_correlation=0.0),
    "no_drift": FitConfig(drift_scale_pos=0.0, drift_scale_ori=0.0),
    "no_radius_prior": FitConfig(radius_prior=False),
    "white_bic": FitConfig(selection="white"),
}
_AR = {"ar_sigma": 0.0025, "ar_rho": 0.9, "ori_sigma": 0.02}
#: name → (errors, stroke ranges (m, rad) or None for the defaults, warp range [m])
REALISTIC = {
    "ar_0.9": (RealisticErrors(**_AR), None, None),
    "ar_0.95": (RealisticErrors(**(_AR | {"ar_rho": 0.95})), None, None),
    "warp": (RealisticErrors(**_AR), None, (0.003, 0.010)),
    "drift_wobble_offset": (
        RealisticErrors(**_AR, drift=0.005, wobble=np.deg2rad(1.5), marker_offset=0.03),
        None,
        None,
    ),
    "gaps_jitter": (RealisticErrors(**_AR, gaps=2, jitter=0.5), None, None),
    "short": (
        RealisticErrors(**_AR),
        ((0.05, 0.10), (np.deg2rad(10), np.deg2rad(20))),
        (0.003, 0.003),
    ),
    "all": (
        RealisticErrors(
            **(_AR | {"ar_rho": 0.95}),
            drift=0.005,
            wobble=np.deg2rad(1.5),
            marker_offset=0.03,
            gaps=2,
            jitter=0.5,
        ),  # fmt: skip
        None,
        (0.003, 0.010),
    ),
}


def _identifiable(kind, tr, err, orientation):
    """Whether the trial's type signal exceeds 3× the condition's errors of its shape."""
    noise = err.ar_sigma
    if kind in ("rigid", "free"):
        return True
    if kind == "prismatic":
        # against rigid: the stroke; against a door: the circle through the
        # bowed track must be an implausible door (radius over 2 m) or, with
        # orientations, turn by more than the wobble and noise could
        stroke = float(np.ptp(tr.q_true))
        r_eq = stroke**2 / (8.0 * (err.warp + 2.0 * noise) + 1e-12)
        door_ruled_out = r_eq > 2.0 or (
            orientation and stroke / r_eq > 3.0 * (err.wobble + err.ori_sigma)
        )
        return stroke > 3.0 * (err.drift + err.warp + noise) and door_ruled_out
    angle = float(np.ptp(tr.q_true))
    sagitta = tr.radius * (1.0 - np.cos(0.5 * angle))
    ok = sagitta > 3.0 * (err.warp + noise)
    if orientation:
        ok |= angle > 3.0 * (err.wobble + err.ori_sigma)
    return bool(ok)


def run_realistic(arm, *, trials, seed):
    config = ARMS[arm]
    rows = []
    for name, (base, strokes, warp_range) in REALISTIC.items():
        rng = np.random.default_rng(seed)  # every arm sees the same trajectories
        for kind in ("revolute", "prismatic", "rigid", "free"):
            for orientation in (False, True):
                hits = ident = ident_hits = 0
                brier = logloss = cpu = 0.0
                poses = 0
                for _ in range(trials):
                    n = int(rng.integers(60, 201))
                    kw = {}
                    if strokes is not None:
                        kw = {"opening_m": strokes[0], "opening_rad": strokes[1]}
                    tr = synthetic_trajectory(
                        kind, rng=rng, n=n, noise_pos=0.0, noise_ori=0.0, **kw
                    )
                    warp = float(rng.uniform(*warp_range)) if warp_range else 0.0
                    err = RealisticErrors(**(base.__dict__ | {"warp": warp}))
                    t, p, quat = realistic_track(tr, err, rng=rng)
                    t0 = time.process_time()
                    f = fit(p, quat if orientation else None, t=t, rng=rng, config=config)
                    cpu += time.process_time() - t0
                    poses += p.shape[0]
                    hit = f.joint_type == kind
                    hits += hit
                    b, ll = calibration(f.probabilities, kind)
                    brier += b
                    logloss += ll
                    if _identifiable(kind, tr, err, orientation):
                        ident += 1
                        ident_hits += hit
                rows.append({
                    "arm": arm, "condition": name, "kind": kind, "orientation": orientation,
                    "trials": trials, "type_accuracy": hits / trials,
                    "identifiable_share": ident / trials,
                    "type_accuracy_identifiable": ident_hits / ident if ident else None,
                    "brier": brier / trials, "log_loss": logloss / trials,
                    "ms_per_fit": 1e3 * cpu / poses * 100,
                })  # fmt: skip
    return rows


def _text(row):
    return (
        f"{row['arm']:15s} {row['condition']:20s} {row['kind']:9s} ori {row['orientation']!s:5s} "
        f"acc {row['type_accuracy']:.3f} acc_ident {row['type_accuracy_identifiable']} "
        f"brier {row['brier']:.3f} logloss {row['log_loss']:.3f} ms {row['ms_per_fit']:.1f}"
    )


def run_scheme(args, config):
    rng = np.random.default_rng(args.seed)
    for kind in ("revolute", "prismatic", "rigid"):
        for noise in (0.001, 0.005, 0.01):
            for outliers in (0.0, 0.1):
                for orientation in (False, True):
                    row = run_condition(
                        kind, noise, outliers, orientation, trials=args.trials, rng=rng,
                        config=config, fixed=args.fixed_sigma,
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
                            f"brier {row['brier']:.3f} "
                            f"axis {row['axis_err_deg_median']} ms {row['ms_per_fit']:.1f}",
                            flush=True,
                        )


if __name__ == "__main__":
    main()
