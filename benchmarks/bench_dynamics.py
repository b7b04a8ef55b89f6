"""Joint-dynamics inference: dofscout's default, the plain reference, PyMC Metropolis and SMC.

Synthetic series (10 doors in rad, 10 drawers in m per 20), bouncing off no
limit, the upper, the lower or both, sampled at 30 Hz with 2 mm (or 2 mrad)
noise; the truth is simulated with 10 substeps per sample. Every method sees
the same data, the same model (``substeps`` model steps per sample) and the
same priors (the default uniform ones on L, U, F; N(o_0, 0.32²) on p0;
N(first difference / dt, ·) on v0; U(1e-4, 0.1) on σ).

Where the data inform a parameter: a limit is informed when the true path
reaches it (checked on the noise-free truth); friction is informed when the
true speed drops by at least 10 % over the series (every series here). RMSE
and coverage90 (share of informed parameters whose 5–95 % interval holds the
truth) use informed parameters only; ``coverage90_all`` uses all three.

Methods, on the same series in one process:

- ``dofscout``: the default sampler (mode-wise Laplace + importance sampling,
  :mod:`dofscout.dynamics.importance`); ``fallbacks`` counts the series it
  handed to the reference;
- ``reference`` (``--reference`` or ``--compare-pymc``): the plain reference,
  emcee's stretch move from a SciPy MAP, :data:`PAPER_LIKE_CONFIG` sizes;
- ``dofscout-no-<stage>`` (``--ablate``): the default with one stage off;
- ``pymc`` (``--compare-pymc``): PyMC Metropolis as the paper ran it, 20,000
  draws of which 5,000 are tuning/burn-in, thin 2, one chain, started at
  dofscout's MAP search (which its time includes);
- ``pymc-smc`` (``--compare-pymc``): ``pm.sample_smc`` (its default IMH
  kernel, 1,000 particles, one chain) from the priors.

PyMC's likelihood calls the same compiled log likelihood through a PyTensor
Op, so the speedups measure the samplers, not Python against numba. PyMC comes
from ``make bench-env``; ``--pymc-series N`` runs its two arms on the first N
series only (its timings are then compared with dofscout's on those).

Output, one JSON line each: the simulator's speed (10,000 parameter sets ×
200 steps); per method ``seconds`` (wall time: median, p90, p95, max a
series; for dofscout's arms also ``cpu_seconds``, this process's CPU time),
``rmse``, ``coverage90``, ``ess_min`` (median) and R-hat where it applies;
then ``speedup_vs_pymc`` (Metropolis) and ``speedup_vs_pymc_smc`` against
dofscout's arm (run first), and the ``_paired`` ones: dofscout's default
timed again on each series just before PyMC runs it (the median of three),
the median over the series of the ratios, wall and CPU, so that a load
that changes during the run (the PyMC arms take minutes) cancels.

``--mujoco N`` adds a condition nobody here wrote the series of: N doors
and drawers simulated by MuJoCo itself (:func:`make_mujoco_cases`: damping,
friction loss, armature, soft limits of five kinds, 1-5 mm of noise, 30-200
samples), scored as above, with ``confident_miss`` (series with an informed
parameter more than 4 sds off, reported for every dofscout arm) and, for
this set, ``confident_miss_by`` and ``series_by``: damped joints (the true
rate above 0.05 /s), joints a limit stopped dead, and the others.

Usage: ``python benchmarks/bench_dynamics.py --json [--compare-pymc] [--series N] [--mujoco N]``.
"""

import argparse
import json
import logging
import time
from dataclasses import dataclass, replace

import numpy as np

from dofscout.dynamics import (
    DEFAULT_UNIFORM_PRIOR,
    PAPER_LIKE_CONFIG,
    InferenceConfig,
    LaplaceImportanceSampler,
    build_log_posterior,
    find_map,
    infer,
    simulate,
    synthetic_series,
)
from dofscout.dynamics.diagnostics import effective_sample_size
from dofscout.dynamics.model import log_likelihood

