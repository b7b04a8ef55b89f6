"""The MAP search that starts the sampler: vectorised, aware of bounces.

A reached limit makes a thin ridge in (F, p0, v0, limit): the path must get
to the limit with just the speed that explains how far it comes back. The
search therefore describes a reached limit by its *gap* below the extreme
the path would reach without it (``M_up − U``, ``L − m_lo``), so a child that
changes F or v0 keeps its bounce, and an unreached limit by its value. A
population of candidates covering both descriptions for each limit evolves
for a few generations (the noise sd profiled out, so that a bad path is not
rescued by a large σ), and Nelder–Mead polishes the best.
"""

from dataclasses import dataclass, replace

import numba as nb
import numpy as np
from numpy.typing import NDArray
from scipy.optimize import minimize

from dofscout.dynamics.config import InferenceConfig
from dofscout.dynamics.logpost import LogPosterior
from dofscout.dynamics.model import _advance, log_likelihood, simulate
from dofscout.errors import InferenceError

__all__ = ["find_map", "find_modes", "free_extremes", "limit_hits"]

FloatArray = NDArray[np.float64]
BoolArray = NDArray[np.bool_]


def free_extremes(
    params: FloatArray, n: int, dt: float, substeps: int
) -> tuple[FloatArray, FloatArray]:
    """Lowest point of each path without its lower limit, highest without its upper.

    Args:
        params: shape (m, >= 5), rows (L, U, F, p0, v0, ...).
        n: number of samples.
        dt: sample interval [s].
        substeps: model steps per sample.

    Returns:
        ``(m_lo, M_up)``, each shape (m,) [rad or m]. The path is unchanged
        until it first crosses the removed limit, so it reaches ``U`` iff
        ``M_up > U`` (and ``L`` iff ``m_lo < L``).
    """
    free_up = np.array(params[:, :5], dtype=np.float64)
    free_up[:, 1] = np.inf
    free_lo = np.array(params[:, :5], dtype=np.float64)
    free_lo[:, 0] = -np.inf
    m_lo = simulate(free_lo, n, dt, substeps=substeps).min(axis=1)
    m_up = simulate(free_up, n, dt, substeps=substeps).max(axis=1)
    return np.asarray(m_lo), np.asarray(m_up)


def limit_hits(params: FloatArray, n: int, dt: float, substeps: int) -> tuple[BoolArray, BoolArray]:
    """Whether each row's path reaches its lower and its upper limit; shapes (m,)."""
    m_lo, m_up = free_extremes(params, n, dt, substeps)
    return np.asarray(m_lo < params[:, 0]), np.asarray(m_up > params[:, 1])


@dataclass
class _Population:
    """Candidates with, per limit, a flag "reached" and the gap that places it."""

    x: FloatArray  # (m, 6)
    hit_lo: BoolArray
    hit_up: BoolArray
    gap_lo: FloatArray
    gap_up: FloatArray
    direct: BoolArray  # limits searched by value near the data (paths with many bounces)

    @property
    def kind(self) -> NDArray[np.intp]:
        """Breeding group: 0 none, 1 lower, 2 upper, 3 both by gap; 4 direct."""
        by_gap = self.hit_lo.astype(np.intp) + 2 * self.hit_up.astype(np.intp)
        return np.asarray(np.where(self.direct, 4, by_gap))

    def take(self, idx: NDArray[np.intp]) -> "_Population":
        return _Population(
            self.x[idx].copy(),
            self.hit_lo[idx],
            self.hit_up[idx],
            self.gap_lo[idx],
            self.gap_up[idx],
            self.direct[idx],
        )


