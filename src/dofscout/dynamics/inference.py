"""MCMC inference of the joint parameters (lower, upper, friction) from q(t).

Model (paper Sec. VI-B, Eqs. 10–13; units in :mod:`dofscout.dynamics.model`):
``o_t = p_t + ε``, ``ε ~ N(0, σ²)``, with ``p_t`` the point-mass path from
``(p0, v0)`` under Coulomb deceleration ``F`` between elastic limits ``L`` and
``U``. The nuisance parameters ``p0``, ``v0`` and ``σ`` are sampled along with
θ = (L, U, F) and marginalised out.

Priors: θ from a :class:`~dofscout.dynamics.priors.UniformPrior` (the default,
the original code's) or a :class:`~dofscout.dynamics.priors.GaussianPrior`
(the belief's current θ), always restricted to ``F >= 0`` and
``L <= p0 <= U``; ``p0 ~ N(o_0, p0_sd²)``; ``v0 ~ N((o_1 − o_0)/dt, v0_sd² +
2·σ̂²/dt²)`` (the first difference is a noisy centre, so its noise, from the
robust estimate ``σ̂``, widens the prior); ``σ ~ U(noise_sd_range)``.

Why the limits stay honest: the likelihood is flat in a limit the path never
reaches, so such a limit's posterior is its prior truncated at the path's
extreme and keeps all of the prior's mass beyond the observed range.

Sampling, with emcee (one compiled log-posterior call per ensemble step), one
ensemble per *kind of bounce* (which limits the path reflects off: none, the
lower, the upper or both; :func:`~dofscout.dynamics.model.bounce_kinds`). The
kinds split the parameter space into disjoint regions, so the posterior is
the mixture of its restrictions to them, weighted by their evidence:

1. modes: the best point of each of the (at most three) most probable kinds
   (:mod:`~dofscout.dynamics.search`);
2. every kind whose Laplace evidence at its mode is within 30 nats of the
   best gets walkers around its mode (the Hessian covariance; unreached
   limits drawn from their truncated prior). Laplace only screens: at a
   bounce the posterior is a thin, bent ridge, and against bridge sampling
   it was off by up to 21 nats over 200 calibration series;
3. burn-in stage one, on the whole posterior: differential-evolution moves
   plus prior redraws of L, U and F (:func:`~dofscout.dynamics.moves.limit_move`);
   stuck walkers restarted. The ensemble then takes the kind most of its
   walkers are in (so one started in a poor kind can move to a better one;
   of two that meet, the better stays), and a rough bridge-sampling estimate
   from these draws drops kinds more than :data:`SCREEN_NATS` below the best;
4. stage two and the kept run, each ensemble restricted to its kind (the
   posterior times the indicator of the kind, so walkers cannot leak into a
   neighbour's region): the same moves plus a Student-t independence move
   fitted to the stage before, then fixed, so each chain is a proper
   Metropolis–Hastings chain; while R-hat exceeds ``r_hat_target`` and
   ``max_rounds`` allow, it is extended in rounds with the t refitted to the
   draws so far, keeping the second half;
5. each kind's evidence by bridge sampling with a t fitted to its kept draws
   (:func:`~dofscout.dynamics.evidence.bridge_log_evidence`), and the result
   takes from each kind's chain its evidence share of the draws
   (:func:`~dofscout.dynamics.posterior.summarize_mixture`):
   ``limit_hit_prob`` is then the posterior probability of the kinds that
   reach each limit, ``r_hat`` the worst of the contributing chains.

The walkers move in (L, U, log F, p0, v0, σ) with the Jacobian of log F, so
the long tail of F for a joint that stops within a few samples is a straight
ridge (see :class:`~dofscout.dynamics.ensemble.LogFrictionPosterior`); results are
reported in F.

Known limits: a kind that the search misses and no ensemble wanders into is
absent from the mixture. Within one kind, paths with different numbers of
bounces are separate modes that the restricted ensemble has to cross on its
own: the search ended within 3 nats of the truth's mode on each of the 200
calibration series, but on a drawer bouncing three times 2 searches in 20
ended one bounce off. R-hat, computed per kind, flags walkers split between
such sub-modes.

Sequential use: :meth:`DynamicsPosterior.as_prior` moment-matches the samples
to a Gaussian, which is what the belief stores (analytic entropy, cheap
conjugate look-ahead). A moment-matched Gaussian re-spreads some mass over a
truncated side, which errs towards too wide, never too narrow.
"""

