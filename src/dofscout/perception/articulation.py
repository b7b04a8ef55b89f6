"""Joint type, axis and configuration from a pose trajectory (Sturm et al. 2011).

:func:`fit` fits every registered model
(:data:`~dofscout.perception.models.JOINT_MODELS`: rigid, prismatic,
revolute and a free body) to the poses the same way — sample consensus over
minimal sets, then EM over an inlier/outlier mixture whose M-step refits
the model weighted by inlier probability — and chooses among them by a
likelihood that allows for correlated noise and smooth systematic error,
the noise levels estimated from the data (see
:mod:`dofscout.perception.selection`; the white-noise BIC of
:mod:`dofscout.perception.likelihood` is ``FitConfig(selection="white")``).
It asks each model only what the protocol
(:class:`~dofscout.perception.models.JointModel`) offers: no step depends on
which model it is.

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

import warnings
from collections.abc import Callable
from dataclasses import dataclass, field
from functools import cache

import numpy as np
from numpy.typing import NDArray

from dofscout.errors import ConfigError, TrajectoryError
from dofscout.observation import JOINT_TYPES
from dofscout.perception.config import FitConfig, default_config
from dofscout.perception.fitting import ModelFit, fit_model
from dofscout.perception.kernels import quat_mean_jit
from dofscout.perception.likelihood import bic_probabilities
from dofscout.perception.models import JOINT_MODELS, JointModel, Reading
from dofscout.perception.rotations import (
    quat_conjugate,
    quat_multiply,
    rotvec_from_quat,
)
from dofscout.perception.selection import (
    RHO_GRID,
    NoiseFit,
    NoiseProfile,
    along_track_evaluator,
    correlated_profile,
    drift_occam,
    estimate_noise,
    legendre,
    smooth_path_outliers,
    unit_interval,
)
from dofscout.perception.trajectory import TrajectoryWarning, clean_poses

__all__ = ["MODEL_TYPES", "ArticulationFit", "FitConfig", "default_config", "fit"]

FloatArray = NDArray[np.float64]
BoolArray = NDArray[np.bool_]
IntArray = NDArray[np.intp]

#: The types compared, in the order of ties (simplest first): the
#: registered models' names.
MODEL_TYPES: tuple[str, ...] = tuple(m.name for m in JOINT_MODELS)
#: The types fitted by sample consensus and EM: all of them.
JOINT_MODEL_TYPES: tuple[str, ...] = MODEL_TYPES


@dataclass(frozen=True)
class ArticulationFit:
    """The result of :func:`fit`.

    Attributes:
        joint_type: the most probable type: "rigid", "prismatic", "revolute"
            or "free".
        probabilities: type → probability, ∝ exp(−score/2), summing to 1.
        bic: type → score, −2·log of the unnormalised posterior (BIC under
            the "white" selection); ``inf`` where a model could not be fitted.
        log_likelihood: type → log-likelihood (under the "correlated"
            selection: rigid's white, the others' correlated-noise one).
        model: the chosen model's parameters (a free body's has no
            axis and no joint coordinate).
        q: shape (n,), the chosen model's joint coordinate of every input
            pose (NaN for dropped rows, and everywhere for a free body)
            [m or rad].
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
    model: JointModel
    q: FloatArray
    q_range: tuple[float, float]
    residual_rms: float
    outlier_ratio: float
    n: int
    models: dict[str, ModelFit] = field(repr=False)

    @property
    def axis(self) -> FloatArray | None:
        """Unit prismatic direction or revolute axis, shape (3,); ``None`` if rigid."""
        return self.model.joint_axis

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


