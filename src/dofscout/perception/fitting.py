"""Fitting one articulation model: sample consensus, EM refinement, evaluation.

:func:`fit_model` runs the same estimator for any joint model through the
:class:`~dofscout.perception.models.JointModel` protocol;
:func:`dofscout.perception.articulation.fit` calls it once per registered
model (:data:`~dofscout.perception.models.JOINT_MODELS`). The q conventions
(reference pose, sign) are described there.

The EM's noise. The EM weighs each pose's errors by a noise sd: where the
user gives it, that one; where it is estimated ("auto"), the track's (its
wander about a smooth path in time). The track's misses what is smooth in
time: a warp of the sensor's space, noise correlated over many frames
(AR(1) ρ 0.8-0.96), a wobble. Weighed by it, a joint's EM calls the poses
off its curve by more than ~5 of those sds outliers and fits the curve to
the rest: on tracks like real recordings (``benchmarks/bench_fit_joint_files.py``,
doors under a 3-8 mm warp) up to 64 % of a door's poses, its radius
0.16 m for 0.27 m; scored on every pose about that circle, doors read as
free bodies at P = 1.0. With ``FitConfig.em_noise`` the noise becomes the
model's own once the EM has converged: the RMS of its errors over the poses
a smooth path explains (not the gross outliers), floored at the track's;
the EM goes on from there, one weighted refit a round, until the noise
changes by under 25 % (at most three rounds), then to convergence. Where
the errors are no larger than the track's noise (white noise), nothing
changes; the mixture likelihood the "white" selection scores stays at the
track's noise, so that the models' likelihoods compare. It is on by
default. It fits every joint fairly, the straight line through a door's
bowed track too, which the track's noise had fitted to a stretch of it;
that line is then a fair rival of a door, and the correlated selection
tells them apart by the bow a warp of space could give (the warp prior,
:mod:`~dofscout.perception.selection`), not by a misfit of the line. It was
off until the selection scored each channel's offset on the scored poses
and maximised the along-track likelihood's step scale between its grid
points; benchmark figures in ``benchmarks/RESULTS.md``.

The stretch of the joint the EM scores poses against
(:func:`~dofscout.perception.support.traversed_support`) covers, as well as
the inliers, the poses whose position and orientation a smooth path in time
explains and that lie on the model's whole curve or line (more likely
inliers than outliers, unclamped): a fast stretch of the push.
"""

from collections.abc import Callable
from dataclasses import dataclass
from functools import cache

import numpy as np
from numpy.typing import NDArray

from dofscout.errors import TrajectoryError
from dofscout.perception.config import FitConfig
from dofscout.perception.kernels import beyond_support, passing_poses
from dofscout.perception.likelihood import (
    bic,
    latent_occam_factor,
    latent_weight,
    responsibilities,
)
from dofscout.perception.models import JointModel
from dofscout.perception.models.base import Errors
from dofscout.perception.rotations import quat_normalize
from dofscout.perception.scoring import Evaluation, Scorer
from dofscout.perception.support import Support, traversed_support

__all__ = ["ModelFit", "fit_model"]

