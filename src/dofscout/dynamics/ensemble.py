"""The emcee ensembles of :func:`~dofscout.dynamics.inference.infer`, one per kind of bounce.

The walkers move in (L, U, log F, p0, v0, σ) (:class:`LogFrictionPosterior`).
Each ensemble goes through :func:`explore` (stage one of burn-in, on the
whole posterior), :func:`settle` (stage two, restricted to its kind of
bounce) and :func:`kept_run` (the kept draws, extended while R-hat says the
walkers have not mixed). The moves are differential evolution, prior redraws
of L, U and F (:mod:`~dofscout.dynamics.moves`) and, after stage one, a
Student-t independence move fitted to the stage before.
"""

from collections.abc import Callable
from dataclasses import dataclass, replace

import emcee
import numpy as np
from numpy.typing import NDArray

from dofscout.dynamics.config import InferenceConfig
from dofscout.dynamics.diagnostics import split_r_hat
from dofscout.dynamics.evidence import bridge_log_evidence
from dofscout.dynamics.logpost import LogPosterior
from dofscout.dynamics.model import bounce_kinds
from dofscout.dynamics.moves import independence_move
from dofscout.errors import InferenceError

__all__ = [
    "F_TINY",
    "Explored",
    "LogFrictionPosterior",
    "explore",
    "from_log_f",
    "kept_run",
    "make_sampler",
    "repair",
    "settle",
    "to_log_f",
]

FloatArray = NDArray[np.float64]

#: Smallest friction the log-F coordinate represents [rad/s² or m/s²].
F_TINY = 1e-12
# The fitted t of the independence move: 1.2× the draws' covariance, 30 dof.
_T_SCALE = 1.2
_T_DF = 30.0
# Fewest in-kind draws of stage one that a t is fitted to.
_MIN_FIT_DRAWS = 72
# A walker this far below the best is stuck in a poor local mode [nats].
_STUCK_NATS = 25.0


def to_log_f(x: FloatArray) -> FloatArray:
    """Rows (L, U, F, p0, v0, σ) -> (L, U, log F, p0, v0, σ), the sampler's coordinates."""
    z = np.array(x, dtype=np.float64)
    z[:, 2] = np.log(np.maximum(z[:, 2], F_TINY))
    return z


def from_log_f(z: FloatArray) -> FloatArray:
    """Inverse of :func:`to_log_f`."""
    x = np.array(z, dtype=np.float64)
    x[:, 2] = np.exp(x[:, 2])
    return x


class LogFrictionPosterior:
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
            out = self.post(from_log_f(z)) + z[:, 2]
        return np.asarray(np.where(np.isnan(out), -np.inf, out))


