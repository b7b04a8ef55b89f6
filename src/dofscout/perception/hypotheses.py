"""Minimal-set hypotheses of each articulation model for the sample consensus.

The sample consensus draws minimal sets (one pose for rigid, two for
prismatic, three positions or two orientations for revolute) and builds all
hypotheses of a model at once as arrays; :mod:`dofscout.perception.refits`
refines the best.
"""

import numpy as np
from numpy.typing import NDArray

from dofscout.perception.rotations import cross, quat_axis_angle, quat_conjugate, quat_multiply

__all__ = ["perpendicular", "prismatic_hypotheses", "revolute_hypotheses", "rigid_hypotheses"]

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.int64]
BoolArray = NDArray[np.bool_]


def perpendicular(axis: FloatArray) -> FloatArray:
    """A unit vector ⊥ each unit ``axis``, shape (..., 3)."""
    helper = np.where(
        np.abs(axis[..., :1]) < 0.9, np.array([1.0, 0.0, 0.0]), np.array([0.0, 1.0, 0.0])
    )
    v = cross(axis, helper)
    out: FloatArray = v / np.linalg.norm(v, axis=-1, keepdims=True)
    return out


def _distinct(rng: np.random.Generator, n: int, h: int, k: int) -> IntArray:
    """``h`` draws of ``k`` distinct indices below ``n`` (k ≤ n), shape (h, k)."""
    idx: IntArray = np.argpartition(rng.random((h, n)), k - 1, axis=1)[:, :k].astype(np.int64)
    return idx


def rigid_hypotheses(
    p: FloatArray, quat: FloatArray | None, rng: np.random.Generator, h: int
) -> tuple[FloatArray, FloatArray | None]:
    """Rigid poses at ``h`` drawn observations: position (h, 3), orientation (h, 4)."""
    i = rng.integers(0, p.shape[0], size=h)
    return p[i], None if quat is None else quat[i]


def prismatic_hypotheses(
    p: FloatArray, quat: FloatArray | None, rng: np.random.Generator, h: int
) -> tuple[FloatArray, FloatArray, FloatArray | None, BoolArray]:
    """Lines through ``h`` drawn pairs of positions.

    Returns:
        ``(origin (h, 3), direction (h, 3), orientation (h, 4) or None,
        valid (h,))``; a pair of coincident positions is not valid.
    """
    ij = _distinct(rng, p.shape[0], h, 2)
    d = p[ij[:, 1]] - p[ij[:, 0]]
    norm = np.linalg.norm(d, axis=1)
    valid: BoolArray = norm > 1e-12
    direction = np.where(valid[:, None], d / np.maximum(norm, 1e-300)[:, None], [1.0, 0.0, 0.0])
    r0 = None if quat is None else quat[ij[:, 0]]
    return p[ij[:, 0]], direction, r0, valid


# Radius of the flat circle over its chord: its sagitta is chord / 800, a line
# to any data, and its angles stay far from round-off.
_FLAT_RADIUS = 100.0


def _flat_circle(p: FloatArray) -> tuple[FloatArray, FloatArray, IntArray, BoolArray]:
    """One nearly straight circle through the track's two extreme positions.

    The revolute family contains circles as flat as one likes, so its best fit
    can never be worse than the straight line's; without this hypothesis two
    positions (or exactly collinear ones) leave no circle at all, and BIC
    would give a door probability 0 that the data cannot justify. Its
    complexity charge still makes the line preferred when nothing bends.

    Returns:
        ``(center (1, 3), axis (1, 3), first (1,), valid (1,))``.
    """
    mean = p.mean(axis=0)
    rel = p - mean
    direction = np.linalg.eigh(rel.T @ rel)[1][:, -1]
    along = rel @ direction
    i, j = int(np.argmin(along)), int(np.argmax(along))
    chord = p[j] - p[i]
    length = float(np.linalg.norm(chord))
    ok = length > 1e-9 * (1.0 + float(np.max(np.abs(p))))
    u = chord / length if ok else np.array([1.0, 0.0, 0.0])
    normal = perpendicular(u)
    radius = _FLAT_RADIUS * length
    offset = np.sqrt(max(radius**2 - 0.25 * length**2, 0.0))
    center = 0.5 * (p[i] + p[j]) + offset * normal
    return center[None], cross(u, normal)[None], np.array([i]), np.array([ok])


