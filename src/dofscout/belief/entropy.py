"""The two entropy measures of the hybrid belief, vectorized over objects.

``paper``
    Ĥ of the paper's Eqs. 4–7 read literally::

        Ĥ = H(O) + P(movable)·H(J) + P(J=prismatic)·H(θ_p) + P(J=revolute)·H(θ_r)

    where H(J) is the entropy of J's marginal over {nil, revolute, prismatic}
    and H(θ_k) is the differential entropy of θ_k's *marginal*: the nil
    mixture of Eq. 3, P(J=k)·N(μ_k, Σ_k) + (1 − P(J=k))·N(μ_k, σ_nil²·I), the
    Dirac replaced by a narrow Gaussian at the conditional mean. As in the
    original code, the three parameters of θ_k are treated as independent
    (the sum of the three one-dimensional marginal entropies, which for a
    full Σ is the subadditive upper bound of the joint entropy). The entropy
    of a concentric two-Gaussian mixture has no closed form; it is
    ``log σ_nil + g(w, log(σ/σ_nil))`` with ``g`` tabulated once by
    Gauss–Hermite quadrature on a fine grid and interpolated bilinearly
    (error below 1e-3 nats, checked against scipy's quad in the tests;
    outside the tabulated scale range ``g`` is extended linearly with its
    exact asymptotic slope ``w``).

``chain``
    The chain-rule entropy of the hybrid belief with every continuous
    parameter quantized at resolution Δ::

        H = H(O) + P(movable)·H(J | movable) + Σ_k P(J=k)·H_Δ(θ_k | J=k)

    H_Δ is the Shannon entropy of the Gaussian discretized into bins of width
    Δ centred on its mean (per parameter, summed): it is ≥ 0, tends to 0 as
    σ/Δ → 0, and equals ½·log(2πe σ²/Δ²) + 1/(24 σ²/Δ²) to within 1e-6 for
    σ ≥ 8Δ (computed by the direct sum below that). A variable that does not
    exist (J = nil) contributes exactly 0.
    Every term is a Shannon entropy of a discrete variable, so the terms are
    commensurable — our answer to the paper's closing remark that discrete and
    differential entropies are hard to compare.
"""

from functools import cache
from typing import Literal

import numpy as np
from numpy.typing import NDArray
from scipy.special import ndtr

from dofscout.belief.categorical import categorical_entropy

__all__ = [
    "ENTROPY_MEASURES",
    "MIXTURE_N_RHO",
    "MIXTURE_N_W",
    "MIXTURE_RHO_MAX",
    "MIXTURE_RHO_MIN",
    "EntropyMeasure",
    "entropy_terms",
    "hybrid_entropy",
    "mixture_table",
    "nil_mixture_entropy",
    "quantized_gaussian_entropy",
]

FloatArray = NDArray[np.float64]
EntropyMeasure = Literal["paper", "chain"]
ENTROPY_MEASURES: tuple[str, ...] = ("paper", "chain")

_HALF_LOG_2PI_E = 0.5 * float(np.log(2.0 * np.pi * np.e))

# Grid of the tabulated mixture entropy g(w, ρ): w on a cosine grid (dense
# near 0 and 1, where g has infinite slope), ρ = log(σ/σ_nil) uniform.
MIXTURE_N_W = 129
MIXTURE_RHO_MIN, MIXTURE_RHO_MAX, MIXTURE_N_RHO = -10.0, 10.0, 201
_N_T = 160


