import numpy as np
import pytest
from scipy.stats import chi2

from dofscout.perception.likelihood import (
    CHI2_95,
    bic,
    bic_probabilities,
    density_ratio,
    mixture_loglik,
    outlier_ratio_em,
)


def test_chi2_constants():
    for d, v in CHI2_95.items():
        assert v == pytest.approx(chi2.ppf(0.95, d), rel=1e-12)


def test_bic_formula_of_the_reference_notes():
    ll, n, dof, k = -123.4, 50, 1, 8
    assert bic(ll, n, dof, k) == pytest.approx(-2 * (ll - n * dof * np.log(n)) + k * np.log(n))
    assert bic(-np.inf, n, dof, k) == np.inf


def test_probabilities_are_normalised_exp_minus_half_bic():
    p = bic_probabilities(np.array([10.0, 12.0, np.inf]))
    assert p.sum() == pytest.approx(1.0)
    assert p[2] == 0.0
    assert p[0] / p[1] == pytest.approx(np.exp(1.0))


def test_em_recovers_the_outlier_ratio():
    rng = np.random.default_rng(0)
    n, true_gamma = 2000, 0.15
    m2 = rng.chisquare(3, size=n)
    out = rng.random(n) < true_gamma
    m2[out] = rng.uniform(100, 1e4, size=out.sum())  # far from the model
    ratio = density_ratio(m2, CHI2_95[3], 10.0)
    gamma = outlier_ratio_em(ratio[None], max_iter=500, tol=1e-9)[0]
    assert gamma == pytest.approx(out.mean(), abs=0.01)
    # the EM estimate maximises the mixture likelihood
    grid = np.linspace(0.05, 0.3, 251)
    kw = dict(threshold=CHI2_95[3], sigma_pos=0.005, sigma_ori=0.05, with_orientation=False,
              outlier_penalty=10.0)  # fmt: skip
    lls = mixture_loglik(np.broadcast_to(ratio, (grid.size, n)), grid, **kw)
    assert abs(grid[np.argmax(lls)] - gamma) <= 0.002
