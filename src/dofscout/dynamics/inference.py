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

Sampling, with emcee (one compiled log-posterior call per ensemble step):

1. modes: the best point of each kind of bounce (:mod:`~dofscout.dynamics.search`);
2. the mode of largest Laplace evidence starts the walkers (its Hessian
   covariance; unreached limits drawn from their truncated prior);
3. burn-in in two stages: differential-evolution moves plus prior redraws of
   L, U and F (:func:`~dofscout.dynamics.moves.limit_move`), then also a
   Student-t independence move fitted to stage one; stuck walkers restarted;
4. the kept run: the same moves, the t refitted to stage two and then fixed,
   so the chain is a proper Metropolis–Hastings chain; while R-hat exceeds
   ``r_hat_target`` and ``max_rounds`` allow, it is extended in rounds with
   the t refitted to the draws so far, keeping the second half.

The walkers move in (L, U, log F, p0, v0, σ) with the Jacobian of log F, so
the long tail of F for a joint that stops within a few samples is a straight
ridge (see :class:`_LogFrictionPosterior`); results are reported in F.

Known limit: walkers start in one mode, so a second kind of bounce of
comparable evidence (a grazing contact) is not mixed in; ``limit_hit_prob``
and R-hat are the warning signs.

Sequential use: :meth:`DynamicsPosterior.as_prior` moment-matches the samples
to a Gaussian, which is what the belief stores (analytic entropy, cheap
conjugate look-ahead). A moment-matched Gaussian re-spreads some mass over a
truncated side, which errs towards too wide, never too narrow.
"""

import time
from collections.abc import Callable
from dataclasses import replace

import emcee
import numpy as np
from numpy.typing import NDArray
from scipy.integrate import trapezoid

from dofscout.dynamics.config import InferenceConfig
from dofscout.dynamics.diagnostics import split_r_hat
from dofscout.dynamics.logpost import LogPosterior
from dofscout.dynamics.model import simulate
from dofscout.dynamics.moves import independence_move, limit_move, log_friction_move
from dofscout.dynamics.posterior import DynamicsPosterior, summarize
from dofscout.dynamics.priors import DEFAULT_UNIFORM_PRIOR, ThetaPrior, UniformPrior
from dofscout.dynamics.search import find_modes, limit_hits
from dofscout.errors import InferenceError

__all__ = ["build_log_posterior", "infer"]

FloatArray = NDArray[np.float64]
BoolArray = NDArray[np.bool_]

# The fitted t of the independence move: 1.2× the draws' covariance, 30 dof.
_T_SCALE = 1.2
_T_DF = 30.0
# Smallest friction the log-F coordinate represents [rad/s² or m/s²].
_F_TINY = 1e-12


def _to_log_f(x: FloatArray) -> FloatArray:
    """Rows (L, U, F, p0, v0, σ) -> (L, U, log F, p0, v0, σ), the sampler's coordinates."""
    z = np.array(x, dtype=np.float64)
    z[:, 2] = np.log(np.maximum(z[:, 2], _F_TINY))
    return z


def _from_log_f(z: FloatArray) -> FloatArray:
    """Inverse of :func:`_to_log_f`."""
    x = np.array(z, dtype=np.float64)
    x[:, 2] = np.exp(x[:, 2])
    return x


