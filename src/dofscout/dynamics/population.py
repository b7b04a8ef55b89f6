"""The candidate population of the MAP search (:mod:`dofscout.dynamics.search`).

Each candidate describes each limit either by its value or, when its path
reaches it, by its *gap* below the extreme the path would reach without it,
so a child that changes F or v0 keeps its bounce; this module draws the
first candidates (a share seeded from the series' speed profile), places
the limits from either description, breeds children and groups candidates
by the limits they reach.
"""

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from dofscout.dynamics.logpost import LogPosterior
from dofscout.dynamics.model import bounce_kinds, log_likelihood, simulate
from dofscout.dynamics.speed_profile import speed_line
from dofscout.errors import InferenceError

__all__ = [
    "Population",
    "children",
    "concat",
    "describe_by_gaps",
    "free_extremes",
    "group_codes",
    "initial_population",
    "limit_hits",
    "place",
    "place_limits",
    "profiled",
    "seed_from_speed_line",
]

FloatArray = NDArray[np.float64]
BoolArray = NDArray[np.bool_]

# Share of the first candidates whose (F, v0) are seeded from the speed line.
_SEEDED_SHARE = 0.3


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
    """Whether each row's path reaches its lower and its upper limit; shapes (m,).

    The path reaches ``U`` iff its free extreme passes it (see
    :func:`free_extremes`), i.e. iff it reflects off ``U`` (:func:`bounce_kinds`).
    """
    kind = bounce_kinds(params, n, dt, substeps=substeps)
    return np.asarray(kind & 1 > 0), np.asarray(kind & 2 > 0)


@dataclass
class Population:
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

    def take(self, idx: NDArray[np.intp]) -> "Population":
        """The candidates at ``idx``, copied."""
        return Population(
            self.x[idx].copy(),
            self.hit_lo[idx],
            self.hit_up[idx],
            self.gap_lo[idx],
            self.gap_up[idx],
            self.direct[idx],
        )


