"""The revolute family nests the straight line: it is never ruled out by geometry alone."""

import numpy as np
import pytest

from dofscout.perception import FitConfig, fit

WHITE = FitConfig(selection="white")  # the white-noise BIC these tests are about


def test_two_positions_leave_door_and_drawer_open():
    # Two positions fit a line and a circle equally well; only the circle's
    # two extra parameters (2·log 2 in BIC) separate them: 2/3 against 1/3.
    p = np.array([[0.0, 0.0, 0.0], [0.1, 0.0, 0.0]])
    f = fit(p, sigma_pos=0.005, rng=np.random.default_rng(0), config=WHITE)
    assert f.joint_type == "prismatic"
    assert f.probabilities["prismatic"] == pytest.approx(2 / 3, abs=0.01)
    assert f.probabilities["revolute"] == pytest.approx(1 / 3, abs=0.01)


def test_exactly_straight_track_still_scores_a_circle():
    # Noise-free collinear positions: no three of them define a circle, yet a
    # circle as flat as one likes fits them; the line must win on complexity.
    p = np.c_[np.linspace(0.0, 0.3, 40), np.zeros(40), np.full(40, 0.5)]
    f = fit(p, sigma_pos=0.005, rng=np.random.default_rng(1), config=WHITE)
    assert f.joint_type == "prismatic"
    assert np.isfinite(f.bic["revolute"])
    # BIC charges the circle 2·log 40 more: odds 1/40 against the line.
    assert f.probabilities["revolute"] == pytest.approx(1 / 41, rel=0.2)
    assert f.bic["revolute"] - f.bic["prismatic"] == pytest.approx(2 * np.log(40), abs=0.5)
