"""Choosing the joint type when the errors are neither white nor known.

Real tracks carry deviations that are not white Gaussian noise: noise
correlated over successive frames, a smooth warp of the sensor's space that
bows a straight track, slow drift, wobble of the part. Read under a white
likelihood with an assumed σ, that structure is evidence of curvature, and a
drawer comes out a door of radius 5 m. Every model (rigid, prismatic,
revolute, free) is therefore scored on the same poses by one likelihood of
its residuals, in channels: the position error across the track, the
coordinate along it, and the rotation vector of the orientation error.

- **Noise from the data.** Across the track, r = B·c + e with e AR(1)
  (variance σ², lag-1 correlation ρ per median time step, ρ^(Δt/Δt₀) across
  a gap or a jittered sample): σ and ρ are each model's own maximum-
  likelihood estimates over a grid (:func:`correlated_loglik`; σ fixed where
  the user gives it), of the channels across the track and the coordinate
  along it together, which share them (:func:`correlated_profile`). The
  AR(1) part is what keeps the circle from gaining tens of nats by fitting
  a smooth wander of the noise.
- **Systematic error.** B holds low-order Legendre polynomials of the
  model's own q — a warp of space is a smooth function of where the body
  is — and one of time (slow drift); the coefficients c ~ N(0, τ²) are
  integrated out in closed form; each channel's offset (the line's offset
  across it, a circle's radius and height, a fixed orientation: the
  geometry's own parameters) is profiled out on the scored poses with it,
  since the geometry, fitted to the poses, has already taken the mean of a
  warp's bow off its residuals, which the drift without a constant could
  then not absorb. τ is a few millimetres for a 0.5 m track
  (the size of a calibration warp) and shrinks with the track's length (² for
  positions: a warp bows a short track less). A curvature the drift can
  absorb costs ½·(c/τ)² nats, so a door must bend more than a warp plausibly
  does; a track bending by metres' worth of warp cannot hide in it.
- **The motion along the joint.** The coordinate along the track (the
  latent q times the radius, or the twist for a part turning about its own
  centre) is q + e with the same σ and q a random walk with drift
  (:func:`along_track_loglik`; the walk's step scale maximised on a grid
  and refined between its points); the rigid model is the same likelihood on
  its three position channels with nothing moving. A slow motion is thus
  never cheaper as correlated noise than as motion, nor correlated noise
  cheaper as motion: the two see the same noise level. Where σ is
  estimated, the coordinate's correlation ρ is its own, maximised apart
  from the channels across: no walk fits an eased, paused or jerky push
  exactly, and its misfit, smooth in time, is correlated beyond the
  sensor's noise; shared, it drew every channel's noise to the ρ cap, where
  a door's bow no longer beat a line (``articulation._along_noise``). That ρ
  is one more parameter of a moving model, charged ½·log n. A door seen with
  orientations measures its angle twice, by position and by twist: its
  coordinate is the two weighed by their information, and the channels
  keep only their difference (:meth:`~dofscout.perception.models.RevoluteModel.twin_angle`),
  so that neither noise is counted twice.
- **Geometry.** Every model is scored on the same poses; where the EM,
  with orientations, called some of them outliers (a wobble or strongly
  correlated noise exceeds its noise scale), a joint is also read at one
  step of its refit to all of them, and its best reading counts
  (``articulation._scored_geometries``). A circle's reading by position
  carries the Jacobian of its polar coordinates
  (:meth:`~dofscout.perception.models.JointModel.reading_log_jacobian`).
- **Mechanisms.** A revolute model also pays the log-normal prior of its
  radius (:func:`radius_log_prior`): a door whose radius is many times its
  stroke is an implausible mechanism, and the prior says how implausible.
- **Free bodies.** The free model (registered like the joints,
  :class:`~dofscout.perception.models.FreeModel`) is scored as the track's
  principal line plus an unpenalised smooth path (Legendre degree
  ``free_degree`` per channel) as a function of the distance travelled
  along the track's smooth path in time
  (:meth:`~dofscout.perception.models.FreeModel.path_length`; not of the
  measured position along the line, whose noise the path's slope would read
  as turn), with the same drift and noise. It pays ½·log n per coefficient (BIC) and at least
  the Occam factor a warp coefficient would cost under the warp's full
  prior (:func:`drift_occam`): the path spans the warp's basis, so without
  that a straight track at low noise gained the warp's factor, which a joint
  pays, for nothing. It wins only where the path bends or turns by far more
  than the drift prior allows.

Each model adds ½·log n per geometric parameter; the probabilities are
∝ exp(score) with equal priors. A family that holds a simpler model as its
flat limit (circles as flat as one likes hold the line) scores at least
that model's score plus the log prior mass of its members the data cannot
tell from it (radii whose bow over the track is under the resolved bend):
an arc too short to resolve is then about as likely a door as a drawer,
where the fitted circle alone would pay its full parameter count. Where the
fitted member itself bends resolvably (a radius under the flattest resolved
one), its score and the flat region's are disjoint parts of the family's
evidence and add (log-sum); else they overlap and the larger counts.
"""

