"""The plain reference sampler: emcee's stretch move from a SciPy MAP.

The paper's procedure (a MAP estimate, then MCMC from it) in maintained
libraries and nothing more: SciPy's differential evolution over a box around
the data finds the MAP, and an :class:`emcee.EnsembleSampler` with its
default stretch move samples (L, U, F, p0, v0, σ) directly, walkers started
in a small ball at the MAP. No kinds of bounce, no custom moves, no
evidence: it is the baseline the default's stages are measured against.
"""

from dataclasses import dataclass

import emcee
import numpy as np
from numpy.typing import NDArray
from scipy.optimize import differential_evolution

from dofscout.dynamics.config import InferenceConfig
from dofscout.dynamics.logpost import LogPosterior
from dofscout.dynamics.posterior import DynamicsPosterior, summarize
from dofscout.dynamics.priors import UniformPrior
from dofscout.errors import InferenceError

__all__ = ["EmceeReferenceSampler", "scipy_map"]

FloatArray = NDArray[np.float64]


def _box(post: LogPosterior) -> list[tuple[float, float]]:
    """Search bounds: the prior's central range for θ, ±4 sd for p0 and v0, σ's prior."""
    prior = post.prior
    centre, sd = prior.mean, prior.sd
    lo = np.maximum(centre - 4 * sd, [-np.inf, -np.inf, 0.0])
    hi = centre + 4 * sd
    if isinstance(prior, UniformPrior):
        lo, hi = prior.low, prior.high
    return [
        (float(lo[0]), float(hi[0])),
        (float(lo[1]), float(hi[1])),
        (float(lo[2]), float(hi[2])),
        (post.p0_mean - 4 * post.p0_sd, post.p0_mean + 4 * post.p0_sd),
        (post.v0_mean - 4 * post.v0_sd, post.v0_mean + 4 * post.v0_sd),
        (post.noise_lo, post.noise_hi),
    ]


def scipy_map(post: LogPosterior, rng: np.random.Generator) -> FloatArray:
    """The MAP by :func:`scipy.optimize.differential_evolution` (vectorised); shape (6,).

    Raises:
        InferenceError: no point of the box has a finite posterior.
    """

    def objective(x: FloatArray) -> FloatArray:
        lp = post(np.ascontiguousarray(np.atleast_2d(x.T)))
        # A finite penalty: SciPy squares the energies for its convergence test.
        return np.where(np.isfinite(lp), -lp, 1e100)

    result = differential_evolution(
        objective,
        _box(post),
        vectorized=True,
        updating="deferred",
        popsize=20,
        maxiter=300,
        tol=1e-10,
        polish=False,
        rng=np.random.default_rng(rng.integers(2**63)),
    )
    x = np.asarray(result.x, dtype=np.float64)
    if not np.isfinite(post(x[None, :])[0]):
        raise InferenceError(
            "prior: no point has a finite posterior; the series lies outside the "
            "prior's support (check the limits' prior against the observed range)"
        )
    return x


@dataclass(frozen=True)
class EmceeReferenceSampler:
    """emcee's default stretch move from :func:`scipy_map` (see the module).

    Attributes:
        name: the registry name.
    """

    name: str = "emcee"

    def sample(
        self, post: LogPosterior, *, rng: np.random.Generator, config: InferenceConfig
    ) -> DynamicsPosterior:
        """Run ``n_burn + n_steps`` ensemble steps; keep every ``thin``-th after burn-in."""
        x_map = scipy_map(post, rng)
        scale = np.array(
            [post.sigma_hat, post.sigma_hat, 1e-3 * max(x_map[2], 1e-3), post.sigma_hat,
             post.sigma_hat / post.dt, 0.05 * post.sigma_hat]
        )  # fmt: skip
        walkers = x_map + 0.1 * scale * rng.standard_normal((config.n_walkers, 6))
        bad = ~np.isfinite(post(walkers))
        walkers[bad] = x_map
        sampler = emcee.EnsembleSampler(config.n_walkers, 6, post, vectorize=True)
        sampler.random_state = np.random.RandomState(int(rng.integers(2**32))).get_state()
        sampler.run_mcmc(
            walkers, config.n_burn + config.n_steps, progress=False, skip_initial_state_check=True
        )
        chain = np.asarray(sampler.get_chain(discard=config.n_burn, thin=config.thin))
        flat = chain.reshape(-1, 6)
        _, kinds = post.with_kinds(flat)
        log_prob = np.asarray(sampler.get_log_prob()).ravel()
        best = np.asarray(sampler.get_chain()).reshape(-1, 6)[int(np.argmax(log_prob))]
        return summarize(
            chain=chain,
            map_params=best if post(best[None, :])[0] > post(x_map[None, :])[0] else x_map,
            acceptance=float(np.mean(sampler.acceptance_fraction)),
            limit_hit_prob=np.array([np.mean(kinds & 1 > 0), np.mean(kinds & 2 > 0)]),
            n_obs=int(np.isfinite(post.obs).sum()),
            dt=post.dt,
            substeps=post.substeps,
            seconds=0.0,
        ).with_sampler(self.name)
