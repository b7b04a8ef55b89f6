"""Independence moves for emcee: one limit from its prior, or all from a fitted t.

**Limit move.**

A limit the path never reaches has a flat likelihood, so its posterior is its
prior truncated at the path's extreme; ensemble moves cross such a flat
direction slowly. Proposing the limit afresh from its prior marginal and
accepting by the usual Metropolis–Hastings rule samples it almost exactly
(the acceptance rate is the prior mass beyond the data), while a reached limit
simply rejects the proposals.

**Fitted independence move.** After burn-in the ensemble's mean and covariance
define a multivariate Student-t (heavy tails, so the proposal covers the
posterior); proposing every walker from it, fixed for the rest of the run,
decorrelates F, p0, v0 and σ in a few steps where stretch moves need dozens.
Both are plain Metropolis–Hastings moves, so the chain still targets the
exact posterior.
"""

import emcee
import numpy as np
from numpy.typing import NDArray

from dofscout.dynamics.priors import GaussianPrior, ThetaPrior

__all__ = ["independence_move", "limit_move", "log_friction_move"]

FloatArray = NDArray[np.float64]


def limit_move(prior: ThetaPrior, index: int) -> emcee.moves.MHMove:
    """An independence move on coordinate ``index`` of θ, from its prior marginal.

    Meant for the limits (0 lower, 1 upper); on friction (2) it serves a joint
    that did not move, where the data say nothing about F.

    Args:
        prior: the prior over θ; its marginal for ``index`` is the proposal.
        index: 0 lower limit, 1 upper limit, 2 friction.

    Returns:
        A move for :class:`emcee.EnsembleSampler` on rows (L, U, F, p0, v0, σ).
    """
    if isinstance(prior, GaussianPrior):
        mu, sd = float(prior.mean[index]), float(prior.sd[index])

        def propose(
            coords: FloatArray, random: np.random.RandomState
        ) -> tuple[FloatArray, FloatArray]:
            new = coords.copy()
            new[:, index] = mu + sd * random.randn(coords.shape[0])
            # log q(x) − log q(x') for the Gaussian proposal.
            factors = 0.5 * (((new[:, index] - mu) / sd) ** 2 - ((coords[:, index] - mu) / sd) ** 2)
            return new, factors

    else:
        lo, hi = float(prior.low[index]), float(prior.high[index])

        def propose(
            coords: FloatArray, random: np.random.RandomState
        ) -> tuple[FloatArray, FloatArray]:
            new = coords.copy()
            new[:, index] = lo + (hi - lo) * random.rand(coords.shape[0])
            return new, np.zeros(coords.shape[0])

    return emcee.moves.MHMove(propose, ndim=6)


def log_friction_move(prior: ThetaPrior) -> emcee.moves.MHMove:
    """A redraw of the friction from its prior, for a sampler that works in ``log F``.

    The sampler's third coordinate is ``u = log F``; the proposal draws
    ``F'`` from the prior marginal and sets ``u' = log F'``, whose density in
    ``u`` is ``q(u) = prior_F(e^u)·e^u``. A draw ``F' <= 0`` (a Gaussian prior's
    tail; outside the support anyway) leaves the walker where it is, which is
    a valid, rejected proposal.

    Args:
        prior: the prior over θ; its friction marginal is the proposal.

    Returns:
        A move for :class:`emcee.EnsembleSampler` on rows (L, U, log F, p0, v0, σ).
    """
    if isinstance(prior, GaussianPrior):
        mu, sd = float(prior.mean[2]), float(prior.sd[2])

        def log_q(u: FloatArray) -> FloatArray:
            return np.asarray(u - 0.5 * ((np.exp(u) - mu) / sd) ** 2)

        def draw(size: int, random: np.random.RandomState) -> FloatArray:
            return np.asarray(mu + sd * random.randn(size))

    else:
        lo, hi = float(prior.low[2]), float(prior.high[2])

        def log_q(u: FloatArray) -> FloatArray:
            return u

        def draw(size: int, random: np.random.RandomState) -> FloatArray:
            return np.asarray(lo + (hi - lo) * random.rand(size))

    def propose(coords: FloatArray, random: np.random.RandomState) -> tuple[FloatArray, FloatArray]:
        new = coords.copy()
        f_new = draw(coords.shape[0], random)
        ok = f_new > 0
        new[ok, 2] = np.log(f_new[ok])
        factors = np.where(ok, log_q(coords[:, 2]) - log_q(new[:, 2]), 0.0)
        return new, np.asarray(factors)

    return emcee.moves.MHMove(propose, ndim=6)


def independence_move(mean: FloatArray, cov: FloatArray, *, df: float = 4.0) -> emcee.moves.MHMove:
    """An independence move from a multivariate Student-t.

    Args:
        mean: shape (d,), the proposal's centre.
        cov: shape (d, d), its scale matrix (positive definite).
        df: degrees of freedom, > 0.

    Returns:
        A move for :class:`emcee.EnsembleSampler` in ``d`` dimensions.
    """
    d = mean.shape[0]
    chol = np.linalg.cholesky(cov)
    prec = np.linalg.inv(cov)

    def log_q(x: FloatArray) -> FloatArray:
        r = x - mean
        quad = np.einsum("wi,ij,wj->w", r, prec, r)
        return np.asarray(-0.5 * (df + d) * np.log1p(quad / df))

    def propose(coords: FloatArray, random: np.random.RandomState) -> tuple[FloatArray, FloatArray]:
        w = coords.shape[0]
        z = random.randn(w, d) @ chol.T
        scale = np.sqrt(df / random.chisquare(df, size=w))
        new = mean + z * scale[:, None]
        return new, log_q(coords) - log_q(new)

    return emcee.moves.MHMove(propose, ndim=d)
