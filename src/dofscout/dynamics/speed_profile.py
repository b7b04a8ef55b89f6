"""The initial speed and the friction read off a series' speed profile.

Under Coulomb friction the speed falls linearly in time, ``|v(t)| = |v0| − F·t``,
and an elastic bounce keeps it: the sample-to-sample speeds of a series lie
on one line until the joint stops, whatever limits it hits. A line fitted to
them gives ``|v0|`` and ``F`` well enough to seed the MAP search near the
right number of bounces; the first difference alone (the prior centre of
``v0``) can be far off, e.g. when the joint bounces before the second sample.

An interval that contains a bounce shows less than the path's length, so it
falls below the line; such points are trimmed from the fit.
"""

import numpy as np
from numpy.typing import NDArray

__all__ = ["speed_line"]

FloatArray = NDArray[np.float64]

# A speed below this many noise sds of a difference counts as standing still.
_STILL_SDS = 3.0
# The joint has stopped after this many still intervals in a row.
_STILL_RUN = 3
# Points further below the line than this many noise sds are bounces.
_TRIM_SDS = 3.0


def speed_line(obs: FloatArray, dt: float, noise_sd: float) -> tuple[float, float] | None:
    """Fit ``|v(t)| = |v0| − F·t`` to the speeds of a series up to its stop.

    Args:
        obs: shape (n,), the series [rad or m]; NaN = missing (interpolated here).
        dt: sample interval [s].
        noise_sd: noise sd of the samples [rad or m].

    Returns:
        ``(|v0|, F)`` [rad/s or m/s, rad/s² or m/s²], or ``None`` when fewer
        than three intervals move before the joint stops. ``F`` may come out
        negative for a series that barely slows down.
    """
    t = np.arange(obs.size)
    ok = np.isfinite(obs)
    if ok.sum() < 4:
        return None
    q = np.interp(t, t[ok], obs[ok])
    speed = np.abs(np.diff(q)) / dt
    noise = np.sqrt(2.0) * noise_sd / dt
    still = speed < _STILL_SDS * noise
    run = np.convolve(still.astype(np.float64), np.ones(_STILL_RUN), "valid") >= _STILL_RUN
    stop = int(np.argmax(run)) if np.any(run) else speed.size
    if stop < 3:
        return None
    mid = (t[:stop] + 0.5) * dt
    y = speed[:stop]
    keep = np.ones(stop, dtype=np.bool_)
    coef = np.zeros(2)
    for _ in range(3):
        design = np.column_stack([np.ones(int(keep.sum())), mid[keep]])
        coef = np.asarray(np.linalg.lstsq(design, y[keep], rcond=None)[0], dtype=np.float64)
        keep = y - (coef[0] + coef[1] * mid) > -_TRIM_SDS * noise
        if keep.sum() < 3:
            return None
    return float(coef[0]), float(-coef[1])
