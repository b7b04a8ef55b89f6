"""Time parametrisation under velocity and acceleration limits.

The smooth path goes through TOPP-RA (``toppra``): a cubic spline through the
waypoints, parametrised time-optimally under per-coordinate velocity and
acceleration limits on a grid. A spline may leave the checked polyline
between waypoints, so the timed samples are checked again; if any fails, the
polyline itself is timed exactly: each segment a rest-to-rest trapezoidal
(or triangular) velocity profile whose peak velocity and acceleration along
the segment respect every coordinate's limit. Slower, but it is exactly the
checked path.
"""

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from dofscout.errors import ConfigError
from dofscout.motion.space import ConfigSpace

__all__ = ["Trajectory", "time_polyline", "time_spline"]

FloatArray = NDArray[np.float64]


@dataclass(frozen=True)
class Trajectory:
    """A timed motion, sampled finely enough to be checked sample by sample.

    Attributes:
        t: shape (m,), sample times from 0 [s].
        q: shape (m, n), configurations [m or rad].
        method: ``"toppra"`` or ``"trapezoid"``.
    """

    t: FloatArray
    q: FloatArray
    method: str

    @property
    def duration(self) -> float:
        """Total time [s]."""
        return float(self.t[-1])


def _check_limits(vmax: FloatArray, amax: FloatArray) -> None:
    if not (np.all(vmax > 0) and np.all(amax > 0)):
        raise ConfigError("time parametrisation: velocity and acceleration limits must be > 0")


def _fine_times(duration: float, space: ConfigSpace, vmax: FloatArray) -> FloatArray:
    # At full speed a coordinate moves at most vmax * dt between samples.
    dt = float(np.min(space.resolution / vmax))
    return np.linspace(0.0, duration, max(int(np.ceil(duration / dt)), 1) + 1)


def time_spline(
    path: FloatArray, space: ConfigSpace, vmax: FloatArray, amax: FloatArray
) -> Trajectory | None:
    """Time a smooth path with TOPP-RA; ``None`` if the solver finds no parametrisation.

    Args:
        path: shape (k, n), waypoints (distinct consecutive points).
        space: the configuration space (its resolution sets the sampling).
        vmax: shape (n,), velocity limits [m/s or rad/s].
        amax: shape (n,), acceleration limits [m/s^2 or rad/s^2].

    Returns:
        Samples no further apart than the space's resolution in any coordinate.
    """
    import toppra as ta  # noqa: PLC0415  (loaded only when timing)
    from toppra import algorithm, constraint  # noqa: PLC0415

    _check_limits(vmax, amax)
    ta.setup_logging("WARNING")
    seg = np.linalg.norm(np.diff(path, axis=0), axis=1)
    keep = np.concatenate([[True], seg > 1e-9])
    path = path[keep]
    if len(path) < 2:
        return Trajectory(np.zeros(1), path[:1].copy(), "toppra")
    s = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(path, axis=0), axis=1))])
    spline = ta.SplineInterpolator(s, path)
    limits_v = np.stack([-vmax, vmax], axis=1)
    limits_a = np.stack([-amax, amax], axis=1)
    # An explicit grid: toppra's adaptive grid selection costs ~100 ms.
    grid = np.linspace(0.0, s[-1], max(2 * len(path), 50) + 1)
    constraints = [
        constraint.JointVelocityConstraint(limits_v),
        constraint.JointAccelerationConstraint(limits_a),
    ]
    instance = algorithm.TOPPRA(
        constraints,
        spline,
        gridpoints=grid,
        parametrizer="ParametrizeConstAccel",
        solver_wrapper="seidel",
    )
    traj = instance.compute_trajectory()
    if traj is None:
        return None
    t = _fine_times(float(traj.duration), space, vmax)
    q = np.asarray(traj(t), dtype=float)
    # Spline overshoot can make a step longer than the resolution: refine there.
    while np.any(np.max(np.abs(np.diff(q, axis=0)) / space.resolution, axis=1) > 1.0):
        t = np.linspace(0.0, t[-1], 2 * len(t) - 1)
        q = np.asarray(traj(t), dtype=float)
    q[0], q[-1] = path[0], path[-1]
    return Trajectory(t, q, "toppra")


def time_polyline(
    path: FloatArray, space: ConfigSpace, vmax: FloatArray, amax: FloatArray
) -> Trajectory:
    """Time a polyline exactly: each segment rest to rest, trapezoidal speed.

    On a segment of direction ``d`` (per unit path parameter), the speed
    limit along it is ``min(vmax / |d|)`` and the acceleration limit
    ``min(amax / |d|)``; every coordinate then stays within its limits.

    Returns:
        Samples no further apart than the space's resolution in any coordinate.
    """
    _check_limits(vmax, amax)
    ts, qs = [np.zeros(1)], [path[:1]]
    t0 = 0.0
    for a, b in zip(path[:-1], path[1:], strict=True):
        d = b - a
        length = float(np.linalg.norm(d))
        if length < 1e-12:
            continue
        u = np.abs(d) / length
        mask = u > 0
        v = float(np.min(vmax[mask] / u[mask]))
        acc = float(np.min(amax[mask] / u[mask]))
        if length >= v * v / acc:
            t_acc, duration = v / acc, length / v + v / acc
        else:
            t_acc = float(np.sqrt(length / acc))
            duration, v = 2.0 * t_acc, acc * t_acc
        t = _fine_times(duration, space, vmax)[1:]
        s = np.where(
            t < t_acc,
            0.5 * acc * t**2,
            np.where(
                t > duration - t_acc,
                length - 0.5 * acc * (duration - t) ** 2,
                0.5 * acc * t_acc**2 + v * (t - t_acc),
            ),
        )
        ts.append(t0 + t)
        qs.append(a + (s / length)[:, None] * d)
        t0 += duration
    return Trajectory(np.concatenate(ts), np.concatenate(qs), "trapezoid")
