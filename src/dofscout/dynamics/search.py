"""The MAP search that starts the sampler: vectorised, aware of bounces.

A reached limit makes a thin ridge in (F, p0, v0, limit): the path must get
to the limit with just the speed that explains how far it comes back. The
search therefore describes a reached limit by its *gap* below the extreme
the path would reach without it (``M_up − U``, ``L − m_lo``), so a child that
changes F or v0 keeps its bounce, and an unreached limit by its value. A
population of candidates covering both descriptions for each limit evolves
for a few generations (the noise sd profiled out, so that a bad path is not
rescued by a large σ), and Nelder–Mead (:mod:`~dofscout.dynamics.polish`)
polishes the best of each group.

Two things keep the right number of bounces in reach. A share of the
candidates take F and |v0| from the series' speed profile
(:mod:`~dofscout.dynamics.speed_profile`), which fixes the distance
travelled; drawn at random, and v0 from the first difference, they missed
the truth's mode by 190 nats on a drawer that bounced off U before its second
sample. And candidates with both limits placed by value near the data breed
apart by the limits they reach, so that a path reaching one limit does not
crowd out, within a generation, a harder one reaching both.
"""

from dataclasses import dataclass, replace

import numpy as np
from numpy.typing import NDArray

from dofscout.dynamics.config import InferenceConfig
from dofscout.dynamics.logpost import LogPosterior
from dofscout.dynamics.model import bounce_kinds, log_likelihood, simulate
from dofscout.dynamics.polish import polish_in_class, polish_row
from dofscout.dynamics.speed_profile import speed_line
from dofscout.errors import InferenceError

__all__ = ["find_map", "find_modes", "free_extremes", "limit_hits"]

FloatArray = NDArray[np.float64]
BoolArray = NDArray[np.bool_]

# Share of the first candidates whose (F, v0) are seeded from the speed line.
_SEEDED_SHARE = 0.3
# Kinds of bounce returned: at most this many, none further below the best [nats].
_MAX_MODES = 3
_MODE_WINDOW = 50.0
# Candidates of each breeding group that are polished.
_STARTS_PER_GROUP = 3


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