def fit(  # noqa: PLR0914 - the estimator's one pipeline, read top to bottom
    p_world: object,
    quat_world: object | None = None,
    *,
    sigma_pos: float | str = "auto",
    sigma_ori: float | str = "auto",
    rng: np.random.Generator,
    config: FitConfig | None = None,
    reference: int = 0,
    axis_hint: object | None = None,
    t: object | None = None,
) -> ArticulationFit:
    """Fit rigid, prismatic, revolute and free models and choose the type.

    Args:
        p_world: shape (n, 3), observed positions [m].
        quat_world: shape (n, 4), observed orientations, scalar last, or
            ``None`` to fit positions only.
        sigma_pos: position noise per axis [m], or "auto" to estimate it
            (per model, from the data).
        sigma_ori: orientation noise per axis [rad], or "auto".
        rng: drives the sample consensus.
        config: estimator settings; default :func:`default_config`.
        reference: index of the input pose where q = 0; if that row is
            dropped, the first usable pose after it (or before, if none).
        axis_hint: shape (3,); orients the fitted direction/axis towards it.
        t: shape (n,), sample times [s], increasing; default evenly spaced.
            The correlated-noise likelihood spaces its correlation by them.

    Returns:
        The fit; probabilities over :data:`MODEL_TYPES` (see
        :mod:`dofscout.perception.selection` for how they are computed).

    Raises:
        TrajectoryError: malformed poses or times.
        ConfigError: a non-positive noise or bad settings.
    """
    cfg = default_config() if config is None else config
    fixed_pos = _sigma("sigma_pos", sigma_pos)
    fixed_ori = _sigma("sigma_ori", sigma_ori)
    p, quat, valid = clean_poses(p_world, quat_world)
    times = _times(t, valid)
    hint = _hint(axis_hint)
    rows = np.flatnonzero(valid)
    if not isinstance(reference, int | np.integer) or not 0 <= reference < valid.size:
        raise TrajectoryError(f"reference: {reference!r}; must be an index below {valid.size}")
    after = np.flatnonzero(rows >= reference)
    ref = int(after[0]) if after.size else rows.size - 1
    sp = fixed_pos if fixed_pos is not None else estimate_noise(p, times)
    so = fixed_ori if fixed_ori is not None else _orientation_noise(quat, times)
    fits = {k: ModelFit.unfitted(k, p.shape[0]) for k in MODEL_TYPES}
    gross = smooth_path_outliers(p, times)
    # the orientations' smooth path over every pose, fitted only if asked
    # (the supports' cover, the selection's refit where it scores every pose)
    smooth = cache(lambda: _smooth_orientations(quat, _mean_orientation(quat), times))
    cover = _coverable(gross, None if quat is None else smooth)
    estimated = (cfg.em_noise and fixed_pos is None, cfg.em_noise and fixed_ori is None)
    with np.errstate(all="ignore"):
        for registered in JOINT_MODELS:
            model_type = registered.configured(cfg)
            if model_type is None:
                continue
            fits[model_type.name] = fit_model(
                model_type, p, quat, rng=rng, sigma_pos=sp, sigma_ori=so, reference=ref,
                axis_hint=hint, config=cfg,
                estimate_noise=estimated, gross=gross, cover=cover,
            )  # fmt: skip
        if cfg.selection == "white":
            bics = np.array([fits[k].bic for k in MODEL_TYPES])
            lls = {k: fits[k].log_likelihood for k in MODEL_TYPES}
        else:
            bics, lls = _correlated_scores(
                fits, p, quat, times, gross, smooth_all=smooth, fixed_pos=fixed_pos,
                fixed_ori=fixed_ori, config=cfg,
            )  # fmt: skip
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
        bic={k: float(b) for k, b in zip(MODEL_TYPES, bics, strict=True)},
        log_likelihood={k: float(lls[k]) for k in MODEL_TYPES},
        model=chosen.model,
        q=q_full,
        q_range=chosen.q_range,
        residual_rms=chosen.residual_rms,
        outlier_ratio=chosen.outlier_ratio,
        n=int(p.shape[0]),
        models=fits,
    )


def _sigma(name: str, value: object) -> float | None:
    if isinstance(value, str) and value == "auto":
        return None
    if not (isinstance(value, int | float) and np.isfinite(value) and value > 0):
        raise ConfigError(f"{name}: {value!r}; must be a finite number > 0 or 'auto'")
    return float(value)


def _times(t: object | None, valid: BoolArray) -> FloatArray:
    if t is None:
        return np.flatnonzero(valid).astype(np.float64)
    try:
        arr = np.asarray(t, dtype=np.float64).reshape(-1)
    except (TypeError, ValueError) as exc:
        raise TrajectoryError(f"t: not numeric ({exc})") from exc
    if arr.size != valid.size:
        raise TrajectoryError(f"t: {arr.size} times for {valid.size} poses; must match")
    out = arr[valid]
    if not np.all(np.isfinite(out)) or np.any(np.diff(out) < 0.0):
        raise TrajectoryError("t: times must be finite and non-decreasing")
    return _spread_ties(out)


