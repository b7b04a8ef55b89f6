import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.integrate import quad
from scipy.stats import entropy as scipy_entropy
from scipy.stats import multivariate_normal, norm

from dofscout.belief import (
    categorical_entropy,
    gaussian_entropy,
    hybrid_entropy,
    nil_mixture_entropy,
    quantized_gaussian_entropy,
)


def test_categorical_entropy_matches_scipy():
    rng = np.random.default_rng(0)
    p = rng.dirichlet(np.ones(4), size=50)
    p[0] = [1.0, 0.0, 0.0, 0.0]
    np.testing.assert_allclose(categorical_entropy(p), scipy_entropy(p, axis=1), atol=1e-12)


def test_gaussian_entropy_matches_scipy():
    rng = np.random.default_rng(1)
    a = rng.standard_normal((10, 3, 3))
    cov = a @ np.swapaxes(a, 1, 2) + 0.1 * np.eye(3)
    expected = [multivariate_normal(np.zeros(3), c).entropy() for c in cov]
    np.testing.assert_allclose(gaussian_entropy(cov), expected, rtol=1e-10)
    # the reference notes' figures: sd 1.09 → +1.505, sd 0.05 → −1.577 nats
    assert gaussian_entropy(np.array([[1.09**2]])) == pytest.approx(1.505, abs=1e-3)
    assert gaussian_entropy(np.array([[0.05**2]])) == pytest.approx(-1.577, abs=1e-3)


def _mixture_entropy_quad(w: float, s: float, s0: float) -> float:
    def f(t: float) -> float:
        x = np.exp(t)
        m = w * norm.pdf(x, 0, s) + (1 - w) * norm.pdf(x, 0, s0)
        return float(-m * np.log(m) * x) if m > 0 else 0.0

    lo, hi = np.log(min(s, s0)) - 12, np.log(max(s, s0)) + 4
    return 2 * quad(f, lo, hi, limit=500)[0]


@pytest.mark.parametrize(
    ("w", "s"),
    [(0.07, 1.09), (0.5, 1.09), (0.99, 0.3), (0.001, 2.0), (0.3, 0.05), (0.6, 1e-4), (0.6, 50.0)],
)
def test_nil_mixture_entropy_against_quadrature(w, s):
    assert nil_mixture_entropy(np.array(w), np.array(s), 0.05) == pytest.approx(
        _mixture_entropy_quad(w, s, 0.05), abs=1e-3
    )


def test_nil_mixture_limits_are_the_components():
    s = np.array([0.3, 1.09, 4.0])
    np.testing.assert_allclose(
        nil_mixture_entropy(np.ones(3), s, 0.05), norm(scale=s).entropy(), atol=1e-3
    )
    np.testing.assert_allclose(
        nil_mixture_entropy(np.zeros(3), s, 0.05), norm(scale=0.05).entropy(), atol=1e-3
    )


def test_quantized_entropy_against_direct_sum():
    for r in [0.2, 0.7, 1.0, 3.0, 4.99, 5.01, 30.0]:
        k = np.arange(-3000, 3001)
        p = norm.cdf((k + 0.5) / r) - norm.cdf((k - 0.5) / r)
        expected = scipy_entropy(p[p > 0])
        assert quantized_gaussian_entropy(np.array(r * 0.01), 0.01) == pytest.approx(
            expected, abs=1e-6
        )


@given(st.floats(1e-6, 1e3))
def test_quantized_entropy_nonnegative_and_vanishing(sigma):
    h = float(quantized_gaussian_entropy(np.array(sigma), 0.01))
    assert h >= 0.0
    if sigma < 1e-3:
        assert h < 1e-6


@settings(max_examples=60)
@given(
    st.floats(1e-3, 1 - 1e-3),
    st.floats(1e-3, 1 - 1e-3),
    st.floats(1e-3, 10.0),
)
def test_chain_entropy_bounds(p_static, p_rev, sd):
    args = (np.array([p_static]), np.array([[p_rev, 1 - p_rev]]), np.full((1, 2, 3), sd))
    h = hybrid_entropy(*args, measure="chain")[0]
    assert h >= categorical_entropy(np.array([p_static, 1 - p_static])) - 1e-12
    # a certainly static object: the nil variables contribute exactly 0
    h_static = hybrid_entropy(np.array([1.0]), args[1], args[2], measure="chain")[0]
    assert h_static == 0.0
