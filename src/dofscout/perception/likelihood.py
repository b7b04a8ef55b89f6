"""Inlier/outlier mixture likelihood of pose residuals, its EM, and BIC.

Per pose, a model leaves a position error e_p [m] and, when orientations are
observed, an orientation error e_o [rad]. With m = e_p²/σp² + e_o²/σo²:

- inlier: an isotropic Gaussian in the residual, log p_in = c − m/2 with
  c = −(3/2)·log(2π σp²) [− (3/2)·log(2π σo²)];
- outlier: a constant density, log p_out = c − χ²_d(0.95)/2 − λ: Sturm et
  al.'s rule (the inlier density at the 95 % χ² quantile of the residual's
  dimension d, 3 for positions, 6 with orientations — their 1.96² is the
  one-dimensional case) lowered by ``outlier_penalty`` λ nats;
- mixture: LL = Σ log((1 − γ) p_in + γ p_out), the outlier ratio γ estimated
  by EM and *used* (the original code dropped the weights).

Why λ: at λ = 0 the outlier density is only χ²/2 ≈ 4 nats below the inlier
peak, less than the n·DOF·log n that BIC charges a moving model, so a rigid
"all outliers" fit would beat every door with more than ~50 poses. The
original code patched this by subtracting ``prior_outlier_ratio``·n·γ
(≈ 92·n·γ) from the log-likelihood at the EM estimate of γ; that term rewards
a model for every pose it drags inside its inlier band, which amplifies small
differences in γ between models into tens of nats. Lowering the outlier
density instead keeps LL a proper mixture likelihood: γ is its maximum
likelihood estimate and model comparison stays a likelihood comparison.
"""

import math

import numpy as np
from numpy.typing import NDArray

__all__ = [
    "CHI2_95",
    "COMPLEXITY_SCHEMES",
    "bic",
    "bic_probabilities",
    "density_ratio",
    "log_outlier_density",
    "mahalanobis2",
    "latent_occam_factor",
    "latent_weight",
    "mixture_loglik",
    "outlier_ratio_em",
    "responsibilities",
]

FloatArray = NDArray[np.float64]

#: χ²(0.95) quantiles by dimension: 3 (positions) and 6 (positions and
#: orientations); checked against scipy.stats in the tests.
CHI2_95: dict[int, float] = {3: 7.814727903251178, 6: 12.591587243743977}
#: Parameter-count schemes of each joint model's ``parameter_count`` and of
#: :func:`latent_weight`: "sturm" (the reference notes' counts), "free" (the
#: model's free parameters, latent q as in the notes), "bic" (the free
#: parameters and each latent q counted once, like any other parameter: the
#: textbook BIC) and "laplace" (each latent q integrated out, see
#: :func:`latent_occam_factor`; the traversed range's two ends counted as
#: parameters instead). The counts live with each model
#: (:mod:`dofscout.perception.models`).
COMPLEXITY_SCHEMES: tuple[str, ...] = ("sturm", "free", "bic", "laplace")

_GAMMA_MIN = 1e-9


def mahalanobis2(
    e_p: FloatArray, e_o: FloatArray | None, sigma_pos: float, sigma_ori: float
) -> FloatArray:
    """Squared normalised residual m = e_p²/σp² (+ e_o²/σo²), same shape as ``e_p``."""
    m: FloatArray = (e_p / sigma_pos) ** 2
    if e_o is not None:
        m = m + (e_o / sigma_ori) ** 2
    return m


def _log_norm(sigma_pos: float, sigma_ori: float, with_orientation: bool) -> float:
    c = -1.5 * np.log(2.0 * np.pi * sigma_pos**2)
    if with_orientation:
        c -= 1.5 * np.log(2.0 * np.pi * sigma_ori**2)
    return float(c)


def log_outlier_density(
    *,
    threshold: float,
    sigma_pos: float,
    sigma_ori: float,
    with_orientation: bool,
    outlier_penalty: float,
) -> float:
    """The constant outlier log-density of one pose, log p_out = c − χ²/2 − λ."""
    c = _log_norm(sigma_pos, sigma_ori, with_orientation)
    return c - 0.5 * threshold - outlier_penalty


def density_ratio(m2: FloatArray, threshold: float, outlier_penalty: float) -> FloatArray:
    """p_in / p_out of each residual, same shape as ``m2``; at most e^(χ²/2 + λ)."""
    out: FloatArray = np.exp(np.minimum(0.5 * (threshold - m2) + outlier_penalty, 700.0))
    return out


def responsibilities(ratio: FloatArray, gamma: FloatArray) -> FloatArray:
    """Posterior probability that each pose is an outlier.

    Args:
        ratio: shape (..., n), p_in / p_out from :func:`density_ratio`.
        gamma: shape (...), outlier ratios.

    Returns:
        shape (..., n), in [0, 1].
    """
    if np.ndim(gamma) == 0:  # one ratio: a float, not a broadcast (the same numbers)
        s = min(max(float(gamma), _GAMMA_MIN), 1.0 - _GAMMA_MIN)  # NaN stays NaN, as np.clip
        r: FloatArray = s / (s + (1.0 - s) * ratio)
        return r
    g = np.clip(gamma, _GAMMA_MIN, 1.0 - _GAMMA_MIN)[..., None]
    r = g / (g + (1.0 - g) * ratio)
    return r


