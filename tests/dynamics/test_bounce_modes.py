"""Several kinds of bounce: found, weighed by their evidence, mixed honestly.

Series rebuilt from the 100-series calibration (benchmarks/bench_dynamics.py's
generator, seeds 2014 and 7) where the single-mode sampler gave a confident
wrong answer: it started every walker in the mode of largest Laplace
evidence, and the search did not always find the truth's mode.
"""

import numpy as np
import pytest

from dofscout.dynamics import infer, synthetic_series

DT = 1.0 / 30.0


def drawer(theta, p0, v0, n, noise_seed):
    obs, _ = synthetic_series(
        *theta, p0=p0, v0=v0, n=n, dt=DT, noise_sd=0.002, rng=np.random.default_rng(noise_seed)
    )
    return obs


def inside_band(post, theta, lo=0.01, hi=0.99):
    q_lo, q_hi = np.quantile(post.samples, [lo, hi], axis=0)
    return (q_lo <= theta) & (theta <= q_hi)


@pytest.mark.parametrize("seed", [0, 1])
def test_last_small_bounce_off_the_upper_limit_is_not_lost(seed):
    # Seed-7 case 55: after two bounces the drawer creeps back into U and
    # stops 1 cm off it. Reading it as "lower limit only" is 15 nats worse;
    # that was the answer with F 8 sd off (2 seeds of 3 before).
    theta = np.array([-0.2165, 0.15, 0.4475])
    post = infer(drawer(theta, -0.1872, -0.5985, 166, 3), DT, rng=np.random.default_rng(seed))
    assert np.all(post.limit_hit_prob > 0.9)
    assert np.all(inside_band(post, theta))


def test_bounce_before_the_second_sample_is_found():
    # Seed-2014 case 23: the drawer hits U within the first two samples, so
    # the first difference misleads about v0; the search ended 190 nats below
    # the truth's mode and the posterior missed U by 21 sd (seed 1 before).
    theta = np.array([-0.2272, 0.1319, 0.4625])
    post = infer(drawer(theta, 0.0992, 0.8097, 195, 3), DT, rng=np.random.default_rng(1))
    assert np.all(post.limit_hit_prob > 0.9)
    assert np.all(inside_band(post, theta))
    assert np.all(np.abs(post.mean - theta) < 4 * post.sd)


def test_two_plausible_kinds_are_both_in_the_posterior():
    # Seed-7 case 21: the drawer either just reaches L (the truth) or stops
    # short of it at a larger F; bridge sampling gives the bounce ~70 %.
    # Before, all walkers started in the no-bounce mode (its Laplace evidence
    # was higher) and the posterior said P(reach L) = 0 for every seed.
    theta = np.array([-0.292, 0.4259, 1.0689])
    obs = drawer(theta, -0.2133, -0.4304, 151, 3)
    a = infer(obs, DT, rng=np.random.default_rng(0))
    b = infer(obs, DT, rng=np.random.default_rng(1))
    again = infer(obs, DT, rng=np.random.default_rng(0))
    np.testing.assert_array_equal(a.samples, again.samples)
    for post in (a, b):
        assert 0.3 < post.limit_hit_prob[0] < 0.95
        assert post.limit_hit_prob[1] == 0.0
        assert post.r_hat < 1.1
        # The bouncing share of the draws pins L to the truth within 5 mm.
        reached = post.samples[:, 0] > -0.3
        assert np.mean(reached) == pytest.approx(post.limit_hit_prob[0], abs=0.03)
        band = np.quantile(post.samples[reached, 0], [0.05, 0.95])
        np.testing.assert_allclose(band, theta[0], atol=5e-3)
    # The kinds' weights are estimated, not drawn: two seeds agree.
    assert a.limit_hit_prob[0] == pytest.approx(b.limit_hit_prob[0], abs=0.1)


def test_a_search_that_ends_a_bounce_short_is_run_again():
    # A drawer bouncing U, L, U within 28 cm (the calibration's series 71):
    # a third of single searches end on the two-bounce path, 33–44 nats
    # worse, whose noise sd is 1.2–1.3 times the data's robust estimate;
    # the sampler then searches again. Each of these seeds ended there with
    # one search.
    theta = np.array([-0.073, 0.204, 0.413])
    obs = drawer(theta, 0.132, 0.723, 120, 4)
    for seed in (7, 9, 10, 11):
        post = infer(obs, DT, rng=np.random.default_rng(seed))
        assert np.all(post.limit_hit_prob > 0.9)
        assert np.all(inside_band(post, theta)), seed
        assert np.all(np.abs(post.mean - theta) < [2e-3, 2e-3, 0.02]), seed
