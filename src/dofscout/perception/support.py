"""The traversed range of a 1-DOF model's joint coordinate.

A prismatic or revolute model is a whole line or circle, but an articulated
part only ever traversed the stretch of it that the track covers. Scoring a
pose by its distance to the whole line or circle lets a model claim an
outlier that happens to lie on the far side of its circle as an inlier: a
3-D circle has two more free parameters than a line, so for a short drawer
one of the circles compatible with the track can nearly always be bent
through any one outlier, and each claimed outlier is worth χ²/2 + λ ≈ 14
nats — more than any BIC complexity difference. Scoring against the
traversed stretch instead (the model's configuration clamped to the support
of its inlier poses) removes that freedom: inside the support nothing
changes, a pose beyond it is as far from the model as it is from the
stretch's end (each model's ``clamped_errors``).

The support is the range of the inlier poses' q after removing isolated
groups of at most a few poses, separated from the rest by a gap much wider
than both the noise and the typical spacing of the track.
"""

import numpy as np
from numpy.typing import NDArray

from dofscout.perception.kernels import traversed
from dofscout.perception.models.base import Support

__all__ = ["Support", "traversed_support"]

FloatArray = NDArray[np.float64]
BoolArray = NDArray[np.bool_]

_GAP_NOISE = 6.0  # a gap wider than 6 σ_q is not noise between neighbours
_GAP_SPACING = 10.0  # ... nor 10 typical spacings of the track
_MIN_GROUP = 3  # groups of fewer poses beyond such a gap are not the track
_MIN_GROUP_FRACTION = 0.05  # ... nor groups holding under 5 % of the inliers
_MARGIN = 3.0  # the support reaches 3 σ_q past its outermost pose
_OPTIONS = np.array([_GAP_NOISE, _GAP_SPACING, _MIN_GROUP, _MIN_GROUP_FRACTION])


def traversed_support(
    q: FloatArray,
    inlier: BoolArray,
    sigma_q: float,
    *,
    periodic: bool,
    smooth: BoolArray | None = None,
) -> Support | None:
    """Range of q the track traversed, as (centre, half-width).

    Args:
        q: shape (n,), each pose's configuration [m or rad].
        inlier: shape (n,), the poses to take the range from.
        sigma_q: noise of one q [m or rad].
        periodic: q is an angle (revolute); the range is found relative to the
            inliers' circular mean.
        smooth: shape (n,), poses the range covers whatever their groups:
            those a smooth path in time explains (not gross outliers). A
            fast stretch of the push is a few poses far apart in q, which
            the groups alone would cut off as isolated (a door slammed
            through 0.8 rad in six poses read as a free body, its first
            five poses outliers of the door); ``None``: none.

    Returns:
        ``None`` (no clamping) with fewer than two inliers, or when the
        range covers the whole circle.
    """
    return traversed(
        q, inlier, sigma_q, periodic=periodic, smooth=smooth, options=_OPTIONS, margin=_MARGIN
    )