def revolute_hypotheses(
    p: FloatArray, quat: FloatArray | None, rng: np.random.Generator, h: int
) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray, FloatArray | None, BoolArray]:
    """Revolute hypotheses from drawn minimal sets.

    Circles through triples of positions and, with orientations, axes of
    relative rotations between pairs (half of the draws each), plus one
    nearly straight circle through the two extreme positions
    (:func:`_flat_circle`).

    Returns:
        ``(center (h, 3), axis (h, 3), u0 (h, 3), radius (h,), orientation
        (h, 4) or None, valid (h,))``; q = 0 at the first pose of each set.
    """
    n = p.shape[0]
    centers, axes, firsts, valids = [], [], [], []
    h_pairs = h // 2 if quat is not None and n >= 2 else 0
    if n >= 3 and h - h_pairs > 0:
        ijk = _distinct(rng, n, h - h_pairs, 3)
        a = p[ijk[:, 0]] - p[ijk[:, 2]]
        b = p[ijk[:, 1]] - p[ijk[:, 2]]
        axb = cross(a, b)
        s2 = np.sum(axb**2, axis=1)
        ok = s2 > 1e-12 * np.sum(a**2, axis=1) * np.sum(b**2, axis=1) + 1e-300
        num = cross(np.sum(a**2, axis=1)[:, None] * b - np.sum(b**2, axis=1)[:, None] * a, axb)
        centers.append(p[ijk[:, 2]] + num / (2.0 * np.maximum(s2, 1e-300))[:, None])
        axes.append(np.where(ok[:, None], axb / np.sqrt(np.maximum(s2, 1e-300))[:, None], 0.0))
        firsts.append(ijk[:, 0])
        valids.append(ok)
    if h_pairs > 0 and quat is not None:
        ij = _distinct(rng, n, h_pairs, 2)
        axis, angle = quat_axis_angle(quat_multiply(quat[ij[:, 1]], quat_conjugate(quat[ij[:, 0]])))
        ok = angle > 1e-6
        d = p[ij[:, 1]] - p[ij[:, 0]]
        d_perp = d - np.sum(d * axis, axis=1, keepdims=True) * axis
        cot_half = 1.0 / np.tan(0.5 * np.maximum(angle, 1e-6))
        mid = 0.5 * (p[ij[:, 0]] + p[ij[:, 1]])
        centers.append(mid + 0.5 * cot_half[:, None] * cross(axis, d_perp))
        axes.append(axis)
        firsts.append(ij[:, 0])
        valids.append(ok)
    if n >= 2:
        flat_center, flat_axis, flat_first, flat_ok = _flat_circle(p)
        centers.append(flat_center)
        axes.append(flat_axis)
        firsts.append(flat_first)
        valids.append(flat_ok)
    if not centers:
        z = np.zeros((0, 3))
        return z, z, z, np.zeros(0), None if quat is None else np.zeros((0, 4)), np.zeros(0, bool)
    center = np.concatenate(centers)
    first = np.concatenate(firsts)
    valid: BoolArray = np.concatenate(valids)
    axis = np.concatenate(axes)
    axis = np.where(valid[:, None], axis, [0.0, 0.0, 1.0])
    rel = p[first] - center
    radial = rel - np.sum(rel * axis, axis=1, keepdims=True) * axis
    radius = np.linalg.norm(radial, axis=1)
    u0 = np.where(
        (radius > 1e-12)[:, None], radial / np.maximum(radius, 1e-300)[:, None], perpendicular(axis)
    )
    valid &= np.all(np.isfinite(center), axis=1) & np.isfinite(radius)
    center = np.where(valid[:, None], center, p[first])
    return center, axis, u0, radius, None if quat is None else quat[first], valid
