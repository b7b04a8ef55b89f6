"""MCMC diagnostics: effective sample size and split R-hat over walkers.

The walkers of an ensemble sampler are not independent chains, so R-hat
across walkers is a check of mixing rather than a guarantee; it still flags
the failure that matters here (walkers stuck in separate modes).
"""

import emcee
import numpy as np
from numpy.typing import NDArray

__all__ = ["effective_sample_size", "split_r_hat"]

FloatArray = NDArray[np.float64]


def effective_sample_size(chain: FloatArray) -> FloatArray:
    """Effective sample size per parameter.

    Args:
        chain: shape (steps, walkers, d), the kept draws.

    Returns:
        shape (d,), ``steps·walkers / tau`` with ``tau`` the integrated
        autocorrelation time (emcee's estimator, averaged over walkers);
        capped at the number of draws.
    """
    steps, walkers, d = chain.shape
    total = float(steps * walkers)
    if steps < 4:
        return np.full(d, float(walkers))
    # tol=0: report an estimate for short chains instead of raising.
    with np.errstate(invalid="ignore", divide="ignore"):
        tau = np.asarray(emcee.autocorr.integrated_time(chain, c=5, tol=0, quiet=True))
    tau = np.where(np.isfinite(tau) & (tau > 0), tau, steps)
    return np.asarray(np.minimum(total / np.maximum(tau, 1.0), total))


def split_r_hat(chain: FloatArray) -> FloatArray:
    """Split R-hat (Gelman–Rubin) per parameter, each walker a chain.

    Args:
        chain: shape (steps, walkers, d).

    Returns:
        shape (d,); 1.0 for a parameter that does not vary at all.
    """
    steps = chain.shape[0] // 2 * 2
    if steps < 4:
        return np.full(chain.shape[2], np.nan)
    half = steps // 2
    x = np.concatenate([chain[:half], chain[half:steps]], axis=1)  # (half, 2W, d)
    chain_means = x.mean(axis=0)
    chain_vars = x.var(axis=0, ddof=1)
    within = chain_vars.mean(axis=0)
    between = half * chain_means.var(axis=0, ddof=1)
    var_plus = (half - 1) / half * within + between / half
    with np.errstate(invalid="ignore", divide="ignore"):
        r = np.sqrt(var_plus / within)
    return np.asarray(np.where(within > 0, r, 1.0))