def place(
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


def place_limits(post: LogPosterior, pop: Population) -> None:
    """Set every candidate's limits from its description (in place; see :func:`place`)."""
    place(
        pop.x, hit_lo=pop.hit_lo, hit_up=pop.hit_up, gap_lo=pop.gap_lo, gap_up=pop.gap_up, post=post
    )


def describe_by_gaps(post: LogPosterior, pop: Population, idx: NDArray[np.intp]) -> None:
    """Describe the limits a direct candidate reaches by their gaps (in place; see ``place``).

    Polished by value, a candidate that just reaches a limit slides off it
    (a drawer's last, small bounce off U was polished into a path that stops
    short of U, 15 nats worse); by its gap the bounce stays.
    """
    idx = idx[pop.direct[idx]]
    if idx.size == 0:
        return
    x = pop.x[idx]
    n, dt, k = post.obs.shape[0], post.dt, post.substeps
    kind = bounce_kinds(x, n, dt, substeps=k)
    hit_lo, hit_up = kind & 1 > 0, kind & 2 > 0
    up_first = x[:, 4] >= 0
    free = np.array(x[:, :5])
    free[:, 0], free[:, 1] = -np.inf, np.inf
    path = simulate(free, n, dt, substeps=k)
    gap_lo, gap_up = pop.gap_lo[idx].copy(), pop.gap_up[idx].copy()
    first_up, first_lo = hit_up & up_first, hit_lo & ~up_first
    gap_up[first_up] = path[first_up].max(axis=1) - x[first_up, 1]
    gap_lo[first_lo] = x[first_lo, 0] - path[first_lo].min(axis=1)
    bounced = free.copy()
    bounced[first_up, 1] = x[first_up, 1]
    bounced[first_lo, 0] = x[first_lo, 0]
    path = simulate(bounced, n, dt, substeps=k)
    second_lo, second_up = hit_lo & up_first, hit_up & ~up_first
    gap_lo[second_lo] = x[second_lo, 0] - path[second_lo].min(axis=1)
    gap_up[second_up] = path[second_up].max(axis=1) - x[second_up, 1]
    pop.hit_lo[idx], pop.hit_up[idx] = hit_lo, hit_up
    pop.gap_lo[idx], pop.gap_up[idx] = gap_lo, gap_up


def initial_population(post: LogPosterior, rng: np.random.Generator, n: int) -> Population:
    """``n`` first candidates drawn around the data, a share seeded from the speed line.

    Raises:
        InferenceError: a prior with no mass compatible with the series.
    """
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
    seed_from_speed_line(post, x, rng)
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
    pop = Population(x, hit_lo, hit_up, gaps[0], gaps[1], direct)
    place_limits(post, pop)
    return pop


def seed_from_speed_line(post: LogPosterior, x: FloatArray, rng: np.random.Generator) -> None:
    """Put a share of the candidates' (F, v0) near the data's speed line (in place).

    The line (:func:`~dofscout.dynamics.speed_profile.speed_line`) fixes the
    distance travelled, and so the number of bounces, where a random F and a
    v0 near the first difference rarely do. A quarter of the seeded ones start
    the other way: a joint that bounces before the second sample moves away
    from the first difference's direction.
    """
    line = speed_line(post.obs, post.dt, post.sigma_hat)
    if line is None or not line[0] > 0:
        return
    speed, friction = line
    n = x.shape[0]
    seeded = np.asarray(rng.random(n) < _SEEDED_SHARE)
    k = int(seeded.sum())
    heading = 1.0 if post.v0_mean >= 0 else -1.0
    heading_k = np.where(rng.random(k) < 0.75, heading, -heading)
    x[seeded, 4] = heading_k * speed * np.exp(0.05 * rng.standard_normal(k))
    # A line that barely slopes says only that F is small next to |v0|/duration.
    floor = 0.05 * speed / (post.obs.shape[0] * post.dt)
    x[seeded, 2] = max(friction, floor) * np.exp(0.15 * rng.standard_normal(k))


def profiled(post: LogPosterior, x: FloatArray) -> FloatArray:
    """Set each row's σ to its best value for the row's path (in place); log posterior."""
    unit = x.copy()
    unit[:, 5] = 1.0
    count = float(np.isfinite(post.obs).sum())
    ll = log_likelihood(unit, post.obs, post.dt, substeps=post.substeps)
    sse = -2.0 * ll - count * np.log(2.0 * np.pi)
    x[:, 5] = np.clip(np.sqrt(np.maximum(sse, 0.0) / count), post.noise_lo, post.noise_hi)
    return post(x)


def children(pop: Population, rng: np.random.Generator, n: int) -> Population:
    """``n`` children of random parents, perturbed by the population's spread."""
    kids = pop.take(rng.integers(pop.x.shape[0], size=n))
    shrink = rng.uniform(0.1, 1.0, (n, 1))
    spread = pop.x.std(axis=0) + 1e-12
    kids.x += spread * rng.standard_normal((n, 6)) * shrink
    kids.x[:, 2] = np.abs(kids.x[:, 2])
    kids.gap_lo = kids.gap_lo * np.exp(0.5 * shrink[:, 0] * rng.standard_normal(n))
    kids.gap_up = kids.gap_up * np.exp(0.5 * shrink[:, 0] * rng.standard_normal(n))
    return kids


def concat(*parts: Population) -> Population:
    """The candidates of several populations, in order."""
    return Population(
        np.vstack([p.x for p in parts]),
        np.concatenate([p.hit_lo for p in parts]),
        np.concatenate([p.hit_up for p in parts]),
        np.concatenate([p.gap_lo for p in parts]),
        np.concatenate([p.gap_up for p in parts]),
        np.concatenate([p.direct for p in parts]),
    )


def group_codes(post: LogPosterior, pop: Population) -> NDArray[np.intp]:
    """Breeding groups: 0–3 the kinds placed by gap, 4–7 direct ones by the limits they reach.

    A direct candidate (both limits by value) may reach one limit or both;
    grouped together, the kind that is easier to fit crowds out the other
    within a generation (a drawer bouncing off both limits was found as one
    bouncing off the lower only, 15 nats worse, in 4 searches of 10).
    """
    kind = pop.kind
    reach = bounce_kinds(pop.x, post.obs.shape[0], post.dt, substeps=post.substeps)
    return np.asarray(np.where(pop.direct, 4 + reach, kind))
