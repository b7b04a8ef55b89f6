"""The posterior's summary of draws: from one chain or from equally weighted draws."""

import numpy as np
import pytest

from dofscout.dynamics.posterior import from_draws, summarize


def _chain(rng, centre, steps=200, walkers=12):
    return centre + 0.01 * rng.standard_normal((steps, walkers, 6))


def test_a_chain_summary_is_that_of_its_draws():
    rng = np.random.default_rng(0)
    chain = _chain(rng, np.array([-0.3, 0.4, 1.0, 0.0, 1.0, 0.002]))
    post = summarize(
        chain=chain, map_params=chain[0, 0], acceptance=0.4, limit_hit_prob=np.array([1.0, 0.0]),
        n_obs=100, dt=1 / 30, substeps=8, seconds=0.0,
    )  # fmt: skip
    flat = chain.reshape(-1, 6)
    np.testing.assert_allclose(post.mean, flat[:, :3].mean(axis=0))
    np.testing.assert_allclose(post.cov, np.cov(flat[:, :3], rowvar=False), rtol=1e-10)
    np.testing.assert_array_equal(post.nuisance_samples, flat[:, 3:])
    # Independent walkers: R-hat near 1, ESS near the number of draws.
    assert post.r_hat < 1.05 and post.ess_min > 0.5 * flat.shape[0]


def test_draws_summary_reports_what_it_is_given():
    rng = np.random.default_rng(1)
    draws = rng.normal(size=(4000, 6))
    post = from_draws(
        draws, ess=np.array([900.0, 1000.0, 1100.0]), r_hat=np.array([1.01, 1.02]),
        acceptance=0.3, limit_hit_prob=np.array([0.2, 0.7]), map_params=draws[0], n_obs=50,
        dt=0.1, substeps=4, seconds=0.5,
    )  # fmt: skip
    assert post.ess_min == 900.0 and post.r_hat == 1.02
    np.testing.assert_allclose(post.quantiles[2], np.median(draws[:, :3], axis=0))
    assert post.sd == pytest.approx(np.ones(3), rel=0.05)
