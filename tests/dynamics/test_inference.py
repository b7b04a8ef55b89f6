"""Inference of (lower, upper, friction): recovery, honesty, sequential use, bad input."""

import numpy as np
import pytest

from dofscout.dynamics import (
    DEFAULT_UNIFORM_PRIOR,
    GaussianPrior,
    InferenceConfig,
    build_log_posterior,
    infer,
    synthetic_series,
)
from dofscout.errors import ConfigError, DofscoutWarning, InferenceError
from dofscout.observation import THETA_NAMES

DT = 1.0 / 30.0
NOISE = 0.002
#: The belief's initial θ of the original code, an "uninformative-ish" Gaussian.
BELIEF_PRIOR = GaussianPrior.from_sd(np.array([-1.0, 2.0, 0.0]), np.full(3, 1.09))


def series(lower, upper, friction, *, p0, v0, n, seed):
    rng = np.random.default_rng(seed)
    return synthetic_series(
        lower, upper, friction, p0=p0, v0=v0, n=n, dt=DT, noise_sd=NOISE, rng=rng
    )


@pytest.fixture(scope="module")
def both_limits():
    """A door that bounces off both limits: L = −0.3, U = 0.35, F = 0.6."""
    obs, _ = series(-0.3, 0.35, 0.6, p0=0.0, v0=1.4, n=150, seed=10)
    return obs, np.array([-0.3, 0.35, 0.6])


@pytest.fixture(scope="module")
def upper_only():
    """A drawer pushed open that bounces off U = 0.4 only (L = −0.5, F = 1.0)."""
    obs, truth = series(-0.5, 0.4, 1.0, p0=0.0, v0=1.2, n=120, seed=11)
    return obs, truth, np.array([-0.5, 0.4, 1.0])


def test_posterior_structure(both_limits):
    obs, _ = both_limits
    post = infer(obs, DT, rng=np.random.default_rng(0))
    m = post.samples.shape[0]
    assert post.samples.shape == (m, len(THETA_NAMES)) and m >= 1000
    assert post.nuisance_samples.shape == (m, 3)
    np.testing.assert_allclose(post.mean, post.samples.mean(axis=0))
    np.testing.assert_allclose(post.cov, post.cov.T)
    assert np.all(np.linalg.eigvalsh(post.cov) > 0)
    assert np.all(np.diff(post.quantiles, axis=0) >= 0)
    assert 0.05 < post.acceptance < 0.95
    assert post.ess_min > 200 and post.r_hat < 1.3
    assert post.n_obs == obs.size and post.seconds > 0
    assert isinstance(post.as_prior(), GaussianPrior)


@pytest.mark.parametrize("prior", [None, BELIEF_PRIOR], ids=["uniform", "belief-gaussian"])
def test_recovers_limits_and_friction(both_limits, prior):
    obs, truth = both_limits
    post = infer(obs, DT, prior=prior, rng=np.random.default_rng(1))
    # Limits to 3 mm, friction to 3 %, and the truth inside the 1–99 % band.
    np.testing.assert_allclose(post.mean[:2], truth[:2], atol=3e-3)
    assert post.mean[2] == pytest.approx(truth[2], rel=0.03)
    lo, hi = np.quantile(post.samples, [0.01, 0.99], axis=0)
    assert np.all((lo <= truth) & (truth <= hi))
    np.testing.assert_array_equal(post.limit_hit_prob > 0.95, [True, True])


def test_grazing_bounce_is_found():
    # The door just reaches U = 1.1 at low speed and comes back ~1 cm: a thin
    # ridge in (F, v0, U) that a plain random search misses.
    obs, _ = series(-0.4, 1.1, 1.2, p0=0.05, v0=1.6, n=150, seed=5)
    post = infer(obs, DT, rng=np.random.default_rng(0))
    assert post.limit_hit_prob[1] > 0.9
    assert post.mean[1] == pytest.approx(1.1, abs=4e-3)
    assert post.mean[2] == pytest.approx(1.2, rel=0.02)


def test_unreached_limit_stays_wide(upper_only):
    obs, truth_path, truth = upper_only
    post = infer(obs, DT, rng=np.random.default_rng(2))
    lowest = truth_path.min()
    assert post.limit_hit_prob[0] < 0.05 and post.limit_hit_prob[1] > 0.95
    # L is the uniform prior on [−1.5, 1.5] truncated at the path's lowest
    # point: mean, sd and range of that truncated uniform, within 15 %.
    expected_mean = 0.5 * (-1.5 + lowest)
    expected_sd = (lowest + 1.5) / np.sqrt(12)
    assert post.mean[0] == pytest.approx(expected_mean, abs=0.15 * (lowest + 1.5))
    assert post.sd[0] == pytest.approx(expected_sd, rel=0.15)
    assert post.quantiles[0, 0] < -1.3 and post.quantiles[-1, 0] < lowest
    assert post.quantiles[-1, 0] > lowest - 0.2, "collapsed away from the data"
    assert post.mean[1] == pytest.approx(truth[1], abs=3e-3)


def test_second_interaction_narrows_the_posterior(upper_only):
    obs1, _, truth = upper_only
    first = infer(obs1, DT, prior=BELIEF_PRIOR, rng=np.random.default_rng(3))
    # The same drawer pushed the other way: now it bounces off L.
    obs2, _ = series(-0.5, 0.4, 1.0, p0=0.2, v0=-1.5, n=120, seed=12)
    second = infer(obs2, DT, prior=first.as_prior(), rng=np.random.default_rng(4))
    assert first.sd[0] > 0.2, "L was never reached in the first push"
    assert second.sd[0] < 0.05 * first.sd[0]
    assert second.sd[2] < first.sd[2]
    err = np.abs(second.mean - truth)
    assert np.all(err < [0.005, 0.005, 0.03]), err