class _LogFrictionPosterior:
    """The log posterior in the sampler's coordinates (log F instead of F).

    Why log F: for a joint that stops within a few samples the data fix the
    distance ``v0²/(2F)`` far better than ``F`` itself, so the posterior is a
    ridge ``F ∝ v0²`` with a long tail to large F. In log F that ridge is
    nearly straight and of even width, which differential-evolution and the
    fitted t cross in a few steps; in F the walkers stayed in its narrow end
    (R-hat 1.3, F's mean 2.0 against 2.8 from a 14× longer run). The
    Jacobian ``dF = F du`` keeps the target the same posterior.
    """

    def __init__(self, post: LogPosterior) -> None:
        self.post = post

    def __call__(self, z: FloatArray) -> FloatArray:
        """Shape (W, 6) -> (W,) [nats]."""
        z = np.asarray(z, dtype=np.float64)
        with np.errstate(invalid="ignore"):
            out = self.post(_from_log_f(z)) + z[:, 2]
        return np.asarray(np.where(np.isnan(out), -np.inf, out))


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
    """Robust noise sd from second differences (var 6σ² for a smooth path)."""
    d2 = np.diff(obs, 2)
    d2 = d2[np.isfinite(d2)]
    if d2.size < 3:
        return float(np.clip(0.01, low, high))
    mad = 1.4826 * np.median(np.abs(d2 - np.median(d2)))
    return float(np.clip(mad / np.sqrt(6.0), 2 * low, 0.5 * high))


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


def _laplace_cov(
    post: LogPosterior, x_map: FloatArray, scale: FloatArray, curved: BoolArray
) -> FloatArray:
    """Covariance of the curved coordinates from a finite-difference Hessian at the MAP.

    One vectorised call evaluates all the stencil points. Eigenvalues are
    floored so that a kink of the model (a bounce) cannot make it indefinite.
    """
    idx = np.flatnonzero(curved)
    k = idx.size
    h = scale[idx]
    pts = [x_map]
    for a in range(k):
        for sa in (1.0, -1.0):
            p = x_map.copy()
            p[idx[a]] += sa * h[a]
            pts.append(p)
    pairs = [(a, b) for a in range(k) for b in range(a + 1, k)]
    for a, b in pairs:
        for sa, sb in ((1.0, 1.0), (1.0, -1.0), (-1.0, 1.0), (-1.0, -1.0)):
            p = x_map.copy()
            p[idx[a]] += sa * h[a]
            p[idx[b]] += sb * h[b]
            pts.append(p)
    f = post(np.asarray(pts))
    f = np.where(np.isfinite(f), f, f[0] - 50.0)
    hess = np.zeros((k, k))
    for a in range(k):
        hess[a, a] = (f[1 + 2 * a] - 2 * f[0] + f[2 + 2 * a]) / h[a] ** 2
    base = 1 + 2 * k
    for j, (a, b) in enumerate(pairs):
        fpp, fpm, fmp, fmm = f[base + 4 * j : base + 4 * j + 4]
        hess[a, b] = hess[b, a] = (fpp - fpm - fmp + fmm) / (4 * h[a] * h[b])
    # Work in units of the step so that the eigenvalue floor is scale-free.
    unit = -hess * np.outer(h, h)
    vals, vecs = np.linalg.eigh(0.5 * (unit + unit.T))
    vals = np.maximum(vals, 1e-2)
    cov_unit = (vecs / vals) @ vecs.T
    return np.asarray(cov_unit * np.outer(h, h))


def _log_free_volume(
    prior: ThetaPrior, theta: FloatArray, index: int, bound: float, *, above: bool
) -> float:
    """The prior volume an unreached limit spans beyond ``bound``, in log.

    That is log ∫ exp(log prior(θ with θ[index] = u) − log prior(θ)) du, the
    volume relative to the density at the mode.
    """
    sd = float(prior.sd[index])
    centre = float(theta[index])
    if above:
        top = (
            float(prior.high[index])
            if isinstance(prior, UniformPrior)
            else max(bound, centre) + 8 * sd
        )
        grid = np.linspace(bound, top, 257)
    else:
        bottom = (
            float(prior.low[index])
            if isinstance(prior, UniformPrior)
            else min(bound, centre) - 8 * sd
        )
        grid = np.linspace(bottom, bound, 257)
    if grid[-1] <= grid[0]:
        return -np.inf
    rows = np.tile(theta, (grid.size, 1))
    rows[:, index] = grid
    rel = prior.logpdf(rows) - prior.logpdf(theta[None, :])[0]
    peak = float(np.max(rel))
    if not np.isfinite(peak):
        return -np.inf
    return peak + float(np.log(trapezoid(np.exp(rel - peak), grid)))


