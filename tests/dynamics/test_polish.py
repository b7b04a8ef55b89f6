"""The compiled Nelder–Mead of the MAP search and its class coordinates."""

import numpy as np
import pytest
from scipy.optimize import minimize

from dofscout.dynamics import GaussianPrior, build_log_posterior, synthetic_series
from dofscout.dynamics.gaps import limits_from_gaps
from dofscout.dynamics.model import bounce_kinds
from dofscout.dynamics.polish import (
    class_row,
    class_rows,
    polish_in_class,
    polish_in_class_many,
    polish_row,
)

DT = 1.0 / 30.0


@pytest.fixture(scope="module")
def drawer():
    obs, _ = synthetic_series(
        -0.5, 0.4, 1.0, p0=0.0, v0=1.2, n=120, dt=DT, noise_sd=0.002,
        rng=np.random.default_rng(11),
    )  # fmt: skip
    return build_log_posterior(obs, DT)


@pytest.mark.parametrize("maxfev", [50, 300])
def test_polish_row_takes_scipys_nelder_mead_steps(drawer, maxfev):
    x0 = np.array([-0.6, 0.41, 0.9, 0.003, 1.1, 0.003])
    s = drawer.sigma_hat
    steps = np.array([0.2 * s, 0.2 * s, 0.0045, 0.2 * s, 0.5 * s / DT, 0.05 * s])

    def neg(x):
        value = float(drawer(x[None, :])[0])
        return -value if np.isfinite(value) else 1e300

    reference = minimize(
        neg,
        x0,
        method="Nelder-Mead",
        options={"initial_simplex": np.vstack([x0, x0 + np.diag(steps)]), "maxfev": maxfev,
                 "xatol": 1e-10},
    )  # fmt: skip
    np.testing.assert_allclose(polish_row(drawer, x0, steps, maxfev=maxfev), reference.x)


def test_class_coordinates_keep_the_bounce(drawer):
    # U described by its gap below the free path's top: whatever F and v0,
    # the path reaches it, and a gap of e^-5 puts U just below that top.
    n = drawer.obs.shape[0]
    for friction, v0 in [(0.5, 0.8), (1.0, 1.2), (3.0, 2.0)]:
        row = class_row(
            drawer, np.array([-0.5, -5.0, friction, 0.0, v0]), hit_lo=False, hit_up=True
        )
        assert bounce_kinds(row[None, :], n, DT, substeps=drawer.substeps)[0] == 2
        assert row[1] == pytest.approx(v0**2 / (2 * friction) - np.exp(-5.0), abs=0.01)


def test_polish_in_class_finds_the_bounce_from_a_rough_start(drawer):
    z0 = np.array([-0.5, np.log(0.05), 0.8, 0.0, 1.1])
    start = class_row(drawer, z0, hit_lo=False, hit_up=True)
    steps = np.array([0.05, 0.3, 0.04, drawer.sigma_hat, 2 * drawer.sigma_hat / DT])
    row = polish_in_class(drawer, z0, steps, hit_lo=False, hit_up=True, maxfev=2000)
    assert drawer(row[None, :])[0] > drawer(start[None, :])[0] + 100
    assert row[1] == pytest.approx(0.4, abs=0.01)
    assert row[2] == pytest.approx(1.0, rel=0.1)


# Starts in class coordinates with their flags (hit_lo, hit_up): no limit
# reached, U, L (moving down first) and both, by log gaps.
_STARTS = [
    (np.array([-0.55, 0.9, 0.9, 0.0, 1.1]), False, False),
    (np.array([-0.5, np.log(0.05), 0.8, 0.0, 1.1]), False, True),
    (np.array([np.log(0.02), 0.45, 1.2, 0.0, -1.0]), True, False),
    (np.array([np.log(0.03), np.log(0.6), 1.0, 0.001, 1.3]), True, True),
]


@pytest.fixture(scope="module")
def curved(drawer):
    # A Gaussian prior bends every coordinate: with a flat one (an unreached
    # limit under the uniform prior) two vertices tie and the order SciPy's
    # sort gives them depends on NumPy's build.
    prior = GaussianPrior(mean=np.array([-0.5, 0.5, 1.0]), cov=np.diag([0.3, 0.3, 1.0]) ** 2)
    return build_log_posterior(drawer.obs, DT, prior=prior)


@pytest.mark.parametrize("maxfev", [60, 200])
def test_lock_step_polishes_each_take_scipys_steps(curved, maxfev):
    # All four polish at once, each with its own flags and steps; each ends
    # where SciPy's Nelder–Mead on its own objective ends.
    drawer = curved
    s = drawer.sigma_hat
    z0 = np.array([z for z, _, _ in _STARTS])
    hit_lo = np.array([lo for _, lo, _ in _STARTS])
    hit_up = np.array([up for _, _, up in _STARTS])
    steps = np.array(
        [[0.3 if lo else 0.05, 0.3 if up else 0.05, 0.04, s, 2 * s / DT] for _, lo, up in _STARTS]
    )
    rows = polish_in_class_many(drawer, z0, steps, hit_lo=hit_lo, hit_up=hit_up, maxfev=maxfev)
    assert np.all(np.isfinite(drawer(rows)))
    for j, (z, lo, up) in enumerate(_STARTS):

        def neg(v, lo=lo, up=up):
            value = float(drawer(class_row(drawer, v, hit_lo=lo, hit_up=up)[None, :])[0])
            return -value if np.isfinite(value) else 1e300

        reference = minimize(
            neg, z, method="Nelder-Mead",
            options={"initial_simplex": np.vstack([z, z + np.diag(steps[j])]), "maxfev": maxfev,
                     "xatol": 1e-9},
        )  # fmt: skip
        expected = class_row(drawer, reference.x, hit_lo=lo, hit_up=up)
        np.testing.assert_allclose(rows[j], expected, rtol=1e-9, atol=1e-12)
        alone = polish_in_class(drawer, z, steps[j], hit_lo=lo, hit_up=up, maxfev=maxfev)
        np.testing.assert_array_equal(rows[j], alone)


def test_class_rows_place_the_limits_as_the_population_does(drawer):
    z = np.array([z for z, _, _ in _STARTS])
    hit_lo = np.array([lo for _, lo, _ in _STARTS])
    hit_up = np.array([up for _, _, up in _STARTS])
    rows = class_rows(drawer, z, hit_lo=hit_lo, hit_up=hit_up)
    x = z.copy()
    x[:, 2] = np.abs(x[:, 2])
    limits_from_gaps(
        x, hit_lo=hit_lo, hit_up=hit_up, gap_lo=np.exp(z[:, 0]), gap_up=np.exp(z[:, 1]),
        n=drawer.obs.shape[0], dt=DT, substeps=drawer.substeps,
    )  # fmt: skip
    np.testing.assert_array_equal(rows[:, :5], x)
    kinds = bounce_kinds(rows, drawer.obs.shape[0], DT, substeps=drawer.substeps)
    np.testing.assert_array_equal(kinds & 1 > 0, hit_lo)
    np.testing.assert_array_equal(kinds & 2 > 0, hit_up)
