"""Viscous damping in the sampler; a cheap honest answer where the model cannot follow."""

import time

import numpy as np
import pytest
from dynamics_reference import inelastic_path

from dofscout.dynamics import (
    InferenceConfig,
    LaplaceImportanceSampler,
    build_log_posterior,
    infer,
    simulate,
    simulate_one,
    synthetic_series,
)
from dofscout.dynamics.importance import damping_helps, search_modes, stops_dead
from dofscout.errors import ConfigError

DT = 1.0 / 30.0


def damped_door(seed: int) -> np.ndarray:
    """A door swung open under damping 8 /s and Coulomb 1 rad/s², stopping short of U (5 mrad)."""
    path = simulate_one(-0.2, 1.2, 1.0, p0=0.0, v0=4.0, n=45, dt=DT, substeps=40, damping=8.0)
    return path + 0.005 * np.random.default_rng(seed).standard_normal(path.size)


@pytest.mark.parametrize("seed", [0, 1])
def test_a_damped_door_is_read_with_its_damping(seed):
    obs = damped_door(seed)
    post = build_log_posterior(obs, DT)
    config = InferenceConfig()
    undamped = LaplaceImportanceSampler(damped=False).sample(
        post, rng=np.random.default_rng(seed), config=config
    )
    damped = infer(obs, DT, rng=np.random.default_rng(seed))
    # The undamped model bends its path to a geometric slowdown: it misfits,
    # and reads the damping as a Coulomb friction near its prior's bound.
    assert undamped.map_params[5] > 1.5 * post.sigma_hat
    assert undamped.mean[2] > 8.0
    assert damped.sampler == "laplace_is"
    assert damped.map_params[5] < 0.6 * undamped.map_params[5]
    # The rate within a factor of 1.3 of the truth, the friction within 0.6.
    assert 8.0 / 1.3 < damped.damping < 8.0 * 1.3
    assert abs(damped.mean[2] - 1.0) < 0.6


@pytest.mark.parametrize("seed", range(2, 11))
def test_the_damped_door_is_read_damped_whatever_the_noise(seed):
    # At these seeds the undamped fit leaves 1.15-1.47 times the noise; the
    # probe once ran only above 1.5, and the door was read undamped with F
    # 9.5 +- 0.3-0.45 for a truth of 1 (z 17-28). Where the coarse grid's
    # best rate lay a factor of 2 low, F came back 3.5-4.1 (z 6-11).
    out = infer(damped_door(seed), DT, rng=np.random.default_rng(seed))
    assert 8.0 / 1.6 < out.damping < 8.0 * 1.3
    assert abs(out.mean[2] - 1.0) < 4.0 * out.sd[2]
    assert out.mean[2] < 3.0


def inelastic_door(seed: int, restitution: float = 0.85, n: int = 120) -> np.ndarray:
    """A door bouncing between its limits, each bounce keeping 85 % of the speed (5 mrad noise).

    Written out in Python: the model's limits are elastic.
    """
    path = inelastic_path((-0.1, 0.6, 0.5, 0.0, 3.0), n, restitution, dt=DT)
    return path + 0.002 * np.random.default_rng(seed).standard_normal(n)


@pytest.mark.parametrize("seed", [0, 1])
def test_the_damping_probe_tells_a_viscous_misfit_from_one_at_the_limits(seed):
    # Both series misfit the undamped, elastic model; only the first is viscous.
    for obs, viscous in ((damped_door(seed), True), (inelastic_door(seed), False)):
        post = build_log_posterior(obs, DT)
        modes = search_modes(
            post, rng=np.random.default_rng(seed), config=InferenceConfig(), polish_full=False,
            refine=True,
        )  # fmt: skip
        assert modes[0, 5] > 1.5 * post.sigma_hat
        assert damping_helps(post, modes[0], float(post(modes[:1])[0])) is viscous
    assert infer(inelastic_door(seed), DT, rng=np.random.default_rng(seed)).damping == 0.0


