"""Joint type, axis and configuration from a pose trajectory (Sturm et al. 2011).

:func:`fit` fits a rigid, a prismatic and a revolute model to the poses —
sample consensus over minimal sets, then EM over an inlier/outlier mixture
whose M-step refits each model weighted by inlier probability — and compares
them by BIC (see :mod:`dofscout.perception.likelihood`).

Conventions of the joint coordinate q, shared by every model and by
:meth:`ArticulationFit.project`, so that q from several pushes of one object
lines up:

- q = 0 at the reference pose (``reference``, default the first usable pose);
- prismatic q is the signed distance along ``direction`` [m], revolute q the
  angle about ``axis`` by the right-hand rule [rad], in (−π, π];
- sign: with ``axis_hint``, the direction or axis points to the same side as
  the hint; without, it is oriented so that the inlier poses' mean q is ≥ 0
  (the data lie on the positive side of the reference; the original code's
  rule).
"""

from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

from dofscout.errors import ConfigError, TrajectoryError
from dofscout.observation import JOINT_TYPES
from dofscout.perception.config import FitConfig, default_config
from dofscout.perception.fitting import ModelFit, fit_model
from dofscout.perception.likelihood import bic_probabilities
from dofscout.perception.models import PrismaticModel, RevoluteModel, RigidModel
from dofscout.perception.trajectory import clean_poses

__all__ = ["MODEL_TYPES", "ArticulationFit", "FitConfig", "default_config", "fit"]

FloatArray = NDArray[np.float64]
Model = RigidModel | PrismaticModel | RevoluteModel

#: The models compared, in the order of ties (simplest first).
MODEL_TYPES: tuple[str, str, str] = ("rigid", "prismatic", "revolute")


@dataclass(frozen=True)
class ArticulationFit:
    """The result of :func:`fit`.

    Attributes:
        joint_type: the model with the lowest BIC: "rigid", "prismatic" or
            "revolute".
        probabilities: model → probability, ∝ exp(−BIC/2), summing to 1.
        bic: model → BIC (``inf`` where a model could not be fitted).
        log_likelihood: model → penalised log-likelihood.
        model: the chosen model's parameters.
        q: shape (n,), the chosen model's joint coordinate of every input
            pose (NaN for dropped rows) [m or rad].
        q_range: (lowest, highest) q over the chosen model's inlier poses.
        residual_rms: inlier-weighted RMS position error of the chosen
            model [m].
        outlier_ratio: the chosen model's EM outlier ratio γ.
        n: number of poses used.
        models: model → its :class:`ModelFit`, for per-type projection.
    """

    joint_type: str
    probabilities: dict[str, float]
    bic: dict[str, float]
    log_likelihood: dict[str, float]
    model: Model
    q: FloatArray
    q_range: tuple[float, float]
    residual_rms: float
    outlier_ratio: float
    n: int
    models: dict[str, ModelFit] = field(repr=False)

    @property
    def axis(self) -> FloatArray | None:
        """Unit prismatic direction or revolute axis, shape (3,); ``None`` if rigid."""
        if isinstance(self.model, PrismaticModel):
            return self.model.direction
        if isinstance(self.model, RevoluteModel):
            return self.model.axis
        return None

    def joint_evidence(self) -> FloatArray:
        """P(revolute), P(prismatic) renormalised over the two, in ``JOINT_TYPES`` order.

        Returns:
            shape (2,); (0.5, 0.5) when neither has any probability.
        """
        p = np.array([self.probabilities[t] for t in JOINT_TYPES])
        s = p.sum()
        out: FloatArray = p / s if s > 0.0 else np.full(2, 0.5)
        return out

    def project(
        self,
        p_world: object,
        quat_world: object | None = None,
        *,
        joint_type: str | None = None,
    ) -> FloatArray:
        """Joint coordinate of arbitrary poses under a fitted model.

        Same reference and sign as :attr:`q`, so pushes projected separately
        share one coordinate.

        Args:
            p_world: shape (m, 3), [m].
            quat_world: shape (m, 4), scalar last, or ``None`` (positions
                only; a revolute part spinning about its own centre then has
                no measurable angle).
            joint_type: which model; default the chosen one.

        Returns:
            shape (m,), [m or rad]; NaN for non-finite rows.

        Raises:
            TrajectoryError: bad shapes, an unknown type, or a model that
                could not be fitted.
        """
        kind = self.joint_type if joint_type is None else joint_type
        if kind not in self.models:
            raise TrajectoryError(f"joint_type: {kind!r}; allowed are {', '.join(MODEL_TYPES)}")
        mf = self.models[kind]
        if mf.model is None:
            raise TrajectoryError(f"joint_type: no {kind} model could be fitted to these poses")
        return mf.project(p_world, quat_world)


