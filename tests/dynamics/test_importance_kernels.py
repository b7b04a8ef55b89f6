"""The importance stage's compiled kernels against their NumPy references, to the bit."""

import numpy as np
import pytest

from dofscout.dynamics.importance import Component, Mixture, _log_mixture_numpy
from dofscout.dynamics.priors import GaussianPrior, UniformPrior

MASKS = [
    (True, True, True, True, True, True),
    (False, True, True, True, True, True),
    (True, False, True, True, True, True),
    (True, True, False, True, True, True),
    (False, False, True, True, True, True),
    (False, False, False, True, True, True),
]


def components(rng):
    out = []
    for j, mask in enumerate(MASKS):
        curved = np.array(mask)
        k = int(curved.sum())
        a = rng.normal(size=(k, k)) * 0.1
        chol = np.linalg.cholesky(a @ a.T + 0.01 * np.eye(k))
        centre = np.array([-0.5, 0.8, 0.0, 0.0, 0.5, np.log(0.005)]) + rng.normal(size=6) * 0.05
        df = 5.0 if j % 2 else 3.0
        out.append(Component(centre, curved, chol, df, -0.4, 0.7, j % 4, defensive=j == 3))
    return tuple(out)


@pytest.mark.parametrize(
    "prior",
    [UniformPrior(), GaussianPrior.from_sd(np.array([-0.6, 0.9, 1.0]), np.array([0.3, 0.4, 0.8]))],
)
def test_mixture_density_is_the_numpy_one_to_the_bit(prior):
    rng = np.random.default_rng(3)
    comps = components(rng)
    shares = rng.dirichlet(np.ones(len(comps)))
    z = np.array([-0.5, 0.8, 0.0, 0.0, 0.5, np.log(0.005)]) + rng.normal(size=(500, 6)) * 0.3
    z[::37] = np.inf  # a truncated marginal without mass
    z[5::41, 2] = 800.0  # F beyond float range
    z[7::43, 0] = -3.0  # L outside a uniform prior
    got = Mixture.pack(comps, shares, prior).log_pdf(z)
    with np.errstate(all="ignore"):
        want = _log_mixture_numpy(comps, shares, prior, z)
    assert np.isneginf(got[::37]).all()
    assert np.isfinite(got).sum() > 400
    np.testing.assert_array_equal(got, want)


def test_a_zero_share_component_adds_nothing():
    rng = np.random.default_rng(4)
    comps = components(rng)
    shares = np.r_[0.0, np.full(len(comps) - 1, 1.0 / (len(comps) - 1))]
    z = np.array([-0.5, 0.8, 0.0, 0.0, 0.5, np.log(0.005)]) + rng.normal(size=(50, 6)) * 0.1
    got = Mixture.pack(comps, shares, UniformPrior()).log_pdf(z)
    rest = Mixture.pack(comps[1:], shares[1:], UniformPrior()).log_pdf(z)
    np.testing.assert_allclose(got, rest, rtol=0, atol=1e-12)