from collections.abc import Callable
from dataclasses import dataclass
from functools import cache

import numpy as np
from numpy.typing import NDArray

from dofscout.perception.kernels import (
    along_track_kalman_batch,
    along_track_search,
    correlated_grid,
    legendre_basis,
)
from dofscout.perception.rotations import norm

__all__ = [
    "RADIUS_PRIOR_LOG_SD",
    "RADIUS_PRIOR_MEDIAN",
    "RHO_GRID",
    "NoiseFit",
    "NoiseProfile",
    "correlated_loglik",
    "correlated_profile",
    "drift_occam",
    "estimate_noise",
    "legendre",
    "radius_log_prior",
    "unit_interval",
    "white_loglik",
]

FloatArray = NDArray[np.float64]

#: Lag-1 correlations (per median time step) over which ρ is maximised.
RHO_GRID: FloatArray = np.array([0.0, 0.3, 0.5, 0.7, 0.8, 0.86, 0.9, 0.93, 0.95, 0.97])
#: Median of the log-normal prior over a revolute radius [m].
RADIUS_PRIOR_MEDIAN = 0.4
#: Standard deviation of log(radius) under that prior.
RADIUS_PRIOR_LOG_SD = 1.0
_SIGMA_STEPS = 96
_PHI_MAX = 0.995


@dataclass(frozen=True)
class NoiseFit:
    """The maximised (or fixed-σ) likelihood of some residual channels.

    Attributes:
        loglik: log-likelihood [nats], drift integrated out.
        sigma: the noise's standard deviation per channel [m or rad].
        rho: its lag-1 correlation per median time step.
    """

    loglik: float
    sigma: float
    rho: float


@cache
def _geomspace(lo: float, hi: float, steps: int) -> FloatArray:
    """``numpy.geomspace(lo, hi, steps)``, computed once (read-only)."""
    out: FloatArray = np.geomspace(lo, hi, steps)
    out.flags.writeable = False
    return out


def _sigma_grid(lo: float, hi: float) -> FloatArray:
    return _geomspace(lo, hi, _SIGMA_STEPS)


@cache
def _sigma_grid2(lo: float, hi: float) -> FloatArray:
    """The squares of :func:`_sigma_grid`, computed once (read-only)."""
    out: FloatArray = _sigma_grid(lo, hi) ** 2
    out.flags.writeable = False
    return out


def unit_interval(x: FloatArray) -> FloatArray:
    """``x`` mapped affinely onto [−1, 1], shape (n,); zeros where it does not vary."""
    lo, hi = float(x.min()), float(x.max())
    if not hi - lo > 1e-12:
        return np.zeros_like(x)
    out: FloatArray = (2.0 * x - (lo + hi)) / (hi - lo)
    return out


def legendre(s: FloatArray, degree: int) -> FloatArray:
    """Legendre polynomials P1..P_degree at s in [−1, 1], shape (n, degree).

    The three-term recurrence P_{k+1} = ((2k + 1)·s·P_k − k·P_{k−1}) / (k + 1), compiled
    (:func:`~dofscout.perception.kernels.legendre_basis`).
    """
    return legendre_basis(s, degree)


