"""Priors over (lower, upper, friction): validation, densities, truncated draws."""

import numpy as np
import pytest

from dofscout.dynamics import DEFAULT_UNIFORM_PRIOR, GaussianPrior, UniformPrior
from dofscout.errors import ConfigError


def test_default_uniform_prior_is_the_original_codes():
    np.testing.assert_array_equal(DEFAULT_UNIFORM_PRIOR.low, [-1.5, -1.0, 0.0])
    np.testing.assert_array_equal(DEFAULT_UNIFORM_PRIOR.high, [1.5, 2.0, 10.0])
    theta = np.array([[0.0, 0.0, 5.0], [0.0, 2.5, 5.0]])
    np.testing.assert_array_equal(DEFAULT_UNIFORM_PRIOR.logpdf(theta), [0.0, -np.inf])


@pytest.mark.parametrize(
    "make",
    [
        lambda: UniformPrior(low=np.array([0.0, 0.0, 0.0]), high=np.array([1.0, -1.0, 1.0])),
        lambda: UniformPrior(low=np.zeros(2), high=np.ones(2)),
        lambda: GaussianPrior(mean=np.zeros(3), cov=-np.eye(3)),
        lambda: GaussianPrior(mean=np.zeros(3), cov=np.eye(2)),
        lambda: GaussianPrior(mean=np.array([0.0, np.nan, 0.0]), cov=np.eye(3)),
        lambda: GaussianPrior.from_sd(np.zeros(3), np.array([1.0, 0.0, 1.0])),
    ],
)
def test_bad_priors_raise_config_error(make):
    with pytest.raises(ConfigError):
        make()


def test_gaussian_logpdf_and_sample_moments():
    cov = np.array([[0.04, 0.01, 0.0], [0.01, 0.09, 0.0], [0.0, 0.0, 0.25]])
    prior = GaussianPrior(mean=np.array([-1.0, 2.0, 0.5]), cov=cov)
    draws = prior.sample(np.random.default_rng(0), 40000)
    np.testing.assert_allclose(draws.mean(axis=0), prior.mean, atol=0.01)
    np.testing.assert_allclose(np.cov(draws, rowvar=False), cov, atol=0.005)
    d = np.array([0.1, -0.2, 0.3])
    expected = -0.5 * d @ np.linalg.inv(cov) @ d
    assert prior.logpdf((prior.mean + d)[None, :])[0] == pytest.approx(expected)


@pytest.mark.parametrize(
    "prior",
    [DEFAULT_UNIFORM_PRIOR, GaussianPrior.from_sd(np.array([-1.0, 2.0, 0.0]), np.full(3, 1.09))],
)
def test_marginal_sample_respects_truncation(prior):
    rng = np.random.default_rng(1)
    draws = prior.marginal_sample(rng, 1, 5000, above=1.2)
    assert np.all(draws > 1.2)
    below = prior.marginal_sample(rng, 0, 5000, below=-0.3)
    assert np.all(below < -0.3)
