"""The point-mass model: free motion, Coulomb stopping, the limits (elastic or not), likelihood."""

from dataclasses import replace

import numpy as np
import pytest
from dynamics_reference import inelastic_path
from hypothesis import given, settings
from hypothesis import strategies as st

from dofscout.dynamics import (
    build_log_posterior,
    log_likelihood,
    simulate,
    simulate_one,
    synthetic_series,
)
from dofscout.dynamics.model import (
    BOUNCE_KINDS,
    LANES,
    bounce_kinds,
    lane_width,
    log_likelihood_parts,
    step_flagged,
    stop_order,
)
from dofscout.dynamics.population import profiled, profiled_kinds
from dofscout.errors import ConfigError

DT = 1.0 / 30.0


def test_frictionless_free_motion_is_linear():
    path = simulate_one(-5.0, 5.0, 0.0, p0=0.1, v0=0.7, n=50, dt=DT)
    t = np.arange(50) * DT
    np.testing.assert_allclose(path, 0.1 + 0.7 * t, atol=1e-12)


def test_coulomb_stopping_distance_and_time():
    # Kinetic energy drops by F times the distance: the joint stops after
    # v0²/(2F); with fine steps the Euler error is below 0.5 %.
    v0, friction = 1.2, 2.0
    path = simulate_one(-5.0, 5.0, friction, p0=0.0, v0=v0, n=60, dt=DT, substeps=200)
    assert path[-1] == pytest.approx(v0**2 / (2 * friction), rel=5e-3)
    stopped = np.flatnonzero(np.abs(np.diff(path)) < 1e-12)[0] * DT
    assert stopped == pytest.approx(v0 / friction, abs=DT)


def test_elastic_limits_reflect_and_keep_speed():
    lower, upper = -0.2, 0.3
    path = simulate_one(lower, upper, 0.0, p0=0.0, v0=1.0, n=300, dt=DT, substeps=10)
    assert path.min() >= lower - 1e-12 and path.max() <= upper + 1e-12
    # Frictionless: the speed stays 1 between bounces, and both limits are met.
    speeds = np.abs(np.diff(path)) / DT
    assert np.median(speeds) == pytest.approx(1.0, rel=1e-6)
    assert path.max() > upper - 1.0 * DT and path.min() < lower + 1.0 * DT


def test_rows_are_independent_and_match_simulate_one():
    rng = np.random.default_rng(3)
    rows = np.column_stack(
        [
            rng.uniform(-1.0, -0.5, 20),
            rng.uniform(0.5, 1.0, 20),
            rng.uniform(0.0, 3.0, 20),
            rng.uniform(-0.4, 0.4, 20),
            rng.uniform(-2.0, 2.0, 20),
        ]
    )
    paths = simulate(rows, 40, DT, substeps=3)
    for row, path in zip(rows, paths, strict=True):
        one = simulate_one(*row[:3], p0=row[3], v0=row[4], n=40, dt=DT, substeps=3)
        np.testing.assert_array_equal(path, one)


def _scalar_paths(rows, n, substeps):
    """Each row's samples and kind by the one-path step, row by row (the reference)."""
    tau = DT / substeps
    paths, kinds = np.empty((rows.shape[0], n)), np.zeros(rows.shape[0], dtype=np.intp)
    for i, (lo, hi, f, p0, v0) in enumerate(rows[:, :5]):
        p, v = p0, v0
        for t in range(n):
            paths[i, t] = p
            if t < n - 1:
                for _ in range(substeps):
                    p, v, bounced = step_flagged(p, v, f, lo, hi, tau, 1.0, 1.0)
                    kinds[i] |= bounced
    return paths, kinds


