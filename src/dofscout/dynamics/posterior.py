"""The result of the dynamics inference: samples and their Gaussian summary."""

from dataclasses import dataclass, replace

import numpy as np
from numpy.typing import NDArray

from dofscout.dynamics.diagnostics import effective_sample_size, split_r_hat
from dofscout.dynamics.model import simulate
from dofscout.dynamics.priors import GaussianPrior
from dofscout.errors import ConfigError

__all__ = ["QUANTILE_LEVELS", "DynamicsPosterior", "from_draws", "summarize"]

FloatArray = NDArray[np.float64]

#: Probability levels of :attr:`DynamicsPosterior.quantiles`.
QUANTILE_LEVELS: tuple[float, ...] = (0.05, 0.25, 0.5, 0.75, 0.95)


@dataclass(frozen=True)
class DynamicsPosterior:
    """Posterior over θ = (lower, upper, friction) from one series.

    Units: limits in rad or m (as ``q``), friction a Coulomb deceleration in
    rad/s² or m/s²; ``p0`` [rad or m], ``v0`` [rad/s or m/s], ``sigma`` [rad or m].

    Attributes:
        samples: shape (m, 3), draws of (lower, upper, friction), the order of
            :data:`dofscout.observation.THETA_NAMES`.
        nuisance_samples: shape (m, 3), the matching draws of (p0, v0, sigma).
        mean: shape (3,), posterior mean of θ.
        cov: shape (3, 3), posterior covariance of θ.
        quantiles: shape (len(QUANTILE_LEVELS), 3), per-parameter quantiles at
            :data:`QUANTILE_LEVELS`.
        map_params: shape (6,), the most probable point seen,
            (lower, upper, friction, p0, v0, sigma).
        acceptance: the share of the sampler's work kept: the walkers' mean
            acceptance fraction for MCMC, the efficiency ``ess / draws`` for
            importance sampling.
        ess: shape (3,), effective sample size of each θ coordinate.
        ess_min: the smallest of ``ess``.
        r_hat: the largest R-hat over θ: split R-hat with walkers as chains
            for MCMC, Gelman–Rubin over batches of the weighted draws for
            importance sampling (see :mod:`dofscout.dynamics.importance`).
        limit_hit_prob: shape (2,), posterior probability that the path reaches
            the lower / the upper limit; near 0 means the data say little about
            that limit beyond "outside the observed range".
        n_obs: number of finite samples used.
        dt: sample interval [s].
        substeps: model steps per sample used in the fit.
        seconds: wall time of the inference [s].
        sampler: the registry name of the sampler that drew the samples
            (``"seen_range:<reason>"`` where the default could not trust
            the model with the series, see
            :func:`~dofscout.dynamics.importance.seen_range_posterior`;
            ``"emcee"`` where it handed it to the reference).
        damping: posterior mean of the model's viscous damping rate [1/s]
            (0: the undamped model; see :mod:`~dofscout.dynamics.model`).
        damping_sd: its posterior sd [1/s].
        restitution: posterior mean of the limits' restitution coefficient
            (1: the paper's elastic limits; see :mod:`~dofscout.dynamics.model`).
        restitution_sd: its posterior sd.
    """

    samples: FloatArray
    nuisance_samples: FloatArray
    mean: FloatArray
    cov: FloatArray
    quantiles: FloatArray
    map_params: FloatArray
    acceptance: float
    ess: FloatArray
    ess_min: float
    r_hat: float
    limit_hit_prob: FloatArray
    n_obs: int
    dt: float
    substeps: int
    seconds: float
    sampler: str = ""
    damping: float = 0.0
    damping_sd: float = 0.0
    restitution: float = 1.0
    restitution_sd: float = 0.0

    @property
    def sd(self) -> FloatArray:
        """Shape (3,), posterior standard deviations of θ."""
        return np.asarray(np.sqrt(np.diag(self.cov)))

    def with_sampler(self, name: str) -> "DynamicsPosterior":
        """The same posterior, marked as drawn by the sampler ``name``."""
        return replace(self, sampler=name)

    def quantile(self, level: float) -> FloatArray:
        """Shape (3,), the ``level`` quantile of each θ coordinate."""
        return np.asarray(np.quantile(self.samples, level, axis=0))

    def as_prior(self, *, min_sd: float = 1e-4) -> GaussianPrior:
        """The moment-matched Gaussian, to be the prior of the next interaction.

        Args:
            min_sd: floor on each sd [units of θ], so that a parameter pinned
                to numerical precision stays a proper (invertible) Gaussian.
        """
        cov = self.cov + np.diag(np.full(3, min_sd**2))
        return GaussianPrior(mean=self.mean.copy(), cov=cov)

    def predict(self, n: int, *, use: str = "map") -> FloatArray:
        """Predicted path, shape (n,) [rad or m], of the MAP (``"map"``) or the mean.

        ``"mean"`` uses the posterior means of all six parameters.
        """
        if use == "map":
            row = self.map_params
        elif use == "mean":
            row = np.concatenate([self.mean, self.nuisance_samples.mean(axis=0)])
        else:
            raise ConfigError(f"predict.use: expected 'map' or 'mean', got {use!r}")
        return np.asarray(
            simulate(
                row[None, :], n, self.dt, substeps=self.substeps, damping=self.damping,
                restitution=min(self.restitution, 1.0),
            )[0]
        )  # fmt: skip


