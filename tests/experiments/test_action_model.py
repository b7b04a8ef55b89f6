"""The physical world's model of its actions: contact records, no-motion weight, θ direction."""

import numpy as np

from dofscout.belief import SceneBelief
from dofscout.experiments.physical import contact_record, no_motion_weight


def test_contact_record_and_no_motion_weight():
    face, edge = np.array([0.0, -1.0, 0.0]), np.array([1.0, 0.0, 0.0])
    tried = [(face, 2, False), (face, 2, False)]
    np.testing.assert_allclose(contact_record(tried, face, 2), [0.0, 2.0])
    np.testing.assert_allclose(contact_record(tried, face, 1), [0.0, 1.0])  # the other kind, half
    np.testing.assert_allclose(contact_record(tried, edge, 2), [0.0, 0.0])  # untried face
    b = SceneBelief(["a", "b"])
    w = no_motion_weight(b, np.array([0, 1]), np.array([1.0, 0.0]))
    np.testing.assert_allclose(w, [1.0, 0.0])  # the paper's count; nothing from a sure block
    # Nearly a martingale: the expected P(movable) after the action is (about) today's.
    pi, ps = 0.6, 0.5
    wn = float(no_motion_weight(b, np.array([0]), np.array([pi]))[0])
    after_move, after_none = 2 / 3, 1 / (2 + wn)
    expected = pi * (1 - ps) * after_move + (1 - pi * (1 - ps)) * after_none
    assert abs(expected - 0.5) < 0.02