def test_lane_kernels_match_the_one_path_step_to_the_last_bit():
    # 70 rows: two full blocks of lanes and a part; some steps are longer than
    # twice the range (a narrow range, a huge speed), which the lanes hand
    # back to the one-path step.
    rng = np.random.default_rng(5)
    m = 70
    lower = rng.uniform(-1.0, 0.0, m)
    upper = lower + np.where(rng.random(m) < 0.2, 1e-3, rng.uniform(0.05, 1.5, m))
    p0 = lower + rng.random(m) * (upper - lower)
    rows = np.column_stack(
        [lower, upper, rng.uniform(0.0, 5.0, m), p0, rng.uniform(-40.0, 40.0, m),
         rng.uniform(1e-3, 1e-2, m)]
    )  # fmt: skip
    obs = rng.normal(0.0, 0.3, 30)
    obs[[4, 17]] = np.nan
    for substeps in (1, 3):
        paths, kinds = _scalar_paths(rows, 30, substeps)
        np.testing.assert_array_equal(simulate(rows, 30, DT, substeps=substeps), paths)
        np.testing.assert_array_equal(bounce_kinds(rows, 30, DT, substeps=substeps), kinds)
        ok = ~np.isnan(obs)
        sse = np.sum((obs[ok] - paths[:, ok]) ** 2, axis=1)
        sigma = rows[:, 5]
        expected = -0.5 * sse / sigma**2 - ok.sum() * (np.log(sigma) + 0.5 * np.log(2 * np.pi))
        np.testing.assert_allclose(
            log_likelihood(rows, obs, DT, substeps=substeps), expected, rtol=1e-12
        )
    assert np.any(kinds == 3)