def summarize(
    *,
    chain: FloatArray,
    map_params: FloatArray,
    acceptance: float,
    limit_hit_prob: FloatArray,
    n_obs: int,
    dt: float,
    substeps: int,
    seconds: float,
) -> DynamicsPosterior:
    """Build a :class:`DynamicsPosterior` from an ensemble chain.

    Args:
        chain: shape (steps, walkers, 6), kept draws of
            (lower, upper, friction, p0, v0, sigma).
        map_params: shape (6,).
        acceptance: mean acceptance fraction.
        limit_hit_prob: shape (2,).
        n_obs: finite samples used.
        dt: sample interval [s].
        substeps: model steps per sample.
        seconds: wall time so far [s].
    """
    return from_draws(
        chain.reshape(-1, chain.shape[-1]),
        ess=effective_sample_size(chain[:, :, :3]),
        r_hat=split_r_hat(chain[:, :, :3]),
        acceptance=acceptance,
        limit_hit_prob=limit_hit_prob,
        map_params=map_params,
        n_obs=n_obs,
        dt=dt,
        substeps=substeps,
        seconds=seconds,
    )


def from_draws(  # noqa: PLR0913  # the posterior's fields that are not summaries of the draws
    draws: FloatArray,
    *,
    ess: FloatArray,
    r_hat: FloatArray,
    acceptance: float,
    limit_hit_prob: FloatArray,
    map_params: FloatArray,
    n_obs: int,
    dt: float,
    substeps: int,
    seconds: float,
) -> DynamicsPosterior:
    """The posterior of draws shape (m, 6), summaries computed here, the rest as given."""
    theta = np.ascontiguousarray(draws[:, :3])
    # Not np.cov: its BLAS product starts threads, which on a shared machine
    # cost more than this 3 x 3 sum.
    d = theta - theta.mean(axis=0)
    cov = np.einsum("nj,nk->jk", d, d) / max(theta.shape[0] - 1, 1)
    return DynamicsPosterior(
        samples=theta,
        nuisance_samples=np.ascontiguousarray(draws[:, 3:6]),
        mean=theta.mean(axis=0),
        cov=cov,
        quantiles=np.asarray(np.quantile(theta, QUANTILE_LEVELS, axis=0)),
        map_params=map_params,
        acceptance=acceptance,
        ess=ess,
        ess_min=float(ess.min()),
        r_hat=float(np.nanmax(r_hat)) if np.any(np.isfinite(r_hat)) else float("nan"),
        limit_hit_prob=limit_hit_prob,
        n_obs=n_obs,
        dt=dt,
        substeps=substeps,
        seconds=seconds,
    )