def outlier_ratio_em(ratio: FloatArray, *, max_iter: int = 100, tol: float = 1e-6) -> FloatArray:
    """Maximum-likelihood outlier ratio by EM, started at 0.5.

    Args:
        ratio: shape (..., n), p_in / p_out; EM runs independently (and
            vectorized) over the leading dimensions.
        max_iter: most EM iterations.
        tol: stop when no ratio moves by more than this.

    Returns:
        shape (...), γ in [1e-9, 1 − 1e-9].
    """
    gamma: FloatArray = np.full(ratio.shape[:-1], 0.5)
    for _ in range(max_iter):
        new: FloatArray = np.clip(
            responsibilities(ratio, gamma).mean(axis=-1), _GAMMA_MIN, 1.0 - _GAMMA_MIN
        )
        done = bool(np.all(np.abs(new - gamma) < tol))
        gamma = new
        if done:
            break
    return gamma


def mixture_loglik(
    ratio: FloatArray,
    gamma: FloatArray,
    *,
    threshold: float,
    sigma_pos: float,
    sigma_ori: float,
    with_orientation: bool,
    outlier_penalty: float,
) -> FloatArray:
    """Mixture log-likelihood Σ log((1 − γ) p_in + γ p_out), shape (...).

    Args:
        ratio: shape (..., n), p_in / p_out from :func:`density_ratio`.
        gamma: shape (...), outlier ratios.
        threshold: χ² value of the outlier density.
        sigma_pos: position noise per axis [m].
        sigma_ori: orientation noise per axis [rad].
        with_orientation: whether the residuals include orientation errors.
        outlier_penalty: λ, how far the outlier density is lowered [nats].
    """
    g = np.clip(gamma, _GAMMA_MIN, 1.0 - _GAMMA_MIN)
    log_out = log_outlier_density(
        threshold=threshold, sigma_pos=sigma_pos, sigma_ori=sigma_ori,
        with_orientation=with_orientation, outlier_penalty=outlier_penalty,
    )  # fmt: skip
    n = ratio.shape[-1]
    ll: FloatArray = n * log_out + np.log(g[..., None] + (1.0 - g[..., None]) * ratio).sum(-1)
    return ll


def latent_weight(scheme: str) -> float:
    """Weight w of the latent term n·DOF·log n in :func:`bic` under a scheme.

    The notes' BIC charges each pose's latent q 2·log n, twice what BIC
    charges a parameter; "bic" charges it log n (w = ½). The charge matters
    between rigid and moving models: a moving model pays it on every pose, so
    with w = 1 a short drawer seen with 10 mm noise is cheaper as a rigid
    body whose poses scatter (it costs ~(spread/σ)²/2 nats a pose) than as a
    drawer (log n ≈ 5 nats a pose). "laplace" charges nothing here: its
    latent q are integrated out in the likelihood (w = 0).
    """
    if scheme == "laplace":
        return 0.0
    return 0.5 if scheme == "bic" else 1.0


def latent_occam_factor(width: float, sigma_q: float) -> float:
    """The Laplace approximation of integrating one pose's latent q out.

    A 1-DOF model explains a pose by its configuration q, which is not a
    parameter of interest but a latent variable with a prior: uniform over
    the traversed range, width W. Integrating it out of the inlier density,
    ∫ p(pose | q) dq / W ≈ p(pose | q̂) · √(2π)·σ_q / W (Laplace, with σ_q
    the noise of q from :meth:`~dofscout.perception.models.JointModel.q_sigma`), so
    each inlier pose pays log(W / (√(2π)·σ_q)) nats: the number of
    distinguishable configurations it could have taken. That is what the
    latent terms of "sturm" and "bic" stand in for with a fixed log n a pose,
    which overcharges a short or noisy stroke: a 5 cm drawer seen with
    10 mm noise in 150 poses pays ~1.5 nats a pose here against log n ≈ 5.
    Rigid models have no latent q (factor 1).

    Args:
        width: W, the traversed range [m or rad], > 0.
        sigma_q: noise of one pose's q [m or rad], > 0.

    Returns:
        The factor √(2π)·σ_q / W, at most 1 (a range narrower than the
        noise leaves nothing to integrate over).
    """
    if not (width > 0.0 and sigma_q > 0.0 and math.isfinite(width) and math.isfinite(sigma_q)):
        return 1.0
    return float(min(1.0, math.sqrt(2.0 * math.pi) * sigma_q / width))


def bic(loglik: float, n: int, dof: int, complexity: int, *, latent_weight: float = 1.0) -> float:
    """BIC = −2·(LL − w·n·DOF·log n) + k·log n, lowest wins (reference notes §2: w = 1)."""
    if not np.isfinite(loglik):
        return float("inf")
    log_n = float(np.log(n))
    return -2.0 * (loglik - latent_weight * n * dof * log_n) + complexity * log_n


def bic_probabilities(bics: FloatArray) -> FloatArray:
    """Model probabilities P_m ∝ exp(−BIC_m / 2), normalised to sum to 1.

    The usual BIC approximation of the marginal likelihood, with equal prior
    probability for each model; an infinite BIC gets probability 0.

    Args:
        bics: shape (m,), at least one finite.

    Returns:
        shape (m,).
    """
    finite = np.isfinite(bics)
    z = np.where(finite, -0.5 * (bics - np.min(np.where(finite, bics, np.inf))), -np.inf)
    w = np.exp(z)
    p: FloatArray = w / w.sum()
    return p