def _spread_ties(t: FloatArray) -> FloatArray:
    """Times with each run of equal stamps spread evenly up to the next stamp, warned of.

    A sensor that stamps to the millisecond, or re-sends a frame, repeats a
    time. Left equal, the AR(1) noise model reads two poses at one instant
    as one error seen twice (ρ^0 = 1), so any motion between them is
    impossible noise: a 40 cm drawer stroke with one repeated stamp came out
    rigid at P = 1.0.
    """
    dt = np.diff(t)
    if t.size < 2 or np.all(dt > 0.0):
        return t
    positive = dt[dt > 0.0]
    last_step = float(np.median(positive)) if positive.size else 1.0
    out = t.copy()
    starts = np.flatnonzero(np.concatenate([[True], dt > 0.0]))
    ends = np.append(starts[1:], t.size)
    for a, b in zip(starts.tolist(), ends.tolist(), strict=True):
        if b - a > 1:
            step = (t[b] - t[a] if b < t.size else last_step) / (b - a)
            out[a:b] = t[a] + step * np.arange(b - a)
    warnings.warn(
        f"t: {int(np.sum(dt == 0.0))} repeated timestamps; each run of equal times is "
        "spread evenly up to the next time",
        TrajectoryWarning,
        stacklevel=4,
    )
    return out


def _orientation_noise(quat: FloatArray | None, times: FloatArray) -> float:
    if quat is None:
        return 0.05
    rel = rotvec_from_quat(quat_multiply(quat, quat_conjugate(quat[0])))
    return max(estimate_noise(rel, times), 1e-3)


def _across_profiles(  # noqa: PLR0913 - the reading's parts
    r: Reading,
    q: FloatArray | None,
    extent: float,
    *,
    tk: FloatArray,
    config: FitConfig,
    noise: tuple[float | None, float | None],
    rho: FloatArray,
    groups: tuple[bool, bool] = (True, True),
) -> tuple[NoiseProfile | None, NoiseProfile | None]:
    """The profiles over ρ of a reading's position and orientation channels, warped along ``q``.

    ``groups`` says which of the two to compute (``None`` for the other).
    """
    # the last column of the drift is slow drift in time, whose prior is
    # tighter than a warp's (a push at constant speed is not drift, nor is a
    # door's steady turn a drift of the sensor's orientation); the others are
    # a warp along the track (a function of where the body is), which bows a
    # track by ∝ its length² and turns its orientation by ∝ its length; a
    # body that does not move has drift in time only
    drift = legendre(unit_interval(tk), 1)
    if q is not None:
        drift = np.column_stack([legendre(unit_interval(q), 3), drift])
    span = min(1.0, extent / config.warp_span)
    scale = np.full(drift.shape[1], span**2)
    scale[-1] = config.drift_scale_time / max(config.drift_scale_pos, 1e-12)
    scale_o = np.full(drift.shape[1], span)
    scale_o[-1] = config.drift_scale_time_ori / max(config.drift_scale_ori, 1e-12)
    # each channel's offset is the geometry's (the line's offset across it, a
    # circle's radius and height, the fixed orientation), which the model
    # counts among its parameters: it is profiled out on the scored poses with
    # the drift, not left at the EM's. The drift basis has no constant, and a
    # geometry fitted to the poses has already taken the mean of a warp's bow
    # off its residuals: without the offset the drift could not absorb the bow,
    # and a drawer's line paid its warp's mean as noise (a 35 cm drawer under
    # a 4 mm warp: its line 0.85 mm off the scored poses' mean, 1.6 mm of
    # noise at ρ 0 where its circle of 2.75 m had 0.6 mm). A free path's
    # basis is left as it is: with a constant, that path (charged ½·log n a
    # coefficient) outscored doors' circles, and on the fit-joint file set
    # doors read as free bodies at P > 0.9 (confident errors 4/1/4/3 -> 9/4/7/5).
    # The orientation channels keep theirs too: with an offset, a fixed part's
    # revolute reading (1 cm and 0.02 rad white noise, 10 % gross outliers)
    # gained its fixed orientation refitted to the scored poses and read as a
    # door at P = 1.0 (test_selection's fixed parts with gross outliers, 1 of 80)
    offset = np.ones((tk.size, 1)) if r.fixed is None else r.fixed
    pos_fits = ori_fits = None
    if groups[0]:
        pos_fits = correlated_profile(
            r.pos, tk, drift=drift * scale, tau=config.drift_scale_pos, fixed=offset,
            sigma=noise[0], rho_grid=rho,
        )  # fmt: skip
    if r.ori is not None and groups[1]:
        ori_fits = correlated_profile(
            r.ori, tk, drift=drift * scale_o, tau=config.drift_scale_ori, fixed=r.fixed,
            sigma=noise[1], rho_grid=rho, sigma_range=(1e-5, 1.0),
        )  # fmt: skip
    return pos_fits, ori_fits


