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

from dofscout.dynamics.gaps import gaps_from_limits, limits_from_gaps
from dofscout.dynamics.logpost import LogPosterior
from dofscout.dynamics.model import log_likelihood_parts
from dofscout.dynamics.speed_profile import speed_line
from dofscout.errors import InferenceError

__all__ = [
    "Population",
    "children",
    "concat",
    "describe_by_gaps",
    "group_codes",
    "initial_population",
    "place_limits",
    "profiled",
    "profiled_kinds",
    "seed_from_speed_line",
]

FloatArray = NDArray[np.float64]
BoolArray = NDArray[np.bool_]

# Share of the first candidates whose (F, v0) are seeded from the speed line.
_SEEDED_SHARE = 0.3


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


def place_limits(post: LogPosterior, pop: Population) -> None:
    """Set every candidate's reached limits from their gaps (in place; see :mod:`.gaps`)."""
    limits_from_gaps(
        pop.x, hit_lo=pop.hit_lo, hit_up=pop.hit_up, gap_lo=pop.gap_lo, gap_up=pop.gap_up,
        n=post.obs.shape[0], dt=post.dt, substeps=post.substeps, damping=post.damping,
        restitution=post.restitution,
    )  # fmt: skip


def describe_by_gaps(post: LogPosterior, pop: Population, idx: NDArray[np.intp]) -> None:
    """Describe the limits a direct candidate reaches by their gaps (in place).

    Polished by value, a candidate that just reaches a limit slides off it
    (a drawer's last, small bounce off U was polished into a path that stops
    short of U, 15 nats worse); by its gap the bounce stays.
    """
    idx = idx[pop.direct[idx]]
    if idx.size == 0:
        return
    x = pop.x[idx]
    n = post.obs.shape[0]
    kind = post.bounce_kinds(x)
    hit_lo, hit_up = kind & 1 > 0, kind & 2 > 0
    gap_lo, gap_up = pop.gap_lo[idx].copy(), pop.gap_up[idx].copy()
    gaps_from_limits(
        x, hit_lo=hit_lo, hit_up=hit_up, gap_lo=gap_lo, gap_up=gap_up, n=n, dt=post.dt,
        substeps=post.substeps, damping=post.damping, restitution=post.restitution,
    )  # fmt: skip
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
    if np.isnan(x).any():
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
    return profiled_kinds(post, x)[0]


def profiled_kinds(post: LogPosterior, x: FloatArray) -> tuple[FloatArray, NDArray[np.intp]]:
    """:func:`profiled` and each row's kind of bounce (``post.bounce_kinds``), one simulation."""
    unit = x.copy()
    unit[:, 5] = 1.0
    count = float(np.isfinite(post.obs).sum())
    ll, path_sse, kinds = log_likelihood_parts(
        unit,
        post.obs,
        post.dt,
        substeps=post.substeps,
        damping=post.damping,
        restitution=post.restitution,
    )
    sse = -2.0 * ll - count * np.log(2.0 * np.pi)
    x[:, 5] = np.clip(np.sqrt(np.maximum(sse, 0.0) / count), post.noise_lo, post.noise_hi)
    return post.from_sse(x, path_sse, kinds), kinds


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


def group_codes(
    post: LogPosterior, pop: Population, reach: NDArray[np.intp] | None = None
) -> NDArray[np.intp]:
    """Breeding groups: 0–3 the kinds placed by gap, 4–7 direct ones by the limits they reach.

    A direct candidate (both limits by value) may reach one limit or both;
    grouped together, the kind that is easier to fit crowds out the other
    within a generation (a drawer bouncing off both limits was found as one
    bouncing off the lower only, 15 nats worse, in 4 searches of 10).
    ``reach``: the candidates' kinds of bounce if known (:func:`profiled_kinds`).
    """
    kind = pop.kind
    if reach is None:
        reach = post.bounce_kinds(pop.x)
    return np.asarray(np.where(pop.direct, 4 + reach, kind))