def _laplace(post: LogPosterior, x_mode: FloatArray) -> tuple[float, FloatArray, BoolArray]:
    """Laplace evidence of a mode, its covariance and which coordinates it covers.

    Returns:
        ``(log_z, cov, curved)``: log evidence up to the constant shared by all
        modes; covariance of the curved coordinates; shape (6,) mask of those
        (an unreached limit is flat and counted by its prior volume instead).
    """
    n = post.obs.shape[0]
    s = post.sigma_hat
    scale = np.array([s, s, 0.01 * max(x_mode[2], 0.01), 0.3 * s, 0.3 * s / post.dt, 0.05 * s])
    hit_lower, hit_upper = limit_hits(x_mode[None, :], n, post.dt, post.substeps)
    curved = np.array([hit_lower[0], hit_upper[0], True, True, True, True])
    cov = _laplace_cov(post, x_mode, scale, curved)
    log_z = float(post(x_mode[None, :])[0])
    log_z += 0.5 * float(np.linalg.slogdet(2 * np.pi * cov)[1])
    path = simulate(x_mode[None, :], n, post.dt, substeps=post.substeps)[0]
    theta = x_mode[:3]
    if not hit_lower[0]:
        log_z += _log_free_volume(post.prior, theta, 0, float(path.min()), above=False)
    if not hit_upper[0]:
        log_z += _log_free_volume(post.prior, theta, 1, float(path.max()), above=True)
    return log_z, cov, curved


def _initial_walkers(
    post: LogPosterior,
    modes: FloatArray,
    rng: np.random.Generator,
    n_walkers: int,
) -> tuple[FloatArray, FloatArray]:
    """Walkers around the mode of largest Laplace evidence.

    Unreached limits are drawn from their truncated prior. Returns
    ``(walkers, the chosen mode)``.
    """
    laplace = [_laplace(post, m) for m in modes]
    best = int(np.argmax([lz for lz, _, _ in laplace]))
    x_mode = modes[best]
    _, cov, curved = laplace[best]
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
    return _repair(post, walkers, x_mode, spread, rng), x_mode


def _repair(  # noqa: PLR0913, PLR0917  # internal helper
    post: LogPosterior | _LogFrictionPosterior,
    walkers: FloatArray,
    anchor: FloatArray,
    scale: FloatArray,
    rng: np.random.Generator,
    fold_friction: bool = True,
) -> FloatArray:
    """Move walkers outside the support back into a shrinking ball at ``anchor``.

    ``fold_friction``: reflect F to >= 0 (rows in F, not in log F).
    """
    bad = ~np.isfinite(post(walkers))
    for tries in range(1, 30):
        if not np.any(bad):
            return walkers
        jitter = scale * 0.5**tries * rng.standard_normal((int(bad.sum()), 6))
        walkers[bad] = anchor + jitter
        if fold_friction:
            walkers[bad, 2] = np.abs(walkers[bad, 2])
        bad = ~np.isfinite(post(walkers))
    if np.any(bad):
        raise InferenceError(
            "inference: could not place the walkers inside the posterior's support"
        )
    return walkers


def _prune(walkers: FloatArray, log_prob: FloatArray, rng: np.random.Generator) -> FloatArray:
    """Replace walkers stuck far below the ensemble by copies of good ones (burn-in only).

    A walker left in a poor local mode (e.g. a bounce one sample early) drags
    R-hat and the covariance; during burn-in it is safe to restart it.
    """
    # Under the posterior, lp_max − lp ~ χ²_6 / 2, which exceeds 12 once in 1000.
    threshold = np.max(log_prob) - 25.0
    stuck = log_prob < threshold
    if not np.any(stuck):
        return walkers
    good = np.flatnonzero(~stuck)
    out = walkers.copy()
    donors = walkers[rng.choice(good, size=int(stuck.sum()))]
    spread = walkers[good].std(axis=0) * 0.1
    out[stuck] = donors + spread * rng.standard_normal(donors.shape)
    return out