def radius_log_prior(radius: float) -> float:
    """Log prior of a revolute radius [m] relative to the prior's mode, ≤ 0 [nats]."""
    if not radius > 0.0:
        return -np.inf
    z = np.log(radius / RADIUS_PRIOR_MEDIAN) / RADIUS_PRIOR_LOG_SD
    return float(-0.5 * z * z)


def white_loglik(r: FloatArray, sigma: float | None) -> tuple[float, float]:
    """Isotropic white Gaussian log-likelihood of residuals ``r`` shape (n, c).

    Returns:
        ``(loglik, sigma)``: σ is its maximum-likelihood value when ``sigma``
        is ``None`` (floored at 1e-6), else the given one.
    """
    m = r.size
    ss = float((r * r).sum())
    s = max(float(np.sqrt(ss / m)), 1e-6) if sigma is None else sigma
    return float(-0.5 * ss / s**2 - m * np.log(s * np.sqrt(2.0 * np.pi))), s


def correlated_loglik(
    r: FloatArray,
    t: FloatArray,
    *,
    drift: FloatArray | None,
    tau: float,
    fixed: FloatArray | None = None,
    sigma: float | None = None,
    rho_grid: FloatArray = RHO_GRID,
    sigma_range: tuple[float, float] = (1e-5, 0.3),
) -> NoiseFit:
    """Log-likelihood of residual channels under AR(1) noise and a Gaussian drift.

    Each channel (column of ``r``) is r = B·c + F·β + e with e AR(1)
    (variance σ², lag-1 correlation ρ^(Δt/Δt₀), Δt₀ the median step), the
    drift c ~ N(0, τ²·I) integrated out, β (if any) profiled out at its
    maximum likelihood, σ and ρ shared by the channels.

    Args:
        r: shape (n, c), residuals [m or rad].
        t: shape (n,), increasing sample times [any unit].
        drift: shape (n, k), the drift basis B, or ``None``.
        tau: prior standard deviation of each drift coefficient [m or rad].
        fixed: shape (n, kf), a basis F of unpenalised coefficients, or ``None``.
        sigma: a fixed σ, or ``None`` to maximise over a log grid.
        rho_grid: the correlations tried; ``(0.0,)`` for white noise.
        sigma_range: the grid's bounds for σ.

    Returns:
        The best (σ, ρ) and the log-likelihood there.
    """
    profile = correlated_profile(
        r, t, drift=drift, tau=tau, fixed=fixed, sigma=sigma, rho_grid=rho_grid,
        sigma_range=sigma_range,
    )  # fmt: skip
    return profile.at(profile.best())


@dataclass(frozen=True)
class NoiseProfile:
    """Channels' log-likelihood maximised over σ at each ρ of a grid (:func:`correlated_profile`).

    Attributes:
        loglik: shape (R,), the log-likelihood at each ρ [nats].
        sigma: shape (R,), the σ that maximises it (or the σ given).
        rho: shape (R,), the ρ values.
    """

    loglik: FloatArray
    sigma: FloatArray
    rho: FloatArray

    def best(self) -> int:
        """The index of the highest log-likelihood (the first of ties)."""
        return int(np.argmax(self.loglik))

    def at(self, i: int) -> NoiseFit:
        """The noise and log-likelihood at index ``i``."""
        return NoiseFit(float(self.loglik[i]), float(self.sigma[i]), float(self.rho[i]))


