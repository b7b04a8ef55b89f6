"""The evidence of a kind of bounce: a Laplace screen, then bridge sampling.

The posterior splits into disjoint regions, one per kind of bounce (which
limits the path reflects off, :func:`~dofscout.dynamics.model.bounce_kinds`);
its mass in region ``k`` is the evidence ``Z_k = ∫_k p(x) dx`` of the
unnormalised log posterior ``p``, and a mixture of the regions' posteriors
weighted by ``Z_k / Σ Z`` is the whole posterior.

- :func:`laplace_log_evidence` at each kind's best point is cheap and decides
  which kinds are worth sampling. At a bounce the posterior is a thin, bent
  ridge (F, v0 and a limit correlate to 0.99+) and a finite-difference
  Hessian sees it only roughly (and a mode the search left short lowers it
  further): over 200 calibration series it was off by up to 21 nats.
- :func:`bridge_log_evidence` (Meng & Wong 1996, the iterative optimal
  bridge; Gronau et al. 2017) weighs the sampled kinds. It uses the draws of
  the kind's own restricted sampler and a Student-t fitted to them; it stays
  consistent however rough the t, which only costs variance.
"""

from collections.abc import Callable

import numpy as np
from numpy.typing import NDArray
from scipy.integrate import trapezoid
from scipy.special import gammaln, logsumexp

from dofscout.dynamics.logpost import LogPosterior
from dofscout.dynamics.model import bounce_kinds, simulate
from dofscout.dynamics.priors import ThetaPrior, UniformPrior

__all__ = ["LaplaceMode", "bridge_log_evidence", "laplace_log_evidence"]

FloatArray = NDArray[np.float64]
BoolArray = NDArray[np.bool_]

LaplaceMode = tuple[float, FloatArray, BoolArray]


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


def laplace_log_evidence(post: LogPosterior, x_mode: FloatArray) -> LaplaceMode:
    """Laplace evidence of a mode, its covariance and which coordinates it covers.

    Args:
        post: the log posterior.
        x_mode: shape (6,), the mode, rows (L, U, F, p0, v0, σ).

    Returns:
        ``(log_z, cov, curved)``: log evidence up to the constant shared by all
        modes; covariance of the curved coordinates; shape (6,) mask of those
        (an unreached limit is flat and counted by its prior volume instead).
    """
    n = post.obs.shape[0]
    s = post.sigma_hat
    scale = np.array([s, s, 0.01 * max(x_mode[2], 0.01), 0.3 * s, 0.3 * s / post.dt, 0.05 * s])
    kind = int(bounce_kinds(x_mode[None, :], n, post.dt, substeps=post.substeps)[0])
    hit_lower, hit_upper = bool(kind & 1), bool(kind & 2)
    curved = np.array([hit_lower, hit_upper, True, True, True, True])
    cov = _laplace_cov(post, x_mode, scale, curved)
    log_z = float(post(x_mode[None, :])[0])
    log_z += 0.5 * float(np.linalg.slogdet(2 * np.pi * cov)[1])
    path = simulate(x_mode[None, :], n, post.dt, substeps=post.substeps)[0]
    theta = x_mode[:3]
    if not hit_lower:
        log_z += _log_free_volume(post.prior, theta, 0, float(path.min()), above=False)
    if not hit_upper:
        log_z += _log_free_volume(post.prior, theta, 1, float(path.max()), above=True)
    return log_z, cov, curved


def _t_log_density(x: FloatArray, centre: FloatArray, chol: FloatArray, df: float) -> FloatArray:
    """Normalised log density of a multivariate t (scale ``chol @ chol.T``); (m, d) -> (m,).

    Not ``scipy.stats.multivariate_t``: its eigenvalue check rejects the
    nearly singular scale of a series that hardly moves (a constant series),
    which the Cholesky factor the proposal already uses handles.
    """
    d = centre.shape[0]
    r = np.linalg.solve(chol, (x - centre).T)
    quad = np.sum(r * r, axis=0)
    log_norm = (
        gammaln(0.5 * (df + d))
        - gammaln(0.5 * df)
        - 0.5 * d * np.log(df * np.pi)
        - float(np.sum(np.log(np.diag(chol))))
    )
    return np.asarray(log_norm - 0.5 * (df + d) * np.log1p(quad / df))


def bridge_log_evidence(  # noqa: PLR0913  # the estimator's inputs, all needed
    log_target: Callable[[FloatArray], FloatArray],
    draws: FloatArray,
    log_density: FloatArray,
    *,
    n_effective: float,
    rng: np.random.Generator,
    n_proposal: int = 2000,
    scale: float = 1.2,
    df: float = 30.0,
) -> float:
    """Log of ``∫ exp(log_target)`` by bridge sampling with a fitted Student-t.

    Args:
        log_target: the unnormalised log density, shape (m, d) -> (m,),
            −inf outside the region whose mass is wanted.
        draws: shape (m, d), MCMC draws from the normalised target.
        log_density: shape (m,), ``log_target`` at ``draws``.
        n_effective: effective number of independent draws (sets only the
            bridge's mixing weights; the estimate is consistent for any).
        rng: random generator of the proposal draws.
        n_proposal: draws from the t.
        scale: the t's scale matrix is ``scale`` times the draws' covariance.
        df: the t's degrees of freedom.

    Returns:
        The log evidence [nats]; ``-inf`` if no proposal draw lands in the region.
    """
    m, d = draws.shape
    # The t is fitted to one half of the draws and the bridge uses the other,
    # so that the proposal does not depend on the draws it is compared with.
    fit, use = draws[: m // 2], draws[m // 2 :]
    lp_use = log_density[m // 2 :]
    centre = np.asarray(fit.mean(axis=0), dtype=np.float64)
    cov = np.cov(fit, rowvar=False)
    cov = scale * (cov + np.diag(1e-6 * np.diag(cov) + 1e-18))
    chol = np.asarray(np.linalg.cholesky(cov), dtype=np.float64)
    z = rng.standard_normal((n_proposal, d)) @ chol.T
    prop = centre + z * np.sqrt(df / rng.chisquare(df, size=n_proposal))[:, None]
    with np.errstate(invalid="ignore"):
        lp_prop = np.asarray(log_target(prop))
    lp_prop = np.where(np.isnan(lp_prop), -np.inf, lp_prop)
    l1 = lp_use - _t_log_density(use, centre, chol, df)
    l2 = lp_prop - _t_log_density(prop, centre, chol, df)
    if not np.any(np.isfinite(l2)):
        return float("-inf")
    shift = float(np.median(l1))
    l1, l2 = l1 - shift, l2 - shift
    n1 = min(float(n_effective), float(use.shape[0]) / 2.0)
    s1, s2 = n1 / (n1 + n_proposal), n_proposal / (n1 + n_proposal)
    log_s1, log_s2 = np.log(s1), np.log(s2)
    # Start from the importance-sampling estimate, then the optimal bridge.
    log_r = float(logsumexp(l2) - np.log(n_proposal))
    for _ in range(200):
        num = logsumexp(l2 - np.logaddexp(log_s1 + l2, log_s2 + log_r)) - np.log(n_proposal)
        den = logsumexp(-np.logaddexp(log_s1 + l1, log_s2 + log_r)) - np.log(l1.size)
        new = float(num - den)
        if abs(new - log_r) < 1e-6:
            log_r = new
            break
        log_r = new
    return log_r + shift
