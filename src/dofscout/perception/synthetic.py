"""Synthetic noisy trajectories of doors, drawers and fixed parts, with ground truth.

For tests and the articulation benchmark: random axes and placements, an
eased opening motion, isotropic Gaussian noise on positions and orientations,
and a fraction of poses replaced by outliers.
"""

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from dofscout.errors import ConfigError
from dofscout.perception.rotations import cross, quat_from_axis_angle, quat_multiply, quat_normalize

__all__ = [
    "RealisticErrors",
    "SyntheticTrajectory",
    "random_unit",
    "realistic_track",
    "WARP_MIN_LENGTH",
    "synthetic_trajectory",
]

FloatArray = NDArray[np.float64]


@dataclass(frozen=True)
class SyntheticTrajectory:
    """A generated trajectory and its truth.

    Attributes:
        joint_type: "rigid", "prismatic" or "revolute".
        p_world: shape (n, 3), noisy positions [m].
        quat_world: shape (n, 4), noisy orientations, scalar last.
        q_true: shape (n,), true joint coordinate, 0 at the first pose.
        axis: shape (3,), true unit direction/axis (zeros if rigid); q grows
            along/about it.
        point: shape (3,), the revolute centre or the prismatic origin [m].
        radius: revolute radius [m] (0 otherwise).
        outlier: shape (n,), which poses were replaced by outliers.
        p_true: shape (n, 3), noise-free positions [m].
        quat_true: shape (n, 4), noise-free orientations, scalar last.
    """

    joint_type: str
    p_world: FloatArray
    quat_world: FloatArray
    q_true: FloatArray
    axis: FloatArray
    point: FloatArray
    radius: float
    outlier: NDArray[np.bool_]
    p_true: FloatArray
    quat_true: FloatArray


def random_unit(rng: np.random.Generator, size: int | None = None) -> FloatArray:
    """Uniform random unit vectors, shape (3,) or (size, 3)."""
    v = rng.normal(size=(1 if size is None else size, 3))
    v /= np.linalg.norm(v, axis=1, keepdims=True)
    out: FloatArray = v[0] if size is None else v
    return out


