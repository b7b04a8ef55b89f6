"""The compiled Nelder–Mead of the MAP search and its class coordinates."""

import numpy as np
import pytest
from scipy.optimize import minimize

from dofscout.dynamics import build_log_posterior, synthetic_series
from dofscout.dynamics.model import bounce_kinds
from dofscout.dynamics.polish import class_row, polish_in_class, polish_row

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