import time
import warnings
from dataclasses import replace
from functools import partial

import numpy as np
from numpy.typing import NDArray
from scipy.special import logsumexp

from dofscout.dynamics.config import InferenceConfig
from dofscout.dynamics.diagnostics import effective_sample_size
from dofscout.dynamics.ensemble import (
    F_TINY,
    Explored,
    LogFrictionPosterior,
    explore,
    kept_run,
    make_sampler,
    repair,
    settle,
    to_log_f,
)
from dofscout.dynamics.evidence import LaplaceMode, bridge_log_evidence, laplace_log_evidence
from dofscout.dynamics.logpost import LogPosterior
from dofscout.dynamics.model import simulate
from dofscout.dynamics.moves import limit_move, log_friction_move
from dofscout.dynamics.posterior import DynamicsPosterior, summarize_mixture
from dofscout.dynamics.priors import DEFAULT_UNIFORM_PRIOR, ThetaPrior
from dofscout.dynamics.search import find_modes
from dofscout.errors import DofscoutWarning, InferenceError

__all__ = ["SCREEN_NATS", "build_log_posterior", "infer"]

FloatArray = NDArray[np.float64]

#: A kind of bounce whose evidence, estimated from the first stage of burn-in,
#: is more than this below the best kind's is not sampled further [nats]:
#: its share of the posterior would be below 5e-5.
SCREEN_NATS = 10.0
# A kind whose Laplace evidence at the search's point is more than this below
# the best one's is not explored at all [nats]. The Laplace approximation of a
# bounce's thin, bent ridge (and of a mode the search left short) was off by
# up to 21 nats against bridge sampling over 200 calibration series.
_LAPLACE_WINDOW = 30.0


def _prepare(q: FloatArray, dt: float) -> FloatArray:
    """Validate the series; trim leading and trailing NaNs (interior NaN = missing)."""
    try:
        dt_value = float(dt)
    except (TypeError, ValueError):
        dt_value = float("nan")
    if not (np.isfinite(dt_value) and dt_value > 0):
        raise InferenceError(f"dt: must be a finite number > 0 [s], got {dt!r}")
    try:
        arr = np.asarray(q, dtype=np.float64)
    except (TypeError, ValueError):
        raise InferenceError("q: expected a 1-D array of numbers") from None
    if arr.ndim != 1:
        raise InferenceError(f"q: expected a 1-D series, got shape {arr.shape}")
    if np.any(np.isinf(arr)):
        raise InferenceError("q: contains ±inf; only finite values or NaN (missing) are allowed")
    finite = np.flatnonzero(np.isfinite(arr))
    if finite.size < 2:
        raise InferenceError(f"q: need at least 2 finite samples, got {finite.size}")
    return np.ascontiguousarray(arr[finite[0] : finite[-1] + 1])


def _noise_estimate(obs: FloatArray, low: float, high: float) -> float:
    """Robust noise sd from second differences (var 6σ² for a smooth path).

    Warns when the estimate lies above the noise prior's upper bound: σ
    cannot reach the data's scatter, so the path is bent to explain the
    noise and the posterior is narrow and wrong (a door seen with 0.3 rad of
    noise under the default U(1e-4, 0.1) read F as 9 ± 1 for a truth of 1.2).
    """
    d2 = np.diff(obs, 2)
    d2 = d2[np.isfinite(d2)]
    if d2.size < 3:
        return float(np.clip(0.01, low, high))
    raw = 1.4826 * float(np.median(np.abs(d2 - np.median(d2)))) / np.sqrt(6.0)
    if raw > high:
        warnings.warn(
            DofscoutWarning(
                f"q: the series' noise sd is about {raw:.3g} (from its second differences), "
                f"above the noise prior's upper bound {high:g}; the posterior will be too "
                "narrow; widen InferenceConfig.noise_sd_range (CLI: --noise-max)"
            ),
            stacklevel=4,
        )
    return float(np.clip(raw, 2 * low, 0.5 * high))


