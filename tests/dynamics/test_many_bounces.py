"""Series that bounce many times: the search's mode, and an honest answer where no mode fits."""

import numpy as np
import pytest

from dofscout.dynamics import (
    GaussianPrior,
    InferenceConfig,
    LaplaceImportanceSampler,
    build_log_posterior,
    infer,
    simulate,
)
from dofscout.dynamics.horizon import horizon_fit, reversals
from dofscout.dynamics.importance import refine_mode
from dofscout.errors import ConfigError

DT = 1.0 / 30.0
NOISE = 0.002
# A drawer bouncing eleven times (L, U, F, p0, v0), 220 samples: of three
# sampler seeds the search alone read it 12 and 4.1 sds off in two.
DRAWER = (-0.086, 0.25, 1.45, 0.231, -3.36)
N = 220

# The apartment's drawer_high at step 18 of an eig exploration run (run 3):
# 146 samples [10 µm] bouncing about ten times between -0.085 and 0.256, and
# the belief's prior then. Truth: L -0.08, U 0.25, F 0.5 (the scene); the
# soft limits let it go 8 mm past L, and its bounces lose speed, which the
# model lacks: its best mode stays at 11-14 times the noise.
APARTMENT_DRAWER = 1e-5 * np.array([
    25637, 16189, 5578, -4275, -4217, 5479, 15427, 24920, 17648, 8472, -690, -8670, 264, 9508,
    18300, 25281, 16683, 8187, -501, -8855, -1328, 6483, 14953, 23231, 21314, 13269, 5685,
    -1838, -8638, -1330, 5528, 12722, 19484, 25556, 18298, 11716, 4843, -1568, -7933, -3777,
    1946, 8664, 14488, 20764, 25156, 19481, 13582, 8518, 2597, -3206, -8350, -4527, 997, 6409,
    11167, 15993, 21152, 25374, 20390, 15738, 11208, 6827, 2509, -2403, -6454, -6286, -2311,
    1462, 5600, 9653, 13771, 17451, 21450, 25038, 22432, 18471, 15230, 11813, 8280, 5193,
    1658, -1485, -4782, -7824, -6280, -3153, -527, 2000, 4835, 7470, 9964, 12498, 15100,
    17656, 20044, 21906, 24333, 23698, 21792, 19299, 17248, 15509, 13694, 11880, 10023, 7894,
    6828, 4557, 3040, 2080, 247, -1039, -2677, -3954, -4758, -6123, -7184, -7998, -7036,
    -6345, -5006, -4128, -3546, -3010, -2528, -1106, -702, -71, 355, 727, 1236, 1408, 1434,
    1551, 2137, 2089, 2403, 2154, 1921, 2344, 1933, 2107, 2342, 1885, 1717, 1874
])  # fmt: skip
APARTMENT_PRIOR = GaussianPrior(
    mean=np.array([-0.08442161054906026, 1.2730588948362342, 0.5049167860933894]),
    cov=np.array([
        [9.334823913752785e-07, -8.734237457527757e-07, -6.323924370796251e-06],
        [-8.734237457527757e-07, 0.32696287109341626, 0.000583663509432357],
        [-6.323924370796251e-06, 0.000583663509432357, 0.00013883026971405377],
    ]),
)  # fmt: skip


def drawer_series(seed: int, params=DRAWER, n: int = N) -> np.ndarray:
    """The drawer's path, simulated with 10 substeps a sample, plus 2 mm of noise."""
    path = simulate(np.array([params]), (n - 1) * 10 + 1, DT / 10)[0][::10]
    return path + NOISE * np.random.default_rng(seed).standard_normal(n)


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_a_drawer_bouncing_eleven_times_is_read_at_its_mode(seed):
    obs = drawer_series(seed)
    post = build_log_posterior(obs, DT)
    out = infer(obs, DT, rng=np.random.default_rng(seed))
    assert out.sampler == "laplace_is"
    # The mode fits at the noise, and the truth lies within 4 sds.
    assert out.map_params[5] < 1.2 * post.sigma_hat
    assert np.all(np.abs(out.mean - np.array(DRAWER[:3])) < 4.0 * out.sd)


def test_the_growing_horizon_reaches_the_truths_mode():
    obs = drawer_series(0)
    post = build_log_posterior(obs, DT)
    grown = horizon_fit(post, refine_mode)
    assert grown is not None
    truth = refine_mode(post, np.array([*DRAWER, NOISE]))
    assert post(grown[None, :])[0] > post(truth[None, :])[0] - 3.0
    assert np.all(np.abs(grown[:3] - np.array(DRAWER[:3])) < [0.002, 0.002, 0.02])


def test_reversals_count_the_bounces_not_the_noise():
    path = simulate(np.array([DRAWER]), (N - 1) * 10 + 1, DT / 10)[0][::10]
    bounces = int(np.count_nonzero(np.diff(np.sign(np.diff(path)[np.abs(np.diff(path)) > 1e-9]))))
    obs = drawer_series(0)
    sigma = build_log_posterior(obs, DT).sigma_hat
    assert reversals(obs, sigma) == bounces
    still = 0.1 + NOISE * np.random.default_rng(0).standard_normal(100)
    assert reversals(still, NOISE) == 0


