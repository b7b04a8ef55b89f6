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
"no_drift", "no_radius_prior", "white_bic" (the white-noise BIC), "em_noise"
(each model's EM at its own noise, ``FitConfig.em_noise``), "shared_rho"
(one noise for the channels across a joint and the coordinate along it,
``FitConfig.own_along_correlation`` off). There a
trial is *identifiable* when the signal that separates its type from the
others exceeds three times the largest error of the same shape the
condition adds: a door's sagitta (positions) or turn (orientations) against
the warp plus the noise, a drawer's stroke against drift, warp and noise
and, against a door, the circle through its bowed track (sagitta warp + 2σ)
implausible (radius over 2 m) or, with orientations, turning by more than
three times wobble plus noise; fixed parts and free bodies always. Beside
it each realistic line reports the *drift rule* (``*_drift_rule`` fields):
the same, except that a fixed part whose drift (linear in time) exceeds the
noise is not identifiable, since its noise-free track is that of a drawer
pushed as far at constant speed; with the Brier score and log loss of the
trials that rule leaves out.

Each fit draws from its own generator, seeded from the trajectories' stream:
the trajectories do not depend on how many random numbers the estimator
draws, so two versions of it see the same tracks.

``--real-like`` (off by default) runs the issue's two ``fit-joint`` checks —
a drawer of 30–45 cm bowed 5 mm by a warp of the sensor's space, a door of
45–110° and radius 0.25–0.6 m, 80–110 poses, AR(1) noise of 2.5 mm (ρ 0.9),
positions only as the real recordings are, at default settings — under
variants of the errors: ρ 0.8 / 0.96, σ 1.5 / 4 mm, warps of 3 and 10 mm and
of other shapes (asymmetric, S-shaped, a lens's radial distortion, a random
quadratic field), pauses before and after the push, a push out and back, a
jerky push, a marker off the body with wobble, gaps with jittered times,
white noise on top, and all at once. Each line gives ``type_accuracy``, the
identifiable trials' (the rule above: a drawer's circle through its bow must
have a radius over 2 m; a door's sagitta must exceed 3·(warp + σ)) and the
mean and least probability of the true type.
"""

import argparse
import json
import os
import time

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")  # tiny matrices: threads only cost

import numpy as np  # noqa: E402 - after the thread setting

from dofscout.perception import MODEL_TYPES, FitConfig, fit  # noqa: E402
from dofscout.perception.likelihood import COMPLEXITY_SCHEMES  # noqa: E402
from dofscout.perception.rotations import (  # noqa: E402
    cross,
    quat_from_axis_angle,
    quat_multiply,
    quat_normalize,
)
from dofscout.perception.synthetic import (  # noqa: E402
    RealisticErrors,
    random_unit,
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
        fit_rng = np.random.default_rng(int(rng.integers(2**63)))  # own stream: see the docstring
        t0 = time.process_time()
        sig = (noise, 0.02) if fixed else ("auto", "auto")
        f = fit(tr.p_world, tr.quat_world if orientation else None, sigma_pos=sig[0],
                sigma_ori=sig[1], rng=fit_rng, config=config)  # fmt: skip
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
        "--real-like", action="store_true",
        help="also run the fit-joint checks under variants of a real recording's errors",
    )  # fmt: skip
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
    if args.real_like:
        for row in run_real_like(trials=min(args.trials, 20), seed=args.seed):
            print(json.dumps(row), flush=True)


#: Selection arms of the realistic conditions: what each part of the
#: correlated selection buys.
ARMS = {
    "full": FitConfig(),
    "no_ar": FitConfig(max_correlation=0.0),
    "no_drift": FitConfig(drift_scale_pos=0.0, drift_scale_ori=0.0),
    "no_radius_prior": FitConfig(radius_prior=False),
    "white_bic": FitConfig(selection="white"),
    "em_noise": FitConfig(em_noise=True),
    "shared_rho": FitConfig(own_along_correlation=False),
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


def _identifiable_drift_rule(kind, tr, err, orientation):
    """:func:`_identifiable`, and a fixed part not when the drift exceeds the noise.

    A drift linear in time moves a fixed part along a line at constant
    speed: its noise-free track is the track of a drawer pushed as far at
    constant speed, and only priors tell them apart (as only the warp
    separates a short arc from a line). Reported beside the old rule
    (``*_drift_rule`` fields), not in its place.
    """
    if kind == "rigid" and err.drift > err.ar_sigma:
        return False
    return _identifiable(kind, tr, err, orientation)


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
                ident2 = ident2_hits = 0
                unident2 = []  # (Brier, log loss) of the trials the drift rule leaves out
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
                    fit_rng = np.random.default_rng(int(rng.integers(2**63)))
                    t0 = time.process_time()
                    f = fit(p, quat if orientation else None, t=t, rng=fit_rng, config=config)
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
                    if _identifiable_drift_rule(kind, tr, err, orientation):
                        ident2 += 1
                        ident2_hits += hit
                    else:
                        unident2.append((b, ll))
                rows.append({
                    "arm": arm, "condition": name, "kind": kind, "orientation": orientation,
                    "trials": trials, "type_accuracy": hits / trials,
                    "identifiable_share": ident / trials,
                    "type_accuracy_identifiable": ident_hits / ident if ident else None,
                    "brier": brier / trials, "log_loss": logloss / trials,
                    "ms_per_fit": 1e3 * cpu / poses * 100,
                    "identifiable_share_drift_rule": ident2 / trials,
                    "type_accuracy_identifiable_drift_rule": (
                        ident2_hits / ident2 if ident2 else None
                    ),
                    "brier_unidentifiable_drift_rule": (
                        float(np.mean([u[0] for u in unident2])) if unident2 else None
                    ),
                    "log_loss_unidentifiable_drift_rule": (
                        float(np.mean([u[1] for u in unident2])) if unident2 else None
                    ),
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


def _ar1_times(rng, t, sigma, rho):
    """AR(1) noise shape (n, 3) at times t, correlation rho per median step."""
    n = t.size
    e = np.empty((n, 3))
    e[0] = rng.normal(scale=sigma, size=3)
    dt = np.diff(t)
    for i in range(1, n):  # a recursion: n ≤ a few hundred
        r = rho ** (dt[i - 1] / np.median(dt))
        e[i] = r * e[i - 1] + rng.normal(scale=sigma * np.sqrt(1 - r * r), size=3)
    return e


def _profile(rng, n, kind):
    """The push's progress in [0, 1] at n samples: eased, with pauses, out and back, jerky."""
    s = np.linspace(0, 1, n)
    if kind == "pauses":
        a, b = rng.uniform(0.05, 0.25), rng.uniform(0.75, 0.95)
        return 0.5 - 0.5 * np.cos(np.pi * np.clip((s - a) / (b - a), 0, 1))
    if kind == "outback":
        back = rng.uniform(0.3, 0.8)
        ease = lambda x: 0.5 - 0.5 * np.cos(np.pi * x)  # noqa: E731
        return np.where(s < 0.6, ease(s / 0.6), 1 - back * ease((s - 0.6) / 0.4))
    if kind == "jerky":
        k = int(rng.integers(2, 5))
        edges = np.r_[0, np.sort(rng.uniform(0, 1, k - 1)), 1]
        levels = np.r_[0, np.sort(rng.uniform(0, 1, k - 1)), 1]
        x = np.zeros(n)
        for j in range(k):
            m = (s >= edges[j]) & (s <= edges[j + 1])
            loc = (s[m] - edges[j]) / max(edges[j + 1] - edges[j], 1e-9)
            x[m] = levels[j] + (levels[j + 1] - levels[j]) * np.clip(1.5 * loc, 0, 1)
        return x
    return 0.5 - 0.5 * np.cos(np.pi * s)


def _max_bow(q):
    """Largest distance of points q shape (m, 3) from their principal line [m]."""
    c = q - q.mean(0)
    d = np.linalg.svd(c, full_matrices=False)[2][0]
    return float(np.max(np.linalg.norm(c - (c @ d)[:, None] * d, axis=1)))


def _warp(rng, p, ref_len, mag, shape):
    """A smooth warp of space that bows a straight track of ref_len through p by mag."""
    c = p.mean(0)
    along = np.linalg.svd(p - c, full_matrices=False)[2][0]
    line = c + np.linspace(-0.5, 0.5, 50)[:, None] * ref_len * along
    if shape in ("bow", "asym", "s"):
        u = ((p - c) @ along) / (0.5 * ref_len)
        f = {"bow": 1 - u * u, "asym": (1 - u * u) * (1 + 0.6 * u) / 1.13,
             "s": 2.6 * u * (1 - u * u)}[shape]  # fmt: skip
        normal = cross(along, random_unit(rng))
        return p + mag * f[:, None] * (normal / np.linalg.norm(normal))
    if shape == "radial":  # a lens's distortion about a sensor 1-2 m away
        centre = c + rng.uniform(1.0, 2.0) * random_unit(rng)
        field = lambda x, k: centre + (x - centre) * (1 + k * np.sum((x - centre) ** 2, 1))[:, None]  # noqa: E731
        return field(p, 1e-4 * mag / max(_max_bow(field(line, 1e-4)), 1e-15))
    a = rng.normal(size=(3, 3, 3))  # "field": a random quadratic field
    field = lambda x: np.einsum("ijk,nj,nk->ni", a, x - c, x - c)  # noqa: E731
    return p + mag / max(_max_bow(line + field(line)), 1e-12) * field(p)


#: name → changes to the issue's errors, for --real-like
REAL_LIKE = {
    "issue": {}, "rho_0.8": {"rho": 0.8}, "rho_0.96": {"rho": 0.96},
    "sigma_1.5mm": {"sigma": 0.0015}, "sigma_4mm": {"sigma": 0.004},
    "warp_3mm": {"warp": 0.003}, "warp_10mm": {"warp": 0.010},
    "warp_asymmetric": {"shape": "asym"}, "warp_s": {"shape": "s"},
    "warp_radial": {"shape": "radial"}, "warp_field": {"shape": "field"},
    "pauses": {"profile": "pauses"}, "out_and_back": {"profile": "outback"},
    "jerky": {"profile": "jerky"},
    "offset_wobble": {"offset": 0.04, "wobble": np.deg2rad(1.5)},
    "gaps_jitter": {"gaps": 2, "jitter": 0.5}, "white_on_ar": {"white": 0.001},
    "all": {"rho": 0.95, "shape": "field", "profile": "pauses", "offset": 0.03,
            "wobble": np.deg2rad(1.0), "gaps": 1, "jitter": 0.3},
}  # fmt: skip


def _real_like_track(rng, kind, v):  # noqa: PLR0914 - one track, read top to bottom
    """One positions-only track of the --real-like checks: (t, p, stroke, radius)."""
    n = int(rng.integers(80, 111))
    if kind == "prismatic":
        stroke, radius = float(rng.uniform(0.3, 0.45)), 0.4
    else:
        stroke = float(rng.uniform(np.deg2rad(45), np.deg2rad(110)))
        radius = float(rng.uniform(0.25, 0.6))
    q = rng.choice([-1.0, 1.0]) * stroke * _profile(rng, n, v.get("profile", "ease"))
    axis, point = random_unit(rng), rng.uniform(-1, 1, 3)
    quat = np.broadcast_to(quat_normalize(rng.normal(size=4)), (n, 4))
    if kind == "prismatic":
        p, ref_len = point + q[:, None] * axis, stroke
    else:
        u = cross(axis, random_unit(rng))
        u /= np.linalg.norm(u)
        p = point + radius * (np.cos(q)[:, None] * u + np.sin(q)[:, None] * cross(axis, u))
        quat = quat_multiply(quat_from_axis_angle(np.broadcast_to(axis, (n, 3)), q), quat)
        ref_len = 2 * radius * np.sin(stroke / 2)
    if v.get("offset", 0.0) > 0:  # a marker off the body, the body wobbling
        w = v["wobble"] * np.sin(2 * np.pi * rng.uniform(1, 3) * np.linspace(0, 1, n))
        quat = quat_multiply(
            quat_from_axis_angle(np.broadcast_to(random_unit(rng), (n, 3)), w), quat
        )
        off = np.concatenate([v["offset"] * random_unit(rng), [0.0]])
        conj = np.array([-1.0, -1.0, -1.0, 1.0])
        moved = quat_multiply(quat_multiply(quat, np.broadcast_to(off, (n, 4))), quat * conj)[:, :3]
        p = p + moved - moved[0]
    p = _warp(rng, p, max(ref_len, 0.05), v.get("warp", 0.005), v.get("shape", "bow"))
    t = np.arange(n) / 30.0
    if v.get("jitter", 0.0) > 0:
        t = np.maximum.accumulate(t + rng.uniform(-0.5, 0.5, n) * v["jitter"] / 30.0)
    p = p + _ar1_times(rng, t, v.get("sigma", 0.0025), v.get("rho", 0.9))
    p = p + rng.normal(scale=v.get("white", 0.0) + 1e-12, size=p.shape)
    keep = np.ones(n, dtype=bool)
    for _ in range(v.get("gaps", 0)):
        start = int(rng.integers(1, n - n // 10 - 1))
        keep[start : start + n // 10] = False
    return t[keep], p[keep], stroke, radius


def run_real_like(*, trials, seed):
    """The issue's fit-joint checks under variants of the errors (see the docstring)."""
    rows = []
    for name, v in REAL_LIKE.items():
        for kind in ("prismatic", "revolute"):
            rng = np.random.default_rng(seed)
            hits = ident = ident_hits = 0
            p_true, cpu, poses = [], 0.0, 0
            for _ in range(trials):
                t, p, stroke, radius = _real_like_track(rng, kind, v)
                t0 = time.process_time()
                f = fit(p, t=t, rng=np.random.default_rng(0))  # fit-joint's defaults
                cpu += time.process_time() - t0
                poses += p.shape[0]
                hit = f.joint_type == kind
                hits += hit
                p_true.append(f.probabilities[kind])
                bow, sigma = v.get("warp", 0.005), v.get("sigma", 0.0025)
                if kind == "prismatic":
                    ok = stroke**2 / (8.0 * (bow + 2.0 * sigma)) > 2.0
                else:
                    ok = radius * (1.0 - np.cos(0.5 * stroke)) > 3.0 * (bow + sigma)
                ident += ok
                ident_hits += ok and hit
            rows.append({
                "real_like": name, "kind": kind, "trials": trials, "type_accuracy": hits / trials,
                "identifiable_share": ident / trials,
                "type_accuracy_identifiable": ident_hits / ident if ident else None,
                "p_true_mean": float(np.mean(p_true)), "p_true_min": float(np.min(p_true)),
                "ms_per_fit": 1e3 * cpu / poses * 100,
            })  # fmt: skip
    return rows


if __name__ == "__main__":
    main()
