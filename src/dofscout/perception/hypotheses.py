"""Minimal sample sets for the sample consensus, and a helper the models share.

Each joint model (:mod:`dofscout.perception.models`) draws its own minimal
sets (one pose for rigid, two for prismatic, three positions or two
orientations for revolute) with :func:`distinct_samples` and builds all its
hypotheses at once as arrays.
"""

import numpy as np
from numpy.typing import NDArray

from dofscout.perception.kernels import smallest_k
from dofscout.perception.rotations import cross, norm

__all__ = ["distinct_samples", "perpendicular"]

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.int64]


def perpendicular(axis: FloatArray) -> FloatArray:
    """A unit vector ⊥ each unit ``axis``, shape (..., 3)."""
    helper = np.where(
        np.abs(axis[..., :1]) < 0.9, np.array([1.0, 0.0, 0.0]), np.array([0.0, 1.0, 0.0])
    )
    v = cross(axis, helper)
    out: FloatArray = v / norm(v, keepdims=True)
    return out


def distinct_samples(rng: np.random.Generator, n: int, h: int, k: int) -> IntArray:
    """``h`` draws of ``k`` distinct indices below ``n`` (k ≤ n), shape (h, k).

    Each draw is the indices of the k smallest of n uniform numbers, in
    ascending order of those numbers (compiled: O(k·n), not a partition).
    """
    if not 1 <= k <= n:
        msg = f"distinct_samples: k = {k} indices below n = {n}; allowed 1 <= k <= n"
        raise ValueError(msg)
    return smallest_k(rng.random((h, n)), k)