DT = 1.0 / 30.0
NOISE = 0.002
SCENARIOS = ("none", "upper", "lower", "both")


@dataclass(frozen=True)
class Case:
    """One synthetic series and its truth."""

    kind: str
    scenario: str
    theta: np.ndarray  # (lower, upper, friction)
    p0: float
    v0: float
    obs: np.ndarray
    truth: np.ndarray
    informed: np.ndarray  # (3,) bool
    damping: float = 0.0  # the true viscous rate [1/s] (MuJoCo's damping over qM)
    dead_stop: bool = False  # it came to rest at a limit it hit (MuJoCo's soft limits)


def _hits(row5: tuple[float, float, float, float, float], n: int) -> tuple[bool, bool]:
    lower, upper = row5[0], row5[1]
    row = np.array([row5])
    free_up, free_lo = row.copy(), row.copy()
    free_up[0, 1], free_lo[0, 0] = np.inf, -np.inf
    hit_up = simulate(free_up, n, DT, substeps=10)[0].max() > upper
    hit_lo = simulate(free_lo, n, DT, substeps=10)[0].min() < lower
    return bool(hit_lo), bool(hit_up)


def make_cases(rng: np.random.Generator, count: int = 20) -> list[Case]:
    cases = []
    for i in range(count):
        kind = "door" if i % 2 == 0 else "drawer"
        scenario = SCENARIOS[(i // 2) % 4]
        want = (scenario in ("lower", "both"), scenario in ("upper", "both"))
        while True:
            if kind == "door":
                lower, upper = rng.uniform(-1.2, -0.1), rng.uniform(0.3, 1.9)
                friction, speed = rng.uniform(0.3, 4.0), rng.uniform(0.5, 2.0)
            else:
                lower, upper = rng.uniform(-0.6, -0.05), rng.uniform(0.1, 0.8)
                friction, speed = rng.uniform(0.2, 3.0), rng.uniform(0.2, 1.0)
            p0 = rng.uniform(lower + 0.02, upper - 0.02)
            v0 = speed * rng.choice([-1.0, 1.0])
            n = int(rng.integers(60, 201))
            if _hits((lower, upper, friction, p0, v0), n) != want:
                continue
            obs, truth = synthetic_series(
                lower, upper, friction, p0=p0, v0=v0, n=n, dt=DT, noise_sd=NOISE, rng=rng
            )
            speed_drop = (abs(v0) - abs(np.diff(truth[-2:])[0]) / DT) / abs(v0)
            informed = np.array([want[0], want[1], speed_drop >= 0.1])
            theta = np.array([lower, upper, friction])
            cases.append(Case(kind, scenario, theta, p0, v0, obs, truth, informed))
            break
    return cases


# The MuJoCo condition (--mujoco): limit constants (solref, solimp) drawn from
# MuJoCo's default, stiffer and softer ones, a bouncier one and the built
# scenes' direct form (dofscout.worlds.build.LIMIT_SOLREF / LIMIT_SOLIMP).
_SOLREFS = ((0.02, 1.0), (0.005, 1.0), (0.01, 0.3), (0.008, 0.15), (-9.0e4, -6.0))
_SOLIMPS = (
    (0.9, 0.95, 0.001, 0.5, 2.0),
    (0.95, 0.99, 0.001, 0.5, 2.0),
    (0.8, 0.95, 0.01, 0.5, 2.0),
)
_MJ_STEPS = 20  # MuJoCo steps a sample: a 600 Hz simulation seen at 30 Hz


def _mujoco_xml(kind: str, rng: np.random.Generator) -> tuple[str, dict]:
    """One door (hinge) or drawer (slide) with drawn dynamics; the MJCF and its constants."""
    solref, solimp = _SOLREFS[rng.integers(len(_SOLREFS))], _SOLIMPS[rng.integers(len(_SOLIMPS))]
    if kind == "door":
        lower, upper = rng.uniform(-0.6, -0.05), rng.uniform(0.5, 1.8)
        width, mass = rng.uniform(0.4, 0.9), rng.uniform(3.0, 15.0)
        damping = 0.0 if rng.random() < 0.3 else rng.uniform(0.1, 4.0)
        friction, armature = rng.uniform(0.1, 3.0), rng.uniform(0.0, 0.3)
        joint = f'type="hinge" axis="0 0 1" pos="{-width / 2} 0 0"'
        size = f"{width / 2} 0.02 0.4"
    else:
        lower, upper = rng.uniform(-0.08, -0.01), rng.uniform(0.15, 0.5)
        width, mass = 0.0, rng.uniform(1.0, 8.0)
        damping = 0.0 if rng.random() < 0.3 else rng.uniform(0.2, 10.0)
        friction, armature = rng.uniform(0.3, 8.0), rng.uniform(0.0, 1.0)
        joint = 'type="slide" axis="1 0 0"'
        size = "0.2 0.25 0.08"
    ref = " ".join(f"{v:g}" for v in solref)
    imp = " ".join(f"{v:g}" for v in solimp)
    xml = f"""<mujoco><compiler angle="radian"/>
<option timestep="{DT / _MJ_STEPS}" gravity="0 0 0"/><worldbody>
<body name="part"><joint name="j" {joint} range="{lower} {upper}" limited="true"
damping="{damping}" frictionloss="{friction}" armature="{armature}" solreflimit="{ref}"
solimplimit="{imp}"/><geom type="box" size="{size}" mass="{mass}" contype="0"
conaffinity="0"/></body></worldbody></mujoco>"""
    consts = {"lower": lower, "upper": upper, "damping": damping, "frictionloss": friction,
              "solref": solref, "solimp": solimp, "width": width}  # fmt: skip
    return xml, consts


def make_mujoco_cases(rng: np.random.Generator, count: int = 20) -> list[Case]:
    """Doors and drawers simulated by MuJoCo itself: series the model did not write.

    Each joint gets a drawn damping (none in 30 %), friction loss, armature
    and limit constants (:data:`_SOLREFS`, :data:`_SOLIMPS`), a start inside
    its range at a drawn speed, 30-200 samples at 30 Hz (600 Hz simulated)
    and a sensor noise of 1-5 mm (a door's at its handle, its width out).
    The truth: F is the friction loss over the joint's inertia (armature
    included, MuJoCo's own ``qM``); a limit is the furthest the simulated
    path went past the declared range on that side (the learned limit is
    where the bounces turn, soft-limit overshoot included, which the
    twin's export takes off downstream), the declared one where it did not
    go past. Informed: a limit the path came within 1 % of the range (or
    three noise sds) of; F where the friction alone would have taken 10 %
    of the start speed over the time the joint moved.
    """
    import mujoco  # noqa: PLC0415  # only this condition needs the simulator

    cases = []
    for i in range(count):
        kind = "door" if i % 2 == 0 else "drawer"
        xml, c = _mujoco_xml(kind, rng)
        model = mujoco.MjModel.from_xml_string(xml)
        data = mujoco.MjData(model)
        n = int(rng.integers(30, 201))
        lower, upper = c["lower"], c["upper"]
        span = upper - lower
        data.qpos[0] = rng.uniform(lower + 0.05 * span, upper - 0.05 * span)
        speed = rng.uniform(0.5, 4.0) if kind == "door" else rng.uniform(0.2, 1.5)
        data.qvel[0] = speed * rng.choice([-1.0, 1.0])
        mujoco.mj_forward(model, data)
        full = np.zeros((1, 1))
        mujoco.mj_fullM(model, data, full)
        inertia = float(full[0, 0])
        p0, v0 = float(data.qpos[0]), float(data.qvel[0])
        fine = np.empty((n - 1) * _MJ_STEPS + 1)
        fine[0] = p0
        for k in range(1, fine.size):
            mujoco.mj_step(model, data)
            fine[k] = data.qpos[0]
        truth = fine[::_MJ_STEPS].copy()
        noise_mm = rng.uniform(0.001, 0.005)
        noise = noise_mm / c["width"] if kind == "door" else noise_mm
        obs = truth + noise * rng.standard_normal(n)
        friction = c["frictionloss"] / inertia
        low_t = min(lower, float(fine.min())) if fine.min() < lower else lower
        high_t = max(upper, float(fine.max())) if fine.max() > upper else upper
        near = max(0.01 * span, 3.0 * noise)
        speeds = np.abs(np.diff(fine)) / (DT / _MJ_STEPS)
        moving = float(np.count_nonzero(speeds > 0.01 * abs(v0))) * DT / _MJ_STEPS
        informed = np.array(
            [fine.min() < lower + near, fine.max() > upper - near,
             friction * moving >= 0.1 * abs(v0)]
        )  # fmt: skip
        theta = np.array([low_t, high_t, friction])
        # At rest where it ended, within 3 % of the range of a limit it went past.
        rest = fine[-1]
        dead = bool(
            speeds[-_MJ_STEPS:].max() < 0.01 * abs(v0)
            and min(abs(rest - low_t), abs(rest - high_t)) < 0.03 * span
            and (fine.min() < lower or fine.max() > upper)
        )
        cases.append(
            Case(kind, "mujoco", theta, p0, v0, obs, truth, informed,
                 damping=c["damping"] / inertia, dead_stop=dead)
        )  # fmt: skip
    return cases


def _seconds(results: list[dict]) -> dict:
    t = np.array([r["seconds"] for r in results])
    return {
        "median": float(np.median(t)),
        "p90": float(np.quantile(t, 0.9)),
        "p95": float(np.quantile(t, 0.95)),
        "max": float(t.max()),
    }


def score(method: str, results: list[dict], cases: list[Case]) -> dict:
    err: dict[str, list[float]] = {k: [] for k in "LUF"}
    covered, covered_all = [], []
    by: dict[str, list[bool]] = {k: [] for k in "LUF"}
    for res, case in zip(results, cases, strict=False):
        inside = (res["q05"] <= case.theta) & (case.theta <= res["q95"])
        covered_all.extend(inside.tolist())
        for j, key in enumerate("LUF"):
            if case.informed[j]:
                err[key].append(res["mean"][j] - case.theta[j])
                covered.append(bool(inside[j]))
                by[key].append(bool(inside[j]))
    r_hat = [r["r_hat"] for r in results if "r_hat" in r]
    # A confident miss: some informed parameter more than 4 sds from the truth.
    missed = [
        bool(np.any(np.abs(res["mean"] - case.theta)[case.informed]
                    > 4.0 * np.asarray(res["sd"])[case.informed]))
        for res, case in zip(results, cases, strict=False) if "sd" in res
    ]  # fmt: skip
    out = {
        "method": method,
        "seconds_per_series": float(np.median([r["seconds"] for r in results])),
        "seconds": _seconds(results),
        # CPU time of this process: on a shared machine, what the wall time
        # would be without the other jobs (the inference is single-threaded).
        **(
            {"cpu_seconds": _seconds([{"seconds": r["cpu_seconds"]} for r in results])}
            if all("cpu_seconds" in r for r in results)
            else {}
        ),
        "rmse": {k: float(np.sqrt(np.mean(np.square(v)))) if v else None for k, v in err.items()},
        "coverage90": float(np.mean(covered)),
        "coverage90_all": float(np.mean(covered_all)),
        # With 38 informed parameters a 90 % interval covers all of them 1.8 %
        # of the time: use --series 100 or more to judge calibration.
        "coverage90_by": {k: float(np.mean(v)) if v else None for k, v in by.items()},
        "ess_min": float(np.median([r["ess_min"] for r in results])),
        "n_informed": {k: len(v) for k, v in err.items()},
        "series": len(results),
    }
    if missed:
        out["confident_miss"] = int(sum(missed))
    if any(c.damping > 0 or c.dead_stop for c in cases):
        # Where the confident misses are: on damped joints (MuJoCo's rate
        # over qM above 0.05 /s), on joints a limit stopped dead, and others.
        hits = [(m, c) for m, c in zip(missed, cases, strict=False)]
        out["confident_miss_by"] = {
            "damped": int(sum(m and c.damping > 0.05 and not c.dead_stop for m, c in hits)),
            "dead_stop": int(sum(m and c.dead_stop for m, c in hits)),
            "other": int(sum(m and c.damping <= 0.05 and not c.dead_stop for m, c in hits)),
        }
        out["series_by"] = {
            "damped": int(sum(c.damping > 0.05 and not c.dead_stop for c in cases)),
            "dead_stop": int(sum(c.dead_stop for c in cases)),
        }
    if r_hat:
        out["r_hat_median"] = float(np.median(r_hat))
        out["r_hat_over_1.1"] = int(sum(r > 1.1 for r in r_hat))
    if method.startswith("dofscout"):
        # Series the default did not sample itself: handed to emcee, or
        # answered by the range they cover (``seen_range:<reason>``).
        out["fallbacks"] = int(sum(r.get("sampler") != "laplace_is" for r in results))
        out["damped"] = int(sum(r.get("damping", 0.0) > 0.0 for r in results))
    return out


def run_dofscout(
    cases: list[Case], rng: np.random.Generator, config: InferenceConfig
) -> list[dict]:
    infer(cases[0].obs, DT, rng=np.random.default_rng(0), config=config)  # compile / warm caches
    out = []
    for case in cases:
        cpu = time.process_time()
        post = infer(case.obs, DT, rng=rng, config=config)
        out.append(
            {
                "mean": post.mean,
                "sd": post.sd,
                "q05": post.quantiles[0],
                "q95": post.quantiles[-1],
                "seconds": post.seconds,
                "cpu_seconds": time.process_time() - cpu,
                "ess_min": post.ess_min,
                "r_hat": post.r_hat,
                "sampler": post.sampler,
                "damping": post.damping,
            }
        )
    return out


def run_ablation(cases: list[Case], seed: int, stage: str) -> list[dict]:
    """The default with one stage switched off (the sampler called directly)."""
    sampler = replace(LaplaceImportanceSampler(), **{stage: False})
    config = InferenceConfig()
    rng = np.random.default_rng(seed)
    out = []
    for case in cases:
        start = time.perf_counter()
        post = sampler.sample(
            build_log_posterior(case.obs, DT, config=config), rng=rng, config=config
        )
        out.append(
            {
                "mean": post.mean,
                "q05": post.quantiles[0],
                "q95": post.quantiles[-1],
                "seconds": time.perf_counter() - start,
                "ess_min": post.ess_min,
                "r_hat": post.r_hat,
                "sampler": post.sampler,
            }
        )
    return out


def beside(case: Case, config: InferenceConfig, repeats: int = 3) -> dict:
    """The default sampler on one series, ``repeats`` times: the median wall and CPU seconds.

    Run right before PyMC's run of the same series, so that both arms meet
    the same load (the other jobs on the machine change within minutes).
    """
    wall, cpu = [], []
    for r in range(repeats):
        start, start_cpu = time.perf_counter(), time.process_time()
        infer(case.obs, DT, rng=np.random.default_rng(r), config=config)
        wall.append(time.perf_counter() - start)
        cpu.append(time.process_time() - start_cpu)
    return {"seconds": float(np.median(wall)), "cpu_seconds": float(np.median(cpu))}


def run_pymc(
    cases: list[Case],
    rng: np.random.Generator,
    config: InferenceConfig,
    *,
    smc: bool = False,
    paired: list[dict] | None = None,
) -> list[dict]:
    """PyMC Metropolis from dofscout's MAP (the paper's run), or ``pm.sample_smc``.

    With ``paired``, dofscout's default runs on each series just before
    PyMC does (:func:`beside`); its times are appended there.
    """
    # PyMC is the optional `bench` extra: imported only under --compare-pymc.
    import pymc as pm  # noqa: PLC0415
    import pytensor.tensor as pt  # noqa: PLC0415
    from pytensor.graph.op import Op  # noqa: PLC0415

    logging.getLogger("pymc").setLevel(logging.ERROR)

    class LogLik(Op):
        itypes = [pt.dvector]
        otypes = [pt.dscalar]

        def __init__(self, obs: np.ndarray, substeps: int) -> None:
            self.obs = obs
            self.substeps = substeps

        def perform(self, node, inputs, outputs):  # noqa: ARG002
            x = inputs[0]
            lower, upper, _, p0, _, _ = x
            ok = lower < upper and lower <= p0 <= upper
            value = (
                log_likelihood(x[None, :], self.obs, DT, substeps=self.substeps)[0]
                if ok
                else -np.inf
            )
            outputs[0][0] = np.asarray(value, dtype=np.float64)

    out = []
    for case in cases:
        if paired is not None:
            paired.append(beside(case, config))
        start, start_cpu = time.perf_counter(), time.process_time()
        post = build_log_posterior(case.obs, DT, config=config)
        obs = post.obs
        x_map = None if smc else find_map(post, rng=rng, config=config)
        prior = DEFAULT_UNIFORM_PRIOR
        with pm.Model():
            lower = pm.Uniform("L", prior.low[0], prior.high[0])
            upper = pm.Uniform("U", prior.low[1], prior.high[1])
            friction = pm.Uniform("F", prior.low[2], prior.high[2])
            p0 = pm.Normal("p0", mu=post.p0_mean, sigma=post.p0_sd)
            v0 = pm.Normal("v0", mu=post.v0_mean, sigma=post.v0_sd)
            sigma = pm.Uniform("sigma", post.noise_lo, post.noise_hi)
            params = pt.stack([lower, upper, friction, p0, v0, sigma])
            pm.Potential("lik", LogLik(obs, config.substeps)(params))
            seed = int(rng.integers(2**31))
            if smc:
                trace = pm.sample_smc(
                    draws=1000,
                    chains=1,
                    cores=1,
                    progressbar=False,
                    compute_convergence_checks=False,
                    random_seed=seed,
                    return_inferencedata=False,
                )
            else:
                assert x_map is not None  # noqa: S101
                names = ("L", "U", "F", "p0", "v0", "sigma")
                init = dict(zip(names, x_map.tolist(), strict=True))
                trace = pm.sample(
                    draws=15000,
                    tune=5000,
                    step=pm.Metropolis(),
                    chains=1,
                    cores=1,
                    initvals=init,
                    progressbar=False,
                    compute_convergence_checks=False,
                    random_seed=seed,
                    return_inferencedata=False,
                )
        draws = np.column_stack([trace["L"], trace["U"], trace["F"]])
        if not smc:
            draws = draws[::2]
        seconds = time.perf_counter() - start
        cpu_seconds = time.process_time() - start_cpu
        # SMC's particles are independent after resampling: their count is the ESS.
        ess = np.full(3, float(draws.shape[0])) if smc else effective_sample_size(draws[:, None, :])
        out.append(
            {
                "mean": draws.mean(axis=0),
                "q05": np.quantile(draws, 0.05, axis=0),
                "q95": np.quantile(draws, 0.95, axis=0),
                "seconds": seconds,
                "cpu_seconds": cpu_seconds,
                "ess_min": float(ess.min()),
            }
        )
    return out


def time_simulator(rng: np.random.Generator, sets: int = 10_000, steps: int = 200) -> dict:
    """Median wall time of one call simulating ``sets`` parameter sets (one model step a sample)."""
    rows = np.column_stack(
        [
            np.full(sets, -1.0),
            np.full(sets, 1.5),
            rng.uniform(0.0, 5.0, sets),
            rng.uniform(-0.5, 0.5, sets),
            rng.uniform(-2.0, 2.0, sets),
        ]
    )
    simulate(rows[:2], steps, DT)  # compile / load the cache
    times = []
    for _ in range(7):
        start = time.perf_counter()
        simulate(rows, steps, DT)
        times.append(time.perf_counter() - start)
    return {"kernel": "simulate", "sets": sets, "steps": steps, "ms": 1e3 * float(np.median(times))}


def _paired(theirs: list[dict], ours: list[dict], key: str) -> float:
    """Median over the series of PyMC's ``key`` over dofscout's just before it."""
    return float(np.median([t[key] / o[key] for t, o in zip(theirs, ours, strict=True)]))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--json", action="store_true", help="print JSON lines only")
    parser.add_argument(
        "--compare-pymc", action="store_true", help="also run the reference and PyMC's samplers"
    )
    parser.add_argument("--reference", action="store_true", help="also run the plain reference")
    parser.add_argument("--ablate", action="store_true", help="the default with each stage off")
    parser.add_argument("--series", type=int, default=20, help="number of synthetic series")
    parser.add_argument("--pymc-series", type=int, default=None, help="PyMC on the first N only")
    parser.add_argument("--seed", type=int, default=2014)
    parser.add_argument(
        "--mujoco", type=int, default=0, metavar="N",
        help="also N doors and drawers simulated by MuJoCo (make_mujoco_cases)",
    )  # fmt: skip
    args = parser.parse_args()
    cases = make_cases(np.random.default_rng(args.seed), args.series)
    config = InferenceConfig()
    ours_raw = run_dofscout(cases, np.random.default_rng(args.seed + 1), config)
    ours = score("dofscout", ours_raw, cases)
    lines = [time_simulator(np.random.default_rng(args.seed)), ours]
    if args.reference or args.compare_pymc:
        ref = run_dofscout(cases, np.random.default_rng(args.seed + 3), PAPER_LIKE_CONFIG)
        lines.append(score("reference", ref, cases))
    if args.mujoco:
        sim = make_mujoco_cases(np.random.default_rng(args.seed + 5), args.mujoco)
        raw = run_dofscout(sim, np.random.default_rng(args.seed + 6), config)
        lines.append({**score("dofscout-mujoco", raw, sim), "condition": "mujoco"})
    if args.ablate:
        for stage in ("refine", "defensive", "adapt"):
            raw = run_ablation(cases, args.seed + 1, stage)
            lines.append(score(f"dofscout-no-{stage}", raw, cases))
    if args.compare_pymc:
        sub = cases[: args.pymc_series] if args.pymc_series else cases
        ours_sub = float(np.median([r["seconds"] for r in ours_raw[: len(sub)]]))
        by_metro: list[dict] = []
        by_smc: list[dict] = []
        metro_raw = run_pymc(sub, np.random.default_rng(args.seed + 2), config, paired=by_metro)
        smc_raw = run_pymc(
            sub, np.random.default_rng(args.seed + 4), config, smc=True, paired=by_smc
        )
        metro, smc = score("pymc", metro_raw, sub), score("pymc-smc", smc_raw, sub)
        lines += [
            metro,
            smc,
            {
                "pymc_series": len(sub),
                "dofscout_seconds_on_those": ours_sub,
                "speedup_vs_pymc": metro["seconds_per_series"] / ours_sub,
                "speedup_vs_pymc_smc": smc["seconds_per_series"] / ours_sub,
                # Series by series, dofscout timed just before PyMC on the
                # same series (the same load): the median of the ratios.
                "speedup_vs_pymc_paired": _paired(metro_raw, by_metro, "seconds"),
                "speedup_vs_pymc_paired_cpu": _paired(metro_raw, by_metro, "cpu_seconds"),
                "speedup_vs_pymc_smc_paired": _paired(smc_raw, by_smc, "seconds"),
                "speedup_vs_pymc_smc_paired_cpu": _paired(smc_raw, by_smc, "cpu_seconds"),
            },
        ]
    for line in lines:
        print(json.dumps(line) if args.json else json.dumps(line, indent=2), flush=True)


if __name__ == "__main__":
    main()