def build_log_posterior(
    q: FloatArray,
    dt: float,
    *,
    prior: ThetaPrior | None = None,
    config: InferenceConfig | None = None,
) -> LogPosterior:
    """The log posterior of one series, as :func:`infer` samples it.

    Args:
        q: shape (n,), the series [rad or m] (NaN = missing, see :func:`infer`).
        dt: sample interval [s].
        prior: prior over θ; ``None`` for the default uniform priors.
        config: settings (priors on the nuisances, substeps).

    Returns:
        A callable on rows (L, U, F, p0, v0, σ), shape (W, 6) -> (W,).
    """
    config = InferenceConfig() if config is None else config
    obs = _prepare(q, dt)
    prior = DEFAULT_UNIFORM_PRIOR if prior is None else prior
    noise_lo, noise_hi = config.noise_sd_range
    sigma_hat = _noise_estimate(obs, noise_lo, noise_hi)
    finite = np.flatnonzero(np.isfinite(obs))
    gap = float(finite[1] * dt)
    return LogPosterior(
        obs=obs,
        dt=float(dt),
        substeps=config.substeps,
        prior=prior,
        p0_mean=float(obs[0]),
        p0_sd=config.p0_sd,
        v0_mean=float((obs[finite[1]] - obs[0]) / gap),
        v0_sd=float(np.hypot(config.v0_sd, np.sqrt(2.0) * sigma_hat / gap)),
        noise_lo=noise_lo,
        noise_hi=noise_hi,
        sigma_hat=sigma_hat,
    )


def _initial_walkers(
    post: LogPosterior,
    x_mode: FloatArray,
    laplace: LaplaceMode,
    rng: np.random.Generator,
    n_walkers: int,
) -> FloatArray:
    """Walkers around one mode: its Laplace covariance, unreached limits from their prior."""
    _, cov, curved = laplace
    n = post.obs.shape[0]
    walkers = np.tile(x_mode, (n_walkers, 1))
    walkers[:, curved] = rng.multivariate_normal(x_mode[curved], cov, size=n_walkers)
    path = simulate(x_mode[None, :], n, post.dt, substeps=post.substeps)[0]
    s = post.sigma_hat
    if not curved[0]:
        draws = post.prior.marginal_sample(rng, 0, n_walkers, below=float(path.min()))
        walkers[:, 0] = np.where(np.isnan(draws), x_mode[0] - s, draws)
    if not curved[1]:
        draws = post.prior.marginal_sample(rng, 1, n_walkers, above=float(path.max()))
        walkers[:, 1] = np.where(np.isnan(draws), x_mode[1] + s, draws)
    walkers[:, 2] = np.abs(walkers[:, 2])
    spread = np.sqrt(np.diag(np.cov(walkers, rowvar=False)))
    return repair(post, walkers, x_mode, spread, rng)