def _sampler(
    post: _LogFrictionPosterior,
    cfg: InferenceConfig,
    prior_moves: list[tuple[emcee.moves.MHMove, float]],
    fit_to: FloatArray | None,
    rng: np.random.Generator,
) -> emcee.EnsembleSampler:
    """An ensemble sampler: DE and prior moves, plus the t fitted to ``fit_to`` if given."""
    moves: list[tuple[emcee.moves.Move, float]] = list(prior_moves)
    w_de = 1.0 - 3 * cfg.limit_move_weight
    if fit_to is not None:
        centre = fit_to.mean(axis=0)
        scatter = np.cov(fit_to, rowvar=False)
        # A relative ridge keeps it positive definite without blurring correlations.
        scatter += np.diag(1e-6 * np.diag(scatter) + 1e-18)
        moves.append(
            (independence_move(centre, _T_SCALE * scatter, df=_T_DF), cfg.independence_weight)
        )
        w_de -= cfg.independence_weight
    # Differential-evolution moves mix along the thin (F, v0, limits) ridge far
    # better than stretch moves (R-hat 1.05 against 1.4 on a double bounce).
    moves.append((emcee.moves.DEMove(), w_de))
    sampler = emcee.EnsembleSampler(cfg.n_walkers, 6, post, vectorize=True, moves=moves)
    sampler.random_state = np.random.RandomState(int(rng.integers(2**31))).get_state()
    return sampler


