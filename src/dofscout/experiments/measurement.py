"""The parameter measurement model of the physical loop, learned from its own posteriors.

The expected-change strategy needs to know how much one push will narrow
θ = (lower, upper, friction). In the toy world that is the known
measurement noise; here it is whatever the dynamics inference delivers. Each
time the belief's θ_k (prior Σ₀) is replaced by a posterior Σ₁, the
information the push added is Σ₁⁻¹ − Σ₀⁻¹; a conjugate update with a
measurement covariance R adds exactly R⁻¹. So R_k is the inverse of the
mean observed information gain of joint type k. Before the first push of a
type, one pseudo-observation of information Σ_prior⁻¹ (one push as
informative as the prior) stands in; it is averaged with the real gains and
soon outweighed.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from dofscout.strategies import MeasurementModel

__all__ = ["ContractionModel"]

FloatArray = NDArray[np.float64]


def _psd_floor(m: FloatArray, floor: float) -> FloatArray:
    """Symmetrise and clip eigenvalues below ``floor`` (information never negative)."""
    w, v = np.linalg.eigh(0.5 * (m + m.T))
    out: FloatArray = (v * np.maximum(w, floor)) @ v.T
    return out


class ContractionModel:
    """Running mean of the information each push added, per joint type.

    Args:
        prior_cov: shape (3, 3), the belief's prior covariance of θ.
        noise: probability that an outcome is misread, for the strategy.
    """

    def __init__(self, prior_cov: FloatArray, noise: float = 0.0) -> None:
        info0 = np.linalg.inv(prior_cov)
        self._sum = np.stack([info0, info0])  # one pseudo-observation per type
        self._count = np.ones(2)
        self.noise = noise
        self._floor = 1e-6 * float(np.min(np.diag(info0)))

    def observe(self, joint: int, prior_cov: FloatArray, post_cov: FloatArray) -> None:
        """Record one replacement of θ_joint's covariance ``prior_cov`` by ``post_cov``."""
        gain = np.linalg.inv(post_cov) - np.linalg.inv(prior_cov)
        self._sum[joint] += _psd_floor(gain, self._floor)
        self._count[joint] += 1.0

    def measurement_covariance(self) -> FloatArray:
        """Shape (2, 3, 3), the effective R of each joint type."""
        mean_info = self._sum / self._count[:, None, None]
        cov: FloatArray = np.linalg.inv(np.stack([_psd_floor(m, self._floor) for m in mean_info]))
        return cov

    def model(self) -> MeasurementModel:
        """The strategies' measurement model as learned so far."""
        return MeasurementModel(noise=self.noise, theta_cov=self.measurement_covariance())