def _best(fits: NoiseProfile) -> NoiseFit:
    return fits.at(fits.best())


#: A twin reading's share of the position in its angle, and the profiles of
#: its channels that do not hold the twin's difference (position, orientation;
#: ``None`` for the group that does).
Shared = tuple[float, tuple[NoiseProfile | None, NoiseProfile | None]]


def _twin_weights(  # noqa: PLR0913 - the readings and the likelihood's settings
    readings: tuple[Reading, ...],
    *,
    tk: FloatArray,
    config: FitConfig,
    noise: tuple[float | None, float | None],
    rho: FloatArray,
) -> list[Shared | None]:
    """The weights of a model's twin readings (by position and by twist), shared by both.

    The position's noise comes from the channels of the reading by position
    that do not hold the difference of the two angles (axial and radial),
    the twist's from those of the reading by twist (the orientation about
    axes ⊥ the joint's): both readings then weigh the two alike, and these
    profiles are the readings' own, computed once.
    """
    out: list[Shared | None] = [None] * len(readings)
    by_pos = [i for i, r in enumerate(readings) if r.twin is not None and not r.twist]
    by_twist = [i for i, r in enumerate(readings) if r.twin is not None and r.twist]
    if len(by_pos) != 1 or len(by_twist) != 1:
        return out
    rp, rt = readings[by_pos[0]], readings[by_twist[0]]
    pos_fits = _across_profiles(
        rp, rp.q, rp.extent, tk=tk, config=config, noise=noise, rho=rho, groups=(True, False)
    )[0]
    ori_fits = _across_profiles(
        rt, rt.q, rt.extent, tk=tk, config=config, noise=noise, rho=rho, groups=(False, True)
    )[1]
    if pos_fits is None or ori_fits is None:
        return out
    info_p = (rp.combined / _best(pos_fits).sigma) ** 2
    info_o = 1.0 / _best(ori_fits).sigma ** 2
    w_pos = info_p / (info_p + info_o)
    out[by_pos[0]] = (w_pos, (pos_fits, None))
    out[by_twist[0]] = (w_pos, (None, ori_fits))
    return out


def _reading_loglik(  # noqa: PLR0913, PLR0917 - the reading and the likelihood's settings
    r: Reading,
    tk: FloatArray,
    config: FitConfig,
    noise: tuple[float | None, float | None],
    rho: FloatArray,
    shared: Shared | None = None,
) -> tuple[float, NoiseFit, NoiseFit | None]:
    """Correlated-noise log-likelihood of a model's reading, its motion and prior.

    ``shared`` is a twin reading's part of :func:`_twin_weights`.
    """
    if shared is not None and r.twin is not None and r.q is not None:
        w_pos, (pos_fits, ori_fits) = shared
        radius = r.combined
        angle = r.q + (w_pos if r.twist else 1.0 - w_pos) * r.twin
        extent = float(angle.max() - angle.min()) * radius
        again = _across_profiles(
            r, angle, extent, tk=tk, config=config, noise=noise, rho=rho,
            groups=(r.twist, not r.twist),
        )  # fmt: skip
        pos_fits, ori_fits = (again[0], ori_fits) if r.twist else (pos_fits, again[1])
        assert pos_fits is not None and ori_fits is not None  # noqa: S101 - both computed
        return _scored(r, angle if r.twist else angle * radius, (w_pos, 1.0 - w_pos), pos_fits,
                       ori_fits, tk=tk, config=config, noise=noise)  # fmt: skip
    pos_fits, ori_fits = _across_profiles(
        r, r.q, r.extent, tk=tk, config=config, noise=noise, rho=rho
    )
    assert pos_fits is not None  # noqa: S101 - both groups asked for
    coordinate, weights = r.along, None
    if r.twin is not None and r.q is not None and ori_fits is not None:
        # the angle measured twice (Reading.twin): the coordinate along the
        # joint is the two readings weighed by their information under the
        # noise the channels across give (a noisy twist, an outlier's or a
        # wobble's, weighs little), and the warp of the channels that hold
        # their difference (the twist's, or the tangential position's) is a
        # function of it; the other channels are independent of the angle's
        # noise and keep theirs
        radius = r.combined
        info_p = (radius / _best(pos_fits).sigma) ** 2
        info_o = 1.0 / _best(ori_fits).sigma ** 2
        w_pos = info_p / (info_p + info_o)
        angle = r.q + (w_pos if r.twist else 1.0 - w_pos) * r.twin
        coordinate = angle if r.twist else angle * radius
        extent = float(angle.max() - angle.min()) * radius
        again = _across_profiles(
            r, angle, extent, tk=tk, config=config, noise=noise, rho=rho,
            groups=(r.twist, not r.twist),
        )  # fmt: skip
        if r.twist and again[0] is not None:
            pos_fits = again[0]
        elif again[1] is not None:
            ori_fits = again[1]
        weights = (w_pos, 1.0 - w_pos)
    return _scored(r, coordinate, weights, pos_fits, ori_fits, tk=tk, config=config, noise=noise)


