"""The posterior's summary: one chain, or a mixture of kinds of bounce."""

import numpy as np
import pytest

from dofscout.dynamics.posterior import summarize, summarize_mixture


def _chain(rng, centre, steps=200, walkers=12):
    return centre + 0.01 * rng.standard_normal((steps, walkers, 6))


def test_a_mixture_of_one_chain_is_its_summary():
    rng = np.random.default_rng(0)
    chain = _chain(rng, np.array([-0.3, 0.4, 1.0, 0.0, 1.0, 0.002]))
    common = {"map_params": chain[0, 0], "n_obs": 100, "dt": 1 / 30, "substeps": 8, "seconds": 0.0}
    one = summarize(chain=chain, acceptance=0.4, limit_hit_prob=np.array([1.0, 0.0]), **common)
    mix = summarize_mixture(
        chains=[chain], weights=np.array([1.0]), kinds=np.array([1]),
        acceptances=np.array([0.4]), **common,
    )  # fmt: skip
    np.testing.assert_array_equal(mix.samples, one.samples)
    np.testing.assert_array_equal(mix.quantiles, one.quantiles)
    np.testing.assert_allclose(mix.ess, one.ess)
    assert mix.r_hat == one.r_hat and mix.acceptance == one.acceptance
    np.testing.assert_array_equal(mix.limit_hit_prob, [1.0, 0.0])


def test_a_mixture_takes_each_kind_by_its_weight():
    rng = np.random.default_rng(1)
    none = _chain(rng, np.array([-1.0, 1.5, 1.7, 0.0, 1.0, 0.002]))
    lower = _chain(rng, np.array([-0.29, 1.5, 1.05, 0.0, 1.0, 0.002]))
    post = summarize_mixture(
        chains=[none, lower], weights=np.array([0.3, 0.7]), kinds=np.array([0, 1]),
        acceptances=np.array([0.2, 0.6]), map_params=lower[0, 0], n_obs=100, dt=1 / 30,
        substeps=8, seconds=0.0,
    )  # fmt: skip
    m = none.shape[0] * none.shape[1]
    assert post.samples.shape == (m, 3)
    assert np.mean(post.samples[:, 2] < 1.4) == pytest.approx(0.7, abs=1 / m)
    np.testing.assert_allclose(post.limit_hit_prob, [0.7, 0.0], atol=1 / m)
    assert post.acceptance == pytest.approx(0.3 * 0.2 + 0.7 * 0.6, abs=1e-3)
    # The between-kind spread is real posterior width, not poor mixing.
    assert post.sd[2] == pytest.approx(np.sqrt(0.21) * 0.65, rel=0.05)
    assert post.r_hat < 1.05
    assert 0 < post.ess_min <= m
