"""The evidence of a kind of bounce: the restricted posterior and bridge sampling."""

from dataclasses import replace

import emcee
import numpy as np
import pytest
from scipy.stats import norm

from dofscout.dynamics import build_log_posterior, synthetic_series
from dofscout.dynamics.evidence import bridge_log_evidence, laplace_log_evidence
from dofscout.dynamics.model import bounce_kinds
from dofscout.dynamics.search import find_modes
from dofscout.errors import ConfigError

DT = 1.0 / 30.0


@pytest.fixture(scope="module")
def door():
    """A door that bounces off U = 0.35 only (L = −0.3, F = 0.9)."""
    obs, _ = synthetic_series(
        -0.3, 0.35, 0.9, p0=0.0, v0=1.2, n=90, dt=DT, noise_sd=0.002,
        rng=np.random.default_rng(3),
    )  # fmt: skip
    return build_log_posterior(obs, DT)


def test_restricted_posterior_is_the_posterior_on_its_kind(door):
    rng = np.random.default_rng(0)
    x = np.column_stack(
        [
            rng.uniform(-0.6, -0.05, 4000),
            rng.uniform(0.05, 0.8, 4000),
            rng.uniform(0.0, 3.0, 4000),
            rng.uniform(-0.02, 0.02, 4000),
            rng.uniform(-2.0, 2.0, 4000),
            np.full(4000, 0.002),
        ]
    )
    full = door(x)
    kinds = bounce_kinds(x, door.obs.shape[0], DT, substeps=door.substeps)
    assert np.all(np.bincount(kinds, minlength=4) > 100)
    for k in range(4):
        restricted = replace(door, bounce_kind=k)
        # exact equality inside, -inf outside: the kinds partition the space
        lp = restricted(x)
        np.testing.assert_array_equal(lp[kinds == k], full[kinds == k])
        assert np.all(np.isneginf(lp[kinds != k]))


def test_bad_bounce_kind_raises(door):
    with pytest.raises(ConfigError, match="bounce_kind"):
        replace(door, bounce_kind=4)


def test_bridge_sampling_recovers_the_mass_of_a_truncated_gaussian():
    # Z = e^3 · (2π)^{d/2} |Σ|^{1/2} · P(x_0 > 0.5): known in closed form.
    rng = np.random.default_rng(1)
    d = 6
    a = rng.standard_normal((d, d))
    cov = a @ a.T + 0.1 * np.eye(d)
    prec = np.linalg.inv(cov)

    def log_target(x):
        value = 3.0 - 0.5 * np.einsum("ij,jk,ik->i", x, prec, x)
        return np.where(x[:, 0] > 0.5, value, -np.inf)

    x = rng.multivariate_normal(np.zeros(d), cov, size=60000)
    x = x[x[:, 0] > 0.5][:6000]
    truth = 3.0 + 0.5 * np.linalg.slogdet(2 * np.pi * cov)[1] + norm.logsf(0.5 / np.sqrt(cov[0, 0]))
    estimate = bridge_log_evidence(
        log_target, x, log_target(x), n_effective=6000, rng=np.random.default_rng(2)
    )
    assert estimate == pytest.approx(truth, abs=0.05)


def test_bridge_sampling_agrees_with_laplace_on_a_plain_mode(door):
    # Away from a bounce's kink the posterior is near Gaussian, so the two
    # estimates of the upper-only kind's evidence must agree to a nat or so.
    modes = find_modes(door, rng=np.random.default_rng(4))
    n = door.obs.shape[0]
    kinds = bounce_kinds(modes, n, DT, substeps=door.substeps)
    x_mode = modes[kinds == 2][0]
    restricted = replace(door, bounce_kind=2)
    log_z_laplace, cov, curved = laplace_log_evidence(restricted, x_mode)
    sampler = emcee.EnsembleSampler(24, 6, restricted, vectorize=True)
    sampler.random_state = np.random.RandomState(5).get_state()
    start = np.tile(x_mode, (24, 1))
    start[:, curved] = np.random.default_rng(6).multivariate_normal(x_mode[curved], cov / 100, 24)
    start[:, 0] = np.random.default_rng(7).uniform(-1.5, -0.1, 24)  # L is unreached: flat
    assert np.all(np.isfinite(restricted(start)))
    sampler.run_mcmc(start, 3000, progress=False)
    draws = sampler.get_chain(discard=1000, thin=5, flat=True)
    lp = sampler.get_log_prob(discard=1000, thin=5, flat=True)
    log_z = bridge_log_evidence(
        restricted, draws, lp, n_effective=draws.shape[0] / 10, rng=np.random.default_rng(8)
    )
    assert log_z == pytest.approx(log_z_laplace, abs=1.5)