def repair(  # noqa: PLR0913, PLR0917  # internal helper
    post: LogPosterior | LogFrictionPosterior,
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


def _prune(
    walkers: FloatArray, log_prob: FloatArray, rng: np.random.Generator, *, floor: FloatArray
) -> FloatArray:
    """Replace walkers stuck far below the ensemble by copies of good ones (burn-in only).

    A walker left in a poor local mode (e.g. a bounce one sample early) drags
    R-hat and the covariance; during burn-in it is safe to restart it. The
    copies' jitter is at least ``floor`` per coordinate: when a single walker
    has found a far better mode, the good ones alone have no spread, and
    copies of one point are no ensemble.
    """
    # Under the posterior, lp_max − lp ~ χ²_6 / 2, which exceeds 12 once in 1000.
    threshold = np.max(log_prob) - _STUCK_NATS
    stuck = log_prob < threshold
    if not np.any(stuck):
        return walkers
    good = np.flatnonzero(~stuck)
    out = walkers.copy()
    donors = walkers[rng.choice(good, size=int(stuck.sum()))]
    spread = np.maximum(walkers[good].std(axis=0) * 0.1, floor)
    out[stuck] = donors + spread * rng.standard_normal(donors.shape)
    return out


def make_sampler(
    post: LogFrictionPosterior,
    cfg: InferenceConfig,
    prior_moves: list[tuple[emcee.moves.MHMove, float]],
    fit_to: FloatArray | None,
    *,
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


@dataclass(frozen=True)
class Explored:
    """An ensemble after the first, unrestricted stage of burn-in."""

    walkers: FloatArray  # (W, 6) in log F
    fit: FloatArray | None  # draws for the next stage's t, in log F
    kind: int  # the kind of bounce most walkers are in
    best: float  # the best walker's log density
    log_z: float  # a rough bridge estimate of the kind's evidence from stage one [nats]


def _kinds_of(z: FloatArray, post: LogPosterior) -> NDArray[np.intp]:
    """Kinds of bounce of rows in the sampler's coordinates."""
    return bounce_kinds(from_log_f(z), post.obs.shape[0], post.dt, substeps=post.substeps)


def explore(  # noqa: PLR0913  # internal helper
    zpost: LogFrictionPosterior,
    walkers: FloatArray,
    *,
    z_map: FloatArray,
    cfg: InferenceConfig,
    prior_moves: list[tuple[emcee.moves.MHMove, float]],
    rng: np.random.Generator,
) -> Explored:
    """Stage one of burn-in, on the whole posterior, from one mode's walkers.

    DE and prior moves; at the end, stuck walkers are restarted and the
    ensemble takes the kind of bounce of most of its walkers. Unrestricted,
    so that an ensemble started in a poor kind can still move to a better one.
    """
    post = zpost.post
    if cfg.n_burn < 4:
        lp = zpost(walkers)
        kinds = _kinds_of(walkers, post)
        return Explored(walkers, None, int(kinds[int(np.argmax(lp))]), float(lp.max()), np.inf)
    half = cfg.n_burn // 2
    sampler = make_sampler(zpost, cfg, prior_moves, None, rng=rng)
    state = sampler.run_mcmc(walkers, half, progress=False)
    # Every third step: the draws are autocorrelated, and their kinds cost a
    # simulation each.
    fit = np.asarray(sampler.get_chain(discard=half // 2, thin=3)).reshape(-1, 6)
    fit_lp = np.asarray(sampler.get_log_prob(discard=half // 2, thin=3)).reshape(-1)
    floor = 0.01 * walkers.std(axis=0)
    walkers = _prune(np.asarray(state.coords), np.asarray(state.log_prob), rng, floor=floor)
    walkers = repair(zpost, walkers, z_map, walkers.std(axis=0) + 1e-9, rng, fold_friction=False)
    lp = zpost(walkers)
    kinds = _kinds_of(walkers, post)
    counts = np.bincount(kinds, minlength=4)
    # Ties go to the kind of the best walker.
    kind = int(kinds[int(np.argmax(lp))])
    if counts.max() > counts[kind]:
        kind = int(np.argmax(counts))
    # Draws of walkers still stuck far below the others are not from the
    # posterior yet (see _prune); they would drag the evidence down.
    fit_kinds = _kinds_of(fit, post)
    chosen = (fit_kinds == kind) & (fit_lp >= np.max(lp) - _STUCK_NATS)
    in_kind, in_kind_lp = fit[chosen], fit_lp[chosen]
    best = float(np.max(np.where(kinds == kind, lp, -np.inf)))
    if in_kind.shape[0] < _MIN_FIT_DRAWS:
        # Too few draws to fit a t to: no grounds to drop the kind.
        return Explored(walkers, fit, kind, best, np.inf)
    kpost = LogFrictionPosterior(replace(post, bounce_kind=kind))
    log_z = bridge_log_evidence(
        kpost, in_kind, in_kind_lp, n_effective=cfg.n_walkers, rng=rng, n_proposal=500
    )
    return Explored(walkers, in_kind, kind, best, log_z)


def settle(  # noqa: PLR0913  # internal helper
    kpost: LogFrictionPosterior,
    explored: Explored,
    *,
    cfg: InferenceConfig,
    prior_moves: list[tuple[emcee.moves.MHMove, float]],
    rng: np.random.Generator,
) -> tuple[FloatArray, FloatArray | None]:
    """Stage two of burn-in, restricted to the ensemble's kind of bounce.

    Walkers of another kind restart at copies of the others; then DE, prior
    moves and the t fitted to stage one. Returns the walkers and the draws to
    fit the kept run's t to: the posterior is a thin ridge (F, v0 and the
    limits correlate to 0.99+), and the covariance of one ensemble snapshot
    (48 points in 6-D) misses it.
    """
    walkers = explored.walkers.copy()
    lp = kpost(walkers)
    good = np.isfinite(lp)
    if not np.all(good):
        # Jitter on the whole ensemble's scale: a few donors alone may span
        # too few directions for the ensemble moves (emcee refuses such walkers).
        anchor = walkers[int(np.argmax(lp))]
        scale = walkers.std(axis=0) + 1e-9
        donors = walkers[rng.choice(np.flatnonzero(good), size=int((~good).sum()))]
        walkers[~good] = donors + 0.1 * scale * rng.standard_normal(donors.shape)
        walkers = repair(kpost, walkers, anchor, scale, rng, fold_friction=False)
    if explored.fit is None:
        return walkers, None
    sampler = make_sampler(kpost, cfg, prior_moves, explored.fit, rng=rng)
    rest = cfg.n_burn - cfg.n_burn // 2
    walkers = np.asarray(sampler.run_mcmc(walkers, rest, progress=False).coords)
    return walkers, np.asarray(sampler.get_chain(discard=rest // 2)).reshape(-1, 6)


def kept_run(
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
