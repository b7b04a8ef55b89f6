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

Sampling: a rough MAP (vectorised random search, then Nelder–Mead) and an
emcee ensemble around it whose log-probability is vectorised over walkers and
calls the compiled simulator once per step. Limits that the MAP path does not
reach start their walkers spread over the truncated prior, so the ensemble
does not have to diffuse across a flat direction from a point.

Sequential use: :meth:`DynamicsPosterior.as_prior` moment-matches the samples
to a Gaussian, which is what the belief stores (analytic entropy, cheap
conjugate look-ahead). A moment-matched Gaussian re-spreads some mass over a
truncated side, which errs towards too wide, never too narrow.
"""

import time
from dataclasses import dataclass, replace

import emcee
import numpy as np
from numpy.typing import NDArray
from scipy.optimize import minimize

from dofscout.dynamics.logpost import LogPosterior
from dofscout.dynamics.model import log_likelihood, simulate
from dofscout.dynamics.moves import independence_move, limit_move
from dofscout.dynamics.posterior import DynamicsPosterior, summarize
from dofscout.dynamics.priors import DEFAULT_UNIFORM_PRIOR, ThetaPrior
from dofscout.errors import ConfigError, InferenceError

__all__ = ["PAPER_LIKE_CONFIG", "InferenceConfig", "build_log_posterior", "find_map", "infer"]

FloatArray = NDArray[np.float64]
BoolArray = NDArray[np.bool_]


@dataclass(frozen=True)
class InferenceConfig:
    """Settings of :func:`infer`; the defaults take about 0.2–0.4 s per series.

    Attributes:
        n_walkers: ensemble size (even, >= 12).
        n_burn: ensemble steps discarded as burn-in.
        n_steps: ensemble steps kept (before thinning).
        thin: keep every ``thin``-th step.
        p0_sd: sd of the initial-position prior around the first sample [rad or m].
        v0_sd: sd of the initial-velocity prior around the first difference
            [rad/s or m/s].
        noise_sd_range: (low, high) of the uniform prior on the noise sd
            [rad or m]; low > 0 keeps σ → 0 out of reach for tiny series.
        substeps: model steps per sample (``τ = dt / substeps``); 1 is the
            paper's model, more removes the Euler bias of ``F`` for a joint
            that stops within a few samples.
        n_candidates: population of the vectorised MAP search.
        n_rounds: generations of that search.
        n_polish: evaluations of the final Nelder–Mead polish.
        limit_move_weight: share of the steps, for each limit, that redraw it
            from its prior (see :mod:`dofscout.dynamics.moves`); the rest are
            stretch moves.
        independence_weight: share of the steps proposing every parameter
            from a Student-t fitted to the ensemble after burn-in.
    """

    n_walkers: int = 48
    n_burn: int = 100
    n_steps: int = 150
    thin: int = 1
    p0_sd: float = 0.32
    v0_sd: float = 0.32
    noise_sd_range: tuple[float, float] = (1e-4, 0.1)
    substeps: int = 8
    n_candidates: int = 1000
    n_rounds: int = 4
    n_polish: int = 400
    limit_move_weight: float = 0.1
    independence_weight: float = 0.6

    def __post_init__(self) -> None:
        if self.n_walkers < 12 or self.n_walkers % 2:
            raise ConfigError(
                f"InferenceConfig.n_walkers: need an even number >= 12, got {self.n_walkers}"
            )
        for name in ("thin", "substeps", "n_polish"):
            if getattr(self, name) < 1:
                raise ConfigError(f"InferenceConfig.{name}: must be >= 1")
        for name in ("n_burn", "n_rounds"):
            if getattr(self, name) < 0:
                raise ConfigError(f"InferenceConfig.{name}: must be >= 0")
        if self.n_steps < 2 * self.thin:
            raise ConfigError(
                f"InferenceConfig.n_steps: need >= 2·thin = {2 * self.thin}, got {self.n_steps}"
            )
        if not (self.p0_sd > 0 and self.v0_sd > 0):
            raise ConfigError("InferenceConfig.p0_sd, v0_sd: must be > 0")
        lo, hi = self.noise_sd_range
        if not 0 < lo < hi:
            raise ConfigError(
                f"InferenceConfig.noise_sd_range: need 0 < low < high, got {self.noise_sd_range}"
            )
        if not (
            self.limit_move_weight >= 0
            and self.independence_weight >= 0
            and 2 * self.limit_move_weight + self.independence_weight < 1
        ):
            raise ConfigError(
                "InferenceConfig.limit_move_weight, independence_weight: need non-negative "
                "weights with 2·limit_move_weight + independence_weight < 1"
            )
        if self.n_candidates < 16:
            raise ConfigError("InferenceConfig.n_candidates: must be >= 16")


#: Heavier settings in the spirit of the paper's 20,000 draws (5,000 burn-in,
#: thin 2): about 20× the default's work, a few seconds per series.
PAPER_LIKE_CONFIG = InferenceConfig(n_walkers=48, n_burn=2500, n_steps=10000, thin=2)


def _prepare(q: FloatArray, dt: float) -> FloatArray:
    """Validate the series; trim leading and trailing NaNs (interior NaN = missing)."""
    if not (isinstance(dt, int | float) and np.isfinite(dt) and dt > 0):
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


def _candidates(
    post: LogPosterior, sigma_hat: float, rng: np.random.Generator, n: int
) -> FloatArray:
    """Starting points covering each limit both reached and not reached.

    A reached limit lies just beyond the observed extreme (up to one sample's
    travel, since the turning point falls between samples); an unreached one
    anywhere in its prior beyond the data. Friction spans decades whatever the
    prior says, so that a confident but wrong prior cannot hide the data's mode.
    """
    obs = post.obs
    finite = obs[np.isfinite(obs)]
    lo_obs, hi_obs = float(finite.min()), float(finite.max())
    s = sigma_hat
    step = float(np.nanmax(np.abs(np.diff(obs)))) if obs.size > 1 else s
    prior = post.prior
    lower = prior.marginal_sample(rng, 0, n, below=lo_obs)
    upper = prior.marginal_sample(rng, 1, n, above=hi_obs)
    friction = prior.marginal_sample(rng, 2, n, above=0.0)
    for name, arr in (("lower", lower), ("upper", upper), ("friction", friction)):
        if np.all(np.isnan(arr)):
            raise InferenceError(
                f"prior: the {name} prior has no mass compatible with the series "
                f"(observed range [{lo_obs:.4g}, {hi_obs:.4g}]); widen the prior"
            )
    hit_lo = rng.random(n) < 0.5
    hit_hi = rng.random(n) < 0.5
    lower = np.where(hit_lo, lo_obs - rng.uniform(-2 * s, step + 2 * s, n), lower)
    upper = np.where(hit_hi, hi_obs + rng.uniform(-2 * s, step + 2 * s, n), upper)
    wide = rng.random(n) < 0.5
    friction = np.where(wide, np.exp(rng.uniform(np.log(1e-3), np.log(30.0), n)), friction)
    p0 = post.p0_mean + s * rng.standard_normal(n)
    v0 = post.v0_mean + np.sqrt(2.0) * s / post.dt * rng.standard_normal(n)
    cands = np.column_stack([lower, upper, friction, p0, v0, np.full(n, s)])
    return np.asarray(np.where(np.isnan(cands), np.nanmedian(cands, axis=0), cands))


def _profiled(post: LogPosterior, x: FloatArray) -> tuple[FloatArray, FloatArray]:
    """Set each row's σ to its best value for the row's path; returns (x, log posterior).

    With σ profiled out a poor path is not rescued by a large noise, which
    makes the MAP search far less prone to settling on a wrong bounce.
    """
    unit = x.copy()
    unit[:, 5] = 1.0
    count = float(np.isfinite(post.obs).sum())
    sse = -2.0 * (log_likelihood(unit, post.obs, post.dt, substeps=post.substeps)) - count * (
        np.log(2.0 * np.pi)
    )
    out = x.copy()
    out[:, 5] = np.clip(np.sqrt(np.maximum(sse, 0.0) / count), post.noise_lo, post.noise_hi)
    return out, post(out)


def find_map(
    post: LogPosterior, *, rng: np.random.Generator, config: InferenceConfig | None = None
) -> FloatArray:
    """A rough MAP: an evolution of structured candidates, then Nelder–Mead.

    Args:
        post: the log posterior (:func:`build_log_posterior`).
        rng: random generator.
        config: search sizes; ``None`` for the defaults.

    Returns:
        shape (6,), (L, U, F, p0, v0, σ).

    Raises:
        InferenceError: no candidate inside the prior's support.
    """
    config = InferenceConfig() if config is None else config
    n = config.n_candidates
    pop, lp = _profiled(post, _candidates(post, post.sigma_hat, rng, n))
    if not np.any(np.isfinite(lp)):
        raise InferenceError(
            "prior: no candidate has a finite posterior; the series lies outside the "
            "prior's support (check the limits' prior against the observed range)"
        )
    n_elite = max(n // 50, 8)
    for _ in range(config.n_rounds):
        # Children of the elite with a spread shrinking to the elite's own: a
        # vectorised stand-in for many local searches.
        elite = pop[np.argsort(-lp)[:n_elite]]
        spread = elite.std(axis=0) + 1e-9
        parents = elite[rng.integers(n_elite, size=n)]
        children = parents + spread * rng.standard_normal((n, 6)) * rng.uniform(0.1, 1.0, (n, 1))
        children[:, 2] = np.abs(children[:, 2])
        pop, lp = _profiled(post, np.vstack([elite, children]))
    order = np.argsort(-lp)
    best = pop[order[0]]
    best_lp = float(lp[order[0]])

    def neg(x: FloatArray) -> float:
        value = float(post(x[None, :])[0])
        return -value if np.isfinite(value) else 1e300

    spread = np.maximum(pop[order[:n_elite]].std(axis=0), 1e-6)
    simplex = np.vstack([best, best + np.diag(spread)])
    res = minimize(
        neg,
        best,
        method="Nelder-Mead",
        options={"initial_simplex": simplex, "maxfev": config.n_polish, "xatol": 1e-8},
    )
    if -res.fun > best_lp:
        best = np.asarray(res.x)
    return np.asarray(best)


def _limit_hits(
    params: FloatArray, n: int, dt: float, substeps: int
) -> tuple[BoolArray, BoolArray]:
    """Whether each parameter row's path reaches its lower and its upper limit."""
    free_up = params[:, :5].copy()
    free_up[:, 1] = np.inf
    free_lo = params[:, :5].copy()
    free_lo[:, 0] = -np.inf
    # With one limit removed the path is unchanged until it first crosses it.
    hit_upper = simulate(free_up, n, dt, substeps=substeps).max(axis=1) > params[:, 1]
    hit_lower = simulate(free_lo, n, dt, substeps=substeps).min(axis=1) < params[:, 0]
    return hit_lower, hit_upper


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


