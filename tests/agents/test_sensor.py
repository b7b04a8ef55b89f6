"""The pose sensor's noise and its moved test."""

import numpy as np
import pytest

from dofscout.agents import moved_beyond_noise, observe_poses

SIGMA_P, SIGMA_O, ALPHA = 0.002, 0.01, 0.01


def _track(n, shift):
    p = np.zeros((n, 3))
    p[n // 2 :, 0] = shift
    q = np.tile([0.0, 0.0, 0.0, 1.0], (n, 1))
    return p, q


def _moved(p, q, rng):
    po, qo = observe_poses(p, q, rng, SIGMA_P, SIGMA_O)
    return moved_beyond_noise(
        po, qo, rest_n=5, position_noise=SIGMA_P, orientation_noise=SIGMA_O, alpha=ALPHA
    )


def test_noise_has_the_stated_spread():
    rng = np.random.default_rng(0)
    p, q = _track(20000, 0.0)
    po, qo = observe_poses(p, q, rng, SIGMA_P, SIGMA_O)
    assert np.std(po, axis=0) == pytest.approx([SIGMA_P] * 3, rel=0.03)
    # Small rotations: the quaternion's vector part is half the rotation vector.
    assert np.std(2 * qo[:, :3], axis=0) == pytest.approx([SIGMA_O] * 3, rel=0.03)
    assert np.all(qo[:, 3] >= 0)


def test_false_alarm_rate_is_at_most_alpha():
    rng = np.random.default_rng(1)
    p, q = _track(20, 0.0)
    alarms = sum(_moved(p, q, rng) for _ in range(2000))
    assert alarms / 2000 <= ALPHA + 3 * np.sqrt(ALPHA / 2000)  # Bonferroni is conservative


def test_a_move_of_2_cm_is_seen():
    rng = np.random.default_rng(2)
    p, q = _track(20, 0.02)  # the resting-pose threshold is ~8.5 mm at these settings
    assert all(_moved(p, q, rng) for _ in range(200))


def _moved_held(p, q, rng, held):
    po, qo = observe_poses(p, q, rng, SIGMA_P, SIGMA_O)
    return moved_beyond_noise(
        po, qo, rest_n=5, position_noise=SIGMA_P, orientation_noise=SIGMA_O, alpha=ALPHA,
        held=held,
    )  # fmt: skip


def test_a_stroke_hold_off_the_rest_is_motion_and_a_still_hold_is_not():
    # A part held 9 mm up its slide for 8 samples, then let go back where it
    # started (a stove burner): no sample is beyond noise, the hold's mean is.
    rng = np.random.default_rng(2)
    p, q = _track(30, 0.0)
    p[10:18, 2] = 0.009
    held = slice(10, 18)
    assert sum(_moved(p, q, rng) for _ in range(200)) < 100
    assert sum(_moved_held(p, q, rng, held) for _ in range(200)) > 180
    # Still throughout: the extra tests keep the false-alarm rate within alpha.
    still, _ = _track(30, 0.0)
    alarms = sum(_moved_held(still, q, rng, held) for _ in range(2000))
    assert alarms / 2000 <= ALPHA + 3 * np.sqrt(ALPHA / 2000)
