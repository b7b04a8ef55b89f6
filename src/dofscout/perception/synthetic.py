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

__all__ = ["SyntheticTrajectory", "random_unit", "synthetic_trajectory"]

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


def synthetic_trajectory(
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
        joint_type: "rigid", "prismatic" or "revolute".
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
    if joint_type not in ("rigid", "prismatic", "revolute"):
        raise ConfigError(f"joint_type: {joint_type!r}; allowed are rigid, prismatic, revolute")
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