def _initial_walkers(
    post: LogPosterior,
    sigma_hat: float,
    x_map: FloatArray,
    rng: np.random.Generator,
    n_walkers: int,
) -> FloatArray:
    """Walkers from the Laplace approximation; unreached limits from their truncated prior."""
    n = post.obs.shape[0]
    s = sigma_hat
    scale = np.array([s, s, 0.01 * max(x_map[2], 0.01), 0.3 * s, 0.3 * s / post.dt, 0.05 * s])
    hit_lower, hit_upper = _limit_hits(x_map[None, :], n, post.dt, post.substeps)
    curved = np.array([hit_lower[0], hit_upper[0], True, True, True, True])
    cov = _laplace_cov(post, x_map, scale, curved)
    walkers = np.tile(x_map, (n_walkers, 1))
    walkers[:, curved] = rng.multivariate_normal(x_map[curved], cov, size=n_walkers)
    path = simulate(x_map[None, :], n, post.dt, substeps=post.substeps)[0]
    if not hit_lower[0]:
        draws = post.prior.marginal_sample(rng, 0, n_walkers, below=float(path.min()))
        walkers[:, 0] = np.where(np.isnan(draws), x_map[0] - scale[0], draws)
    if not hit_upper[0]:
        draws = post.prior.marginal_sample(rng, 1, n_walkers, above=float(path.max()))
        walkers[:, 1] = np.where(np.isnan(draws), x_map[1] + scale[1], draws)
    walkers[:, 2] = np.abs(walkers[:, 2])
    return _repair(post, walkers, x_map, np.sqrt(np.diag(np.cov(walkers, rowvar=False))), rng)


