"""Synthetic joint series for tests, benchmarks and the CLI's examples.

The truth is simulated with a finer step than the observations (``substeps``
per sample) so that inference does not fit data made by its own
discretisation.
"""

import numpy as np
from numpy.typing import NDArray

from dofscout.dynamics.model import simulate
from dofscout.errors import ConfigError

__all__ = ["synthetic_series"]

FloatArray = NDArray[np.float64]


def synthetic_series(
    lower: float,
    upper: float,
    friction: float,
    *,
    p0: float,
    v0: float,
    n: int,
    dt: float,
    noise_sd: float,
    rng: np.random.Generator,
    substeps: int = 10,
) -> tuple[FloatArray, FloatArray]:
    """A noisy series of the point-mass model and its noise-free truth.

    Args:
        lower: lower limit L [rad or m].
        upper: upper limit U > L [rad or m].
        friction: Coulomb deceleration F >= 0 [rad/s² or m/s²].
        p0: initial position in [L, U] [rad or m].
        v0: initial velocity [rad/s or m/s].
        n: number of samples >= 1.
        dt: sample interval [s].
        noise_sd: observation noise sd >= 0 [rad or m].
        rng: random generator for the noise.
        substeps: simulation steps per sample for the truth.

    Returns:
        ``(observed, truth)``, each shape (n,) [rad or m].
    """
    if not (upper > lower and lower <= p0 <= upper and friction >= 0 and n >= 1 and dt > 0):
        raise ConfigError(
            "synthetic_series: need lower <= p0 <= upper, upper > lower, friction >= 0, "
            f"n >= 1, dt > 0; got L={lower}, U={upper}, p0={p0}, F={friction}, n={n}, dt={dt}"
        )
    k = max(int(substeps), 1)
    row = np.array([[lower, upper, friction, p0, v0]])
    fine = simulate(row, (n - 1) * k + 1, dt / k)[0]
    truth = np.asarray(fine[::k])
    observed = truth + noise_sd * rng.standard_normal(n)
    return np.asarray(observed), truth
