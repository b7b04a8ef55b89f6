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

Objects differ: a small lever's track is noisy and its limits hard to pin
down, a door's one push may reveal both. So each object has its own R_ik:
an exponentially weighted mean of its own gains (weight
:data:`OBJECT_GAIN_WEIGHT` on the newest), starting from the type's mean
gain. Real posteriors are not conjugate fusions — once systematic errors
dominate, another push adds little — so the recent gains, not the first
(measured against the broad prior), predict the next: a push that keeps
failing to narrow an object's θ soon stops being predicted to narrow it
(down to :data:`TYPE_SHARE` of the type's mean).
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from dofscout.strategies import MeasurementModel

__all__ = ["OBJECT_GAIN_WEIGHT", "TYPE_SHARE", "ContractionModel"]

#: Weight of an object's newest information gain in its running estimate.
OBJECT_GAIN_WEIGHT = 0.5
#: Share of the type's mean gain kept in every object's prediction once it
#: has its own (0: a lever whose pushes stopped narrowing its friction is not
#: kept attractive by the doors' gains).
TYPE_SHARE = 0.0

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
        n_objects: objects with their own model (0: one model per type only).
    """

    def __init__(self, prior_cov: FloatArray, noise: float = 0.0, n_objects: int = 0) -> None:
        info0 = np.linalg.inv(prior_cov)
        self._sum = np.stack([info0, info0])  # one pseudo-observation per type
        self._count = np.ones(2)
        self._obj_info = np.zeros((n_objects, 2, 3, 3))
        self._obj_seen = np.zeros((n_objects, 2), dtype=bool)
        self.noise = noise
        self._floor = 1e-6 * float(np.min(np.diag(info0)))

    def observe(
        self, joint: int, prior_cov: FloatArray, post_cov: FloatArray, obj: int | None = None
    ) -> None:
        """Record one replacement of θ_joint's covariance ``prior_cov`` by ``post_cov``."""
        gain = _psd_floor(np.linalg.inv(post_cov) - np.linalg.inv(prior_cov), self._floor)
        self._sum[joint] += gain
        self._count[joint] += 1.0
        if obj is not None and self._obj_info.shape[0]:
            before = (
                self._obj_info[obj, joint]
                if self._obj_seen[obj, joint]
                else self._sum[joint] / self._count[joint]
            )
            w = OBJECT_GAIN_WEIGHT
            self._obj_info[obj, joint] = (1.0 - w) * before + w * gain
            self._obj_seen[obj, joint] = True

    def measurement_covariance(self) -> FloatArray:
        """Shape (2, 3, 3), the effective R of each joint type."""
        mean_info = self._sum / self._count[:, None, None]
        cov: FloatArray = np.linalg.inv(np.stack([_psd_floor(m, self._floor) for m in mean_info]))
        return cov

    def object_covariance(self) -> FloatArray:
        """Shape (n, 2, 3, 3), each object's effective R (its recent gains; the type's before)."""
        type_mean = self._sum / self._count[:, None, None]
        own = (1.0 - TYPE_SHARE) * self._obj_info + TYPE_SHARE * type_mean[None]
        info = np.where(self._obj_seen[..., None, None], own, type_mean[None])
        flat = info.reshape(-1, 3, 3)
        cov: FloatArray = np.linalg.inv(np.stack([_psd_floor(m, self._floor) for m in flat]))
        return cov.reshape(info.shape)

    def model(self) -> MeasurementModel:
        """The strategies' measurement model as learned so far (per object where it has objects)."""
        cov = self.object_covariance() if self._obj_info.shape[0] else self.measurement_covariance()
        return MeasurementModel(noise=self.noise, theta_cov=cov)
