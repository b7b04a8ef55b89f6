"""The sampler in log F: exact prior redraws of F; convergence on a drawer that stops at once."""

import emcee
import numpy as np
import pytest

from dofscout.dynamics import (
    PAPER_LIKE_CONFIG,
    GaussianPrior,
    InferenceConfig,
    UniformPrior,
    infer,
    synthetic_series,
)
from dofscout.dynamics.moves import log_friction_move
from dofscout.errors import ConfigError

DT = 1.0 / 30.0


def _friction_draws(prior, log_target, seed):
    """Run only the log-F prior redraw on a target that is the prior itself."""
    sampler = emcee.EnsembleSampler(
        12, 6, log_target, vectorize=True, moves=[(log_friction_move(prior), 1.0)]
    )
    sampler.random_state = np.random.RandomState(seed).get_state()
    start = np.zeros((12, 6))
    start[:, 2] = np.log(1.0)
    sampler.run_mcmc(start, 1500, progress=False, skip_initial_state_check=True)
    return np.exp(sampler.get_chain(discard=100)[:, :, 2].ravel()), sampler


def test_log_friction_move_is_exact_for_a_uniform_prior():
    prior = UniformPrior(low=np.array([-1.0, 0.0, 0.0]), high=np.array([0.0, 1.0, 10.0]))

    def log_target(z):
        # F ~ U(0, 10) seen in u = log F: density e^u on u < log 10.
        return np.where(z[:, 2] < np.log(10.0), z[:, 2], -np.inf)

    f, sampler = _friction_draws(prior, log_target, 1)
    # The proposal is the target, so every proposal is accepted.
    assert np.mean(sampler.acceptance_fraction) > 0.99
    assert f.mean() == pytest.approx(5.0, abs=0.1)
    assert np.quantile(f, 0.1) == pytest.approx(1.0, abs=0.1)


def test_log_friction_move_is_exact_for_a_gaussian_prior():
    prior = GaussianPrior.from_sd(np.array([0.0, 1.0, 1.0]), np.array([1.0, 1.0, 0.8]))

    def log_target(z):
        f = np.exp(z[:, 2])
        return z[:, 2] - 0.5 * ((f - 1.0) / 0.8) ** 2

    f, sampler = _friction_draws(prior, log_target, 2)
    # Draws F' <= 0 (11 % of them) stay put, which emcee counts as accepted;
    # all others are accepted because the proposal is the target.
    assert np.mean(sampler.acceptance_fraction) > 0.99
    # Mean of N(1, 0.8²) truncated to F > 0: 1 + 0.8·φ(1.25)/Φ(1.25) = 1.1633.
    assert f.mean() == pytest.approx(1.1633, abs=0.03)


def test_drawer_that_stops_within_three_samples_converges():
    """The benchmark's hardest series: v0 = −0.25 m/s, F = 2.98 m/s², stops in 0.08 s.

    The data fix the distance v0²/(2F) ≈ 1 cm, not F: the posterior has a long
    tail to large F (a 14× longer run gives mean ≈ 2.8, q95 ≈ 6). Sampling in
    F, the default settings stayed in its narrow end (mean 2.0, q95 3.1–3.6,
    R-hat 1.3–2.4).
    """
    obs, _ = synthetic_series(
        -0.543,
        0.550,
        2.98,
        p0=0.445,
        v0=-0.247,
        n=92,
        dt=DT,
        noise_sd=0.002,
        rng=np.random.default_rng(5),
    )
    post = infer(obs, DT, rng=np.random.default_rng(0))
    reference = infer(obs, DT, rng=np.random.default_rng(1), config=PAPER_LIKE_CONFIG)
    assert post.r_hat < 1.15
    # Agreement with the long run, in units of its posterior sd of F.
    sd = reference.sd[2]
    assert abs(post.mean[2] - reference.mean[2]) < 0.3 * sd
    assert abs(post.quantiles[-1, 2] - reference.quantiles[-1, 2]) < 0.5 * sd
    assert abs(post.sd[2] - sd) < 0.3 * sd


@pytest.mark.parametrize("kwargs", [{"r_hat_target": 1.0}, {"max_rounds": 0}])
def test_bad_convergence_settings_raise(kwargs):
    with pytest.raises(ConfigError):
        InferenceConfig(**kwargs)


def test_the_extended_run_is_reproducible():
    # The extension is bounded by a count of rounds, not by wall time, so the
    # same seed gives the same posterior however busy the machine is.
    obs, _ = synthetic_series(
        -0.08, 0.3, 2.98, p0=0.0, v0=-0.247, n=92, dt=DT, noise_sd=0.002,
        rng=np.random.default_rng(5),
    )  # fmt: skip
    a = infer(obs, DT, rng=np.random.default_rng(3))
    b = infer(obs, DT, rng=np.random.default_rng(3))
    np.testing.assert_array_equal(a.samples, b.samples)