@pytest.mark.parametrize("seed", [0, 1])
def test_limits_that_lose_speed_fit_better_with_restitution(seed):
    # The elastic fit bends F and the limits to the lost speed. Both
    # fits misfit (20-23 and 6-9 σ̂); above eight times the noise the default
    # answers with the seen range (test_many_bounces): the fits themselves
    # are compared here.
    obs = inelastic_door(seed)
    post = build_log_posterior(obs, DT)
    config = InferenceConfig()
    elastic = LaplaceImportanceSampler(restitution=False, misfit_limit=np.inf).sample(
        post, rng=np.random.default_rng(seed), config=config
    )
    inelastic = LaplaceImportanceSampler(restitution=True, misfit_limit=np.inf).sample(
        post, rng=np.random.default_rng(seed), config=config
    )
    assert elastic.restitution == 1.0 and inelastic.restitution < 0.95
    assert inelastic.map_params[5] < 0.5 * elastic.map_params[5]
    assert abs(inelastic.mean[1] - 0.6) < 0.5 * abs(elastic.mean[1] - 0.6)
    assert abs(inelastic.mean[2] - 0.5) < 0.5 * abs(elastic.mean[2] - 0.5)


@pytest.mark.parametrize(("restitution", "seed"), [(0.95, 0), (0.95, 2), (0.7, 1)])
def test_restitution_is_recovered_where_the_scalar_search_finds_it(restitution, seed):
    # Four of nine such doors (e 0.7, 0.85, 0.95 x 3 seeds) come back at the
    # noise; the others stop 0.02-0.06 off (restitution_fits' docstring).
    obs = inelastic_door(seed, restitution=restitution)
    post = build_log_posterior(obs, DT)
    out = LaplaceImportanceSampler(restitution=True).sample(
        post, rng=np.random.default_rng(seed), config=InferenceConfig()
    )
    assert abs(out.restitution - restitution) < 0.01
    assert out.map_params[5] < 1.3 * post.sigma_hat
    assert np.all(np.abs(out.mean - [-0.1, 0.6, 0.5]) < [0.003, 0.003, 0.02])


def dead_stop_door(seed: int) -> np.ndarray:
    """A door stopped dead at U = 0.6 (restitution 0.05: a MuJoCo default limit), 2 mrad noise."""
    row = np.array([[-0.3, 0.6, 1.3, 0.0, 2.5]])
    path = simulate(row, 119 * 10 + 1, DT / 10, restitution=0.05)[0][::10]
    return path + 0.002 * np.random.default_rng(seed).standard_normal(path.size)


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_a_door_stopped_dead_at_a_limit_is_read_with_its_friction(seed):
    # No bounce to read a speed ratio from: the elastic model read F 7.9-8.0
    # (z 29-31) and U 6-7 sds out; a stop at the series' extreme right
    # after a large move starts the restitution's profile at 0.1.
    obs = dead_stop_door(seed)
    assert stops_dead(obs, 0.002)
    out = infer(obs, DT, rng=np.random.default_rng(seed))
    assert out.restitution < 0.2
    assert abs(out.mean[2] - 1.3) < 4.0 * out.sd[2] and out.mean[2] < 2.0
    assert abs(out.mean[1] - 0.6) < 4.0 * out.sd[1]


def test_a_friction_stop_is_not_a_dead_stop():
    obs, _ = synthetic_series(-0.3, 0.6, 1.3, p0=0.0, v0=1.5, n=120, dt=DT, noise_sd=0.002,
                              rng=np.random.default_rng(0))  # fmt: skip
    assert not stops_dead(obs, 0.002)
    assert stops_dead(dead_stop_door(0), 0.002)


def test_an_undamped_series_stays_undamped():
    rng = np.random.default_rng(4)
    obs, _ = synthetic_series(-0.3, 0.35, 0.6, p0=0.0, v0=1.4, n=150, dt=DT, noise_sd=0.002,
                              rng=rng)  # fmt: skip
    post = infer(obs, DT, rng=np.random.default_rng(0))
    assert post.damping == 0.0 and post.sampler == "laplace_is"


def test_noise_beyond_the_prior_gives_the_seen_range_at_once():
    rng = np.random.default_rng(3)
    obs, _ = synthetic_series(-0.3, 0.4, 1.2, p0=0.0, v0=0.8, n=150, dt=DT, noise_sd=0.3, rng=rng)
    start = time.perf_counter()
    with pytest.warns(Warning):
        post = infer(obs, DT, rng=np.random.default_rng(0))
    assert time.perf_counter() - start < 0.5
    assert post.sampler == "seen_range:noise"
    # Wide and honest: the truth inside the 90 % intervals, limits as wide as
    # their prior beyond the range seen.
    assert np.all(post.quantiles[0] <= [-0.3, 0.4, 1.2])
    assert np.all(post.quantiles[-1] >= [-0.3, 0.4, 1.2])
    assert post.sd[0] > 0.2 and post.sd[1] > 0.2 and post.sd[2] > 1.0