@cache
def mixture_table() -> tuple[FloatArray, FloatArray]:
    """g(w, ρ) on the grid, and the ρ grid; built once per process (~0.3 s).

    g(w, ρ) = −∫ m log m dx for m = w·N(0, e^{2ρ}) + (1 − w)·N(0, 1), by the
    trapezoid rule in t = log|x| on a grid spanning both scales: the
    integrand is smooth in t, so the rule converges fast even when the two
    scales differ by orders of magnitude (Gauss–Hermite at either scale
    would miss the other component's spike).
    """
    u = np.linspace(0.0, 1.0, MIXTURE_N_W)
    w = 0.5 * (1.0 - np.cos(np.pi * u))[:, None, None]
    rho = np.linspace(MIXTURE_RHO_MIN, MIXTURE_RHO_MAX, MIXTURE_N_RHO)
    lo = np.minimum(rho, 0.0) - 9.0
    hi = np.maximum(rho, 0.0) + 3.5
    t = lo[:, None] + (hi - lo)[:, None] * np.linspace(0.0, 1.0, _N_T)[None, :]
    dt = (hi - lo) / (_N_T - 1)
    x2 = np.exp(2.0 * t)[None, :, :]
    s1 = np.exp(rho)[None, :, None]
    with np.errstate(divide="ignore"):
        a = np.log(w) - np.log(s1) - 0.5 * x2 / s1**2
        b = np.log(1.0 - w) - 0.5 * x2
    m = np.maximum(a, b)
    log_mix = m + np.log(np.exp(a - m) + np.exp(b - m)) - 0.5 * np.log(2.0 * np.pi)
    # 2·∫_0^∞ −m log m dx, dx = x dt; x·m → 0 at both ends of the t grid.
    integrand = -np.exp(log_mix) * log_mix * np.exp(t)[None, :, :]
    trap = integrand.sum(axis=-1) - 0.5 * (integrand[..., 0] + integrand[..., -1])
    table: FloatArray = 2.0 * trap * dt[None, :]
    return table, rho


def nil_mixture_entropy(w: FloatArray, sigma: FloatArray, sigma_nil: float) -> FloatArray:
    """Differential entropy [nats] of w·N(μ, σ²) + (1 − w)·N(μ, σ_nil²) (1-D).

    Args:
        w: shape (...), weight of the existing variable, in [0, 1].
        sigma: shape (...), its standard deviation, > 0.
        sigma_nil: the sd of the narrow Gaussian standing in for the Dirac.

    Returns:
        shape (...), broadcast of ``w`` and ``sigma``.
    """
    table, rho_grid = mixture_table()
    w, sigma = np.broadcast_arrays(np.asarray(w, dtype=float), np.asarray(sigma, dtype=float))
    rho = np.log(sigma / sigma_nil)
    rho_c = np.clip(rho, MIXTURE_RHO_MIN, MIXTURE_RHO_MAX)
    u = np.arccos(np.clip(1.0 - 2.0 * w, -1.0, 1.0)) / np.pi * (MIXTURE_N_W - 1)
    i = np.clip(np.floor(u).astype(np.intp), 0, MIXTURE_N_W - 2)
    fu = u - i
    r = (rho_c - MIXTURE_RHO_MIN) / (rho_grid[1] - rho_grid[0])
    j = np.clip(np.floor(r).astype(np.intp), 0, MIXTURE_N_RHO - 2)
    fr = r - j
    g = (
        (1 - fu) * (1 - fr) * table[i, j]
        + fu * (1 - fr) * table[i + 1, j]
        + (1 - fu) * fr * table[i, j + 1]
        + fu * fr * table[i + 1, j + 1]
    )
    # Beyond the grid the components are fully separated in scale: the
    # entropy grows like w·log σ.
    g = g + w * (rho - rho_c)
    result: FloatArray = np.log(sigma_nil) + g
    return result


def quantized_gaussian_entropy(sigma: FloatArray, delta: FloatArray | float) -> FloatArray:
    """Entropy [nats] of N(μ, σ²) discretized into bins of width Δ centred on μ.

    Args:
        sigma: shape (...), standard deviations ≥ 0.
        delta: resolution Δ > 0, broadcastable against ``sigma``.

    Returns:
        shape (...), ≥ 0; 0 for σ = 0.
    """
    r = np.asarray(sigma, dtype=float) / np.asarray(delta, dtype=float)
    r_safe = np.maximum(r, 8.0)
    out = _HALF_LOG_2PI_E + np.log(r_safe) + 1.0 / (24.0 * r_safe**2)
    small = r < 8.0
    if np.any(small):
        rs = np.maximum(r[small], 1e-12)[..., None]
        k = np.arange(-70, 71, dtype=float)  # ±70 bins cover ±8.7σ at σ = 8Δ
        p = ndtr((k + 0.5) / rs) - ndtr((k - 0.5) / rs)
        out = np.array(out, dtype=float, copy=True)
        out[small] = categorical_entropy(np.clip(p, 0.0, 1.0))
    result: FloatArray = np.maximum(out, 0.0)
    return result