def infer(
    q: FloatArray,
    dt: float,
    *,
    prior: ThetaPrior | None = None,
    rng: np.random.Generator,
    config: InferenceConfig | None = None,
) -> DynamicsPosterior:
    """Posterior over (lower, upper, friction) from one free-motion series.

    Args:
        q: shape (n,), observed joint coordinate [rad or m], sampled every
            ``dt`` from the moment the push ends; NaN marks a missing sample
            (leading and trailing NaNs are dropped), ±inf is an error.
        dt: sample interval [s].
        prior: prior over θ = (lower, upper, friction); ``None`` gives the
            default uniform priors (``L ~ U(−1.5, 1.5)``, ``U ~ U(−1, 2)``,
            ``F ~ U(0, 10)``). A Gaussian is typically the belief's θ, i.e.
            the previous interaction's :meth:`DynamicsPosterior.as_prior`.
        rng: random generator (candidates, walkers and the sampler's moves).
        config: sampler settings; ``None`` gives :class:`InferenceConfig()`.

    Returns:
        The posterior: samples shape (m, 3) in the order of
        :data:`dofscout.observation.THETA_NAMES`, mean, covariance, quantiles
        and diagnostics.

    Raises:
        InferenceError: a series that is not 1-D, has fewer than 2 finite
            samples or ±inf, a bad ``dt``, or data outside the prior's support.
    """
    start = time.perf_counter()
    cfg = InferenceConfig() if config is None else config
    theta_prior: ThetaPrior = DEFAULT_UNIFORM_PRIOR if prior is None else prior
    post = build_log_posterior(q, dt, prior=theta_prior, config=cfg)
    modes = find_modes(post, rng=rng, config=cfg)
    laplace = [laplace_log_evidence(post, m) for m in modes]
    log_z_laplace = np.array([lz for lz, _, _ in laplace])
    window = _LAPLACE_WINDOW if cfg.n_burn >= 4 else SCREEN_NATS
    screened = [
        int(i)
        for i in np.argsort(-log_z_laplace)
        if log_z_laplace[i] >= log_z_laplace.max() - window
    ]
    # The sampler works in log F (see LogFrictionPosterior).
    zpost = LogFrictionPosterior(post)
    # Prior redraws of L, U and F: exact for a flat direction (an unreached
    # limit, the friction of a joint that never moved), rejected otherwise.
    limit_moves = [(limit_move(theta_prior, j), cfg.limit_move_weight) for j in range(2)]
    limit_moves.append((log_friction_move(theta_prior), cfg.limit_move_weight))
    explored: dict[int, Explored] = {}
    for i in screened:
        walkers = to_log_f(_initial_walkers(post, modes[i], laplace[i], rng, cfg.n_walkers))
        z_mode = to_log_f(modes[i][None, :])[0]
        run = explore(zpost, walkers, z_map=z_mode, cfg=cfg, prior_moves=limit_moves, rng=rng)
        # Two ensembles that settled on one kind: the better one samples it.
        if run.kind not in explored or run.best > explored[run.kind].best:
            explored[run.kind] = run
    finite = [run.log_z for run in explored.values() if np.isfinite(run.log_z)]
    rough = max(finite, default=-np.inf)
    chains, log_z, kinds, acceptances, ess_by_chain = [], [], [], [], []
    lp_modes = post(np.asarray(modes))
    best_x, best_lp = modes[int(np.argmax(lp_modes))], float(np.max(lp_modes))
    for kind in sorted(explored, key=lambda k: -explored[k].best):
        if explored[kind].log_z < rough - SCREEN_NATS:
            continue
        kpost = LogFrictionPosterior(replace(post, bounce_kind=kind))
        walkers, fit = settle(kpost, explored[kind], cfg=cfg, prior_moves=limit_moves, rng=rng)
        make = partial(make_sampler, kpost, cfg, limit_moves, rng=rng)
        chain, log_prob, acceptance = kept_run(make, walkers, fit, cfg)
        flat = chain.reshape(-1, 6)
        ess = effective_sample_size(chain[:, :, :3])
        log_z.append(
            bridge_log_evidence(
                kpost,
                to_log_f(flat),
                log_prob,
                n_effective=float(ess.min()),
                rng=rng,
                n_proposal=1000,
            )
        )
        ess_by_chain.append(ess)
        chains.append(chain)
        kinds.append(kind)
        acceptances.append(acceptance)
        # The chain's log densities carry the Jacobian of log F; the MAP is in F.
        lp_x = log_prob - np.log(np.maximum(flat[:, 2], F_TINY))
        if lp_x.max() > best_lp:
            best_x, best_lp = flat[int(np.argmax(lp_x))], float(lp_x.max())
    log_z_arr = np.asarray(log_z)
    if not np.any(np.isfinite(log_z_arr)):
        # No proposal landed in any kind's region: no grounds to weigh them.
        log_z_arr = np.zeros(len(log_z))
    log_w = log_z_arr - logsumexp(log_z_arr)
    result = summarize_mixture(
        chains=chains,
        weights=np.exp(log_w),
        kinds=np.asarray(kinds, dtype=np.intp),
        acceptances=np.asarray(acceptances),
        ess=ess_by_chain,
        map_params=np.asarray(best_x, dtype=np.float64),
        n_obs=int(np.isfinite(post.obs).sum()),
        dt=float(dt),
        substeps=cfg.substeps,
        seconds=0.0,
    )
    return replace(result, seconds=time.perf_counter() - start)