def correlated_profile(
    r: FloatArray,
    t: FloatArray,
    *,
    drift: FloatArray | None,
    tau: float,
    fixed: FloatArray | None = None,
    sigma: float | None = None,
    rho_grid: FloatArray = RHO_GRID,
    sigma_range: tuple[float, float] = (1e-5, 0.3),
) -> NoiseProfile:
    """:func:`correlated_loglik` at each ρ of ``rho_grid``: σ maximised (or given) per ρ.

    The profile over ρ, for channels that share the noise with others scored
    elsewhere (the coordinate along the joint): their noise is the maximum of
    the sum, not of either part. Arguments as for :func:`correlated_loglik`.
    """
    dt = np.diff(t)
    expo = np.maximum(dt / _median_step(dt), 1e-3)
    s2 = np.array([sigma**2]) if sigma is not None else _sigma_grid2(*sigma_range)
    rho = np.asarray(rho_grid, dtype=np.float64)
    ll = correlated_grid(
        r, expo, drift=drift, tau=tau, fixed=fixed, s2_grid=s2, rho_grid=rho, phi_max=_PHI_MAX
    )
    best = np.argmax(ll, axis=1)
    rows = np.arange(rho.size)
    return NoiseProfile(ll[rows, best], np.sqrt(s2[best]), rho)


def _median_step(dt: FloatArray) -> float:
    """The median of the positive time steps ``dt`` (``numpy.median``'s value), 1 without any."""
    pos = np.sort(dt[dt > 0])
    if not pos.size:
        return 1.0
    mid = pos.size // 2
    return float(pos[mid]) if pos.size % 2 else float(0.5 * (pos[mid - 1] + pos[mid]))


def drift_occam(
    drift: FloatArray, t: FloatArray, *, tau: float, sigma: float, rho: float
) -> FloatArray:
    """Occam factor of each drift direction in one channel, ½·log(1 + τ²·λ/σ²) [nats].

    λ are the eigenvalues of BᵀB for the drift basis B whitened by the AR(1)
    noise (σ, ρ per median time step, as in :func:`correlated_loglik`): what
    integrating each coefficient out under N(0, τ²) costs a channel against
    fixing it at zero, where the data determine it.

    Args:
        drift: shape (n, k), the drift basis B.
        t: shape (n,), increasing sample times.
        tau: prior standard deviation of each coefficient.
        sigma: the noise's standard deviation (> 0).
        rho: its lag-1 correlation.

    Returns:
        shape (k,), ascending.
    """
    dt = np.diff(t)
    phi = np.minimum(rho ** np.maximum(dt / _median_step(dt), 1e-3), _PHI_MAX)[:, None]
    white = np.vstack([drift[:1], (drift[1:] - phi * drift[:-1]) / np.sqrt(1.0 - phi * phi)])
    lam = np.maximum(np.linalg.eigvalsh(white.T @ white), 0.0)
    out: FloatArray = 0.5 * np.log1p(tau * tau * lam / (sigma * sigma))
    return out


def estimate_noise(x: FloatArray, t: FloatArray, degree: int = 6) -> float:
    """Robust noise scale of a track about a smooth path, [units of x].

    A Legendre polynomial of ``degree`` in time is fitted to each column of
    ``x`` shape (n, c) with one round of outlier rejection; the result is the
    MAD-based standard deviation of what is left, floored at 1e-5. It sets
    the scale of the consensus and EM stages, not the selection.
    """
    n = x.shape[0]
    if n < degree + 3:
        return 1e-3
    basis = np.column_stack([np.ones(n), legendre(unit_interval(t), degree)])
    keep = np.ones(n, dtype=bool)
    mad = 0.0
    for _ in range(2):
        coef, *_ = np.linalg.lstsq(basis[keep], x[keep], rcond=None)
        res = norm(x - basis @ coef)
        mad = float(np.median(res[keep]))
        new = res <= 4.0 * mad + 1e-12
        if np.array_equal(new, keep):  # the next round would repeat this one
            break
        keep = new
    # |res| of c-dimensional N(0, σ²): median ≈ σ·√(c − 2/3)
    return max(float(mad / np.sqrt(max(x.shape[1] - 2.0 / 3.0, 0.5))), 1e-5)


