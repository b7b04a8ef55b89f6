"""A joint that starts at one of its limits: a drawer knocked open from shut.

Its posterior's mode lies on the support's edge L <= p0: the data would
have the start a little below the limit. The Laplace fit's finite
differences there once counted every step across that edge as 50 nats down,
which read the posterior 3-6 times too narrow; the importance weights then
left a few dozen draws effective or a few hundred by chance, and a one-ulp
change of the series (a perception commit that reordered a sum) sent the
apartment's bouncing drawer from L = -0.083 to the seen-range fallback's
-0.78 (tests/experiments/test_bounce_inference.py, seed 0).
"""

import numpy as np
import pytest

from dofscout.dynamics import infer, synthetic_series

DT = 1.0 / 30.0

# The apartment's drawer_low after the flying ball's push (seed 0), as
# perception at 5b516c9 projected it (tests/experiments/test_bounce_inference.py
# makes it). Truth in this coordinate: L = -0.08, U = 0.30, F = 0.8; the
# drawer starts at L, bounces off U and L and stops; the soft limits of the
# simulator let it in by 3 mm, which the model's elastic limits lack.
APARTMENT_DRAWER = np.array(
    [
        -0.08022013069326402,
        -0.03815941601255039,
        0.011844942689530936,
        0.06250752606089113,
        0.11383905104210713,
        0.15794393478181454,
        0.20390461482758931,
        0.2505877019258274,
        0.29876335391014064,
        0.2739531867715605,
        0.23423572381864805,
        0.19224604268797843,
        0.14815527260651373,
        0.10597035857132507,
        0.06921455968621325,
        0.03212637921923114,
        -0.005310598591527941,
        -0.047288328017637604,
        -0.07828308875614597,
        -0.054180689562473794,
        -0.018118503812275567,
        0.009631501411287026,
        0.04380883243614758,
        0.0760986108520065,
        0.10368036613142281,
        0.1356829989219638,
        0.16292918387732294,
        0.18780600273590994,
        0.21491086058807382,
        0.24157693364168165,
        0.26278126439075433,
        0.28629692874484103,
        0.3005715235494934,
        0.27879847106330813,
        0.26130501626355934,
        0.23735833314991783,
        0.21888019130547504,
        0.20180694863407514,
        0.18696823270340332,
        0.17276677705246596,
        0.1589048656053371,
        0.14324815147272071,
        0.1304498266179946,
        0.11853877148714176,
        0.10610586893434298,
        0.09728447448880077,
        0.0871931390931373,
        0.07699174537964702,
        0.06934379009711017,
        0.06470752779262498,
        0.06240027466979645,
        0.05563749506148517,
        0.05032716277458574,
        0.043466874529573235,
        0.04780682402548582,
        0.042585692478880825,
        0.044502325637232436,
        0.04073920264400836,
        0.04512726471182575,
        0.04286175837551351,
        0.042865821996013964,
        0.03728743551121424,
        0.0423024687519388,
        0.04303081592087562,
        0.04204618567897636,
        0.040556367536198096,
    ]
)
APARTMENT_TRUTH = np.array([-0.08, 0.30, 0.8])


def perturbed(q: np.ndarray, draw: int, rel: float = 1e-12) -> np.ndarray:
    """q with relative noise rel (draw 0: q itself)."""
    if draw == 0:
        return q.copy()
    return q * (1.0 + rel * np.random.default_rng(100 + draw).standard_normal(q.size))


def test_the_apartment_drawer_is_read_alike_under_a_last_digit_change():
    # Before: the series as saved and 8 of 11 such copies fell back to the
    # seen range (L -0.78 ± 0.41) at sampler seed 0; the rest read L -0.083.
    posts = [infer(perturbed(APARTMENT_DRAWER, k), DT, rng=np.random.default_rng(0))
             for k in range(5)]  # fmt: skip
    for post in posts:
        assert post.sampler == "laplace_is"
        assert post.ess_min > 150
        # The tolerances of tests/experiments/test_bounce_inference.py.
        assert post.mean[:2] == pytest.approx(APARTMENT_TRUTH[:2], abs=0.02)
        assert post.mean[2] == pytest.approx(APARTMENT_TRUTH[2], rel=0.2)
    means = np.array([p.mean for p in posts])
    assert np.all(np.ptp(means, axis=0) < 0.25 * posts[0].sd)


@pytest.mark.parametrize("seed", [0, 1, 2, 3])
def test_the_apartment_drawer_is_read_alike_by_every_sampler_seed(seed):
    # Before: 7 sampler seeds of 16 fell back to the seen range.
    post = infer(APARTMENT_DRAWER, DT, rng=np.random.default_rng(seed))
    assert post.sampler == "laplace_is"
    assert post.mean[:2] == pytest.approx(APARTMENT_TRUTH[:2], abs=0.02)
    assert post.mean[2] == pytest.approx(APARTMENT_TRUTH[2], rel=0.2)


@pytest.mark.parametrize("noise_seed", [0, 3, 5])
def test_a_drawer_knocked_open_from_shut_is_read_alike_under_a_last_digit_change(noise_seed):
    # The model's own drawer (elastic limits) starting at L: noise seed 3 fell
    # back to the seen range for every copy before, and seed 5 kept 83 draws.
    theta = np.array([-0.08, 0.30, 0.8])
    obs, _ = synthetic_series(
        *theta, p0=-0.08, v0=1.55, n=66, dt=DT, noise_sd=0.0017,
        rng=np.random.default_rng(noise_seed),
    )  # fmt: skip
    posts = [infer(perturbed(obs, k), DT, rng=np.random.default_rng(0)) for k in range(3)]
    for post in posts:
        assert post.sampler == "laplace_is"
        assert np.all(post.limit_hit_prob > 0.99)
        assert np.all(np.abs(post.mean - theta) < 4 * post.sd)
    means = np.array([p.mean for p in posts])
    assert np.all(np.ptp(means, axis=0) < 0.25 * posts[0].sd)


@pytest.mark.parametrize("seed", [1, 5])
def test_a_search_that_ends_far_off_the_series_searches_again(seed):
    # A drawer knocked open from shut at 1.7 m/s that bounces 4 times in 3 s:
    # the first search ends a bounce off (σ 8 σ̂, 200 nats below the truth's
    # mode). Beyond 5 σ̂ no second search ran: the posterior missed L and F
    # by 9-16 sd (both seeds; seed 1's weights fell back before the Laplace
    # fit at the limit).
    theta = np.array([-0.16092, 0.14886, 1.18549])
    obs, _ = synthetic_series(
        *theta, p0=theta[0], v0=1.65677, n=91, dt=DT, noise_sd=0.002,
        rng=np.random.default_rng(seed),
    )  # fmt: skip
    post = infer(obs, DT, rng=np.random.default_rng(seed))
    assert post.sampler == "laplace_is"
    assert post.map_params[5] < 1.5 * 0.002
    assert np.all(np.abs(post.mean - theta) < 4 * post.sd)
