"""The importance stage's compiled kernels against their NumPy references, to the bit."""

import numpy as np
import pytest

from dofscout.dynamics.importance import (
    _PAIRS,
    Component,
    Mixture,
    _log_mixture_numpy,
    _stencil,
    _with_jacobian,
    x_from_z,
)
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


def stencil_numpy(z, basis, idx):
    """The finite-difference stencil as the NumPy code built it before it was compiled."""
    k = idx.size
    pairs = np.array([(a, b) for a in range(k) for b in range(a + 1, k)], dtype=np.intp).reshape(
        -1, 2
    )
    signs = np.array([(1.0, 1.0), (1.0, -1.0), (-1.0, 1.0), (-1.0, -1.0)])
    axis = np.repeat(basis.T, 2, axis=0) * np.tile([1.0, -1.0], k)[:, None]
    cross = (
        signs[None, :, 0, None] * basis.T[pairs[:, 0]][:, None, :]
        + signs[None, :, 1, None] * basis.T[pairs[:, 1]][:, None, :]
    ).reshape(-1, k)
    pts = np.tile(z, (1 + axis.shape[0] + cross.shape[0], 1))
    pts[1:, idx] += np.vstack([axis, cross])
    return pts


@pytest.mark.parametrize("mask", MASKS)
def test_stencil_is_the_numpy_one_to_the_bit(mask):
    rng = np.random.default_rng(5)
    idx = np.flatnonzero(mask)
    z = rng.normal(size=6)
    basis = rng.normal(size=(idx.size, idx.size)) * 1e-3
    got = _stencil(z, basis, idx, _PAIRS[idx.size])
    assert got.shape == (1 + 2 * idx.size + 2 * idx.size * (idx.size - 1), 6)
    np.testing.assert_array_equal(got, stencil_numpy(z, basis, idx))


def test_x_from_z_and_the_target_jacobian_are_the_numpy_ones():
    rng = np.random.default_rng(6)
    z = rng.normal(size=(200, 6)) * 3
    z[::17, 2] = 900.0
    with np.errstate(all="ignore"):
        want = z.copy()
        want[:, 2] = np.exp(z[:, 2])
        want[:, 4] = z[:, 4] * np.exp(0.5 * z[:, 2])
        want[:, 5] = np.exp(z[:, 5])
        lp = rng.normal(size=200)
        lp[::9] = -np.inf
        jac = lp + 1.5 * z[:, 2] + z[:, 5]
        jac = np.where(np.isnan(jac), -np.inf, jac)
    np.testing.assert_array_equal(x_from_z(z), want)
    np.testing.assert_array_equal(_with_jacobian(lp, z), jac)