def _scored(  # noqa: PLR0913 - the reading's parts
    r: Reading,
    coordinate: FloatArray | None,
    weights: tuple[float, float] | None,
    pos_fits: NoiseProfile,
    ori_fits: NoiseProfile | None,
    *,
    tk: FloatArray,
    config: FitConfig,
    noise: tuple[float | None, float | None],
) -> tuple[float, NoiseFit, NoiseFit | None]:
    """A reading's log-likelihood from its channels' profiles and its coordinate along the joint.

    ``noise`` is the σ given for positions and orientations (``None``: estimated).
    """
    pos = _best(pos_fits)
    ori = None if ori_fits is None else _best(ori_fits)
    along = 0.0
    if coordinate is not None:
        by_twist = r.twist and ori_fits is not None
        own = noise[1 if by_twist else 0] is None and config.own_along_correlation
        if by_twist:
            assert ori_fits is not None  # noqa: S101 - by_twist says so
            ori, along = _along_noise(r, coordinate, weights, tk, config, ori_fits, pos, own=own)
        else:
            pos, along = _along_noise(r, coordinate, weights, tk, config, pos_fits, ori, own=own)
        if own:
            # the coordinate's own ρ is one more noise parameter, which a
            # fixed part (nothing along a joint) does not have: charged
            # ½·log n like the others, else moving models gained it for
            # nothing and fixed parts read as drawers (bench_articulation,
            # "all" condition, fixed parts by position: 0.96 -> 0.88 at
            # seed 0 and 0.92 at seed 1 without the charge, 1.0 with it)
            along -= 0.5 * float(np.log(max(tk.size, 2)))
    ll = pos.loglik + (r.prior if config.radius_prior else 0.0) + along + r.log_jacobian
    if r.fixed is not None:
        ll -= _path_charge(r.fixed, tk, config.drift_scale_pos, pos, r.pos)
    if ori is not None:
        ll += ori.loglik
        if r.fixed is not None and r.ori is not None:
            ll -= _path_charge(r.fixed, tk, config.drift_scale_ori, ori, r.ori)
    return ll, pos, ori