FloatArray = NDArray[np.float64]
BoolArray = NDArray[np.bool_]
IntArray = NDArray[np.intp]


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
        noise: the position and orientation noise sds the EM weighed the
            errors by at the end [m, rad]: the track's, or the model's own
            where :func:`fit_model` estimated it.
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
    noise: tuple[float, float] = (np.nan, np.nan)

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
    estimate_noise: tuple[bool, bool] = (False, False),
    gross: BoolArray | None = None,
    cover: "Callable[[IntArray], BoolArray] | None" = None,
) -> ModelFit:
    """Fit one model to usable poses p shape (m, 3), quat shape (m, 4) or ``None``.

    Sample consensus (``model_type.best_hypothesis``), then EM with the
    model's own refit, then its canonical frame. A model without a joint
    coordinate (``joint_coordinate`` false: a free body) reports q and its
    range as NaN. ``estimate_noise`` (position, orientation): the EM goes on
    at the model's own noise (the module docstring); ``gross`` shape (m,):
    the poses no smooth path in time explains, left out of that noise;
    ``cover``: which of some poses (indices) the traversed stretch may
    cover (:func:`~dofscout.perception.support.traversed_support`).
    """
    n = p.shape[0]
    with_ori = quat is not None
    cfg = config
    sac = Scorer(
        sigma_pos, sigma_ori, with_ori=with_ori, penalty=cfg.outlier_penalty,
        em_iter=cfg.sac_em_iterations, em_tol=0.01,
    )  # fmt: skip

    @cache
    def scorer(noise: tuple[float, float]) -> Scorer:
        return Scorer(
            noise[0], noise[1], with_ori=with_ori, penalty=cfg.outlier_penalty,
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

    errors = _RecentErrors(p, quat)

    def evaluate(m: JointModel, inlier: BoolArray | None, noise: tuple[float, float]) -> Evaluation:
        e_p, e_o, q = errors(m)
        occam = 1.0
        if m.dof > 0 and (inlier is not None or marginal):
            periodic = m.periodic
            sq = m.q_sigma(sigma_pos=noise[0], sigma_ori=noise[1], with_ori=with_ori)
            chosen = np.ones(n, dtype=bool) if inlier is None else inlier
            support = _covering(
                traversed_support(q, chosen, sq, periodic=periodic), q, chosen, sq, periodic,
                cover, lambda i: _passing(i, q, periodic, scorer(noise), e_p, e_o),
            )  # fmt: skip
            if support is not None and inlier is not None and clamp:
                e_p, e_o = m.clamped_errors(p, quat, q, support)
            if marginal:
                occam = latent_occam_factor(_support_width(support, q, sq, periodic), sq)
        ll, gamma, ratio = scorer(noise).mixture(e_p, e_o, occam)
        return Evaluation(m, float(ll), float(gamma), ratio)

    steps = cfg.lsq_max_nfev if with_ori else cfg.lsq_max_nfev_positions
    track = (sigma_pos, sigma_ori)
    cur = evaluate(model, None, track)
    if clamp:  # the first inlier set comes from the unclamped fit
        cur = evaluate(model, cur.inlier(), track)
    if not with_ori:
        cur = _better_start(
            cur, p, steps, lambda m: evaluate(m, cur.inlier() if clamp else None, track)
        )
    em = _EM(p, quat, evaluate, steps, cfg.refine_iterations, clamp, errors)
    cur = em.refine(cur, track)
    ll, noise = cur.ll, track
    if any(estimate_noise):
        use = np.ones(n, dtype=bool) if gross is None or gross.all() else ~gross
        estimate = (estimate_noise[0], estimate_noise[1] and with_ori)
        at_track = cur
        cur, noise = em.own_noise(cur, track, estimate, use)
        if cur is not at_track:  # the mixture likelihood ("white" selection's) at the track's noise
            ll = evaluate(cur.model, cur.inlier() if clamp else None, track).ll
    model, gamma = cur.model, cur.gamma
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
        noise=noise,
    )


class _RecentErrors:
    """``model.errors(p, quat)`` of the last two models asked for, computed once each (read-only).

    The EM evaluates a model again at a new inlier set or noise (the first
    fit unclamped then clamped, each noise round's start), and a rejected
    refit comes between a model and its next evaluation.
    """

    def __init__(self, p: FloatArray, quat: FloatArray | None) -> None:
        self.p, self.quat = p, quat
        self.recent: list[tuple[JointModel, Errors]] = []

    def __call__(self, model: JointModel) -> Errors:
        for seen, out in self.recent:
            if seen is model:
                return out
        e_p, e_o, q = model.errors(self.p, self.quat)
        for a in (e_p, e_o, q):
            if a is not None:
                a.flags.writeable = False
        self.recent = [(model, (e_p, e_o, q)), *self.recent[:1]]
        return e_p, e_o, q


#: Most rounds of re-estimating the EM's noise from a model's errors.
_NOISE_ROUNDS = 3
#: The rounds stop once the noise changes by less than this factor.
_NOISE_CHANGE = 1.25


@dataclass(frozen=True)
class _EM:
    """The EM rounds of :func:`fit_model` over one model's poses."""

    p: FloatArray
    quat: FloatArray | None
    evaluate: "Callable[[JointModel, BoolArray | None, tuple[float, float]], Evaluation]"
    steps: int
    rounds: int
    clamp: bool
    errors: "Callable[[JointModel], Errors]"

    def refine(self, cur: Evaluation, noise: tuple[float, float]) -> Evaluation:
        """Weighted refits at ``noise`` until a round gains under 0.01 nats."""
        for _ in range(self.rounds):
            w = cur.weights()
            if not w.sum() > 1e-12:
                break
            candidate = cur.model.refit(self.p, self.quat, w, self.steps)
            new = self.evaluate(candidate, cur.inlier() if self.clamp else None, noise)
            if not new.ll > cur.ll:
                break
            gain = new.ll - cur.ll
            cur = new
            if gain < 1e-2:  # nats: far below any BIC difference that matters
                break
        return cur

    def own_noise(
        self,
        cur: Evaluation,
        track: tuple[float, float],
        estimate: tuple[bool, bool],
        use: BoolArray,
    ) -> tuple[Evaluation, tuple[float, float]]:
        """The EM at the model's own noise (module docstring): the fit and that noise.

        Each round sets the noise to the RMS of the model's errors over
        ``use`` (floored at ``track``, where ``estimate`` says so) and refits
        once at it; then the EM runs to convergence at the last noise.
        """
        noise = track
        for _ in range(_NOISE_ROUNDS):
            scale = _error_scale(cur.model, self.errors(cur.model), use)
            new = (
                max(track[0], scale[0]) if estimate[0] else track[0],
                max(track[1], scale[1]) if estimate[1] else track[1],
            )
            ratios = (new[0] / noise[0], new[1] / noise[1])
            if all(1.0 / _NOISE_CHANGE <= r <= _NOISE_CHANGE for r in ratios):
                break
            noise = new
            start = self.evaluate(cur.model, None, noise)
            if self.clamp:
                start = self.evaluate(cur.model, start.inlier(), noise)
            w = start.weights()
            cur = start
            if not w.sum() > 1e-12:
                break
            refit = cur.model.refit(self.p, self.quat, w, self.steps)
            cur = self.evaluate(refit, start.inlier() if self.clamp else None, noise)
        if noise == track:
            return cur, noise
        return self.refine(cur, noise), noise


