"""The pose sensor: Gaussian noise on true poses, and whether a track moved beyond it."""

import numpy as np
from numpy.typing import NDArray
from scipy.spatial.transform import Rotation
from scipy.stats import chi

__all__ = ["moved_beyond_noise", "observe_poses"]

FloatArray = NDArray[np.float64]


def observe_poses(
    p_world: FloatArray,
    quat_xyzw: FloatArray,
    rng: np.random.Generator,
    position_noise: float,
    orientation_noise: float,
) -> tuple[FloatArray, FloatArray]:
    """Noisy observations of true poses.

    Args:
        p_world: shape (n, 3), true positions [m].
        quat_xyzw: shape (n, 4), true orientations, scalar last.
        rng: the noise's randomness.
        position_noise: standard deviation per position component [m].
        orientation_noise: standard deviation per component of a random
            rotation vector composed onto each orientation [rad].

    Returns:
        ``(p, quat)``: shape (n, 3) and (n, 4); quaternions with w >= 0.
    """
    p = p_world + rng.normal(scale=position_noise, size=p_world.shape)
    noise = Rotation.from_rotvec(rng.normal(scale=orientation_noise, size=p_world.shape))
    quat = (noise * Rotation.from_quat(quat_xyzw)).as_quat()
    quat *= np.where(quat[:, 3:4] < 0, -1.0, 1.0)  # one hemisphere: w >= 0
    return p, quat


def moved_beyond_noise(
    p_world: FloatArray,
    quat_xyzw: FloatArray,
    *,
    rest_n: int,
    position_noise: float,
    orientation_noise: float,
    alpha: float,
    held: slice | None = None,
) -> bool:
    """Whether observed poses moved beyond noise, at false-alarm rate ``alpha``.

    Three tests share ``alpha`` (Bonferroni): the largest position and
    orientation displacement from the first sample, and the displacement of
    the mean of the last ``rest_n`` samples (the resting pose, less noisy).
    Without motion each displacement is a 3-D Gaussian of known variance per
    axis (rotation vectors alike), so its norm over its scale is chi(3).

    Args:
        p_world: shape (n, 3), observed positions [m].
        quat_xyzw: shape (n, 4), observed orientations, scalar last.
        rest_n: samples averaged for the final pose.
        position_noise: the sensor's position standard deviation [m].
        orientation_noise: the sensor's orientation standard deviation [rad].
        alpha: probability of calling a still object moved.
        held: the samples of a stroke's stall hold, or ``None``: their mean's
            displacement from the first pose and from the resting one are a
            fourth and a fifth test. A part held at its stop that falls back
            once let go (a stove burner 1 cm up its slide, under a sensor
            noise of 2 mm) showed no single sample beyond noise; its hold's
            mean of 8 samples lay 8.7 mm from the first pose, within that
            pose's noise, and clearly off the mean of where it came to rest.
    """
    n = len(p_world) - 1
    if n < 1:
        return False
    sp, so = max(position_noise, 1e-6), max(orientation_noise, 1e-6)
    dp = np.linalg.norm(p_world[1:] - p_world[0], axis=1)
    rot = Rotation.from_quat(quat_xyzw)
    da = (rot[1:] * rot[0].inv()).magnitude()
    tests = 3 if held is None else 5
    c_max = float(chi.ppf(1.0 - alpha / (tests * n), 3)) * np.sqrt(2.0)
    r = min(rest_n, n)
    c_end = float(chi.ppf(1.0 - alpha / tests, 3)) * np.sqrt(1.0 + 1.0 / r)
    d_end = float(np.linalg.norm(p_world[-r:].mean(axis=0) - p_world[0]))
    moved = bool(np.any(dp > c_max * sp) or np.any(da > c_max * so) or d_end > c_end * sp)
    if held is None or moved:
        return moved
    hold = p_world[held]
    if len(hold) == 0:
        return False
    # The hold's mean against the first pose and against the resting one.
    c = float(chi.ppf(1.0 - alpha / tests, 3))
    h = hold.mean(axis=0)
    from_start = np.linalg.norm(h - p_world[0]) > c * np.sqrt(1.0 + 1.0 / len(hold)) * sp
    from_rest = (
        np.linalg.norm(h - p_world[-r:].mean(axis=0)) > c * np.sqrt(1.0 / r + 1.0 / len(hold)) * sp
    )
    return bool(from_start or from_rest)