def _burn_in(
    post: _LogFrictionPosterior,
    walkers: FloatArray,
    *,
    x_map: FloatArray,
    cfg: InferenceConfig,
    prior_moves: list[tuple[emcee.moves.MHMove, float]],
    rng: np.random.Generator,
) -> tuple[FloatArray, FloatArray | None]:
    """Two stages of burn-in; returns the walkers and the draws to fit the t to.

    Stage one: DE and prior moves from the start, stuck walkers restarted
    at its end. Stage two adds the t fitted to the second half of stage one.
    The t of the main run is fitted to the second half of stage two: the
    posterior is a thin ridge (F, v0 and the limits correlate to 0.99+), and
    the covariance of one ensemble snapshot (48 points in 6-D) misses it.
    """
    if cfg.n_burn < 4:
        return walkers, None
    half = cfg.n_burn // 2
    sampler = _sampler(post, cfg, prior_moves, None, rng)
    state = sampler.run_mcmc(walkers, half, progress=False)
    fit = np.asarray(sampler.get_chain(discard=half // 2)).reshape(-1, 6)
    walkers = _prune(np.asarray(state.coords), np.asarray(state.log_prob), rng)
    walkers = _repair(post, walkers, x_map, walkers.std(axis=0) + 1e-9, rng, fold_friction=False)
    sampler = _sampler(post, cfg, prior_moves, fit, rng)
    rest = cfg.n_burn - half
    walkers = np.asarray(sampler.run_mcmc(walkers, rest, progress=False).coords)
    return walkers, np.asarray(sampler.get_chain(discard=rest // 2)).reshape(-1, 6)


def _kept_run(
    make: Callable[[FloatArray | None], emcee.EnsembleSampler],
    walkers: FloatArray,
    fit: FloatArray | None,
    cfg: InferenceConfig,
) -> tuple[FloatArray, FloatArray, float]:
    """The kept run, extended while R-hat says it has not mixed.

    Runs ``n_steps``; while the split R-hat of θ exceeds ``cfg.r_hat_target``
    and fewer than ``cfg.max_rounds`` rounds have run (a count, not a time
    budget, so that the same seed gives the same posterior on any machine),
    refits the t to the second half of the draws so far, runs ``n_steps``
    more and keeps the second half of everything (the first half serves as
    further burn-in), thinned evenly to one round's number of draws. Every
    round's moves leave the posterior invariant, so the kept draws still
    target it; the refit is what lets a long-tailed
    posterior (a drawer that stops within 3 samples) be covered in a few
    rounds instead of one very long run.

    Returns:
        ``(chain, log_prob, acceptance)``: shape (steps, walkers, 6) in F
        (not log F), the flat log densities in the sampler's coordinates, and
        the mean acceptance of the last round.
    """
    chains: list[FloatArray] = []
    probs: list[FloatArray] = []
    while True:
        sampler = make(fit)
        state = sampler.run_mcmc(walkers, cfg.n_steps, progress=False)
        walkers = np.asarray(state.coords)
        acceptance = float(np.mean(sampler.acceptance_fraction))
        chains.append(np.asarray(sampler.get_chain(thin=cfg.thin)))
        probs.append(np.asarray(sampler.get_log_prob(thin=cfg.thin)))
        z_all = np.concatenate(chains)
        keep = z_all.shape[0] // 2 if len(chains) > 1 else 0
        chain = z_all[keep:].copy()
        chain[:, :, 2] = np.exp(chain[:, :, 2])
        r_hat = split_r_hat(chain[:, :, :3])
        worst = float(np.nanmax(r_hat)) if np.any(np.isfinite(r_hat)) else 1.0
        if worst <= cfg.r_hat_target or len(chains) >= cfg.max_rounds:
            log_prob = np.concatenate(probs)[keep:]
            # Thin evenly to one round's length: the number of draws is the
            # caller's setting (n_walkers · n_steps / thin), extended or not.
            rows = np.linspace(0, chain.shape[0] - 1, chains[0].shape[0]).round().astype(np.intp)
            return chain[rows], log_prob[rows].reshape(-1), acceptance
        fit = z_all[keep:].reshape(-1, 6) if keep else z_all[z_all.shape[0] // 2 :].reshape(-1, 6)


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
    obs = post.obs
    modes = find_modes(post, rng=rng, config=cfg)
    walkers, x_map = _initial_walkers(post, modes, rng, cfg.n_walkers)
    # The sampler works in log F (see _LogFrictionPosterior).
    zpost = _LogFrictionPosterior(post)
    walkers = _to_log_f(walkers)
    z_map = _to_log_f(x_map[None, :])[0]
    # Prior redraws of L, U and F: exact for a flat direction (an unreached
    # limit, the friction of a joint that never moved), rejected otherwise.
    limit_moves = [(limit_move(theta_prior, j), cfg.limit_move_weight) for j in range(2)]
    limit_moves.append((log_friction_move(theta_prior), cfg.limit_move_weight))
    walkers, fit = _burn_in(zpost, walkers, x_map=z_map, cfg=cfg, prior_moves=limit_moves, rng=rng)
    chain, log_prob, acceptance = _kept_run(
        lambda draws: _sampler(zpost, cfg, limit_moves, draws, rng), walkers, fit, cfg
    )
    flat = chain.reshape(-1, 6)
    # The chain's log densities carry the Jacobian of log F; the MAP is in F.
    log_prob = log_prob - np.log(np.maximum(flat[:, 2], _F_TINY))
    map_lp = float(post(x_map[None, :])[0])
    best = x_map if map_lp >= log_prob.max() else flat[int(np.argmax(log_prob))]
    probe = flat[rng.choice(flat.shape[0], size=min(256, flat.shape[0]), replace=False)]
    hit_lower, hit_upper = limit_hits(probe, obs.shape[0], float(dt), cfg.substeps)
    result = summarize(
        chain=chain,
        map_params=np.asarray(best, dtype=np.float64),
        acceptance=acceptance,
        limit_hit_prob=np.array([hit_lower.mean(), hit_upper.mean()]),
        n_obs=int(np.isfinite(obs).sum()),
        dt=float(dt),
        substeps=cfg.substeps,
        seconds=0.0,
    )
    return replace(result, seconds=time.perf_counter() - start)