def _along_noise(  # noqa: PLR0913, PLR0917 - the reading's parts
    r: Reading,
    coordinate: FloatArray,
    weights: tuple[float, float] | None,
    tk: FloatArray,
    config: FitConfig,
    fits: NoiseProfile,
    other: NoiseFit | None,
    *,
    own: bool,
) -> tuple[NoiseFit, float]:
    """The noise of the channels across the joint and the coordinate along it, and their likelihood.

    The coordinate along the joint carries the sensor's noise as the
    channels across it do (the position's, or the orientation's read by
    twist): its σ is theirs. Its correlation is its own (``own``, where σ is
    estimated): the walk (:func:`~dofscout.perception.selection.along_track_loglik`)
    fits no push exactly (eased, paused, jerky), and what it misses is
    smooth in time, so the coordinate's residuals are correlated beyond the
    sensor's. Shared, that misfit set the noise of every channel: the
    along-track likelihood rose by 10 nats from ρ 0.7 to 0.97 and drew a
    door's noise there (σ 4.4 mm, where its channels across wanted ρ 0.8,
    σ 1.8 mm, AR(1) 2.5 mm ρ 0.9 in truth), and there the circle's bow no
    longer beat a line's (P(door) 0.38; bench_articulation's realistic
    conditions at seed 1, ar_0.9 and drift_wobble_offset doors by position
    0.91 and 0.89 on the identifiable ones, 1.0 and 1.0 with the
    coordinate's own ρ). So the channels across take their best noise, and
    the coordinate its best ρ at their σ; that ρ is one more parameter,
    which :func:`_scored` charges ½·log n. The inflated noise had also
    kept some drawers prismatic whose warp bows their track like a door of
    radius 1-1.5 m (30-36 cm strokes bowed 5-10 mm), which no rule can tell
    from such a door: at the channels' own noise they read as doors (the
    trade is in benchmarks/RESULTS.md). With σ given (``own`` false) the
    noise is the maximum of their summed likelihood over ``fits``' ρ, as it
    was (a search from the channels' best ρ up or down while the sum rose
    stopped at local maxima).

    ``fits`` is the across channels' profile over ρ
    (:func:`~dofscout.perception.selection.correlated_profile`); the
    along-track likelihood (a Kalman filter over the track) is evaluated at
    each of its candidate noises in one compiled pass. ``other`` is the best
    noise of the other channel group (the orientation's read by position,
    the position's read by twist), or ``None``; ``weights`` are the
    position's and the twist's shares in a coordinate that combines them
    (its noise is then w_p²·σp² + w_o²·(R·σo)², in metres along the arc), or
    ``None``.

    Returns:
        The chosen noise of ``fits`` and the along-track log-likelihood there.
    """
    tau_t = config.drift_scale_ori if r.twist else config.drift_scale_time
    along = along_track_evaluator(coordinate, tk, drift_scale=tau_t, smooth=config.smooth_motion)
    # the candidates are the profile's; the other group's noise is its best
    other_sigma = np.full(fits.sigma.size, np.nan if other is None else other.sigma)
    sigma_pos, sigma_ori = (other_sigma, fits.sigma) if r.twist else (fits.sigma, other_sigma)
    if weights is not None:
        sigma = np.hypot(weights[0] * sigma_pos, weights[1] * r.combined * sigma_ori)
        if r.twist:
            sigma = sigma / r.combined
    else:
        sigma = sigma_ori if r.twist else sigma_pos
    if own:
        best = fits.best()
        a_ll = along(np.full(fits.rho.size, sigma[best]), fits.rho)[0]
        return fits.at(best), float(np.max(a_ll))
    a_ll = along(sigma, fits.rho)[0]
    best = int(np.argmax(a_ll + fits.loglik))
    return fits.at(best), float(a_ll[best])


def _path_charge(
    path: FloatArray, tk: FloatArray, tau: float, noise: NoiseFit, channels: FloatArray
) -> float:
    """What a reading's unpenalised path coefficients owe beyond their ½·log n [nats].

    A free body's path is charged ½·log n a coefficient, the Occam factor
    of a prior only about σ·√(n/λ) wide, while a joint pays the warp's
    factor under its prior τ (:func:`~dofscout.perception.selection.drift_occam`)
    for a bow the free path takes for nothing: the free path spans the warp's
    basis. At low noise over a long track the warp's factor is the larger,
    and a straight drawer read as a free body (white 1 mm noise, 43-49 cm
    strokes). A free path bends at least as much as a warp of the sensor's
    space, so each coefficient pays at least the factor of a warp coefficient
    under the full prior τ, in every channel.
    """
    if not tau > 0.0:
        return 0.0
    per = drift_occam(path, tk, tau=tau, sigma=noise.sigma, rho=noise.rho)
    half_log_n = 0.5 * float(np.log(max(tk.size, 2)))
    return float(channels.shape[1] * np.sum(np.maximum(per - half_log_n, 0.0)))