def _repair(
    post: LogPosterior,
    walkers: FloatArray,
    anchor: FloatArray,
    scale: FloatArray,
    rng: np.random.Generator,
) -> FloatArray:
    """Move walkers outside the support back into a shrinking ball at ``anchor``."""
    bad = ~np.isfinite(post(walkers))
    for tries in range(1, 30):
        if not np.any(bad):
            return walkers
        jitter = scale * 0.5**tries * rng.standard_normal((int(bad.sum()), 6))
        walkers[bad] = anchor + jitter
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


def _burn_in(
    post: LogPosterior,
    walkers: FloatArray,
    *,
    x_map: FloatArray,
    cfg: InferenceConfig,
    limit_moves: list[tuple[emcee.moves.MHMove, float]],
    seed_state: object,
    rng: np.random.Generator,
) -> FloatArray:
    """Stretch and limit moves from the MAP ball; stuck walkers restarted halfway."""
    if cfg.n_burn == 0:
        return walkers
    w_stretch = 1.0 - 2 * cfg.limit_move_weight
    sampler = emcee.EnsembleSampler(
        cfg.n_walkers,
        6,
        post,
        vectorize=True,
        moves=[(emcee.moves.StretchMove(), w_stretch), *limit_moves],
    )
    sampler.random_state = seed_state
    half = cfg.n_burn // 2
    state = sampler.run_mcmc(walkers, max(half, 1), progress=False)
    walkers = _prune(np.asarray(state.coords), np.asarray(state.log_prob), rng)
    walkers = _repair(post, walkers, x_map, walkers.std(axis=0) + 1e-9, rng)
    if cfg.n_burn - half > 0:
        sampler.reset()
        state = sampler.run_mcmc(walkers, cfg.n_burn - half, progress=False)
        walkers = np.asarray(state.coords)
    return walkers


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
    x_map = find_map(post, rng=rng, config=cfg)
    walkers = _initial_walkers(post, post.sigma_hat, x_map, rng, cfg.n_walkers)
    limit_moves = [
        (limit_move(theta_prior, 0), cfg.limit_move_weight),
        (limit_move(theta_prior, 1), cfg.limit_move_weight),
    ]
    seed_state = np.random.RandomState(int(rng.integers(2**31))).get_state()
    walkers = _burn_in(
        post, walkers, x_map=x_map, cfg=cfg, limit_moves=limit_moves, seed_state=seed_state, rng=rng
    )
    centre = walkers.mean(axis=0)
    scatter = np.cov(walkers, rowvar=False)
    # A relative ridge keeps it positive definite without blurring correlations.
    scatter += np.diag(1e-6 * np.diag(scatter) + 1e-18)
    w_stretch = 1.0 - 2 * cfg.limit_move_weight - cfg.independence_weight
    sampler = emcee.EnsembleSampler(
        cfg.n_walkers,
        6,
        post,
        vectorize=True,
        moves=[
            (emcee.moves.StretchMove(), w_stretch),
            (independence_move(centre, 1.2 * scatter, df=30.0), cfg.independence_weight),
            *limit_moves,
        ],
    )
    sampler.random_state = np.random.RandomState(int(rng.integers(2**31))).get_state()
    sampler.run_mcmc(walkers, cfg.n_steps, progress=False)
    chain = np.asarray(sampler.get_chain(thin=cfg.thin))
    log_prob = np.asarray(sampler.get_log_prob(thin=cfg.thin)).reshape(-1)
    flat = chain.reshape(-1, 6)
    map_lp = float(post(x_map[None, :])[0])
    best = x_map if map_lp >= log_prob.max() else flat[int(np.argmax(log_prob))]
    probe = flat[rng.choice(flat.shape[0], size=min(256, flat.shape[0]), replace=False)]
    hit_lower, hit_upper = _limit_hits(probe, obs.shape[0], float(dt), cfg.substeps)
    result = summarize(
        chain=chain,
        map_params=np.asarray(best, dtype=np.float64),
        acceptance=float(np.mean(sampler.acceptance_fraction)),
        limit_hit_prob=np.array([hit_lower.mean(), hit_upper.mean()]),
        n_obs=int(np.isfinite(obs).sum()),
        dt=float(dt),
        substeps=cfg.substeps,
        seconds=0.0,
    )
    return replace(result, seconds=time.perf_counter() - start)
