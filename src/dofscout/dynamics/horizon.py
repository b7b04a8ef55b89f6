"""The MAP of a series that bounces many times: fitted over a growing horizon.

Each bounce of a path shifts every later one, so over a series with many
bounces the log posterior in (L, U, F, v0) is a comb of narrow local optima,
one per phase slip of the late bounces: a limit a centimetre off puts the
tenth bounce a sample early. A population search
(:mod:`~dofscout.dynamics.search`) lands on whichever tooth its best
candidates reach (a drawer knocked open hard, 5-12 bounces, n 150-250: 85
of 180 searches ended 4-850 nats below the truth's mode), and no local
polish climbs from one tooth to the next.

Over the first few bounces the comb has not formed yet: one optimum, which
a start read off the series reaches. So this fit starts there and grows the
horizon: the limits at the series' extremes (a path reverses at its limits,
and a sample lies within a step of each reversal), the start at the first
sample, ``|v0|`` and F from the speed line
(:func:`~dofscout.dynamics.speed_profile.speed_line`: Coulomb friction
slows the speed linearly and an elastic bounce keeps it), both headings;
then a Nelder–Mead polish (:func:`~dofscout.dynamics.search.polish_six`)
and Newton steps (:func:`~dofscout.dynamics.importance.refine_mode`'s
:func:`~dofscout.dynamics.importance._local_fit`) on the first 15 %, 30 %,
60 % and all of the samples, each from the last one's optimum: every
horizon adds a few bounces, which the optimum of the shorter one already
places within a fraction of a tooth. On that family it reached the truth's
mode in 180 of 180 series.
"""

from collections.abc import Callable
from dataclasses import replace

import numpy as np
from numpy.typing import NDArray

from dofscout.dynamics.logpost import LogPosterior
from dofscout.dynamics.population import profiled
from dofscout.dynamics.search import polish_six
from dofscout.dynamics.speed_profile import speed_line

__all__ = ["HORIZONS", "MANY_REVERSALS", "horizon_fit", "reversals"]

FloatArray = NDArray[np.float64]

#: Shares of the series the successive fits see (the last is all of it).
HORIZONS: tuple[float, ...] = (0.15, 0.3, 0.6, 1.0)
# Fewest samples a horizon holds.
_MIN_SAMPLES = 10
# Evaluations of each horizon's Nelder–Mead polish.
_MAXFEV = 150
#: A series that reverses this often bounces many times (:func:`reversals`).
MANY_REVERSALS = 3
# A difference beyond this many noise sds of a difference moves.
_MOVING_SDS = 3.0


def reversals(obs: FloatArray, noise_sd: float) -> int:
    """How often a series reverses: sign changes between its differences that clearly move.

    Differences within three noise sds of one (``√2·noise_sd``) are left
    out, so the noise of a joint at rest does not count; missing samples
    are skipped.
    """
    d = np.diff(obs[np.isfinite(obs)])
    moving = d[np.abs(d) > _MOVING_SDS * np.sqrt(2.0) * noise_sd]
    return int(np.count_nonzero(np.diff(np.sign(moving))))


def _start(post: LogPosterior, heading: float) -> FloatArray | None:
    """The start read off the series (see the module), or ``None`` without a speed line."""
    obs = post.obs
    line = speed_line(obs, post.dt, post.sigma_hat)
    if line is None or not line[0] > 0:
        return None
    speed, friction = line
    low, high = float(np.nanmin(obs)), float(np.nanmax(obs))
    first = float(obs[np.flatnonzero(np.isfinite(obs))[0]])
    floor = 0.05 * speed / (obs.shape[0] * post.dt)
    return np.array([low, high, max(friction, floor), first, heading * speed, post.sigma_hat])


def horizon_fit(
    post: LogPosterior,
    refine: Callable[[LogPosterior, FloatArray], FloatArray],
    headings: tuple[float, ...] = (1.0, -1.0),
) -> FloatArray | None:
    """The best of the growing-horizon fits from both headings (see the module).

    Args:
        post: the log posterior of the whole series.
        refine: the Newton refinement of a point under a posterior
            (:func:`~dofscout.dynamics.importance.refine_mode`).
        headings: the signs of ``v0`` to start from (both by default; one
            where an earlier fit of the series settled it).

    Returns:
        shape (6,), the row (L, U, F, p0, v0, σ) with the higher log
        posterior on the whole series; ``None`` where the series has no
        speed line (fewer than three moving intervals) or neither fit ends
        inside the support.
    """
    n = post.obs.shape[0]
    best, lp_best = None, -np.inf
    for heading in headings:
        x = _start(post, heading)
        if x is None:
            return None
        for share in HORIZONS:
            m = n if share >= 1.0 else max(round(share * n), _MIN_SAMPLES)
            part = post if m >= n else replace(post, obs=post.obs[:m])
            row = x[None, :].copy()
            profiled(part, row)
            x = refine(part, polish_six(part, row[0], _MAXFEV))
        lp = float(post(x[None, :])[0])
        if lp > lp_best:
            best, lp_best = x, lp
    return best
