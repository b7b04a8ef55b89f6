"""The MAP search that starts the sampler: vectorised, aware of bounces.

A reached limit makes a thin ridge in (F, p0, v0, limit): the path must get
to the limit with just the speed that explains how far it comes back. The
search therefore describes a reached limit by its *gap* below the extreme
the path would reach without it (``M_up − U``, ``L − m_lo``), so a child that
changes F or v0 keeps its bounce, and an unreached limit by its value. A
population of candidates (:mod:`~dofscout.dynamics.population`) covering
both descriptions for each limit evolves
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

from dataclasses import replace

import numpy as np
from numpy.typing import NDArray

from dofscout.dynamics.config import InferenceConfig
from dofscout.dynamics.logpost import LogPosterior
from dofscout.dynamics.polish import polish_in_class_many, polish_row
from dofscout.dynamics.population import (
    Population,
    children,
    concat,
    describe_by_gaps,
    group_codes,
    initial_population,
    place_limits,
    profiled_kinds,
)
from dofscout.errors import InferenceError

__all__ = ["find_map", "find_modes", "polish_six"]

FloatArray = NDArray[np.float64]
BoolArray = NDArray[np.bool_]

# Kinds of bounce returned: at most this many, none further below the best [nats].
_MAX_MODES = 3
_MODE_WINDOW = 50.0
# Candidates of each breeding group that are polished.
_STARTS_PER_GROUP = 3


def _class_start(
    post: LogPosterior, pop: Population, i: int
) -> tuple[FloatArray, FloatArray, bool, bool]:
    """Start, simplex steps and flags of candidate ``i``'s Nelder–Mead in class coordinates.

    Reached limits are described by log gaps (σ is profiled in the polish).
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
    return z0, steps, hit_lo, hit_up


def _polish_classes(post: LogPosterior, starts: list[tuple[FloatArray, FloatArray, bool, bool]],
                    maxfev: int) -> FloatArray:  # fmt: skip
    """Nelder–Mead from every start of :func:`_class_start`, all at once; rows shape (k, 6)."""
    if not starts:
        return np.empty((0, 6))
    z0, steps, hit_lo, hit_up = (np.array(col) for col in zip(*starts, strict=True))
    return polish_in_class_many(post, z0, steps, hit_lo=hit_lo, hit_up=hit_up, maxfev=maxfev)


def find_modes(
    post: LogPosterior,
    *,
    rng: np.random.Generator,
    config: InferenceConfig | None = None,
    polish_full: bool = True,
) -> FloatArray:
    """The best points of the most probable kinds of bounce (none, lower, upper, both).

    Args:
        post: the log posterior (see :func:`dofscout.dynamics.build_log_posterior`).
        rng: random generator.
        config: search sizes; ``None`` for the defaults.
        polish_full: end with a Nelder–Mead polish on the full model; without
            it the rows are the optimum of the coarser model step the search
            runs on (for a caller that refines them itself).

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
    pop = initial_population(post, rng, n)
    lp, reach = profiled_kinds(post, pop.x)
    if not np.any(np.isfinite(lp)):
        raise InferenceError(
            "prior: no candidate has a finite posterior; the series lies outside the "
            "prior's support (check the limits' prior against the observed range)"
        )
    per_class = max(n // 100, 4)
    group = group_codes(post, pop, reach)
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
        kids = concat(
            *(
                children(
                    elite.take(np.flatnonzero(elite_group == g)),
                    rng,
                    n // 5 if g < 4 else max(n // (5 * n_direct), per_class),
                )
                for g in present
            )
        )
        place_limits(post, kids)
        pop = concat(elite, kids)
        lp, reach = profiled_kinds(post, pop.x)
        group = group_codes(post, pop, reach)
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
    by_value = [_class_start(post, pop, i) for i in starts]
    reaching = [i for i in starts if pop.direct[i] and group[i] > 4]
    describe_by_gaps(post, pop, np.asarray(reaching, dtype=np.intp))
    by_gap = [_class_start(post, pop, i) for i in reaching]
    rows = _polish_classes(post, by_value + by_gap, cfg.n_polish)
    # Breeding groups are not kinds of bounce (a "direct" candidate may reach
    # either limit): sort the polished rows by the limits they reflect off.
    lp_rows, kinds = profiled_kinds(full, rows)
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
    if polish_full:
        polished = np.asarray([polish_six(full, rows[i], cfg.n_polish) for i in picked])
        cand = np.vstack([polished, rows[picked]])
    else:
        cand = rows[picked]
    lp_cand = full(cand)
    kinds_cand = full.bounce_kinds(cand)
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


def polish_six(post: LogPosterior, x0: FloatArray, maxfev: int) -> FloatArray:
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