def smooth_path_outliers(x: FloatArray, t: FloatArray, degree: int = 6) -> NDArray[np.bool_]:
    """Poses far off a smooth path through the track: gross outliers, shape (n,).

    The path is :func:`estimate_noise`'s polynomial; a pose is an outlier
    when it lies more than six robust standard deviations (and 1 cm) off it.
    A pose the path was fitted to is judged by its studentized residual
    (over √(1 − h), h its leverage): a polynomial of degree 6 passes close
    to a gross outlier at either end of the track, where h is near 1, and
    its raw residual there would hide it. A one-DOF model may call poses
    outliers that are only off *its* path; these are the poses no smooth
    motion explains. Gross outliers are sporadic: a run of more than
    :data:`MAX_OUTLIER_RUN` consecutive poses off the path is a motion the
    polynomial could not follow, not outliers (measured on the kitchen
    fixture: a kettle flung 2 m in 45 poses, then spinning in place for 190,
    had its fling called outliers; scored on the spin alone its fit said
    revolute with P = 1.0 for two of three random streams).
    """
    n = x.shape[0]
    if n < degree + 3:
        return np.zeros(n, dtype=bool)
    basis = np.column_stack([np.ones(n), legendre(unit_interval(t), degree)])
    keep = np.ones(n, dtype=bool)
    res = np.zeros(n)
    for _ in range(3):
        u, s, vt = np.linalg.svd(basis[keep], full_matrices=False)
        rank = s > 1e-10 * s[0]
        u, s, vt = u[:, rank], s[rank], vt[rank]
        coef = vt.T @ ((u.T @ x[keep]) / s[:, None])
        res = norm(x - basis @ coef)
        res[keep] /= np.sqrt(np.maximum(1.0 - (u * u).sum(axis=1), 1e-6))
        scale = float(np.median(res[keep])) / np.sqrt(max(x.shape[1] - 2.0 / 3.0, 0.5))
        new = res <= max(6.0 * scale, 0.01)
        if np.array_equal(new, keep):  # the next rounds would repeat this one
            break
        keep = new
    out: NDArray[np.bool_] = ~keep & ~_long_runs(~keep, MAX_OUTLIER_RUN)
    return out


#: Longest run of consecutive poses :func:`smooth_path_outliers` calls gross
#: outliers: a longer run is motion the polynomial could not follow.
MAX_OUTLIER_RUN = 10


def _long_runs(flags: NDArray[np.bool_], longest: int) -> NDArray[np.bool_]:
    """Which of ``flags`` lie in a run of more than ``longest`` consecutive ``True``.

    A single ``False`` with two ``True`` on either side does not end a run:
    the polynomial crosses a fast stretch of the push it cannot follow, and
    the pose where it crosses breaks the run in two (a door slammed through
    0.8 rad in six poses: poses 0-2 and 4-11 flagged, each run short, all
    called gross outliers). Sporadic outliers, one or two in a row, are not
    bridged (bridged between single flags, 10 % outliers formed runs).
    """
    bridged = flags.copy()
    bridged[2:-2] |= flags[:-4] & flags[1:-3] & flags[3:-1] & flags[4:]
    edges = np.diff(np.concatenate([[0], bridged.astype(np.int8), [0]]))
    starts, ends = np.flatnonzero(edges == 1), np.flatnonzero(edges == -1)
    out = np.zeros(flags.shape[0], dtype=bool)
    for a, b in zip(starts, ends, strict=True):
        if b - a > longest:
            out[a:b] = True
    return out & flags


def along_track_loglik(
    a: FloatArray,
    t: FloatArray,
    *,
    sigma: float,
    rho: float,
    steps: int = 6,
    still: bool = False,
    drift_scale: float = 0.0,
    smooth: bool = False,
) -> tuple[float, float]:
    """Log-likelihood of a track's coordinate along its joint, q latent and smooth.

    a = q + e: the noise e is AR(1) (σ, ρ per median time step, as in
    :func:`correlated_loglik`), the latent coordinate q a random walk with
    drift (an unknown start and speed, profiled out, and a step scale s per
    median time step, maximised over a grid). A body that does not move is
    the case s = 0 with no speed, so a rigid model and a moving one see the
    same noise and differ only in how they explain the motion. The
    likelihood is a Kalman filter over (walk, noise, drift)
    (:func:`~dofscout.perception.kernels.along_track_kalman`).

    Args:
        a: shape (n,), the coordinate [m or rad].
        t: shape (n,), sample times, non-decreasing.
        sigma: the noise's standard deviation [units of a].
        rho: its lag-1 correlation.
        steps: grid points for s.
        still: the body does not move: s = 0 and no speed (the rigid case).
        drift_scale: prior standard deviation of a sensor drift linear in
            time [units of a], as the other channels carry it.
        smooth: the motion's speed, not the coordinate, is the random walk
            (an integrated random walk: a smooth motion).

    Returns:
        ``(loglik, s)``.
    """
    ll, s = along_track_evaluator(
        a, t, steps=steps, still=still, drift_scale=drift_scale, smooth=smooth
    )(np.array([sigma]), np.array([rho]))
    return float(ll[0]), float(s[0])