def _describe_by_gaps(post: LogPosterior, pop: _Population, idx: NDArray[np.intp]) -> None:
    """Describe the limits a direct candidate reaches by their gaps (in place; see ``_place``).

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
    return polish_in_class(post, z0, steps, hit_lo=hit_lo, hit_up=hit_up, maxfev=maxfev)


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
    _seed_from_speed_line(post, x, rng)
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


def _seed_from_speed_line(post: LogPosterior, x: FloatArray, rng: np.random.Generator) -> None:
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


def _group_codes(post: LogPosterior, pop: _Population) -> NDArray[np.intp]:
    """Breeding groups: 0–3 the kinds placed by gap, 4–7 direct ones by the limits they reach.

    A direct candidate (both limits by value) may reach one limit or both;
    grouped together, the kind that is easier to fit crowds out the other
    within a generation (a drawer bouncing off both limits was found as one
    bouncing off the lower only, 15 nats worse, in 4 searches of 10).
    """
    kind = pop.kind
    reach = bounce_kinds(pop.x, post.obs.shape[0], post.dt, substeps=post.substeps)
    return np.asarray(np.where(pop.direct, 4 + reach, kind))


def find_modes(
    post: LogPosterior, *, rng: np.random.Generator, config: InferenceConfig | None = None
) -> FloatArray:
    """The best points of the most probable kinds of bounce (none, lower, upper, both).

    Args:
        post: the log posterior (see :func:`dofscout.dynamics.build_log_posterior`).
        rng: random generator.
        config: search sizes; ``None`` for the defaults.

    Returns:
        shape (k, 6), rows (L, U, F, p0, v0, σ), best first, ``k`` 1 to 3:
        the best point of each of the three most probable kinds of bounce
        (each row reflects off other limits, see
        :func:`~dofscout.dynamics.model.bounce_kinds`), less any more than 50
        nats below the best.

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
    group = _group_codes(post, pop)
    for _ in range(cfg.n_rounds):
        # The best of each kind of bounce survive and breed apart, so that a
        # kind whose ridge is hard to find is not lost to an easier, worse one
        # in the first generation.
        keep = np.concatenate(
            [np.flatnonzero(group == g)[np.argsort(-lp[group == g])[:per_class]] for g in range(8)]
        )
        elite, elite_group = pop.take(keep), group[keep]
        present = [g for g in range(8) if np.any(elite_group == g)]
        # The direct candidates' share is split among the kinds they reach.
        n_direct = max(sum(g >= 4 for g in present), 1)
        kids = _concat(
            *(
                _children(
                    elite.take(np.flatnonzero(elite_group == g)),
                    rng,
                    n // 5 if g < 4 else max(n // (5 * n_direct), per_class),
                )
                for g in present
            )
        )
        _place_limits(post, kids)
        pop = _concat(elite, kids)
        lp = _profiled(post, pop.x)
        group = _group_codes(post, pop)
    # The best of each group, and the best few of the two leading groups: a
    # group's best may sit one bounce off the right path.
    present = [g for g in range(8) if np.any((group == g) & np.isfinite(lp))]
    leading = sorted(present, key=lambda g: -np.max(lp[group == g]))[:2]
    starts = [
        int(i)
        for g in present
        for i in np.flatnonzero(group == g)[
            np.argsort(-lp[group == g])[: _STARTS_PER_GROUP if g in leading else 1]
        ]
        if np.isfinite(lp[i])
    ]
    # A direct candidate that reaches a limit is polished twice: by value (it
    # may move to a better number of bounces) and by gap (it keeps its bounce).
    by_value = [_polish_class(post, pop, i, cfg.n_polish) for i in starts]
    reaching = [i for i in starts if pop.direct[i] and group[i] > 4]
    _describe_by_gaps(post, pop, np.asarray(reaching, dtype=np.intp))
    rows = np.asarray(by_value + [_polish_class(post, pop, i, cfg.n_polish) for i in reaching])
    lp_rows = _profiled(full, rows)
    # Breeding groups are not kinds of bounce (a "direct" candidate may reach
    # either limit): sort the polished rows by the limits they reflect off.
    kinds = bounce_kinds(rows, full.obs.shape[0], full.dt, substeps=full.substeps)
    order = np.argsort(-lp_rows)
    order = order[
        np.isfinite(lp_rows[order]) & (lp_rows[order] >= lp_rows[order[0]] - _MODE_WINDOW)
    ]
    # The best kind's runner-up too (another breeding group's take on it): the
    # polish of a many-bounce path often stops short, and two starts help.
    first = [int(i) for i in order[kinds[order] == kinds[order[0]]][:2]]
    others = [int(order[kinds[order] == k][0]) for k in range(4) if np.any(kinds[order] == k)]
    others = [i for i in others if kinds[i] != kinds[order[0]]][: _MAX_MODES - 1]
    # The full-model polish (slower). It may carry a row into another kind
    # (a stop just short of a limit becomes a graze): the unpolished row then
    # still stands for its own kind.
    picked = first + others
    polished = np.asarray([_polish(full, rows[i], cfg.n_polish) for i in picked])
    cand = np.vstack([polished, rows[picked]])
    lp_cand = full(cand)
    kinds_cand = bounce_kinds(cand, full.obs.shape[0], full.dt, substeps=full.substeps)
    out = np.asarray(
        [
            cand[np.flatnonzero(kinds_cand == k)[np.argmax(lp_cand[kinds_cand == k])]]
            for k in range(4)
            if np.any((kinds_cand == k) & np.isfinite(lp_cand))
        ]
    )
    lp_out = full(out)
    order = np.argsort(-lp_out)[:_MAX_MODES]
    return np.asarray(out[order[lp_out[order] >= lp_out[order[0]] - _MODE_WINDOW]])


def _polish(post: LogPosterior, x0: FloatArray, maxfev: int) -> FloatArray:
    """Nelder–Mead on all six coordinates of the full model from ``x0``."""
    s = post.sigma_hat
    steps = np.array(
        [0.2 * s, 0.2 * s, 0.005 * max(abs(x0[2]), 0.01), 0.2 * s, 0.5 * s / post.dt, 0.05 * s]
    )
    # Nelder–Mead stalls on the thin ridge of a path with many bounces; a
    # restart from where it stopped, with a fresh simplex, goes on.
    x1 = polish_row(post, x0, steps, maxfev=maxfev)
    return polish_row(post, x1, steps, maxfev=maxfev)


def find_map(
    post: LogPosterior, *, rng: np.random.Generator, config: InferenceConfig | None = None
) -> FloatArray:
    """A rough MAP of the log posterior: the best of :func:`find_modes`; shape (6,)."""
    return np.asarray(find_modes(post, rng=rng, config=config)[0])
