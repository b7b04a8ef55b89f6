"""Categorical distributions from pseudo-counts, vectorized over leading axes."""

import numpy as np
from numpy.typing import NDArray

__all__ = ["categorical_entropy", "probabilities_from_counts"]

FloatArray = NDArray[np.float64]


def probabilities_from_counts(counts: FloatArray) -> FloatArray:
    """Normalise pseudo-counts along the last axis.

    Args:
        counts: shape (..., k), non-negative, positive sum.

    Returns:
        shape (..., k), the predictive probabilities count / total.
    """
    p: FloatArray = counts / counts.sum(axis=-1, keepdims=True)
    return p


def categorical_entropy(p: FloatArray) -> FloatArray:
    """Shannon entropy [nats] along the last axis, with 0·log 0 = 0.

    Args:
        p: shape (..., k), probabilities summing to 1 along the last axis.

    Returns:
        shape (...), the entropies.
    """
    with np.errstate(divide="ignore", invalid="ignore"):
        terms = np.where(p > 0.0, -p * np.log(np.where(p > 0.0, p, 1.0)), 0.0)
    result: FloatArray = terms.sum(axis=-1)
    return result