def test_no_motion_keeps_the_prior_for_limits_and_friction_honest():
    rng = np.random.default_rng(5)
    obs = 0.1 + NOISE * rng.standard_normal(60)
    post = infer(obs, DT, rng=np.random.default_rng(6))
    # Limits: the prior truncated at the resting position, to 15 % of its span.
    assert post.mean[0] == pytest.approx(0.5 * (-1.5 + 0.1), abs=0.15 * 1.6)
    assert post.mean[1] == pytest.approx(0.5 * (2.0 + 0.1), abs=0.15 * 1.9)
    assert post.sd[0] > 0.3 and post.sd[1] > 0.35
    # Friction: the data cannot tell, so its posterior stays broad (the prior
    # U(0, 10) has sd 2.9) instead of collapsing on some value.
    assert post.sd[2] > 1.5 and post.quantiles[-1, 2] - post.quantiles[0, 2] > 5.0


def test_motion_that_reaches_no_limit_leaves_both_wide_and_reads_the_friction():
    # A door swung from 0 that stops 0.21 rad on, far from L = -1 and U = 1.
    obs, truth = series(-1.0, 1.0, 1.5, p0=0.0, v0=0.8, n=90, seed=4)
    post = infer(obs, DT, rng=np.random.default_rng(10))
    assert np.all(post.limit_hit_prob < 0.05)
    # Each limit: its prior truncated at the path, so sd near that of the
    # uniform beyond the path ((1.5 − 0)/√12 ≈ 0.43, (2 − 0.21)/√12 ≈ 0.52).
    assert post.sd[0] == pytest.approx(1.5 / np.sqrt(12), rel=0.2)
    assert post.sd[1] == pytest.approx((2.0 - truth.max()) / np.sqrt(12), rel=0.2)
    assert post.quantiles[-1, 0] < truth.min() and post.quantiles[0, 1] > truth.max()
    assert post.mean[2] == pytest.approx(1.5, rel=0.03)


def test_nan_samples_are_missing_not_fatal(both_limits):
    obs, truth = both_limits
    holed = obs.copy()
    holed[[0, 1, 40, 41, 42, 90]] = np.nan
    holed = np.append(holed, [np.nan, np.nan])
    post = infer(holed, DT, rng=np.random.default_rng(7))
    assert post.n_obs == obs.size - 6
    # Two leading NaNs are dropped: the series starts 2 samples later.
    np.testing.assert_allclose(post.mean[:2], truth[:2], atol=5e-3)
    assert post.mean[2] == pytest.approx(truth[2], rel=0.05)


@pytest.mark.parametrize(
    "obs",
    [np.array([0.1, 0.12]), np.full(40, 0.25), np.array([0.0, np.nan, 0.05])],
    ids=["two-samples", "exactly-constant", "two-with-gap"],
)
def test_tiny_or_constant_series_do_not_crash(obs):
    post = infer(obs, DT, rng=np.random.default_rng(8))
    assert np.all(np.isfinite(post.mean)) and np.all(np.isfinite(post.cov))
    # Nothing reached a limit: both stay about as wide as the prior.
    assert post.sd[0] > 0.2 and post.sd[1] > 0.2


@pytest.mark.parametrize(
    ("q", "dt"),
    [
        (np.array([0.1]), DT),
        (np.array([np.nan, 0.1, np.nan]), DT),
        (np.zeros((5, 2)), DT),
        (np.array([0.0, np.inf, 0.1]), DT),
        (np.zeros(10), 0.0),
        (np.zeros(10), float("nan")),
        (np.full(10, 3.0), DT),  # above the U prior's support U(−1, 2)
    ],
)
def test_bad_input_raises_inference_error(q, dt):
    with pytest.raises(InferenceError):
        infer(q, dt, rng=np.random.default_rng(0))


def test_same_seed_same_posterior(upper_only):
    obs = upper_only[0]
    a = infer(obs, DT, rng=np.random.default_rng(42))
    b = infer(obs, DT, rng=np.random.default_rng(42))
    np.testing.assert_array_equal(a.samples, b.samples)


@pytest.mark.parametrize(
    "kwargs",
    [
        {"n_walkers": 7},
        {"n_steps": 1},
        {"thin": 0},
        {"substeps": 0},
        {"noise_sd_range": (0.1, 0.01)},
        {"n_particles": 10},
        {"n_draws": 0},
        {"sampler": "metropolis"},
    ],
)
def test_bad_config_raises(kwargs):
    with pytest.raises(ConfigError):
        InferenceConfig(**kwargs)


def test_default_prior_is_used_when_none(upper_only):
    obs = upper_only[0]
    post = infer(obs, DT, prior=DEFAULT_UNIFORM_PRIOR, rng=np.random.default_rng(9))
    assert post.samples[:, 2].min() >= 0.0 and post.samples[:, 0].min() >= -1.5


def test_noise_beyond_the_noise_prior_warns_and_a_wider_prior_silences_it():
    # 0.3 rad of noise under the default U(1e-4, 0.1) on σ: σ cannot reach the
    # scatter, so the user is told what to widen.
    rng = np.random.default_rng(3)
    obs, _ = synthetic_series(-0.3, 0.4, 1.2, p0=0.0, v0=0.8, n=150, dt=DT, noise_sd=0.3, rng=rng)
    with pytest.warns(DofscoutWarning, match=r"noise sd is about 0\.3.*noise_sd_range"):
        build_log_posterior(obs, DT)
    wide = InferenceConfig(noise_sd_range=(1e-4, 1.0))
    post = build_log_posterior(obs, DT, config=wide)  # filterwarnings = error: none may escape
    assert post.sigma_hat == pytest.approx(0.3, rel=0.2)