def _correlated_scores(  # noqa: PLR0914 - one pass over the models
    fits: dict[str, ModelFit],
    p: FloatArray,
    quat: FloatArray | None,
    times: FloatArray,
    gross: BoolArray,
    *,
    smooth_all: Callable[[], FloatArray],
    fixed_pos: float | None,
    fixed_ori: float | None,
    config: FitConfig,
) -> tuple[FloatArray, dict[str, float]]:
    """The scores of :mod:`~dofscout.perception.selection` as −2·log score, and log-likelihoods.

    ``smooth_all``: :func:`_smooth_orientations` of every pose (computed once, if asked).
    """
    n_all = p.shape[0]
    models = {k: m for k, f in fits.items() if (m := f.model) is not None}
    joints = [k for k, m in models.items() if m.dof > 0 and m.joint_coordinate]
    # every model is scored on the same poses: all but those that neither the
    # best one-DOF joint nor a smooth path explains, so that a model pays for
    # the poses it calls outliers unless they are gross
    keep = ~gross
    if joints:
        # the joint whose errors are least (its EM's noise, then its outliers)
        keep |= fits[min(joints, key=lambda k: (fits[k].noise[0], fits[k].outlier_ratio))].inlier
    # a frame the sensor repeated is not a new measurement (and would read
    # as noise correlated at lag one)
    repeat = np.zeros(n_all, dtype=bool)
    repeat[1:] = np.all(p[1:] == p[:-1], axis=1)
    if quat is not None:
        repeat[1:] &= np.all(quat[1:] == quat[:-1], axis=1)
    if np.count_nonzero(keep & ~repeat) >= 3:
        keep &= ~repeat
    if np.count_nonzero(keep) < 3:
        keep = np.ones(n_all, dtype=bool)
    pk, qk, tk = p[keep], None if quat is None else quat[keep], times[keep]
    n = pk.shape[0]
    log_n = float(np.log(max(n, 2)))
    rho = RHO_GRID[config.max_correlation + 1e-12 >= RHO_GRID]
    # a fixed orientation (and the rigid position) at their estimates on the
    # scored poses, so that models differ only where their motion does
    r_mean = None if qk is None else quat_mean_jit(qk, np.ones(n))
    # each model's noise (σ and ρ per channel group) is its own maximum-
    # likelihood estimate (or σ as given): with the motion itself smooth in
    # every moving model (a random walk with drift along the joint), no
    # model gains by reading structure as noise that another reads as motion;
    # a model read several ways (a revolute one with orientations: its angle
    # from the position or from the twist) counts its best reading
    noise = (fixed_pos, fixed_ori)
    lls = {k: -np.inf for k in MODEL_TYPES}
    scores = {k: -np.inf for k in MODEL_TYPES}
    best: dict[str, tuple[Reading, NoiseFit, NoiseFit | None]] = {}
    smooth = (  # only where a refit needs it; every pose's, where every pose is scored
        smooth_all if n == n_all else cache(lambda: _smooth_orientations(qk, r_mean, tk))
    )
    for kind, model in models.items():
        for geometry in _scored_geometries(model, fits[kind].inlier[keep], pk, qk, smooth):
            found = _best_reading(
                geometry.selection_readings(pk, qk, tk, r_mean), tk=tk, config=config,
                noise=noise, rho=rho,
            )  # fmt: skip
            if found is not None and found[0] > lls[kind]:
                ll, reading, pos_noise, ori_noise = found
                lls[kind], scores[kind] = ll, ll - 0.5 * reading.k * log_n
                best[kind] = (reading, pos_noise, ori_noise)
    for kind, model in models.items():
        # a family that holds a simpler model as its flat limit (circles as
        # flat as one likes hold the line) explains the track at least as well
        # as that model, weighted by the prior mass of the members the data
        # cannot tell from it; the fitted member alone would charge the family
        # its full parameter count where its curvature is not resolved
        # (the bend and turn resolved: twice the standard error of a bow or
        # a turn under the simpler model's own AR(1) noise, or what its warp
        # and drift priors would absorb)
        limit = model.flat_limit
        if limit is None or limit not in best or not config.radius_prior:
            continue
        reading, pos_noise, ori_noise = best[limit]
        span = min(1.0, reading.extent / config.warp_span)
        bend = float(np.hypot(_resolved(pos_noise, n), config.drift_scale_pos * span**2))
        turn = None
        if ori_noise is not None:
            absorbed = float(np.hypot(config.drift_scale_ori * span, config.drift_scale_time_ori))
            turn = float(np.hypot(_resolved(ori_noise, n), absorbed))
        flat = scores[limit] + model.flat_log_mass(reading.extent, bend, turn)
        if model.resolved_from_flat(reading.extent, bend, turn):
            # the fitted member's score stands for the members that bend
            # resolvably, the flat region for the rest: the two add
            scores[kind] = float(np.logaddexp(scores[kind], flat))
        else:
            scores[kind] = max(scores[kind], flat)
    out = np.array([-2.0 * scores[k] for k in MODEL_TYPES])
    return out, lls


def _best_reading(
    readings: tuple[Reading, ...],
    *,
    tk: FloatArray,
    config: FitConfig,
    noise: tuple[float | None, float | None],
    rho: FloatArray,
) -> tuple[float, Reading, NoiseFit, NoiseFit | None] | None:
    """A model's best reading: its log-likelihood, the reading, its noise; ``None`` without."""
    shared = _twin_weights(readings, tk=tk, config=config, noise=noise, rho=rho)
    out: tuple[float, Reading, NoiseFit, NoiseFit | None] | None = None
    for reading, twin in zip(readings, shared, strict=True):
        ll, pos_noise, ori_noise = _reading_loglik(reading, tk, config, noise, rho, twin)
        if out is None or ll > out[0]:
            out = (ll, reading, pos_noise, ori_noise)
    return out