def test_paths_at_rest_are_the_one_path_step_to_the_last_bit():
    # Short motions that stop at many different times (the kernels order
    # rows by |v0| / F and stop stepping a block once all its paths rest),
    # some never (F = 0), some bouncing first: each row is its own path.
    rng = np.random.default_rng(8)
    m, n = 150, 90
    lower = rng.uniform(-0.6, -0.1, m)
    upper = rng.uniform(0.1, 0.6, m)
    friction = np.where(rng.random(m) < 0.1, 0.0, rng.uniform(0.5, 8.0, m))
    rows = np.column_stack(
        [lower, upper, friction, rng.uniform(-0.05, 0.05, m), rng.uniform(-1.5, 1.5, m),
         rng.uniform(1e-3, 1e-2, m)]
    )  # fmt: skip
    obs = simulate(rows[:1], n, DT, substeps=8)[0] + rng.normal(0.0, 0.003, n)
    obs[[3, 50]] = np.nan
    for substeps in (1, 8):
        paths, kinds = _scalar_paths(rows, n, substeps)
        np.testing.assert_array_equal(simulate(rows, n, DT, substeps=substeps), paths)
        np.testing.assert_array_equal(bounce_kinds(rows, n, DT, substeps=substeps), kinds)
        alone = np.concatenate(
            [log_likelihood(rows[i : i + 1], obs, DT, substeps=substeps) for i in range(m)]
        )
        np.testing.assert_array_equal(log_likelihood(rows, obs, DT, substeps=substeps), alone)
        post = replace(build_log_posterior(obs, DT), substeps=substeps)
        lp, lp_kinds = post.with_kinds(rows)
        one = [post.with_kinds(rows[i : i + 1]) for i in range(m)]
        np.testing.assert_array_equal(lp, np.concatenate([o[0] for o in one]))
        np.testing.assert_array_equal(lp_kinds, np.concatenate([o[1] for o in one]))
    # Most paths rest well before the end, some bounce, some never stop.
    resting = np.all(paths[:, n // 2 :] == paths[:, -1:], axis=1)
    assert 0.5 < resting.mean() < 1.0 and np.any(kinds > 0)
    # One block of lanes (kept in its order) whose last path to stop, by
    # half a second, is its first lane, then its last.
    key = np.abs(rows[:, 4]) / np.maximum(rows[:, 2], 1e-9)
    block = rows[np.flatnonzero((rows[:, 2] > 0) & (key < 1.5))[: LANES - 1]]
    block = np.vstack([[[-0.6, 0.6, 0.4, 0.0, 1.0, 5e-3]], block])  # stops at 2.5 s
    for lanes in (block, block[::-1]):
        paths, _ = _scalar_paths(lanes, n, 8)
        np.testing.assert_array_equal(simulate(lanes, n, DT, substeps=8), paths)
        lp = post.with_kinds(lanes)[0]
        np.testing.assert_array_equal(lp, [post.with_kinds(r[None, :])[0][0] for r in lanes])


def test_a_partial_block_runs_its_rows_rounded_up_to_four_lanes():
    assert [lane_width(k) for k in (1, 4, 5, 17, 31, 32)] == [4, 4, 8, 20, 32, 32]


def test_stop_order_sorts_rows_by_when_they_come_to_rest():
    rng = np.random.default_rng(2)
    rows = np.column_stack(
        [np.full(100, -1.0), np.full(100, 1.0), rng.uniform(0.0, 4.0, 100), np.zeros(100),
         rng.uniform(-2.0, 2.0, 100)]
    )  # fmt: skip
    rows[:5, 2] = 0.0
    idx = np.arange(3, 100)
    order = stop_order(rows, idx)
    assert sorted(order.tolist()) == idx.tolist()
    f = rows[order, 2]
    key = np.where(f > 0, np.abs(rows[order, 4]) / np.where(f > 0, f, 1.0), np.inf)
    assert np.all(np.diff(key[np.isfinite(key)]) >= 0) and np.all(np.isinf(key[-2:]))
    # One block of lanes or fewer is left as it is.
    np.testing.assert_array_equal(stop_order(rows, idx[:LANES]), idx[:LANES])


def test_log_likelihood_matches_gaussian_and_skips_nan():
    rng = np.random.default_rng(4)
    row = np.array([[-0.5, 0.6, 1.0, 0.0, 1.5, 0.003]])
    path = simulate(row, 80, DT, substeps=4)[0]
    obs = path + 0.003 * rng.standard_normal(80)
    obs[[10, 11, 50]] = np.nan
    ok = np.isfinite(obs)
    r = obs[ok] - path[ok]
    expected = np.sum(-0.5 * (r / 0.003) ** 2 - np.log(0.003) - 0.5 * np.log(2 * np.pi))
    got = log_likelihood(row, obs, DT, substeps=4)[0]
    assert got == pytest.approx(expected, rel=1e-10)


@settings(max_examples=60, deadline=None)
@given(
    lower=st.floats(-2.0, -0.01),
    width=st.floats(0.02, 3.0),
    frac=st.floats(0.0, 1.0),
    v0=st.floats(-20.0, 20.0),
    friction=st.floats(0.0, 10.0),
)
def test_path_never_leaves_the_limits(lower, width, frac, v0, friction):
    upper = lower + width
    p0 = lower + frac * width
    path = simulate_one(lower, upper, friction, p0=p0, v0=v0, n=100, dt=DT)
    assert np.all(path >= lower - 1e-9) and np.all(path <= upper + 1e-9)


def test_synthetic_series_validates_and_adds_noise():
    rng = np.random.default_rng(5)
    obs, truth = synthetic_series(
        -0.3, 0.4, 1.0, p0=0.0, v0=1.0, n=200, dt=DT, noise_sd=0.002, rng=rng
    )
    assert np.std(obs - truth) == pytest.approx(0.002, rel=0.15)
    with pytest.raises(ConfigError):
        synthetic_series(0.3, 0.1, 1.0, p0=0.2, v0=1.0, n=10, dt=DT, noise_sd=0.0, rng=rng)


@settings(max_examples=40, deadline=None)
@given(
    lower=st.floats(-1.0, -0.01),
    width=st.floats(0.02, 1.5),
    frac=st.floats(0.0, 1.0),
    v0=st.floats(-3.0, 3.0),
    friction=st.floats(0.0, 5.0),
    n=st.integers(2, 120),
    substeps=st.integers(1, 8),
)
def test_bounce_kinds_are_the_limits_the_free_path_would_pass(  # noqa: PLR0917  # one argument per strategy
    lower, width, frac, v0, friction, n, substeps
):
    # A path reflects off U exactly when the same path without U passes it.
    upper = lower + width
    row = np.array([[lower, upper, friction, lower + frac * width, v0]])
    free_up, free_lo = row.copy(), row.copy()
    free_up[0, 1], free_lo[0, 0] = np.inf, -np.inf
    passes_up = simulate(free_up, n, DT, substeps=substeps).max() > upper
    passes_lo = simulate(free_lo, n, DT, substeps=substeps).min() < lower
    kind = bounce_kinds(row, n, DT, substeps=substeps)[0]
    assert kind == int(passes_lo) + 2 * int(passes_up)
    assert BOUNCE_KINDS[kind] in ("none", "lower", "upper", "both")


def test_damping_zero_is_the_undamped_model_to_the_last_bit():
    rows = np.array([[-0.3, 0.4, 2.0, 0.0, 1.5], [-0.2, 0.1, 0.5, 0.05, -2.0]])
    np.testing.assert_array_equal(
        simulate(rows, 60, DT, substeps=8, damping=0.0), simulate(rows, 60, DT, substeps=8)
    )


def test_viscous_damping_follows_the_exponential_solution():
    # F = 0, no limit reached: x(t) = x0 + v0·(1 − exp(−c·t))/c.
    c, v0, n = 12.0, 2.0, 30
    path = simulate_one(-10.0, 10.0, 0.0, p0=0.0, v0=v0, n=n, dt=DT, substeps=400, damping=c)
    t = np.arange(n) * DT
    np.testing.assert_allclose(path, v0 * (1 - np.exp(-c * t)) / c, atol=2e-4)
    # With Coulomb friction as well the joint stops where dv/dt = -F - c·v says:
    # the distance travelled is v0/c - F/c² · log(1 + c·v0/F).
    f = 3.0
    stop = simulate_one(-10.0, 10.0, f, p0=0.0, v0=v0, n=n, dt=DT, substeps=400, damping=c)[-1]
    assert stop == pytest.approx(v0 / c - f / c**2 * np.log1p(c * v0 / f), abs=5e-4)


def test_damping_must_be_a_finite_rate():
    with pytest.raises(ConfigError, match="damping"):
        simulate(np.zeros((1, 5)), 3, DT, damping=-1.0)


DT_R = 1.0 / 30.0


def test_restitution_one_is_the_elastic_model_to_the_last_bit():
    rng = np.random.default_rng(11)
    rows = np.column_stack(
        [rng.uniform(-0.5, -0.1, 300), rng.uniform(0.1, 0.5, 300), rng.uniform(0, 3, 300),
         rng.uniform(-0.05, 0.05, 300), rng.uniform(-4, 4, 300), np.full(300, 0.003)]
    )  # fmt: skip
    obs = simulate(rows[:1], 90, DT_R, substeps=8)[0]
    for damping in (0.0, 5.0):
        kw = {"substeps": 8, "damping": damping}
        assert np.array_equal(
            simulate(rows, 90, DT_R, **kw), simulate(rows, 90, DT_R, **kw, restitution=1.0)
        )
        assert np.array_equal(
            log_likelihood(rows, obs, DT_R, **kw),
            log_likelihood(rows, obs, DT_R, **kw, restitution=1.0),
        )
        assert np.array_equal(
            bounce_kinds(rows, 90, DT_R, **kw), bounce_kinds(rows, 90, DT_R, **kw, restitution=1.0)
        )


@pytest.mark.parametrize("restitution", [0.95, 0.85, 0.6])
def test_restitution_keeps_that_share_of_the_speed_at_each_bounce(restitution):
    # The lanes, the one-path step and a Python loop agree; each bounce
    # leaves the joint e times as fast.
    path = simulate_one(
        -0.1, 0.6, 0.0, p0=0.0, v0=3.0, n=120, dt=DT_R, substeps=8, restitution=restitution
    )
    reference = inelastic_path((-0.1, 0.6, 0.0, 0.0, 3.0), 120, restitution, dt=DT_R)
    np.testing.assert_allclose(path, reference, atol=1e-12)
    elastic = simulate_one(-0.1, 0.6, 0.0, p0=0.0, v0=3.0, n=120, dt=DT_R, substeps=8)
    assert np.ptp(np.diff(path[-20:])) < np.ptp(np.diff(elastic[-20:]))
    # Without friction the speed between bounces is v0·e^k: the first leg's
    # 3.0, then 3.0·e after the upper limit.
    speed = np.abs(np.diff(path)) / DT_R
    assert speed[2] == pytest.approx(3.0, rel=1e-9)
    assert speed[9] == pytest.approx(3.0 * restitution, rel=1e-9)
    post = replace(build_log_posterior(path, DT_R), restitution=restitution)
    row = np.array([[-0.1, 0.6, 0.0, 0.0, 3.0, 1e-3]])
    # The likelihood over a grid of coefficients peaks at the true one.
    grid = np.round(np.arange(0.5, 1.0001, 0.01), 2)
    lp = [float(log_likelihood(row, path, DT_R, substeps=8, restitution=e)[0]) for e in grid]
    assert grid[int(np.argmax(lp))] == pytest.approx(restitution)
    assert post(row)[0] > replace(post, restitution=1.0)(row)[0] + 100.0


@pytest.mark.parametrize("bad", [0.0, -0.5, 1.2, float("nan")])
def test_bad_restitution_raises(bad):
    with pytest.raises(ConfigError, match="restitution"):
        simulate_one(-0.1, 0.6, 0.5, p0=0.0, v0=1.0, n=10, dt=DT_R, restitution=bad)
    with pytest.raises(ConfigError, match="restitution"):
        replace(build_log_posterior(np.zeros(10), DT_R), restitution=bad)


def test_one_pass_gives_the_likelihood_residuals_kinds_and_posterior():
    # log_likelihood_parts, LogPosterior.from_sse and profiled_kinds: the same
    # numbers as the calls that each simulate the paths again.
    rng = np.random.default_rng(12)
    m, n = 80, 70
    rows = np.column_stack(
        [rng.uniform(-0.3, -0.05, m), rng.uniform(0.05, 0.3, m), rng.uniform(0.0, 4.0, m),
         rng.uniform(-0.04, 0.04, m), rng.uniform(-1.5, 1.5, m), rng.uniform(1e-3, 1e-2, m)]
    )  # fmt: skip
    rows[:5, 3] = 1.0  # outside the support: p0 above U
    obs = simulate(rows[5:6], n, DT, substeps=4)[0] + rng.normal(0.0, 0.003, n)
    obs[9] = np.nan
    ll, sse, kinds = log_likelihood_parts(rows, obs, DT, substeps=4)
    np.testing.assert_array_equal(ll, log_likelihood(rows, obs, DT, substeps=4))
    np.testing.assert_array_equal(kinds, bounce_kinds(rows, n, DT, substeps=4))
    ok = ~np.isnan(obs)
    paths = simulate(rows, n, DT, substeps=4)
    np.testing.assert_allclose(sse, np.sum((obs[ok] - paths[:, ok]) ** 2, axis=1), rtol=1e-12)
    post = replace(build_log_posterior(obs, DT), substeps=4)
    lp = post.from_sse(rows, sse, kinds)
    np.testing.assert_array_equal(lp, post(rows))
    assert np.all(np.isinf(lp[:5])) and np.all(np.isfinite(lp[5:]))
    x1, x2 = rows.copy(), rows.copy()
    lp1, kinds1 = profiled_kinds(post, x1)
    np.testing.assert_array_equal(lp1, profiled(post, x2))
    np.testing.assert_array_equal(x1, x2)
    np.testing.assert_array_equal(kinds1, post.bounce_kinds(x2))
    assert np.any(kinds > 0) and np.any(kinds == 0)