def along_track_evaluator(
    a: FloatArray,
    t: FloatArray,
    *,
    steps: int = 6,
    still: bool = False,
    drift_scale: float = 0.0,
    smooth: bool = False,
) -> Callable[[FloatArray, FloatArray], tuple[FloatArray, FloatArray]]:
    """:func:`along_track_loglik` of one coordinate as a function of the noise.

    What does not depend on the noise (the times in median steps, the
    drift's ramp) is computed once, for a noise searched over. Arguments as
    for :func:`along_track_loglik`.

    Returns:
        A function of σ and ρ, shape (C,) each, that gives the log-likelihood
        and the step scale s at each noise, shape (C,) each.
    """
    n = a.size
    if n < 3:
        return lambda sigma, rho: (np.zeros(sigma.shape), np.zeros(sigma.shape))
    tau = (t - t[0]) / _median_step(np.diff(t))
    ramp = legendre(unit_interval(t), 1)[:, 0] if drift_scale > 0.0 else np.zeros(n)
    ptp = float(a.max() - a.min())
    a_c = np.ascontiguousarray(a, dtype=np.float64)
    if smooth:  # an integrated walk drifts from its start and speed by ~ s·τ^1.5
        geom, reach = _geomspace(1e-3, 3.0, steps + 2), max(tau[-1], 1.0) ** 1.5
    else:
        geom, reach = _geomspace(3e-3, 1.0, steps), max(tau[-1], 1.0) ** 0.5

    n_fixed = 1 if still else 2
    log_geom = np.log(geom)

    def evaluate(sigma: FloatArray, rho: FloatArray, s_grid: FloatArray) -> FloatArray:
        out: FloatArray = along_track_kalman_batch(
            a_c, tau, ramp, sigmas=sigma, rhos=rho, s_grids=s_grid, drift_scale=drift_scale,
            n_fixed=n_fixed, smooth=smooth,
        )  # fmt: skip
        return out

    def loglik(sigma: FloatArray, rho: FloatArray) -> tuple[FloatArray, FloatArray]:
        if still:
            s_grid = np.zeros((sigma.size, 1))
            return evaluate(sigma, rho, s_grid)[:, 0], s_grid[:, 0]
        # the grid, then a pattern search in log s about its best point,
        # halving its steps, then one parabolic step through the last three
        # points, in one compiled pass
        scale = np.maximum(ptp, sigma) / reach
        return along_track_search(
            a_c, tau, ramp, sigmas=sigma, rhos=rho, scale=scale, geom=geom, log_geom=log_geom,
            drift_scale=drift_scale, n_fixed=n_fixed, smooth=smooth, pattern_steps=PATTERN_STEPS,
        )  # fmt: skip

    return loglik


#: Halvings of the step by which :func:`along_track_evaluator` searches for
#: the best step scale about the best of its grid (a ratio of about 3 apart),
#: before one parabolic step. The
#: likelihood falls by about 14 nats a factor of 1.4 in s below its peak (a
#: 145-pose door, AR(1) 2.5 mm ρ 0.95): on the grid alone it was 15-25 nats
#: below its maximum, by an amount that depends on ρ, which moved the noise's
#: ρ to the grid's cap.
PATTERN_STEPS = 2