def _coverable(
    gross: BoolArray, smooth: Callable[[], FloatArray] | None
) -> Callable[[IntArray], BoolArray]:
    """Which of some poses (indices) a smooth path in time explains, position and orientation.

    The joints' traversed stretch may cover them (``fit_model``'s
    ``cover``); ``smooth``: :func:`_smooth_orientations` of every pose,
    called only if asked, or ``None`` without orientations.
    """

    def cover(idx: IntArray) -> BoolArray:
        out: BoolArray = ~gross[idx]
        if smooth is not None and out.any():
            out &= smooth()[idx] > 0
        return out

    return cover


def _mean_orientation(quat: FloatArray | None) -> FloatArray | None:
    """The orientations' mean (:func:`~dofscout.perception.kernels.quat_mean_jit`), or ``None``."""
    return None if quat is None else quat_mean_jit(quat, np.ones(quat.shape[0]))


def _smooth_orientations(
    quat: FloatArray | None, mean: FloatArray | None, t: FloatArray
) -> FloatArray:
    """1 for the poses whose orientation a smooth path in time explains, 0 for gross outliers.

    The weights of :func:`_scored_geometries`' refit, shape (n,): a gross
    outlier's orientation is random (all 1 without orientations).
    """
    if quat is None or mean is None:
        return np.ones(t.size)
    rel = rotvec_from_quat(quat_multiply(quat, quat_conjugate(mean)))
    out: FloatArray = (~smooth_path_outliers(rel, t)).astype(np.float64)
    return out


def _scored_geometries(
    model: JointModel,
    inlier: BoolArray,
    p: FloatArray,
    quat: FloatArray | None,
    weights: Callable[[], FloatArray],
) -> tuple[JointModel, ...]:
    """The joint geometries the selection reads: the EM's and, where it left poses out, a refit.

    With orientations the EM weighs each pose's orientation error under a
    noise scale from the track's wander about a smooth path in time, which a
    wobble of the part and noise correlated over many frames exceed: in the
    benchmark's "all" condition (AR(1) 2.5 mm ρ 0.95, 1.5° wobble, 3 cm
    marker offset, 3-10 mm warp) it called 36-65 % of a drawer's poses and
    48-66 % of a door's outliers and fitted the joint to stretches of the
    track, a drawer's line 5-12° and a door's axis 9-18° off (the scored
    poses' principal line 0.5-2.4° off); scored on all the poses about that
    geometry, drawers lost to free paths and doors, doors to drawers. Where
    the EM, with orientations, called any of the scored poses ``inlier``
    (shape (n,)) an outlier, a joint is also read at one step of its refit
    with the scored poses weighed ``weights()`` (shape (n,): 1 where a smooth path
    explains the orientation, 0 for a gross outlier's random one; a line's
    refit is its exact principal axis, a circle's one Levenberg–Marquardt
    step from the EM's), the way the rigid and free models are read at
    their estimates on the scored poses, and its best reading counts. An
    exact refit (a line's) is the best geometry of those poses and replaces
    the EM's: on 80 realistic tracks seen with orientations the EM's line
    never scored more than 0.05 nats above it, and 100-300 nats below it on
    half of them. A circle refitted to convergence (five
    steps) fitted free bodies' slides and turns better than their free
    paths, which pay ½·log n for 34 coefficients: 6-16 % of the free
    bodies seen with orientations read as doors. Positions only, the EM's
    inliers are decided by the positions themselves and are kept.
    """
    if quat is None or model.dof == 0 or not model.joint_coordinate or bool(np.all(inlier)):
        return (model,)
    w = weights()
    if not w.sum() >= 3.0:
        return (model,)
    refit = model.refit(p, quat, w, 1)
    return (refit,) if model.exact_refit else (model, refit)


def _resolved(noise: NoiseFit, n: int) -> float:
    """Twice the standard error of a smooth offset under AR(1) noise over n samples."""
    n_eff = max(n * (1.0 - noise.rho) / (1.0 + noise.rho), 1.0)
    return 2.0 * noise.sigma / float(np.sqrt(n_eff))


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