@pytest.mark.parametrize("seed", [1, 2, 3, 4])
def test_the_apartment_drawer_is_not_read_narrow_and_wrong(seed):
    # Before: U 0.2225 +- 0.005, 0.257 +- 0.007 or 1.33 +- 0.54 by seed, from
    # modes at 14-34 times the noise; then the seen range with F from the
    # prior. With limits that lose speed (the default's restitution stage)
    # the model follows it (1.7 times the noise) and reads its friction.
    out = infer(APARTMENT_DRAWER, DT, prior=APARTMENT_PRIOR, rng=np.random.default_rng(seed))
    assert out.sampler == "laplace_is"
    # The scene's limits keep about 97 % of the speed.
    assert 0.95 < out.restitution < 0.99
    # The friction within 4 sds and 0.02 of the scene's 0.5.
    assert abs(out.mean[2] - 0.5) < min(4.0 * out.sd[2], 0.02)
    # The limits where the bounces turn: beyond the sharp limits (the soft
    # limits' overshoot, which the export takes off) and within the series'
    # extremes and a few mm.
    low, high = APARTMENT_DRAWER.min(), APARTMENT_DRAWER.max()
    assert low - 0.005 < out.quantiles[0][0] and out.quantiles[-1][0] < -0.08
    assert out.quantiles[0][1] > 0.25 and out.quantiles[-1][1] < high + 0.005
    # It turns at both ends: both limits are reached.
    assert np.all(out.limit_hit_prob == 1.0)


@pytest.mark.parametrize("seed", [1, 2])
def test_without_restitution_the_apartment_drawer_gets_the_seen_range(seed):
    # The elastic model alone stays at 11-14 times the noise: the range seen.
    post = build_log_posterior(APARTMENT_DRAWER, DT, prior=APARTMENT_PRIOR)
    out = LaplaceImportanceSampler(restitution=False).sample(
        post, rng=np.random.default_rng(seed), config=InferenceConfig()
    )
    assert out.sampler == "seen_range:misfit"
    # The upper limit's 90 % interval holds the truth; its lower end stays
    # within the range the series surely covers (its extreme less 3 noise sds).
    assert out.quantiles[0][1] <= 0.25 <= out.quantiles[-1][1]
    assert out.quantiles[0][1] >= APARTMENT_DRAWER.max() - 0.01
    assert np.all(out.limit_hit_prob == 1.0)


def lossy_drawer(seed: int) -> tuple[np.ndarray, np.ndarray]:
    """A drawer knocked open hard, its limits keeping 97 % of the speed (2 mm noise); θ."""
    rng = np.random.default_rng(seed)
    lower, upper = rng.uniform(-0.1, -0.02), rng.uniform(0.15, 0.45)
    friction = rng.uniform(0.3, 1.5)
    n = int(rng.integers(150, 251))
    v0 = np.sqrt(2 * friction * rng.uniform(5.5, 12) * (upper - lower))
    row = np.array([[lower, upper, friction, rng.uniform(lower, upper), v0]])
    path = simulate(row, (n - 1) * 10 + 1, DT / 10, restitution=0.97)[0][::10]
    return path + 0.002 * rng.standard_normal(n), row[0, :3]


@pytest.mark.parametrize("seed", [0, 1, 2, 3])
def test_limits_that_keep_97_percent_give_an_honest_friction(seed):
    # The elastic model charged the lost speed to F, 10-15 % high and 7-24
    # sds off (80 of 80 such drawers); the restitution's profile, marginal
    # over the coefficient, reads it (3 of 80 still more than 4 sds off).
    obs, theta = lossy_drawer(seed)
    out = infer(obs, DT, rng=np.random.default_rng(seed))
    assert out.restitution < 0.99
    assert np.all(np.abs(out.mean - theta) < 4.0 * out.sd)
    assert abs(out.mean[2] - theta[2]) < 0.05 * theta[2]


def test_a_series_the_model_follows_is_not_sent_to_the_seen_range():
    obs = drawer_series(0, params=(-0.3, 0.35, 0.6, 0.0, 1.4), n=150)
    out = LaplaceImportanceSampler(misfit_limit=1.01).sample(
        build_log_posterior(obs, DT), rng=np.random.default_rng(0), config=InferenceConfig()
    )
    # A limit just above 1 sends even this one; the default (8) does not.
    assert out.sampler == "seen_range:misfit"
    assert infer(obs, DT, rng=np.random.default_rng(0)).sampler == "laplace_is"


def test_a_misfit_limit_at_or_below_one_is_refused():
    with pytest.raises(ConfigError, match="misfit_limit"):
        LaplaceImportanceSampler(misfit_limit=1.0)