def synthetic_trajectory(  # noqa: PLR0915 - one branch per kind, read top to bottom
    joint_type: str,
    *,
    rng: np.random.Generator,
    n: int = 100,
    noise_pos: float = 0.005,
    noise_ori: float = 0.02,
    outlier_ratio: float = 0.0,
    radius: tuple[float, float] = (0.2, 1.0),
    opening_rad: tuple[float, float] = (np.deg2rad(10.0), np.deg2rad(120.0)),
    opening_m: tuple[float, float] = (0.05, 0.5),
) -> SyntheticTrajectory:
    """Draw one trajectory.

    Args:
        joint_type: "rigid", "prismatic", "revolute" or "free" (a body
            pushed across a surface: S-shaped slide, turn, slight tip).
        rng: the only source of randomness.
        n: number of poses.
        noise_pos: position noise per axis [m].
        noise_ori: orientation noise per axis (rotation vector) [rad].
        outlier_ratio: fraction of poses replaced by uniform outliers within
            0.3 m of the path, with uniform random orientations.
        radius: range of revolute radii [m].
        opening_rad: range of revolute openings [rad].
        opening_m: range of prismatic openings [m].

    Returns:
        The trajectory; the opening's sign is random.
    """
    if joint_type not in ("rigid", "prismatic", "revolute", "free"):
        raise ConfigError(
            f"joint_type: {joint_type!r}; allowed are rigid, prismatic, revolute, free"
        )
    if n < 1 or not 0.0 <= outlier_ratio < 1.0:
        raise ConfigError(f"n={n}, outlier_ratio={outlier_ratio}; need n ≥ 1 and ratio in [0, 1)")
    s = np.linspace(0.0, 1.0, n)
    ease = 0.5 - 0.5 * np.cos(np.pi * s)  # slow start and stop, like a push
    sign = rng.choice([-1.0, 1.0])
    base_q = quat_normalize(rng.normal(size=4))
    point = rng.uniform(-1.0, 1.0, size=3)
    axis = random_unit(rng)
    r = 0.0
    if joint_type == "revolute":
        r = float(rng.uniform(*radius))
        q_true = sign * rng.uniform(*opening_rad) * ease
        u = cross(axis, random_unit(rng))
        u /= np.linalg.norm(u)
        v = cross(axis, u)
        p = point + r * (np.cos(q_true)[:, None] * u + np.sin(q_true)[:, None] * v)
        quat = quat_multiply(quat_from_axis_angle(np.broadcast_to(axis, (n, 3)), q_true), base_q)
    elif joint_type == "free":
        # pushed across a surface: an S-shaped slide (no line or circle fits
        # it), a turn about the surface normal and a slight tip
        e1 = axis
        e2 = cross(e1, random_unit(rng))
        e2 /= np.linalg.norm(e2)
        e3 = cross(e1, e2)
        q_true = rng.uniform(*opening_m) * ease
        bend = rng.uniform(0.03, 0.08) * rng.choice([-1.0, 1.0])
        p = (
            point
            + q_true[:, None] * e1
            + bend * np.sin(2.0 * np.pi * ease)[:, None] * e2
            + 0.02 * ease[:, None] ** 2 * e3
        )
        yaw = sign * rng.uniform(np.deg2rad(20.0), np.deg2rad(90.0)) * ease
        tip = np.deg2rad(5.0) * np.sin(np.pi * ease)
        quat = quat_multiply(
            quat_from_axis_angle(np.broadcast_to(e3, (n, 3)), yaw),
            quat_multiply(quat_from_axis_angle(np.broadcast_to(e1, (n, 3)), tip), base_q),
        )
    elif joint_type == "prismatic":
        q_true = sign * rng.uniform(*opening_m) * ease
        p = point + q_true[:, None] * axis
        quat = np.broadcast_to(base_q, (n, 4)).copy()
    else:
        q_true = np.zeros(n)
        axis = np.zeros(3)
        p = np.broadcast_to(point, (n, 3)).copy()
        quat = np.broadcast_to(base_q, (n, 4)).copy()
    p_true, quat_true = p.copy(), quat.copy()
    p = p + rng.normal(scale=noise_pos, size=(n, 3))
    rotvec = rng.normal(scale=noise_ori, size=(n, 3))
    angle = np.linalg.norm(rotvec, axis=1)
    noise_axis = rotvec / np.maximum(angle, 1e-300)[:, None]
    quat = quat_normalize(quat_multiply(quat_from_axis_angle(noise_axis, angle), quat))
    outlier = rng.random(n) < outlier_ratio
    k = int(outlier.sum())
    if k:
        lo, hi = p.min(axis=0) - 0.3, p.max(axis=0) + 0.3
        p[outlier] = rng.uniform(lo, hi, size=(k, 3))
        quat[outlier] = quat_normalize(rng.normal(size=(k, 4)))
    return SyntheticTrajectory(
        joint_type, p, quat, q_true, axis, point, r, outlier, p_true, quat_true
    )


#: The shortest track over which :class:`RealisticErrors` applies its whole
#: bow [m]: a smooth warp of space that bows a 5 cm track by millimetres
#: moves the points of a millimetre-long track (a fixed part wobbling) by
#: about as much as each other, not by the bow.
WARP_MIN_LENGTH = 0.05


@dataclass(frozen=True)
class RealisticErrors:
    """Errors of a real recording, applied by :func:`realistic_track`.

    Attributes:
        ar_sigma: stationary standard deviation of AR(1) position noise [m].
        ar_rho: its lag-1 correlation per sample.
        ori_sigma: the same for orientations (rotation vector) [rad].
        warp: bow of a straight track by a smooth warp of space, at the
            middle of the track [m]; a track shorter than
            :data:`WARP_MIN_LENGTH` is bowed as its stretch of the bow of a
            track that long (a smooth field displaces nearby points alike).
        drift: slow drift over the recording, linear in time [m].
        wobble: amplitude of the part's wobble about a random axis [rad].
        marker_offset: distance of the tracked point from the body's origin,
            rigidly attached [m].
        gaps: number of gaps, each dropping 10 % of the poses.
        jitter: timestamp jitter, a fraction of the sample period.
    """

    ar_sigma: float = 0.0
    ar_rho: float = 0.0
    ori_sigma: float = 0.0
    warp: float = 0.0
    drift: float = 0.0
    wobble: float = 0.0
    marker_offset: float = 0.0
    gaps: int = 0
    jitter: float = 0.0


