"""Convergence on a drawer that stops at once: the default against the long plain reference."""

import numpy as np
import pytest

from dofscout.dynamics import (
    PAPER_LIKE_CONFIG,
    InferenceConfig,
    infer,
    synthetic_series,
)
from dofscout.errors import ConfigError

DT = 1.0 / 30.0


def test_drawer_that_stops_within_three_samples_converges():
    """The benchmark's hardest series: v0 = −0.25 m/s, F = 2.98 m/s², stops in 0.08 s.

    The data fix the distance v0²/(2F) ≈ 1 cm, not F: the posterior has a long
    tail to large F (the plain reference, emcee over 4,000 steps, gives mean
    ≈ 2.8, q95 ≈ 6). A proposal straight in (F, v0) misses that bent ridge.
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


def test_unknown_sampler_names_the_allowed_ones():
    with pytest.raises(ConfigError, match=r"sampler: unknown 'nuts'; allowed: laplace_is, emcee"):
        InferenceConfig(sampler="nuts")


def test_the_long_tail_posterior_is_reproducible():
    # Every size is a count, not a time budget, so the same seed gives the
    # same posterior however busy the machine is.
    obs, _ = synthetic_series(
        -0.08, 0.3, 2.98, p0=0.0, v0=-0.247, n=92, dt=DT, noise_sd=0.002,
        rng=np.random.default_rng(5),
    )  # fmt: skip
    a = infer(obs, DT, rng=np.random.default_rng(3))
    b = infer(obs, DT, rng=np.random.default_rng(3))
    np.testing.assert_array_equal(a.samples, b.samples)
