"""Fitting one articulation model: sample consensus, EM refinement, evaluation.

:func:`fit_model` runs the same estimator for any joint model through the
:class:`~dofscout.perception.models.JointModel` protocol;
:func:`dofscout.perception.articulation.fit` calls it once per registered
model (:data:`~dofscout.perception.models.JOINT_MODELS`). The q conventions
(reference pose, sign) are described there.
"""

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from dofscout.errors import TrajectoryError
from dofscout.perception.config import FitConfig
from dofscout.perception.likelihood import (
    bic,
    latent_occam_factor,
    latent_weight,
    responsibilities,
)
from dofscout.perception.models import JointModel
from dofscout.perception.rotations import quat_normalize
from dofscout.perception.scoring import Evaluation, Scorer
from dofscout.perception.support import Support, traversed_support

__all__ = ["ModelFit", "fit_model"]

FloatArray = NDArray[np.float64]
BoolArray = NDArray[np.bool_]


@dataclass(frozen=True)
class ModelFit:
    """One model fitted to the usable poses.

    Attributes:
        joint_type: the model's name: "rigid", "prismatic", "revolute" or "free".
        model: the parameters, or ``None`` when too few or degenerate poses
            left nothing to fit (then ``bic`` is ``inf``).
        log_likelihood: penalised mixture log-likelihood (each latent q
            integrated out under the "laplace" scheme).
        bic: BIC, lower is better.
        outlier_ratio: EM outlier ratio γ.
        q: shape (m,), joint coordinate of the usable poses [m or rad]
            (NaN for a model without one, a free body).
        q_range: (lowest, highest) q over the inlier poses (NaN without q).
        residual_rms: inlier-weighted RMS position error [m].
        inlier: shape (m,), poses more likely inliers than outliers.
    """

    joint_type: str
    model: JointModel | None
    log_likelihood: float
    bic: float
    outlier_ratio: float
    q: FloatArray
    q_range: tuple[float, float]
    residual_rms: float
    inlier: BoolArray

    @classmethod
    def unfitted(cls, joint_type: str, n: int) -> "ModelFit":
        """The result for a model the poses left nothing to fit (``n`` of them)."""
        return cls(
            joint_type, None, -np.inf, np.inf, 1.0, np.full(n, np.nan), (np.nan, np.nan), np.nan,
            np.zeros(n, dtype=bool),
        )  # fmt: skip

    def project(self, p_world: object, quat_world: object | None = None) -> FloatArray:
        """Joint coordinate of poses p shape (m, 3), quat shape (m, 4) or ``None``.

        Returns:
            shape (m,); NaN for non-finite rows.

        Raises:
            TrajectoryError: bad shapes, no fitted model, or a model without
                a joint coordinate (a free body).
        """
        if self.model is None:
            raise TrajectoryError(f"no {self.joint_type} model could be fitted")
        if not self.model.joint_coordinate:
            raise TrajectoryError(
                f"joint_type: a {self.joint_type} body has no joint coordinate to project on"
            )
        try:
            p = np.array(p_world, dtype=np.float64)
            quat = None if quat_world is None else np.array(quat_world, dtype=np.float64)
        except (TypeError, ValueError) as exc:
            raise TrajectoryError(f"poses to project are not numeric ({exc})") from exc
        if p.ndim != 2 or p.shape[1] != 3:
            raise TrajectoryError(f"p_world: must have shape (m, 3), got {p.shape}")
        if quat is not None and quat.shape != (p.shape[0], 4):
            raise TrajectoryError(
                f"quat_world: must have shape ({p.shape[0]}, 4), got {quat.shape}"
            )
        ok = np.all(np.isfinite(p), axis=1)
        if quat is not None:
            with np.errstate(all="ignore"):
                ok &= np.all(np.isfinite(quat), axis=1) & (np.linalg.norm(quat, axis=1) > 1e-9)
        out: FloatArray = np.full(p.shape[0], np.nan)
        if np.any(ok):
            qq = None if quat is None else quat_normalize(quat[ok])
            with np.errstate(all="ignore"):
                out[ok] = self.model.errors(p[ok], qq)[2]
        return out