def entropy_terms(
    p_static: FloatArray,
    p_joint_given_movable: FloatArray,
    theta_sd: FloatArray,
    *,
    measure: EntropyMeasure,
    sigma_nil: float = 0.05,
    delta: FloatArray | float = 0.01,
) -> dict[str, FloatArray]:
    """The terms of each object's entropy under the chosen measure.

    Args:
        p_static: shape (n,), P(O = static).
        p_joint_given_movable: shape (n, K), P(J = k | movable) over
            (revolute, prismatic) or (revolute, prismatic, free); ``free``
            has no θ (its parameters are nil).
        theta_sd: shape (n, 2, 3), marginal standard deviations of
            (lower, upper, friction) for each joint type with θ.
        measure: ``"paper"`` or ``"chain"`` (see the module docstring).
        sigma_nil: sd of the narrow Gaussian standing in for nil (paper only).
        delta: quantization resolution per parameter, shape (3,) or scalar
            (chain only).

    Returns:
        Arrays of shape (n,): ``H_O``; ``H_J`` (paper: of J's marginal with
        nil; chain: of J given movable); ``H_theta_revolute`` and
        ``H_theta_prismatic`` (paper: differential entropy of the nil-mixture
        marginal; chain: quantized entropy of the conditional); the weights
        ``w_J``, ``w_revolute``, ``w_prismatic`` with which they enter the
        total (and ``w_free``, P(J = free), when K = 3); and ``total``.
    """
    p_mov = 1.0 - p_static
    h_o = categorical_entropy(np.stack([p_static, p_mov], axis=-1))
    p_joint = p_mov[:, None] * p_joint_given_movable  # marginal P(J = k), (n, K)
    p_theta = p_joint[:, :2]  # the types with θ; θ is nil under static and free
    if measure == "paper":
        h_j = categorical_entropy(np.concatenate([p_static[:, None], p_joint], axis=-1))
        h_theta = nil_mixture_entropy(p_theta[:, :, None], theta_sd, sigma_nil).sum(axis=-1)
    elif measure == "chain":
        h_j = categorical_entropy(p_joint_given_movable)
        h_theta = quantized_gaussian_entropy(theta_sd, np.asarray(delta, dtype=float)).sum(axis=-1)
    else:
        allowed = ", ".join(ENTROPY_MEASURES)
        raise ValueError(f"unknown entropy measure {measure!r}; allowed: {allowed}")
    total = h_o + p_mov * h_j + (p_theta * h_theta).sum(axis=-1)
    extra = {"w_free": p_joint[:, 2]} if p_joint.shape[1] > 2 else {}
    return {
        **extra,
        "H_O": h_o,
        "H_J": h_j,
        "H_theta_revolute": h_theta[:, 0],
        "H_theta_prismatic": h_theta[:, 1],
        "w_J": p_mov,
        "w_revolute": p_joint[:, 0],
        "w_prismatic": p_joint[:, 1],
        "total": total,
    }


def hybrid_entropy(
    p_static: FloatArray,
    p_joint_given_movable: FloatArray,
    theta_sd: FloatArray,
    *,
    measure: EntropyMeasure,
    sigma_nil: float = 0.05,
    delta: FloatArray | float = 0.01,
) -> FloatArray:
    """Shape (n,), each object's entropy [nats]; arguments as :func:`entropy_terms`."""
    return entropy_terms(
        p_static, p_joint_given_movable, theta_sd, measure=measure, sigma_nil=sigma_nil, delta=delta
    )["total"]