def fit(
    p_world: object,
    quat_world: object | None = None,
    *,
    sigma_pos: float = 0.005,
    sigma_ori: float = 0.05,
    rng: np.random.Generator,
    config: FitConfig | None = None,
    reference: int = 0,
    axis_hint: object | None = None,
) -> ArticulationFit:
    """Fit rigid, prismatic and revolute models and select by BIC.

    Args:
        p_world: shape (n, 3), observed positions [m].
        quat_world: shape (n, 4), observed orientations, scalar last, or
            ``None`` to fit positions only.
        sigma_pos: position noise per axis [m].
        sigma_ori: orientation noise per axis [rad].
        rng: drives the sample consensus.
        config: estimator settings; default :func:`default_config`.
        reference: index of the input pose where q = 0; if that row is
            dropped, the first usable pose after it (or before, if none).
        axis_hint: shape (3,); orients the fitted direction/axis towards it.

    Returns:
        The fit; probabilities are normalised over the three models from
        their BIC with equal priors.

    Raises:
        TrajectoryError: malformed poses.
        ConfigError: a non-positive noise or bad settings.
    """
    cfg = default_config() if config is None else config
    for name, value in (("sigma_pos", sigma_pos), ("sigma_ori", sigma_ori)):
        if not (isinstance(value, int | float) and np.isfinite(value) and value > 0):
            raise ConfigError(f"{name}: {value!r}; must be a finite number > 0")
    p, quat, valid = clean_poses(p_world, quat_world)
    hint = _hint(axis_hint)
    rows = np.flatnonzero(valid)
    if not isinstance(reference, int | np.integer) or not 0 <= reference < valid.size:
        raise TrajectoryError(f"reference: {reference!r}; must be an index below {valid.size}")
    after = np.flatnonzero(rows >= reference)
    ref = int(after[0]) if after.size else rows.size - 1
    fits: dict[str, ModelFit] = {}
    with np.errstate(all="ignore"):
        for kind in MODEL_TYPES:
            fits[kind] = fit_model(
                kind,
                p,
                quat,
                rng=rng,
                sigma_pos=float(sigma_pos),
                sigma_ori=float(sigma_ori),
                reference=ref,
                axis_hint=hint,
                config=cfg,
            )
    bics = np.array([fits[k].bic for k in MODEL_TYPES])
    probs = bic_probabilities(bics)
    best = MODEL_TYPES[int(np.argmin(bics))]
    chosen = fits[best]
    if chosen.model is None:  # pragma: no cover - rigid always fits one pose or more
        raise TrajectoryError("no model could be fitted")
    q_full = np.full(valid.size, np.nan)
    q_full[valid] = chosen.q
    return ArticulationFit(
        joint_type=best,
        probabilities={k: float(v) for k, v in zip(MODEL_TYPES, probs, strict=True)},
        bic={k: fits[k].bic for k in MODEL_TYPES},
        log_likelihood={k: fits[k].log_likelihood for k in MODEL_TYPES},
        model=chosen.model,
        q=q_full,
        q_range=chosen.q_range,
        residual_rms=chosen.residual_rms,
        outlier_ratio=chosen.outlier_ratio,
        n=int(p.shape[0]),
        models=fits,
    )


def _hint(axis_hint: object | None) -> FloatArray | None:
    if axis_hint is None:
        return None
    try:
        h = np.asarray(axis_hint, dtype=np.float64).reshape(-1)
    except (TypeError, ValueError) as exc:
        raise TrajectoryError(f"axis_hint: not numeric ({exc})") from exc
    norm = float(np.linalg.norm(h)) if h.size == 3 else 0.0
    if h.size != 3 or not np.isfinite(norm) or norm == 0.0:
        raise TrajectoryError(f"axis_hint: {axis_hint!r}; must be a finite non-zero 3-vector")
    out: FloatArray = h / norm
    return out