def fit_model(
    model_type: type[JointModel],
    p: FloatArray,
    quat: FloatArray | None,
    *,
    rng: np.random.Generator,
    sigma_pos: float,
    sigma_ori: float,
    reference: int,
    axis_hint: FloatArray | None,
    config: FitConfig,
) -> ModelFit:
    """Fit one model to usable poses p shape (m, 3), quat shape (m, 4) or ``None``.

    Sample consensus (``model_type.best_hypothesis``), then EM with the
    model's own refit, then its canonical frame. A model without a joint
    coordinate (``joint_coordinate`` false: a free body) reports q and its
    range as NaN.
    """
    n = p.shape[0]
    with_ori = quat is not None
    cfg = config
    sac = Scorer(
        sigma_pos, sigma_ori, with_ori=with_ori, penalty=cfg.outlier_penalty,
        em_iter=cfg.sac_em_iterations, em_tol=0.01,
    )  # fmt: skip
    final = Scorer(
        sigma_pos, sigma_ori, with_ori=with_ori, penalty=cfg.outlier_penalty,
        em_iter=cfg.em_max_iterations, em_tol=cfg.em_tol,
    )  # fmt: skip
    model = model_type.best_hypothesis(
        p, quat, rng=rng, h=cfg.sac_iterations, score=sac, sigma_pos=sigma_pos,
        sigma_ori=sigma_ori,
    )  # fmt: skip
    if model is None:
        return ModelFit.unfitted(model_type.name, n)

    marginal = cfg.complexity == "laplace"
    clamp = cfg.clamp_to_support

    def evaluate(m: JointModel, inlier: BoolArray | None) -> Evaluation:
        e_p, e_o, q = m.errors(p, quat)
        occam = 1.0
        if m.dof > 0 and (inlier is not None or marginal):
            periodic = m.periodic
            sq = m.q_sigma(sigma_pos=sigma_pos, sigma_ori=sigma_ori, with_ori=with_ori)
            chosen = np.ones(n, dtype=bool) if inlier is None else inlier
            support = traversed_support(q, chosen, sq, periodic=periodic)
            if support is not None and inlier is not None and clamp:
                e_p, e_o = m.clamped_errors(p, quat, q, support)
            if marginal:
                occam = latent_occam_factor(_support_width(support, q, sq, periodic), sq)
        ll, gamma, ratio = final.mixture(e_p, e_o, occam)
        return Evaluation(m, float(ll), float(gamma), ratio)

    steps = cfg.lsq_max_nfev if with_ori else cfg.lsq_max_nfev_positions
    cur = evaluate(model, None)
    if clamp:  # the first inlier set comes from the unclamped fit
        cur = evaluate(model, cur.inlier())
    if not with_ori:
        cur = _better_start(cur, p, steps, lambda m: evaluate(m, cur.inlier() if clamp else None))
    for _ in range(cfg.refine_iterations):
        w = cur.weights()
        if not w.sum() > 1e-12:
            break
        candidate = cur.model.refit(p, quat, w, steps)
        new = evaluate(candidate, cur.inlier() if clamp else None)
        if not new.ll > cur.ll:
            break
        gain = new.ll - cur.ll
        cur = new
        if gain < 1e-2:  # nats: far below any BIC difference that matters
            break
    model, ll, gamma = cur.model, cur.ll, cur.gamma
    r = responsibilities(cur.ratio, np.asarray(gamma))
    inlier: BoolArray = r < 0.5
    w = 1.0 - r
    model = model.canonical(p, quat, weights=w * inlier, reference=reference, hint=axis_hint)
    e_p, _, q = model.errors(p, quat)
    q, q_range = _reported(model_type, q, inlier)
    rms = float(np.sqrt((w @ e_p**2) / w.sum())) if w.sum() > 0 else float(np.sqrt(np.mean(e_p**2)))
    k = model_type.parameter_count(cfg.complexity, with_orientation=with_ori)
    return ModelFit(
        joint_type=model_type.name,
        model=model,
        log_likelihood=ll,
        bic=bic(ll, n, model_type.dof, k, latent_weight=latent_weight(cfg.complexity)),
        outlier_ratio=gamma,
        q=q,
        q_range=q_range,
        residual_rms=rms,
        inlier=inlier,
    )


def _reported(
    model_type: type[JointModel], q: FloatArray, inlier: BoolArray
) -> tuple[FloatArray, tuple[float, float]]:
    """The q and range over the inliers the fit reports: NaN without a joint coordinate."""
    if not model_type.joint_coordinate:
        return np.full(q.size, np.nan), (np.nan, np.nan)
    sel = q[inlier] if np.any(inlier) else q
    return q, (float(np.min(sel)), float(np.max(sel)))


def _better_start(
    cur: "Evaluation", p: FloatArray, steps: int, evaluate: "Callable[[JointModel], Evaluation]"
) -> "Evaluation":
    """The consensus model or one of its restarts, whichever refits to the higher likelihood."""
    w = cur.weights()
    restarts = cur.model.restarts(p, w)
    if not restarts:
        return cur
    best = cur
    for start in (cur.model, *restarts):
        new = evaluate(start.refit(p, None, w, steps))
        if new.ll > best.ll:
            best = new
    return best


def _support_width(support: Support | None, q: FloatArray, sigma_q: float, periodic: bool) -> float:
    """Width of the traversed range [m or rad]; the whole circle or the spread of q without one."""
    if support is not None:
        return 2.0 * support[1]
    if periodic:
        return 2.0 * np.pi
    finite = q[np.isfinite(q)]
    return float(np.ptp(finite)) + 6.0 * sigma_q if finite.size else 6.0 * sigma_q