def _place(
    x: FloatArray,
    *,
    hit_lo: BoolArray,
    hit_up: BoolArray,
    gap_lo: FloatArray,
    gap_up: FloatArray,
    post: LogPosterior,
) -> None:
    """Set each reached limit from its gap beyond the path's free extreme (in place).

    Without limits the path is monotone in the direction of v0, so that side's
    limit is met first: it is placed from the free path, the other one from the
    path that bounces off the first.
    """
    n, dt, k = post.obs.shape[0], post.dt, post.substeps
    up_first = x[:, 4] >= 0
    free = np.array(x[:, :5])
    free[:, 0], free[:, 1] = -np.inf, np.inf
    path = simulate(free, n, dt, substeps=k)
    first_up = hit_up & up_first
    first_lo = hit_lo & ~up_first
    x[first_up, 1] = path[first_up].max(axis=1) - gap_up[first_up]
    x[first_lo, 0] = path[first_lo].min(axis=1) + gap_lo[first_lo]
    second_lo = hit_lo & up_first
    second_up = hit_up & ~up_first
    if np.any(second_lo | second_up):
        bounced = free.copy()
        bounced[first_up, 1] = x[first_up, 1]
        bounced[first_lo, 0] = x[first_lo, 0]
        path = simulate(bounced, n, dt, substeps=k)
        x[second_lo, 0] = path[second_lo].min(axis=1) + gap_lo[second_lo]
        x[second_up, 1] = path[second_up].max(axis=1) - gap_up[second_up]


def _place_limits(post: LogPosterior, pop: _Population) -> None:
    _place(
        pop.x, hit_lo=pop.hit_lo, hit_up=pop.hit_up, gap_lo=pop.gap_lo, gap_up=pop.gap_up, post=post
    )


@nb.njit(cache=True)
def _free_extreme(  # noqa: PLR0917  # a compiled kernel takes flat arguments
    lo: float, hi: float, f: float, p: float, v: float, n: int, tau: float, substeps: int
) -> tuple[float, float]:
    """(min, max) over the samples of one path."""
    p_min, p_max = p, p
    for _ in range(n - 1):
        p, v = _advance(p, v, f, lo, hi, tau, substeps)
        p_min = min(p_min, p)
        p_max = max(p_max, p)
    return p_min, p_max


@nb.njit(cache=True)
def _class_row(  # noqa: PLR0917  # a compiled kernel takes flat arguments
    z: FloatArray,
    hit_lo: bool,
    hit_up: bool,
    obs: FloatArray,
    dt: float,
    substeps: int,
    noise_lo: float,
    noise_hi: float,
) -> FloatArray:
    """The row (L, U, F, p0, v0, σ) of class coordinates ``z``, σ profiled; see ``_place``."""
    n = obs.shape[0]
    tau = dt / substeps
    lo, hi, f, p0, v0 = z[0], z[1], abs(z[2]), z[3], z[4]
    if hit_lo:
        lo = -np.inf
    if hit_up:
        hi = np.inf
    up_first = v0 >= 0
    first_lo, first_hi = (-np.inf, np.inf)
    if up_first and hit_up:
        hi = _free_extreme(-np.inf, np.inf, f, p0, v0, n, tau, substeps)[1] - np.exp(z[1])
        first_hi = hi
    if not up_first and hit_lo:
        lo = _free_extreme(-np.inf, np.inf, f, p0, v0, n, tau, substeps)[0] + np.exp(z[0])
        first_lo = lo
    if up_first and hit_lo:
        lo = _free_extreme(-np.inf, first_hi, f, p0, v0, n, tau, substeps)[0] + np.exp(z[0])
    if not up_first and hit_up:
        hi = _free_extreme(first_lo, np.inf, f, p0, v0, n, tau, substeps)[1] - np.exp(z[1])
    # Profile σ: its best value for this path.
    p, v = p0, v0
    sse, count = 0.0, 0
    for t in range(n):
        if not np.isnan(obs[t]):
            sse += (obs[t] - p) ** 2
            count += 1
        p, v = _advance(p, v, f, lo, hi, tau, substeps)
    sigma = min(max(np.sqrt(sse / max(count, 1)), noise_lo), noise_hi)
    return np.array([lo, hi, f, p0, v0, sigma])


