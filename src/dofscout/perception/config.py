"""Settings of the articulation estimator."""

from dataclasses import dataclass

import numpy as np

from dofscout.errors import ConfigError
from dofscout.perception.likelihood import COMPLEXITY_SCHEMES

__all__ = ["SELECTIONS", "FitConfig", "default_config"]

#: Type-selection rules of :attr:`FitConfig.selection`.
SELECTIONS: tuple[str, ...] = ("correlated", "white")


@dataclass(frozen=True)
class FitConfig:
    """Settings of the estimator.

    Attributes:
        sac_iterations: minimal-set hypotheses drawn per model.
        sac_em_iterations: EM iterations when scoring hypotheses.
        refine_iterations: most EM rounds of refitting the best hypothesis;
            they stop early once a round gains less than 0.01 nats.
        em_max_iterations: most EM iterations for the final outlier ratio.
        em_tol: the final EM stops when γ moves less than this.
        outlier_penalty: λ, nats charged per expected outlier.
        lsq_max_nfev: most Levenberg–Marquardt steps per revolute refit (per
            EM round) when orientations are fitted; fewer once a step gains
            less than 1e-9 of the cost. The residual includes the twist
            about the axis, as the likelihood does, so a step does not lower
            the likelihood. On the articulation benchmark (50 trials a
            condition) 5 steps fit doors as well as 3 (seeds 0 and 1) and as
            7, 10 or 30 (seed 0), and fit drawers faster than 3 (fewer EM
            rounds); from 7 steps on, the better-converged circle outscored
            the line for one drawer in 50 in two conditions (seed 0), which
            then read as a door.
        lsq_max_nfev_positions: the same from positions only, where the
            residual is the likelihood's and the refit may converge: with 3
            steps a short, noisy door was left at a circle ~9 nats worse
            than its optimum, below the straight line, and read as a drawer.
        complexity: how the BIC charges a model: "sturm", the reference
            notes' k = rigid 6 / prismatic 8 / revolute 9 and 2·log n for
            each pose's latent q; "free", the models' free parameters — 3 / 4
            / 6 from positions, 6 / 7 / 9 with orientations (derived in
            :attr:`~dofscout.perception.models.JointModel.free_parameters`) — and the
            same latent charge; "bic", those and each latent q charged once
            (:func:`~dofscout.perception.likelihood.latent_weight`);
            "laplace", the free parameters plus the two ends of the
            traversed range, and each latent q integrated out of the
            likelihood instead of charged
            (:func:`~dofscout.perception.likelihood.latent_occam_factor`).
            The default is "laplace": on the articulation benchmark (50
            trials a condition) it is at least as accurate as "bic" in every
            condition, and it alone keeps a 5 cm drawer seen with 10 mm noise
            and orientations a drawer (the fixed log n a latent q costs under
            "bic" made 4 % of them rigid); with the notes' "sturm" counts a
            drawer reads as a door about n^-½ of the time (2ΔLL of circle
            against line is ~χ²₂ but the counts charge one log n).
        clamp_to_support: score each pose against the stretch of the line or
            circle the track traversed, not the whole of it (see
            :mod:`dofscout.perception.support`).
        selection: how the type is chosen: "correlated" (the default; AR(1)
            noise, drift, radius prior and the free model, see
            :mod:`dofscout.perception.selection`) or "white" (BIC of the
            white-noise mixture likelihood under ``complexity``; no free
            model).
        max_correlation: the highest lag-1 noise correlation the
            "correlated" selection considers; 0 reads the noise as white.
        drift_scale_pos: prior standard deviation τ of each position drift
            coefficient of the warp (a function of q) [m]; 0 turns the drift
            off. A Legendre P2 coefficient c bows a track by 1.5·c, so 4 mm
            (scaled by (0.45 / 0.5)²) gives a 45 cm track a bow of RMS
            4.9 mm, the real recordings' "about 5 mm" (5 mm: 6.1 mm, under
            which, once the EM fitted the line fairly, a 21 mm-sagitta door
            under AR(1) ρ 0.95 was as likely a warped line, P(door) 0.88-0.95).
        drift_scale_time: the same for the slow drift in time [m]; tighter,
            since a push at constant speed is also linear in time.
        drift_scale_ori: the same for orientations [rad].
        drift_scale_time_ori: the slow drift in time of orientations [rad];
            tighter than a warp's, since a door turning at a steady rate is
            also linear in time.
        warp_span: the track length [m] over which a warp reaches its full
            prior scale; a shorter track's warp coefficients are scaled by
            (length / span)² (positions) and length / span (orientations).
        radius_prior: charge a revolute model the log-normal prior of its
            radius.
        free_degree: Legendre degree of the free model's path (in the
            distance travelled along the track); 0 leaves the free model out.
        smooth_motion: the "correlated" selection reads the motion along
            the joint as an integrated random walk (its speed a random walk:
            smooth), not a random walk.
        em_noise: where the noise is estimated ("auto"), each model's EM
            weighs its errors, once converged at the track's noise, by the
            RMS of its own errors, floored at the track's
            (:mod:`~dofscout.perception.fitting`). On by default: on the
            fit-joint file set (``benchmarks/bench_fit_joint_files.py``,
            seeds 0-3) it took type accuracy from 0.90/0.94/0.92/0.92 to
            0.94/0.95/0.93/0.92, and with the selection's channel offsets,
            refined step scale and a 4 mm warp prior to 0.95/0.95/0.94/0.93.
        own_along_correlation: where σ is estimated, the coordinate along
            a joint has its own noise correlation ρ at the σ of the channels
            across it, charged ½·log n (the "correlated" selection; see
            ``articulation._along_noise``); false shares one noise between
            them, the maximum of their summed likelihood (the default before
            3018f5a; bench_articulation's "shared_rho" arm).
    """

    sac_iterations: int = 100
    sac_em_iterations: int = 10
    refine_iterations: int = 10
    em_max_iterations: int = 200
    em_tol: float = 1e-6
    outlier_penalty: float = 10.0
    lsq_max_nfev: int = 5
    lsq_max_nfev_positions: int = 30
    complexity: str = "laplace"
    clamp_to_support: bool = True
    selection: str = "correlated"
    max_correlation: float = 0.97
    drift_scale_pos: float = 0.004
    drift_scale_time: float = 0.0015
    drift_scale_ori: float = 0.03
    drift_scale_time_ori: float = 0.01
    warp_span: float = 0.5
    radius_prior: bool = True
    free_degree: int = 5
    smooth_motion: bool = False
    em_noise: bool = True
    own_along_correlation: bool = True

    def __post_init__(self) -> None:  # noqa: PLR0912 - one check a field
        for name in (
            "sac_iterations", "sac_em_iterations", "em_max_iterations", "lsq_max_nfev",
            "lsq_max_nfev_positions",
        ):  # fmt: skip
            value = getattr(self, name)
            if not isinstance(value, int) or value < 1:
                raise ConfigError(f"FitConfig.{name}: {value!r}; must be an integer ≥ 1")
        if not isinstance(self.refine_iterations, int) or self.refine_iterations < 0:
            raise ConfigError(
                f"FitConfig.refine_iterations: {self.refine_iterations!r}; must be an integer ≥ 0"
            )
        if not (0.0 < self.em_tol < 1.0):
            raise ConfigError(f"FitConfig.em_tol: {self.em_tol!r}; must be in (0, 1)")
        if not (np.isfinite(self.outlier_penalty) and self.outlier_penalty >= 0.0):
            raise ConfigError(
                f"FitConfig.outlier_penalty: {self.outlier_penalty!r}; must be finite and ≥ 0"
            )
        if self.complexity not in COMPLEXITY_SCHEMES:
            raise ConfigError(
                f"FitConfig.complexity: {self.complexity!r}; allowed are "
                + ", ".join(COMPLEXITY_SCHEMES)
            )
        if self.selection not in SELECTIONS:
            raise ConfigError(
                f"FitConfig.selection: {self.selection!r}; allowed are " + ", ".join(SELECTIONS)
            )
        if not (0.0 <= self.max_correlation < 1.0):
            raise ConfigError(
                f"FitConfig.max_correlation: {self.max_correlation!r}; must be in [0, 1)"
            )
        for name in (
            "drift_scale_pos", "drift_scale_time", "drift_scale_ori", "drift_scale_time_ori",
        ):  # fmt: skip
            value = getattr(self, name)
            if not (np.isfinite(value) and value >= 0.0):
                raise ConfigError(f"FitConfig.{name}: {value!r}; must be finite and ≥ 0")
        if not (np.isfinite(self.warp_span) and self.warp_span > 0.0):
            raise ConfigError(f"FitConfig.warp_span: {self.warp_span!r}; must be finite and > 0")
        if not isinstance(self.free_degree, int) or not 0 <= self.free_degree <= 12:
            raise ConfigError(
                f"FitConfig.free_degree: {self.free_degree!r}; must be an integer in 0..12"
            )
        if not isinstance(self.em_noise, bool):
            raise ConfigError(f"FitConfig.em_noise: {self.em_noise!r}; must be true or false")
        if not isinstance(self.own_along_correlation, bool):
            raise ConfigError(
                f"FitConfig.own_along_correlation: {self.own_along_correlation!r}; "
                "must be true or false"
            )
        if not isinstance(self.smooth_motion, bool):
            raise ConfigError(
                f"FitConfig.smooth_motion: {self.smooth_motion!r}; must be true or false"
            )
        if not isinstance(self.radius_prior, bool):
            raise ConfigError(
                f"FitConfig.radius_prior: {self.radius_prior!r}; must be true or false"
            )
        if not isinstance(self.clamp_to_support, bool):
            raise ConfigError(
                f"FitConfig.clamp_to_support: {self.clamp_to_support!r}; must be true or false"
            )


def default_config() -> FitConfig:
    """The estimator's default settings."""
    return FitConfig()