def _rotate(quat: FloatArray, v: FloatArray) -> FloatArray:
    """Vectors v shape (3,) rotated by unit quaternions shape (n, 4), shape (n, 3)."""
    vq = np.concatenate(
        [np.broadcast_to(v, quat.shape[:-1] + (3,)), np.zeros(quat.shape[:-1] + (1,))], -1
    )
    conj = quat * np.array([-1.0, -1.0, -1.0, 1.0])
    out: FloatArray = quat_multiply(quat_multiply(quat, vq), conj)[..., :3]
    return out


def _ar1(rng: np.random.Generator, n: int, sigma: float, rho: float) -> FloatArray:
    e = np.empty((n, 3))
    e[0] = rng.normal(scale=sigma, size=3)
    innov = rng.normal(scale=sigma * np.sqrt(1.0 - rho * rho), size=(n, 3))
    for i in range(1, n):  # a recursion: n ≤ a few hundred
        e[i] = rho * e[i - 1] + innov[i]
    return e


def realistic_track(
    tr: SyntheticTrajectory,
    errors: RealisticErrors,
    *,
    rng: np.random.Generator,
    rate: float = 30.0,
) -> tuple[FloatArray, FloatArray, FloatArray]:
    """The noise-free path of ``tr`` observed with a real recording's errors.

    Args:
        tr: a trajectory; its ``p_true``/``quat_true`` are used.
        errors: what to apply.
        rng: the only source of randomness.
        rate: nominal sample rate [Hz].

    Returns:
        ``(t, p_world, quat_world)``: times [s] shape (m,), positions shape
        (m, 3) [m] and orientations shape (m, 4), m ≤ n after the gaps.
    """
    n = tr.p_true.shape[0]
    s = np.linspace(0.0, 1.0, n)
    quat = tr.quat_true.copy()
    if errors.wobble > 0.0:
        w_axis = random_unit(rng)
        cycles = rng.uniform(1.0, 3.0)
        angle = errors.wobble * np.sin(2.0 * np.pi * cycles * s + rng.uniform(0, 2 * np.pi))
        quat = quat_multiply(quat_from_axis_angle(np.broadcast_to(w_axis, (n, 3)), angle), quat)
    p = tr.p_true.copy()
    if errors.marker_offset > 0.0:
        offset = errors.marker_offset * random_unit(rng)
        p = p + _rotate(quat, offset) - _rotate(tr.quat_true[:1], offset)
    if errors.warp > 0.0:
        centred = p - p.mean(axis=0)
        along = np.linalg.svd(centred, full_matrices=False)[2][0]
        xi = centred @ along
        span = max(float(np.ptp(xi)), WARP_MIN_LENGTH)
        normal = cross(along, random_unit(rng))
        normal /= np.linalg.norm(normal)
        u = 2.0 * (xi - 0.5 * (xi.max() + xi.min())) / span
        p = p + errors.warp * (1.0 - u * u)[:, None] * normal
    if errors.drift > 0.0:
        p = p + errors.drift * s[:, None] * random_unit(rng)
    if errors.ar_sigma > 0.0:
        p = p + _ar1(rng, n, errors.ar_sigma, errors.ar_rho)
    if errors.ori_sigma > 0.0:
        rotvec = _ar1(rng, n, errors.ori_sigma, errors.ar_rho)
        angle = np.linalg.norm(rotvec, axis=1)
        axis = rotvec / np.maximum(angle, 1e-300)[:, None]
        quat = quat_normalize(quat_multiply(quat_from_axis_angle(axis, angle), quat))
    t = np.arange(n) / rate
    if errors.jitter > 0.0:
        t = t + rng.uniform(-0.5, 0.5, n) * errors.jitter / rate
        t = np.maximum.accumulate(t)
    keep = np.ones(n, dtype=bool)
    for _ in range(errors.gaps):
        width = max(1, n // 10)
        start = int(rng.integers(1, max(2, n - width - 1)))
        keep[start : start + width] = False
    return t[keep], p[keep], quat[keep]