def _polish_class(post: LogPosterior, pop: _Population, i: int, maxfev: int) -> FloatArray:
    """Nelder–Mead on one candidate in its bounce kind's coordinates.

    Reached limits are described by log gaps and σ is profiled; returns the
    row (L, U, F, p0, v0, σ).
    """
    hit_lo, hit_up = bool(pop.hit_lo[i]), bool(pop.hit_up[i])
    z0 = pop.x[i, :5].copy()
    if hit_lo:
        z0[0] = np.log(max(pop.gap_lo[i], 1e-9))
    if hit_up:
        z0[1] = np.log(max(pop.gap_up[i], 1e-9))
    fixed = (post.obs, post.dt, post.substeps, post.noise_lo, post.noise_hi)

    def neg(z: FloatArray) -> float:
        row = _class_row(z, hit_lo, hit_up, *fixed)
        value = float(post(row[None, :])[0])
        return -value if np.isfinite(value) else 1e300

    s = post.sigma_hat
    steps = np.array(
        [
            0.3 if hit_lo else 0.05,
            0.3 if hit_up else 0.05,
            0.05 * max(abs(z0[2]), 0.05),
            s,
            2 * s / post.dt,
        ]
    )
    simplex = np.vstack([z0, z0 + np.diag(steps)])
    res = minimize(
        neg,
        z0,
        method="Nelder-Mead",
        options={"initial_simplex": simplex, "maxfev": maxfev, "xatol": 1e-9},
    )
    z = res.x if res.fun < neg(z0) else z0
    return np.asarray(_class_row(np.asarray(z, dtype=np.float64), hit_lo, hit_up, *fixed))


def _initial(post: LogPosterior, rng: np.random.Generator, n: int) -> _Population:
    obs = post.obs
    finite = obs[np.isfinite(obs)]
    lo_obs, hi_obs = float(finite.min()), float(finite.max())
    s = post.sigma_hat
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
    # Friction spans decades whatever the prior says, so that a confident but
    # wrong prior cannot hide the data's mode.
    wide = rng.random(n) < 0.5
    friction = np.where(wide, np.exp(rng.uniform(np.log(1e-3), np.log(30.0), n)), friction)
    p0 = post.p0_mean + s * rng.standard_normal(n)
    v0 = post.v0_mean + np.sqrt(2.0) * s / post.dt * rng.standard_normal(n)
    x = np.column_stack([lower, upper, friction, p0, v0, np.full(n, s)])
    x = np.where(np.isnan(x), np.nanmedian(x, axis=0), x)
    diffs = np.abs(np.diff(obs))
    diffs = diffs[np.isfinite(diffs)]
    step = (float(diffs.max()) if diffs.size else 0.0) + s
    gaps = np.exp(rng.uniform(np.log(0.1 * s), np.log(2 * step), (2, n)))
    # A fifth of the candidates put both limits by value just beyond the data:
    # a path with several bounces is easier to find that way.
    direct = rng.random(n) < 0.2
    hit_lo = ~direct & (rng.random(n) < 0.5)
    hit_up = ~direct & (rng.random(n) < 0.5)
    x[direct, 0] = lo_obs - rng.uniform(-2 * s, step + 2 * s, int(direct.sum()))
    x[direct, 1] = hi_obs + rng.uniform(-2 * s, step + 2 * s, int(direct.sum()))
    pop = _Population(x, hit_lo, hit_up, gaps[0], gaps[1], direct)
    _place_limits(post, pop)
    return pop


def _profiled(post: LogPosterior, x: FloatArray) -> FloatArray:
    """Set each row's σ to its best value for the row's path (in place); log posterior."""
    unit = x.copy()
    unit[:, 5] = 1.0
    count = float(np.isfinite(post.obs).sum())
    ll = log_likelihood(unit, post.obs, post.dt, substeps=post.substeps)
    sse = -2.0 * ll - count * np.log(2.0 * np.pi)
    x[:, 5] = np.clip(np.sqrt(np.maximum(sse, 0.0) / count), post.noise_lo, post.noise_hi)
    return post(x)


def _children(pop: _Population, rng: np.random.Generator, n: int) -> _Population:
    kids = pop.take(rng.integers(pop.x.shape[0], size=n))
    shrink = rng.uniform(0.1, 1.0, (n, 1))
    spread = pop.x.std(axis=0) + 1e-12
    kids.x += spread * rng.standard_normal((n, 6)) * shrink
    kids.x[:, 2] = np.abs(kids.x[:, 2])
    kids.gap_lo = kids.gap_lo * np.exp(0.5 * shrink[:, 0] * rng.standard_normal(n))
    kids.gap_up = kids.gap_up * np.exp(0.5 * shrink[:, 0] * rng.standard_normal(n))
    return kids


