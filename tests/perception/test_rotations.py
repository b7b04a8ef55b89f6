import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.spatial.transform import Rotation

from dofscout.perception.rotations import (
    cross,
    quat_angle,
    quat_axis_angle,
    quat_mean,
    quat_multiply,
    quat_swing_angle,
    quat_twist_angle,
)


def test_multiply_and_angle_match_scipy():
    a = Rotation.random(50, random_state=1)
    b = Rotation.random(50, random_state=2)
    got = quat_multiply(a.as_quat(), b.as_quat())
    want = (a * b).as_quat()
    # q and -q are the same rotation
    assert np.allclose(np.abs(np.sum(got * want, axis=1)), 1.0, atol=1e-12)
    assert np.allclose(quat_angle(got), (a * b).magnitude(), atol=1e-9)


def test_cross_matches_numpy():
    rng = np.random.default_rng(0)
    a, b = rng.normal(size=(7, 3)), rng.normal(size=(7, 3))
    assert np.allclose(cross(a, b), np.cross(a, b), atol=1e-14)


@settings(max_examples=40, deadline=None)
@given(
    st.floats(-3.1, 3.1),
    st.floats(0.0, 1.5),
    st.integers(0, 2**31 - 1),
)
def test_swing_twist_split(twist, swing, seed):
    rng = np.random.default_rng(seed)
    axis = rng.normal(size=3)
    axis /= np.linalg.norm(axis)
    perp = np.cross(axis, rng.normal(size=3))
    perp /= np.linalg.norm(perp)
    q = (Rotation.from_rotvec(swing * perp) * Rotation.from_rotvec(twist * axis)).as_quat()
    # q = swing·twist with swing ⊥ axis splits back exactly (up to rounding)
    assert abs(quat_twist_angle(q, axis) - twist) < 1e-9
    assert abs(quat_swing_angle(q, axis) - swing) < 1e-6


def test_axis_angle_and_mean():
    r = Rotation.from_rotvec([0.0, 0.3, 0.0])
    axis, angle = quat_axis_angle(r.as_quat())
    assert np.allclose(axis, [0, 1, 0]) and abs(angle - 0.3) < 1e-12
    rng = np.random.default_rng(3)
    base = Rotation.random(random_state=4)
    noisy = (Rotation.from_rotvec(rng.normal(scale=0.01, size=(200, 3))) * base).as_quat()
    mean = quat_mean(noisy, np.ones(200))
    err = quat_angle(quat_multiply(mean, base.inv().as_quat()))
    assert err < 0.003  # 0.01 rad / sqrt(200) * a few
