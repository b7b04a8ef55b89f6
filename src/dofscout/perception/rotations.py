"""Vectorized unit-quaternion helpers, scalar last (x, y, z, w) as in ``Interaction``.

Pure functions on arrays that broadcast over leading dimensions; written here
rather than through ``scipy.spatial.transform.Rotation`` because the sample
consensus evaluates thousands of (hypothesis, pose) pairs at once and needs
plain arrays of any leading shape.
"""

import numpy as np
from numpy.typing import NDArray

__all__ = [
    "cross",
    "norm",
    "quat_angle",
    "quat_axis_angle",
    "quat_conjugate",
    "quat_from_axis_angle",
    "quat_mean",
    "quat_multiply",
    "quat_normalize",
    "quat_swing_angle",
    "quat_twist_angle",
    "rotvec_from_quat",
]

FloatArray = NDArray[np.float64]


def norm(x: FloatArray, *, keepdims: bool = False) -> FloatArray:
    """Euclidean norm over the last axis: ``numpy.linalg.norm(x, axis=-1)``, same values.

    Without its argument handling, which costs more than the sum on the
    small arrays of the estimator's inner loops.
    """
    out: FloatArray = np.sqrt(np.sum(x * x, axis=-1, keepdims=keepdims))
    return out


def cross(a: FloatArray, b: FloatArray) -> FloatArray:
    """Cross product over the last axis, broadcasting, shape (..., 3).

    Component-wise because ``numpy.cross`` costs ~15x more on small arrays.
    """
    a0, a1, a2 = a[..., 0], a[..., 1], a[..., 2]
    b0, b1, b2 = b[..., 0], b[..., 1], b[..., 2]
    out: FloatArray = np.stack([a1 * b2 - a2 * b1, a2 * b0 - a0 * b2, a0 * b1 - a1 * b0], axis=-1)
    return out


def quat_normalize(q: FloatArray) -> FloatArray:
    """Unit quaternions with non-negative w (q and -q are the same rotation).

    Args:
        q: shape (..., 4), scalar last; must have non-zero norm.

    Returns:
        shape (..., 4).
    """
    q = q / norm(q, keepdims=True)
    out: FloatArray = np.where(q[..., 3:4] < 0.0, -q, q)
    return out


def quat_conjugate(q: FloatArray) -> FloatArray:
    """The inverse of unit quaternions, shape (..., 4)."""
    out: FloatArray = q * np.array([-1.0, -1.0, -1.0, 1.0])
    return out


def quat_multiply(a: FloatArray, b: FloatArray) -> FloatArray:
    """Hamilton product a·b (apply b, then a), broadcasting, shape (..., 4)."""
    ax, ay, az, aw = a[..., 0], a[..., 1], a[..., 2], a[..., 3]
    bx, by, bz, bw = b[..., 0], b[..., 1], b[..., 2], b[..., 3]
    out: FloatArray = np.stack(
        [
            aw * bx + ax * bw + ay * bz - az * by,
            aw * by - ax * bz + ay * bw + az * bx,
            aw * bz + ax * by - ay * bx + az * bw,
            aw * bw - ax * bx - ay * by - az * bz,
        ],
        axis=-1,
    )
    return out


def quat_angle(q: FloatArray) -> FloatArray:
    """Rotation angle of unit quaternions, shape (...), in [0, pi] [rad].

    Uses atan2 of the vector and scalar parts, accurate near zero where
    ``arccos(w)`` is not.
    """
    out: FloatArray = 2.0 * np.arctan2(norm(q[..., :3]), np.abs(q[..., 3]))
    return out


def quat_axis_angle(q: FloatArray) -> tuple[FloatArray, FloatArray]:
    """Unit axis, shape (..., 3), and angle, shape (...), in [0, pi] [rad].

    The axis of a (near) identity rotation is returned as +z.
    """
    q = np.where(q[..., 3:4] < 0.0, -q, q)
    v = q[..., :3]
    s = norm(v, keepdims=True)
    axis: FloatArray = np.where(s > 1e-12, v / np.maximum(s, 1e-300), np.array([0.0, 0.0, 1.0]))
    angle: FloatArray = 2.0 * np.arctan2(s[..., 0], q[..., 3])
    return axis, angle


def quat_from_axis_angle(axis: FloatArray, angle: FloatArray) -> FloatArray:
    """Quaternions of rotations by ``angle`` [rad] about unit ``axis``.

    Args:
        axis: shape (..., 3), unit vectors.
        angle: shape (...), [rad].

    Returns:
        shape (..., 4).
    """
    half = 0.5 * np.asarray(angle, dtype=np.float64)[..., None]
    out: FloatArray = np.concatenate(
        [axis * np.sin(half), np.broadcast_to(np.cos(half), axis.shape[:-1] + (1,))], axis=-1
    )
    return out


def quat_twist_angle(q: FloatArray, axis: FloatArray) -> FloatArray:
    """Signed angle of the twist of ``q`` about ``axis`` (swing-twist split).

    Args:
        q: shape (..., 4), unit quaternions.
        axis: shape (..., 3), unit vectors (broadcast against ``q``).

    Returns:
        shape (...), in (-pi, pi] [rad], positive by the right-hand rule.
    """
    proj = np.sum(q[..., :3] * axis, axis=-1)
    out: FloatArray = 2.0 * np.arctan2(proj, q[..., 3])
    out = np.where(out > np.pi, out - 2.0 * np.pi, out)
    out = np.where(out <= -np.pi, out + 2.0 * np.pi, out)
    return out


def quat_swing_angle(q: FloatArray, axis: FloatArray) -> FloatArray:
    """Angle of the part of ``q`` that is not a rotation about ``axis`` [rad].

    It is the orientation error left once the best rotation about ``axis`` is
    taken out; shape (...), in [0, pi].
    """
    proj = np.sum(q[..., :3] * axis, axis=-1)
    perp2 = np.maximum(np.sum(q[..., :3] ** 2, axis=-1) - proj**2, 0.0)
    out: FloatArray = 2.0 * np.arctan2(np.sqrt(perp2), np.sqrt(q[..., 3] ** 2 + proj**2))
    return out


def quat_mean(q: FloatArray, weights: FloatArray) -> FloatArray:
    """Weighted chordal mean of unit quaternions (Markley et al. 2007).

    Args:
        q: shape (n, 4).
        weights: shape (n,), non-negative, not all zero.

    Returns:
        shape (4,), the eigenvector of sum w q qᵀ with the largest eigenvalue.
    """
    m = (q * weights[:, None]).T @ q
    _, vecs = np.linalg.eigh(m)
    out: FloatArray = quat_normalize(vecs[:, -1])
    return out


def rotvec_from_quat(q: FloatArray) -> FloatArray:
    """Rotation vectors (axis · angle, angle in [0, π]) of unit quaternions, shape (..., 3)."""
    q = np.where(q[..., 3:4] < 0.0, -q, q)
    v = q[..., :3]
    s = norm(v, keepdims=True)
    angle = 2.0 * np.arctan2(s, q[..., 3:4])
    # angle / s → 2 as s → 0 (small-angle limit of 2·atan2(s, w) / s with w → 1)
    scale = np.where(s > 1e-12, angle / np.maximum(s, 1e-300), 2.0)
    out: FloatArray = v * scale
    return out
