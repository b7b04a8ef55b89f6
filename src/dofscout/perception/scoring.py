"""Scoring a model's pose errors: the penalised mixture log-likelihood, with EM for γ."""

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from dofscout.perception.kernels import em_errors, em_outlier_ratio, mixture
from dofscout.perception.likelihood import (
    CHI2_95,
    density_ratio,
    log_outlier_density,
    mahalanobis2,
    responsibilities,
)
from dofscout.perception.models import JointModel

__all__ = ["Evaluation", "Scorer"]

FloatArray = NDArray[np.float64]
BoolArray = NDArray[np.bool_]


class Scorer:
    """Penalised log-likelihood of error arrays, with EM for γ."""

    def __init__(
        self, sigma_pos: float, sigma_ori: float, *, with_ori: bool, penalty: float,
        em_iter: int, em_tol: float,
    ) -> None:  # fmt: skip
        self.sigma_pos, self.sigma_ori, self.with_ori = sigma_pos, sigma_ori, with_ori
        self.penalty, self.em_iter, self.em_tol = penalty, em_iter, em_tol
        self.threshold = CHI2_95[6 if with_ori else 3]
        self.log_out = log_outlier_density(
            threshold=self.threshold, sigma_pos=sigma_pos, sigma_ori=sigma_ori,
            with_orientation=with_ori, outlier_penalty=penalty,
        )  # fmt: skip

    def ratio(self, e_p: FloatArray, e_o: FloatArray | None) -> FloatArray:
        """p_in / p_out of each pose's errors, shape of ``e_p``."""
        m2 = mahalanobis2(e_p, e_o, self.sigma_pos, self.sigma_ori)
        return density_ratio(m2, self.threshold, self.penalty)

    def evaluate(self, ratio: FloatArray) -> tuple[FloatArray, FloatArray]:
        """``(LL, γ)`` of density ratios shape (..., n), each shape (...)."""
        gamma, sumlog = em_outlier_ratio(
            ratio.reshape(-1, ratio.shape[-1]), max_iter=self.em_iter, tol=self.em_tol
        )
        ll = (ratio.shape[-1] * self.log_out + sumlog).reshape(ratio.shape[:-1])
        ll = np.where(np.isfinite(ll), ll, -np.inf)
        return ll, gamma.reshape(ratio.shape[:-1])

    def mixture(
        self, e_p: FloatArray, e_o: FloatArray | None, factor: float = 1.0
    ) -> tuple[float, float, FloatArray]:
        """``(LL, γ, ratio)`` of one model's errors shape (n,), the ratios times ``factor``.

        :meth:`evaluate` of ``factor`` · :meth:`ratio`, in one compiled pass
        (:func:`~dofscout.perception.kernels.mixture`).
        """
        ratio, gamma, sumlog = mixture(
            e_p, e_o, sigma_pos=self.sigma_pos, sigma_ori=self.sigma_ori,
            threshold=self.threshold, penalty=self.penalty, factor=factor,
            max_iter=self.em_iter, tol=self.em_tol,
        )  # fmt: skip
        ll = e_p.shape[-1] * self.log_out + sumlog
        return (ll if math.isfinite(ll) else -np.inf), gamma, ratio

    def __call__(self, e_p: FloatArray, e_o: FloatArray | None) -> FloatArray:
        """LL of error arrays shape (..., n), shape (...): :meth:`evaluate` of :meth:`ratio`.

        In one compiled pass (:func:`~dofscout.perception.kernels.em_errors`).
        """
        n = e_p.shape[-1]
        _, sumlog = em_errors(
            e_p.reshape(-1, n), None if e_o is None else e_o.reshape(-1, n),
            sigma_pos=self.sigma_pos, sigma_ori=self.sigma_ori, threshold=self.threshold,
            penalty=self.penalty, max_iter=self.em_iter, tol=self.em_tol,
        )  # fmt: skip
        ll = (n * self.log_out + sumlog).reshape(e_p.shape[:-1])
        out: FloatArray = np.where(np.isfinite(ll), ll, -np.inf)
        return out


@dataclass(frozen=True)
class Evaluation:
    """A model with its mixture log-likelihood, γ and per-pose density ratios."""

    model: JointModel
    ll: float
    gamma: float
    ratio: FloatArray

    # weights() and inlier() are kept in the instance's dict once computed, as
    # functools.cached_property would keep them, without its lock

    def weights(self) -> FloatArray:
        """Each pose's inlier probability, shape (n,) (computed once, read-only)."""
        w: FloatArray | None = self.__dict__.get("_weights")
        if w is None:
            w = 1.0 - responsibilities(self.ratio, np.asarray(self.gamma))
            w.flags.writeable = False
            self.__dict__["_weights"] = w
        return w

    def inlier(self) -> BoolArray:
        """Poses more likely inliers than outliers, shape (n,) (computed once, read-only)."""
        out: BoolArray | None = self.__dict__.get("_inlier")
        if out is None:
            out = self.weights() > 0.5
            out.flags.writeable = False
            self.__dict__["_inlier"] = out
        return out