def _error_scale(model: JointModel, errors: Errors, use: BoolArray) -> tuple[float, float]:
    """Per-axis RMS noise of a model's position and orientation errors over ``use`` [m, rad].

    Over the channels' count: 2 across a one-DOF joint's path or a free
    body's, 3 for a fixed part; orientations 3. ``use`` leaves out the gross
    outliers (the poses no smooth path explains). ``errors``: the model's
    errors at every pose (each pose's are its own, so these are the same
    numbers as the errors of the poses ``use`` alone).
    """
    e_p, e_o = errors[0][use], None if errors[1] is None else errors[1][use]
    c = 3.0 if model.dof == 0 else 2.0
    s_pos = float(np.sqrt((e_p**2).mean() / c)) if e_p.size else 0.0
    s_ori = float(np.sqrt((e_o**2).mean() / 3.0)) if e_o is not None and e_o.size else 0.0
    return (s_pos if np.isfinite(s_pos) else 0.0), (s_ori if np.isfinite(s_ori) else 0.0)


def _covering(  # noqa: PLR0913, PLR0917 - the support's inputs
    support: Support | None,
    q: FloatArray,
    chosen: BoolArray,
    sigma_q: float,
    periodic: bool,
    cover: "Callable[[IntArray], BoolArray] | None",
    passing: "Callable[[IntArray], BoolArray]",
) -> Support | None:
    """The support widened over the poses beyond it that ``cover`` and ``passing`` keep.

    The poses a smooth path explains, on the model's whole curve (more
    likely in than out) and along it between their neighbours in time: the
    push passing through (the module docstring). Computed only where a pose
    lies beyond the support; ``None`` (no support, or no ``cover``) as it is.
    """
    if support is None or cover is None:
        return support
    idx = _beyond(support, q, sigma_q, periodic)
    for keep in (passing, cover):  # the cheaper test first
        if not idx.size:
            return support
        idx = idx[keep(idx)]
    if not idx.size:
        return support
    near = np.zeros(q.size, dtype=bool)
    near[idx] = True
    return traversed_support(q, chosen, sigma_q, periodic=periodic, smooth=near)


def _beyond(support: Support, q: FloatArray, sigma_q: float, periodic: bool) -> IntArray:
    """Indices of the poses whose q lies beyond the outermost of those a support was taken from.

    Compiled (:func:`~dofscout.perception.kernels.beyond_support`).
    """
    mid, half = support
    return beyond_support(
        q, mid, half - 3.0 * sigma_q, periodic=periodic
    )  # traversed_support's margin


def _passing(  # noqa: PLR0913, PLR0917 - the poses' coordinates and errors
    idx: IntArray,
    q: FloatArray,
    periodic: bool,
    score: Scorer,
    e_p: FloatArray,
    e_o: FloatArray | None,
) -> BoolArray:
    """Which poses ``idx`` lie on the whole curve, q between their neighbours' in time.

    On the curve: more likely inliers than outliers by their unclamped
    errors (m² under χ² + 2λ). Between: a pose the push passes through (the
    ends: in line with the next two), not one off the track and back (an
    outlier beyond the stretch traversed is beyond its neighbours too).
    Compiled (:func:`~dofscout.perception.kernels.passing_poses`).
    """
    return passing_poses(
        idx, q, e_p, e_o, periodic=periodic, sigma_pos=score.sigma_pos,
        sigma_ori=score.sigma_ori, limit=score.threshold + 2.0 * score.penalty,
    )  # fmt: skip


def _reported(
    model_type: type[JointModel], q: FloatArray, inlier: BoolArray
) -> tuple[FloatArray, tuple[float, float]]:
    """The q and range over the inliers the fit reports: NaN without a joint coordinate."""
    if not model_type.joint_coordinate:
        return np.full(q.size, np.nan), (np.nan, np.nan)
    sel = q[inlier] if inlier.any() else q
    return q, (float(sel.min()), float(sel.max()))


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
    return float(finite.max() - finite.min()) + 6.0 * sigma_q if finite.size else 6.0 * sigma_q