def _concat(*parts: _Population) -> _Population:
    return _Population(
        np.vstack([p.x for p in parts]),
        np.concatenate([p.hit_lo for p in parts]),
        np.concatenate([p.hit_up for p in parts]),
        np.concatenate([p.gap_lo for p in parts]),
        np.concatenate([p.gap_up for p in parts]),
        np.concatenate([p.direct for p in parts]),
    )


def _groups(pop: _Population) -> list[NDArray[np.intp]]:
    """Indices of each non-empty bounce kind."""
    kind = pop.kind
    return [np.flatnonzero(kind == k) for k in range(5) if np.any(kind == k)]


def find_modes(
    post: LogPosterior, *, rng: np.random.Generator, config: InferenceConfig | None = None
) -> FloatArray:
    """The best points of the most probable kinds of bounce (none, lower, upper, both).

    Args:
        post: the log posterior (see :func:`dofscout.dynamics.build_log_posterior`).
        rng: random generator.
        config: search sizes; ``None`` for the defaults.

    Returns:
        shape (k, 6), rows (L, U, F, p0, v0, σ), best first, ``k`` 1 or 2:
        the two most probable kinds, less any more than 50 nats below the best.

    Raises:
        InferenceError: no candidate inside the prior's support.
    """
    cfg = InferenceConfig() if config is None else config
    n = cfg.n_candidates
    full = post
    # The search runs on a coarser model step; the polish on the real one.
    post = replace(post, substeps=min(post.substeps, 2))
    pop = _initial(post, rng, n)
    lp = _profiled(post, pop.x)
    if not np.any(np.isfinite(lp)):
        raise InferenceError(
            "prior: no candidate has a finite posterior; the series lies outside the "
            "prior's support (check the limits' prior against the observed range)"
        )
    per_class = max(n // 100, 4)
    for _ in range(cfg.n_rounds):
        # The best of each kind of bounce survive and breed apart, so that a
        # kind whose ridge is hard to find is not lost to an easier, worse one
        # in the first generation.
        kind = pop.kind
        keep = [np.flatnonzero(kind == k)[np.argsort(-lp[kind == k])[:per_class]] for k in range(5)]
        elite = pop.take(np.concatenate(keep))
        kids = _concat(*(_children(elite.take(idx), rng, n // 5) for idx in _groups(elite)))
        _place_limits(post, kids)
        pop = _concat(elite, kids)
        lp = _profiled(post, pop.x)
    kind = pop.kind
    starts = [
        int(np.flatnonzero(kind == k)[np.argmax(lp[kind == k])])
        for k in range(5)
        if np.any((kind == k) & np.isfinite(lp))
    ]
    rows = np.asarray([_polish_class(post, pop, i, cfg.n_polish) for i in starts])
    lp_rows = _profiled(full, rows)
    # The full-model polish (slower) only for the two best kinds.
    keep_rows = np.argsort(-lp_rows)[:2]
    keep_rows = keep_rows[lp_rows[keep_rows] >= lp_rows.max() - 50.0]
    polished = [_polish(full, rows[i], cfg.n_polish) for i in keep_rows]
    out = np.asarray(polished)
    return np.asarray(out[np.argsort(-full(out))])


def _polish(post: LogPosterior, x0: FloatArray, maxfev: int) -> FloatArray:
    """Nelder–Mead on all six coordinates of the full model from ``x0``."""

    def neg(x: FloatArray) -> float:
        value = float(post(x[None, :])[0])
        return -value if np.isfinite(value) else 1e300

    s = post.sigma_hat
    steps = np.array(
        [0.2 * s, 0.2 * s, 0.005 * max(abs(x0[2]), 0.01), 0.2 * s, 0.5 * s / post.dt, 0.05 * s]
    )
    simplex = np.vstack([x0, x0 + np.diag(steps)])
    res = minimize(
        neg,
        x0,
        method="Nelder-Mead",
        options={"initial_simplex": simplex, "maxfev": maxfev, "xatol": 1e-10},
    )
    return np.asarray(res.x) if res.fun < neg(x0) else np.asarray(x0)


def find_map(
    post: LogPosterior, *, rng: np.random.Generator, config: InferenceConfig | None = None
) -> FloatArray:
    """A rough MAP of the log posterior: the best of :func:`find_modes`; shape (6,)."""
    return np.asarray(find_modes(post, rng=rng, config=config)[0])
