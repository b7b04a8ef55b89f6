"""Gaussians over parameter vectors: entropy and conjugate update, batched."""

import numpy as np
from numpy.typing import NDArray

__all__ = ["conjugate_update", "gaussian_entropy", "posterior_covariance"]

FloatArray = NDArray[np.float64]

_LOG_2PI_E = float(np.log(2.0 * np.pi * np.e))


def gaussian_entropy(cov: FloatArray) -> FloatArray:
    """Differential entropy [nats] of N(μ, Σ): ½·log det(2πe Σ).

    Args:
        cov: shape (..., d, d), symmetric positive definite.

    Returns:
        shape (...).
    """
    d = cov.shape[-1]
    _, logdet = np.linalg.slogdet(cov)
    result: FloatArray = 0.5 * (d * _LOG_2PI_E + logdet)
    return result


def posterior_covariance(cov: FloatArray, meas_cov: FloatArray) -> FloatArray:
    """Covariance after fusing one linear measurement z = θ + ε, ε ~ N(0, R).

    Σ' = Σ − Σ (Σ + R)⁻¹ Σ, which does not depend on the measured value.

    Args:
        cov: shape (..., d, d), prior covariance Σ.
        meas_cov: shape (..., d, d) or (d, d), measurement covariance R.

    Returns:
        shape (..., d, d).
    """
    gain = np.linalg.solve(cov + meas_cov, cov)  # (Σ+R)⁻¹Σ, symmetric product below
    post: FloatArray = cov - cov @ gain
    return 0.5 * (post + np.swapaxes(post, -1, -2))


def conjugate_update(
    mean: FloatArray, cov: FloatArray, z: FloatArray, meas_cov: FloatArray
) -> tuple[FloatArray, FloatArray]:
    """Posterior of a Gaussian prior after one measurement z = θ + ε, ε ~ N(0, R).

    Args:
        mean: shape (..., d), prior mean.
        cov: shape (..., d, d), prior covariance.
        z: shape (..., d), the measurement.
        meas_cov: shape (..., d, d), its covariance.

    Returns:
        The posterior mean, shape (..., d), and covariance, shape (..., d, d).
    """
    s = cov + meas_cov
    gain = np.swapaxes(np.linalg.solve(s, cov), -1, -2)  # K = Σ (Σ+R)⁻¹
    innovation = (z - mean)[..., None]
    new_mean: FloatArray = mean + (gain @ innovation)[..., 0]
    return new_mean, posterior_covariance(cov, meas_cov)