def test_weights_too_uneven_give_the_seen_range_not_seconds_of_emcee():
    # Any series, with a threshold no weights reach: the fallback's answer.
    rng = np.random.default_rng(5)
    obs, truth = synthetic_series(-0.3, 0.35, 0.6, p0=0.0, v0=1.4, n=150, dt=DT, noise_sd=0.002,
                                  rng=rng)  # fmt: skip
    post = build_log_posterior(obs, DT)
    start = time.perf_counter()
    out = LaplaceImportanceSampler(fallback_ess=1e9).sample(
        post, rng=np.random.default_rng(0), config=InferenceConfig()
    )
    assert time.perf_counter() - start < 1.0
    assert out.sampler == "seen_range:weights"
    # The limits lie beyond the range the path surely covers (the observed
    # extremes pulled in by three noise sds), as wide as the prior there.
    assert out.samples[:, 0].max() <= truth.min() + 4 * 0.002
    assert out.samples[:, 1].min() >= truth.max() - 4 * 0.002
    assert out.quantiles[0, 0] <= -0.3 and out.quantiles[-1, 1] >= 0.35
    assert out.sd[0] > 0.2 and out.sd[1] > 0.2


def test_unknown_fallback_raises():
    with pytest.raises(ConfigError, match="fallback"):
        LaplaceImportanceSampler(fallback="nuts")


def lightly_damped_door(seed: int) -> np.ndarray:
    """A door swinging freely under Coulomb 0.6 rad/s² and damping 0.3 /s (3.7 mrad of noise)."""
    path = simulate_one(-0.5, 1.6, 0.6, p0=0.8, v0=-1.3, n=87, dt=DT, substeps=40, damping=0.3)
    return path + 0.0037 * np.random.default_rng(seed).standard_normal(path.size)


@pytest.mark.parametrize("seed", range(6))
def test_a_damping_the_series_cannot_rule_out_widens_the_friction(seed):
    # Over 2.9 s of free motion the undamped model fits as well as the truth
    # (no misfit for the damping probe to see), with F on the ridge's
    # undamped end: 0.757-0.764 +- 0.005 for 0.6 (z 29-35) before the
    # damping rate was marginalised (damping_quadrature).
    out = infer(lightly_damped_door(seed), DT, rng=np.random.default_rng(seed))
    assert abs(out.mean[2] - 0.6) < 4.0 * out.sd[2]
    assert out.mean[2] < 0.7
    assert 0.1 < out.damping < 0.6


def test_the_quadrature_nodes_carry_their_shares_and_the_rest_joins_the_undamped_fit():
    from dataclasses import replace  # noqa: PLC0415

    from dofscout.dynamics.importance import Weighted, _mixture  # noqa: PLC0415

    post = build_log_posterior(lightly_damped_door(0), DT)

    def fit(damping: float, log_evidence: float, share: float = float("nan")) -> Weighted:
        return Weighted(
            post=replace(post, damping=damping), modes=np.zeros((1, 6)), z=np.zeros((2, 6)),
            kinds=np.zeros(2, dtype=np.intp), log_target=np.zeros(2), w=np.full(2, 0.5),
            ess=2.0, log_evidence=log_evidence, share=share,
        )  # fmt: skip

    # Equal evidence: the undamped fit has its half and the nodes' leftover
    # cells (1 - 0.1 - 0.3 of the other half); each node its share of it.
    prob, w = _mixture([fit(0.0, 0.0), fit(0.4, 0.0, 0.1), fit(0.8, 0.0, 0.3)])
    assert prob == pytest.approx([0.5 + 0.5 * 0.6, 0.05, 0.15])
    assert w.sum() == pytest.approx(1.0)
    # Without shares (the damping probe's rates) the family's half is split evenly.
    prob, _ = _mixture([fit(0.0, 0.0), fit(0.4, 0.0), fit(0.8, 0.0)])
    assert prob == pytest.approx([0.5, 0.25, 0.25])
    # Evidence weighs in: a node 2 nats better.
    prob, _ = _mixture([fit(0.0, 0.0), fit(0.4, 2.0, 0.5)])
    odds = 0.25 * np.exp(2.0) / 0.75
    assert prob[1] == pytest.approx(odds / (1 + odds))
