"""The physical world's model of its actions: contact records, no-motion weight, θ direction."""

import numpy as np
import pytest

from dofscout.agents.push import Contact
from dofscout.belief import SceneBelief
from dofscout.errors import ConfigError
from dofscout.experiments.episode import _first_per_object_kind
from dofscout.experiments.interpret import constrain_limits
from dofscout.experiments.measurement import ContractionModel
from dofscout.experiments.physical import (
    ACROSS_FLOOR,
    action_force,
    blocked_at_limit,
    contact_alignment,
    contact_record,
    drag_directions,
    gesture_efficacy,
    no_motion_weight,
    panel_contact,
    prior_record,
    reach_factor,
    vertical_drag_directions,
    with_handle_pulls,
)
from dofscout.observation import ACTION_KINDS, Observation
from dofscout.strategies import ActionSet, MeasurementModel


def test_contact_record_and_no_motion_weight():
    face, edge = np.array([0.0, -1.0, 0.0]), np.array([1.0, 0.0, 0.0])
    tried = [(face, 2, False), (face, 2, False)]
    np.testing.assert_allclose(contact_record(tried, face, 2), [0.0, 2.0])
    np.testing.assert_allclose(contact_record(tried, face, 1), [0.0, 1.0])  # the other kind, half
    # Across both failed pulls: likelier to move (it moves across them, if at all).
    np.testing.assert_allclose(contact_record(tried, edge, 2), [3.0, 0.0])
    np.testing.assert_allclose(contact_record(tried, edge, 1), [1.5, 0.0])
    b = SceneBelief(["a", "b"])
    w = no_motion_weight(b, np.array([0, 1]), np.array([1.0, 0.0]))
    np.testing.assert_allclose(w, [1.0, 0.0])  # the paper's count; nothing from a sure block
    # Nearly a martingale: the expected P(movable) after the action is (about) today's.
    pi, ps = 0.6, 0.5
    wn = float(no_motion_weight(b, np.array([0]), np.array([pi]))[0])
    after_move, after_none = 2 / 3, 1 / (2 + wn)
    expected = pi * (1 - ps) * after_move + (1 - pi * (1 - ps)) * after_none
    assert abs(expected - 0.5) < 0.02


def test_failures_across_the_whole_horizontal_plane_make_a_vertical_force_likelier():
    from dofscout.experiments.physical import (  # noqa: PLC0415
        ACROSS_GAIN,
        DRAG_RECORD,
        VERTICAL_GAIN,
    )

    x, y, down = np.eye(3)[0], np.eye(3)[1], -np.eye(3)[2]
    pull = 2
    # One horizontal line failed: the room's prior keeps a vertical force's odds.
    np.testing.assert_allclose(contact_record([(y, pull, False)], down, pull), [0.0, 0.0])
    # Out of the face and along it, both failed: up or down is what is left.
    tried = [(y, pull, False), (x, pull, False), (-y, pull, False)]
    np.testing.assert_allclose(contact_record(tried, down, pull), [VERTICAL_GAIN, 0.0])
    # Half of it where the failures were of the other kind; none for a horizontal force.
    other = [(n, 1, m) for n, _, m in tried]
    np.testing.assert_allclose(contact_record(other, down, pull), [0.5 * VERTICAL_GAIN, 0.0])
    # A horizontal force gains across the other failures (the two along y),
    # and its own failure (along x) takes half of that bet back.
    np.testing.assert_allclose(contact_record(tried, x, pull), [2 * ACROSS_GAIN / 2, 1.0])
    # The mjkitchen toaster's lever: pulled out of its face (+x) twice and
    # dragged ±y, all failed. The pull that failed twice was the likeliest
    # action (its across gain 3 moved against 2 failed); pressing it down is.
    lever = [(x, pull, False), (y, pull, False), (x, pull, False), (-y, pull, False)]

    def p(record):
        return (record[0] + 1.0) / (record.sum() + 2.0)

    press = contact_record(lever, down, pull) + DRAG_RECORD  # a drag down its face
    assert p(press) > p(contact_record(lever, x, pull))


def test_a_try_the_opposite_way_counts_half():
    face = np.array([0.0, -1.0, 0.0])
    tried = [(face, 1, False)]
    # Pressed into a stop, or across a slide: an even bet for the other way.
    np.testing.assert_allclose(contact_record(tried, -face, 1), [0.0, 0.5])
    np.testing.assert_allclose(contact_record(tried, -face, 0), [0.0, 0.25])


def test_a_failure_one_way_along_a_line_others_put_it_on_means_a_stop_on_that_side():
    from dofscout.experiments.physical import ACROSS_GAIN, STOP_SIDE_GAIN  # noqa: PLC0415

    x, y = np.eye(3)[0], np.eye(3)[1]
    pull = 2
    # home's closed patio door: pulled out of its face (-x), then dragged shut
    # into its stop (-y); both failed. The pull out of the face says a part
    # that moves slides along y, so the failed drag says it rests at its stop
    # on -y: the drag open (+y) is likelier to move it than the even bet.
    tried = [(-x, pull, False), (-y, pull, False)]
    np.testing.assert_allclose(contact_record(tried, y, pull), [ACROSS_GAIN + STOP_SIDE_GAIN, 0.0])
    # Without the failure across it, the failed drag is the even bet it was.
    np.testing.assert_allclose(contact_record(tried[1:], y, pull), [0.0, 0.5])
    # Failed both ways along y: no stop on one side; the drag's own failure
    # takes its gains back, as it takes back the gain across.
    both = [*tried, (y, pull, False)]
    assert contact_record(both, y, pull)[0] == pytest.approx((ACROSS_GAIN + STOP_SIDE_GAIN) / 2.0)


def test_drags_run_both_ways_along_an_upright_face_and_not_along_a_top():
    n = np.array([1.0, 0.0, 0.0])
    drags = drag_directions(n)
    assert len(drags) == 2
    for t in drags:
        assert abs(float(t @ n)) < 1e-12 and abs(t[2]) < 1e-12
        assert np.linalg.norm(t) == pytest.approx(1.0)
    np.testing.assert_allclose(drags[0], -drags[1])
    assert drag_directions(np.array([0.0, 0.1, 0.995])) == []


def test_vertical_drags_run_up_and_down_a_tilted_face_and_start_more_doubtful():
    n = np.array([0.0, -0.8, 0.6])  # a face tilted up (a lid's front)
    up, down = vertical_drag_directions(n)
    assert abs(float(up @ n)) < 1e-12 and up[2] > 0.7
    np.testing.assert_allclose(up, -down)
    assert vertical_drag_directions(np.array([0.0, 0.1, 0.995])) == []
    ct = Contact(
        point_world=np.zeros(3), normal_world=np.array([0.0, 1.0, 0.0]),
        direction_world=np.array([0.0, -1.0, 0.0]), route=None,
    )  # fmt: skip
    contacts = with_handle_pulls([ct])[0]
    pull = ACTION_KINDS.index("pull")
    horizontal = prior_record([], contacts[1], action_force(contacts[1], "pull"), pull, drag=True)
    vertical = prior_record([], contacts[3], action_force(contacts[3], "pull"), pull, drag=True)
    assert vertical[1] > horizontal[1] and vertical[0] == horizontal[0]
    # Failed horizontal drags are across a vertical one, but lend it nothing:
    # the room's mechanisms mostly move in the horizontal plane.
    tried = [(action_force(contacts[1], "pull"), pull, False)]
    np.testing.assert_allclose(contact_record(tried, action_force(contacts[3], "pull"), pull), 0)


def test_a_robot_action_without_contact_counts_its_failures_whole():
    # The robot picks its own grasp: no force to compare, so every earlier
    # try of the kind bears on the next, and none is "across" it (which made
    # each failure raise the odds of the next try).
    none = np.zeros(3)
    tried = [(none, 2, False), (none, 2, False), (none, 1, True)]
    np.testing.assert_allclose(contact_record(tried, none, 2), [0.5, 2.0])


def test_a_force_across_the_fitted_motion_keeps_little_of_the_odds():
    class Model:
        axis = np.array([0.0, 0.0, 1.0])
        center = np.zeros(3)
        direction = np.array([1.0, 0.0, 0.0])

    class Fit:
        models = {"revolute": type("R", (), {"model": Model()})(),
                  "prismatic": type("P", (), {"model": Model()})()}  # fmt: skip

    point = np.array([0.5, 0.0, 0.0])  # on a door 0.5 m from its vertical hinge
    through_hinge = np.array([-1.0, 0.0, 0.0])
    assert reach_factor(Fit(), "revolute", point, through_hinge) == ACROSS_FLOOR
    assert reach_factor(Fit(), "revolute", point, np.array([0.0, 1.0, 0.0])) == 1.0
    assert reach_factor(Fit(), "revolute", point, np.array([-0.995, 0.0998, 0.0])) < 0.6
    # A slide: along it moves, across it does not.
    assert reach_factor(Fit(), "prismatic", point, np.array([-1.0, 0.0, 0.0])) == 1.0
    assert reach_factor(Fit(), "prismatic", point, np.array([0.0, 0.0, 1.0])) == ACROSS_FLOOR
    assert reach_factor(None, "revolute", point, through_hinge) == 1.0
    assert contact_alignment(Fit(), "revolute", np.zeros(3), through_hinge) is None


def test_with_pull_every_upright_contact_is_dragged_and_tagged():
    ct = Contact(
        point_world=np.zeros(3), normal_world=np.array([0.0, 1.0, 0.0]),
        direction_world=np.array([0.0, -1.0, 0.0]), route=None,
    )  # fmt: skip
    contacts, kinds, drags = with_handle_pulls([ct])
    # Two horizontal drags along the face, then up and down it.
    assert drags == [False, True, True, True, True]
    assert kinds[1] == kinds[2] == kinds[3] == kinds[4] == ("pull",)
    for c in contacts[1:]:
        assert abs(float(c.pull_direction_world @ ct.normal_world)) < 1e-12
    np.testing.assert_allclose([c.pull_direction_world[2] for c in contacts[1:]], [0, 0, 1, -1])
    # The paper's push alone: no drags.
    assert with_handle_pulls([ct], inward_push=False)[2] == [False]


def test_an_object_whose_motion_told_nothing_is_predicted_to_tell_little_until_it_does():
    prior = np.eye(3)
    m = ContractionModel(prior, n_objects=2)
    # Object 0's first motion narrowed nothing (a part its friction stops at once).
    m.observe(1, prior, prior * 0.999, obj=0)
    # Object 1 of the same type is then measured well.
    m.observe(1, prior, prior * 1e-4, obj=1)
    r = m.model().theta_cov
    type_info = np.linalg.inv(m.measurement_covariance()[1])
    # Geometric: the share falls by orders of magnitude, not to a quarter.
    assert np.all(np.diag(np.linalg.inv(r[0, 1])) < 1e-2 * np.diag(type_info))
    assert np.all(np.diag(np.linalg.inv(r[0, 1])) > 0.0)
    # Its next push narrows as its type's do: its prediction recovers.
    m.observe(1, prior, prior * 1e-4, obj=0)
    assert np.all(np.diag(np.linalg.inv(m.model().theta_cov[0, 1])) > 0.05 * np.diag(type_info))
    # Pushes that keep telling nothing: the prediction decays towards nothing.
    for _ in range(6):
        m.observe(1, prior * 1e-4, prior * 1e-4, obj=1)
    assert np.all(np.diag(np.linalg.inv(m.model().theta_cov[1, 1])) < 0.02 * np.diag(type_info))
    # An untouched object gets its type's mean.
    assert np.allclose(
        np.linalg.inv(m.model().theta_cov[1, 0]), np.linalg.inv(m.measurement_covariance()[0])
    )


def test_limits_are_kept_outside_the_range_the_joint_was_seen_in():
    prior_sd = np.array([1.0, 1.0, 1.0])
    cov = np.diag([0.03, 0.03, 0.5]) ** 2
    # A lower limit inferred at 1.335 ± 0.03 for a door seen at 0: no measurement at all.
    m, c, reset = constrain_limits(np.array([1.335, 1.76, 1.2]), cov, 0.0, 1.55, prior_sd)
    assert reset and m[0] < 0.0 and np.sqrt(c[0, 0]) > 0.5
    assert m[1] == pytest.approx(1.76) and c[1, 1] == pytest.approx(0.03**2)  # consistent: kept
    assert m[2] == 1.2 and c[2, 2] == pytest.approx(0.25)
    # A limit near its bound is truncated: it moves out and narrows, never crosses.
    m, c, reset = constrain_limits(np.array([-0.1, 1.56, 1.0]), cov, 0.0, 1.55, prior_sd)
    assert not reset and m[0] == pytest.approx(-0.1) and 1.55 < m[1] < 1.6
    assert np.sqrt(c[1, 1]) < 0.03
    # Every component consistent: unchanged.
    m0 = np.array([-0.5, 2.0, 1.0])
    m, c, reset = constrain_limits(m0, cov, 0.0, 1.55, prior_sd)
    np.testing.assert_allclose(m, m0)
    np.testing.assert_allclose(c, cov)


def test_clairvoyant_candidates_are_one_per_object_kind_and_family():
    obj = np.array([0, 0, 0, 0, 1, 1])
    kind = np.array([2, 2, 2, 1, 2, 2])
    family = np.array([0, 1, 1, 0, 0, 0])  # object 0: a pull, two drags, a push
    ones = np.ones(6)
    acts = ActionSet(obj, kind, ones, ones, ones, family=family)
    first, index = _first_per_object_kind(acts)
    assert index.tolist() == [0, 1, 3, 4]  # the drag is a candidate of its own
    assert first.family is not None and first.family.tolist() == [0, 1, 0, 0]
    plain, index = _first_per_object_kind(ActionSet(obj, kind, ones, ones, ones))
    assert index.tolist() == [0, 3, 4]


def test_a_push_towards_one_limit_leaves_the_other_limits_efficiency():
    prior = np.eye(3)
    m = ContractionModel(prior, n_objects=1)
    # Towards the upper limit: the upper limit and the friction narrowed, the lower did not.
    m.observe(0, prior, np.diag([1.0, 1e-4, 1e-4]), obj=0, direction=1.0)
    info = np.diag(np.linalg.inv(m.model().theta_cov[0, 0]))
    type_info = np.diag(np.linalg.inv(m.measurement_covariance()[0]))
    assert info[0] == pytest.approx(type_info[0], rel=1e-6)  # lower: as its type
    # The same push of unknown direction counts against the lower limit too.
    m2 = ContractionModel(prior, n_objects=1)
    m2.observe(0, prior, np.diag([1.0, 1e-4, 1e-4]), obj=0)
    assert np.diag(np.linalg.inv(m2.model().theta_cov[0, 0]))[0] < 0.5 * type_info[0]


def test_a_motions_direction_is_the_farther_end_of_its_path():
    from dofscout.experiments.interpret import _motion_direction  # noqa: PLC0415

    assert _motion_direction(np.array([0.1, 0.3, 0.5, 0.45])) == 1.0
    # A drawer pushed in that bounced back out past where it started: still towards the lower stop.
    assert _motion_direction(np.array([0.2, 0.0, -0.08, 0.1, 0.25])) == -1.0
    assert _motion_direction(np.array([np.nan, 0.2])) == 0.0  # one finite pose: unknown


def test_a_blocked_action_measures_a_stop_only_at_the_end_of_the_seen_range():
    b = SceneBelief(["lever"])
    b.joint_q[0] = 0.8  # resting at the top of where it was seen, [0, 0.8]
    b.theta_mean[0, 0] = [-0.3, 0.9, 5.0]
    obs = Observation(object=0, moved=False, blocked=True)
    seen = (0.0, 0.8)
    # Towards the upper limit: the stop is where it rests.
    up = blocked_at_limit(obs, b, 0, 1.0, 0.08, seen=seen)
    assert up.theta_mean is not None and up.theta_mean[1] == pytest.approx(0.8)
    assert up.theta_cov is not None and up.theta_cov[0, 0] > 1e3  # the lower limit: unmeasured
    # Towards the lower limit, seen 0.8 below where it rests: friction held it, no stop.
    assert blocked_at_limit(obs, b, 0, -1.0, 0.08, seen=seen) is obs
    # Without a seen range (as before): the lower limit would be put at 0.8.
    down = blocked_at_limit(obs, b, 0, -1.0, 0.08)
    assert down.theta_mean is not None and down.theta_mean[0] == pytest.approx(0.8)


def test_an_action_into_the_stop_it_rests_at_is_predicted_to_measure_that_stop():
    from dofscout.experiments.physical import stop_span  # noqa: PLC0415
    from dofscout.strategies import action_information  # noqa: PLC0415

    b = SceneBelief(["door"])
    b.object_counts[0] = [1.0, 3.0]
    b.joint_counts[0] = [1.0, 4.0]
    b.theta_mean[0, 1] = [-1.4, 1.6, 5.0]
    b.joint_q[0] = 0.0  # closed again, at the low end of where it was seen
    seen = (0.0, 1.55)
    assert stop_span(b, 0, 1, -1.0, seen) == pytest.approx(1.55)  # a push closing it: its stop
    assert stop_span(b, 0, 1, 1.0, seen) is None  # opening it: no stop that way
    b.joint_q[0] = 0.6
    assert stop_span(b, 0, 1, -1.0, seen) is None  # half open: friction held it
    # A push that closes it is likely blocked (p_move 0.1); with the stop it is worth trying.
    one = np.ones(1)
    plain = ActionSet(np.array([0]), np.array([1]), one * 0.1, one * 0.0, one, direction=-one)
    into = ActionSet(
        np.array([0]), np.array([1]), one * 0.1, one * 0.0, one, direction=-one,
        stop_sd=np.array([[np.inf, 0.04 * 1.55]]),
    )  # fmt: skip
    g_plain = action_information(b, plain, MeasurementModel())
    g_into = action_information(b, into, MeasurementModel())
    assert g_into[0] > g_plain[0] + 0.5
    with pytest.raises(ConfigError, match="stop_sd"):
        ActionSet(np.array([0]), np.array([1]), one, one, one, stop_sd=np.ones((1, 2)))


def test_each_gesture_learns_its_own_efficiency_and_the_strategy_reads_its_row():
    from dofscout.strategies import MeasurementModel, action_information  # noqa: PLC0415

    prior = np.eye(3)
    m = ContractionModel(prior, n_objects=1, gestures=3)
    m.observe(0, prior, np.diag([1e-4, 1e-4, 1e-4]), obj=0, gesture=1)  # a pull that measured all
    m.observe(0, prior * 1e-4, prior * 1e-4, obj=0, gesture=1)  # then one that measured nothing
    cov = m.model().theta_cov
    assert cov.shape == (3, 2, 3, 3)
    push, pull = np.diag(np.linalg.inv(cov[0, 0])), np.diag(np.linalg.inv(cov[1, 0]))
    assert np.all(pull < 0.5 * push)  # the pull fell behind; the untried push kept its type's
    b = SceneBelief(["lever"])
    b.object_counts[0] = [1.0, 5.0]
    b.joint_counts[0] = [5.0, 1.0]
    ones = np.ones(2)
    acts = ActionSet(
        np.array([0, 0]), np.array([1, 2]), ones, ones * 0.0, ones,
        direction=np.zeros(2), model_row=np.array([0, 1]),
    )  # fmt: skip
    gain = action_information(b, acts, MeasurementModel(theta_cov=cov))
    assert gain[0] > gain[1]  # the push is predicted to tell more than another pull


def test_a_limit_far_from_its_prior_is_widened_to_cover_both():
    from dofscout.experiments.interpret import widen_conflicts  # noqa: PLC0415

    prior_mean, prior_cov = np.array([-0.019, 1.575, 4.4]), np.diag([0.003, 0.003, 0.3]) ** 2
    post_mean, post_cov = np.array([-0.02, 1.710, 5.2]), np.diag([0.002, 0.001, 0.2]) ** 2
    m, c, widened = widen_conflicts(post_mean, post_cov, prior_mean, prior_cov)
    assert widened
    assert m[1] == pytest.approx(0.5 * (1.575 + 1.710)) and np.sqrt(c[1, 1]) > 0.06  # both covered
    assert m[0] == post_mean[0] and c[0, 0] == post_cov[0, 0]  # consistent: kept
    assert m[2] == post_mean[2]  # friction is not a limit
    same = widen_conflicts(prior_mean + 0.001, prior_cov, prior_mean, prior_cov)
    assert not same[2]


def test_a_stall_measures_the_stop_on_its_side_with_its_holds_noise():
    from dofscout.experiments.physical import stalled_at_limit  # noqa: PLC0415

    b = SceneBelief(["door"])
    b.theta_mean[0, 0] = [-1.4, 1.6, 5.0]
    obs = Observation(object=0, moved=True)
    out = stalled_at_limit(obs, b, (0, 1.57, 0.003), 1.0, 0.04, seen=(0.0, 1.55))
    assert out.theta_joint == 0 and out.theta_mean is not None and out.theta_cov is not None
    assert out.theta_mean[1] == pytest.approx(1.57)
    assert out.theta_cov[1, 1] == pytest.approx((0.04 * 1.55) ** 2 + 0.003**2)
    assert out.theta_cov[0, 0] > 1e3 and out.theta_cov[2, 2] > 1e3  # nothing else measured
    down = stalled_at_limit(obs, b, (0, -0.01, 0.003), -1.0, 0.04, seen=(0.0, 1.55))
    assert down.theta_mean is not None and down.theta_mean[0] == pytest.approx(-0.01)
    # A motion of unknown way measures no stop.
    assert stalled_at_limit(obs, b, (0, 1.57, 0.003), 0.0, 0.04, seen=(0.0, 1.55)) is obs


def test_a_strokes_stall_is_the_mean_over_its_hold_and_reaches_the_belief():
    from dofscout.experiments.interpret import ObjectTrack, _stall_q, interpret  # noqa: PLC0415
    from dofscout.observation import Interaction  # noqa: PLC0415

    rng = np.random.default_rng(0)
    t = np.arange(60) / 30.0
    # A drawer driven out along x at a capped speed to its stop at 0.3 m, held there.
    x = np.minimum(t * 0.3, 0.3)
    p = np.stack([x, np.zeros_like(x), np.zeros_like(x)], axis=1) + rng.normal(0, 0.002, (60, 3))
    quat = np.tile([0.0, 0.0, 0.0, 1.0], (60, 1))
    base = dict(
        object="drawer", t=t, p_world=p, quat_world=quat, moved=True, contact_world=np.zeros(3),
        force_world=np.array([150.0, 0.0, 0.0]), push_duration=1.7, sim_seconds=2.0,
        kind="pull", stroke=True,
    )  # fmt: skip
    q = x.copy()
    mean, sd = _stall_q(Interaction(**base, stalled_from=1.4), q)
    assert mean == pytest.approx(0.3) and sd == 0.0  # a noiseless coordinate
    assert _stall_q(Interaction(**base, stalled_from=None), q) is None
    b = SceneBelief(["drawer"])
    result = interpret(
        0, Interaction(**base, stalled_from=1.4), ObjectTrack(),
        theta_prior=(b.theta_mean[0].copy(), b.theta_cov[0].copy()), dt=1 / 30,
        sigma_pos=0.002, sigma_ori=0.01, rng=np.random.default_rng(1),
    )  # fmt: skip
    assert result.stall is not None and result.posterior is None  # no dynamics of a stroke
    joint, q_stall, noise = result.stall
    assert joint == 1 and result.direction == 1.0
    assert abs(abs(q_stall) - 0.3) < 0.003 and 0.0 < noise < 0.002
    # Not stalled: a stroke that ran out of time measures no stop.
    result = interpret(
        0, Interaction(**base, stalled_from=None), ObjectTrack(),
        theta_prior=(b.theta_mean[0].copy(), b.theta_cov[0].copy()), dt=1 / 30,
        sigma_pos=0.002, sigma_ori=0.01, rng=np.random.default_rng(1),
    )  # fmt: skip
    assert result.stall is None and result.observation.theta_joint is None


def test_a_stroke_is_predicted_to_measure_the_stop_it_drives_to_and_nothing_else():
    from dofscout.strategies import action_information  # noqa: PLC0415

    b = SceneBelief(["door"])
    b.object_counts[0] = [1.0, 3.0]
    b.joint_counts[0] = [1.0, 4.0]
    b.theta_mean[0, 1] = [-1.4, 1.6, 5.0]
    one = np.ones(1)

    def gain(stroke_sd):
        actions = ActionSet(
            np.array([0]), np.array([2]), one, one * 0.0, one, direction=one,
            stroke_sd=np.array([[stroke_sd, stroke_sd]]),
        )  # fmt: skip
        return action_information(b, actions, MeasurementModel())[0]

    impulse = gain(np.inf)
    # A stall measured to 0.06 rad beats an impulse's inference of the dynamics ...
    assert gain(0.06) > impulse + 0.5
    # ... and a stroke that would measure no stop says less than an impulse (no friction).
    assert gain(1e6) < impulse
    with pytest.raises(ConfigError, match="stroke_sd"):
        ActionSet(np.array([0]), np.array([1]), one, one, one, stroke_sd=np.ones((1, 2)))


def test_a_stroke_that_rarely_stalls_is_worth_its_chance_of_the_stall():
    from dofscout.strategies import action_information  # noqa: PLC0415

    b = SceneBelief(["lever"])
    b.object_counts[0] = [1.0, 6.0]
    b.joint_counts[0] = [6.0, 1.0]
    one = np.ones(1)

    def gain(stroke_sd, stall_p=None):
        actions = ActionSet(
            np.array([0]), np.array([1]), one, one * 0.0, one, direction=one,
            stroke_sd=np.array([[stroke_sd, stroke_sd]]),
            stall_p=None if stall_p is None else np.array([stall_p]),
        )  # fmt: skip
        return action_information(b, actions, MeasurementModel())[0]

    # A stroke's motion that does not stall measures nothing (an sd of 1e9).
    sure, none = gain(0.008), gain(1e9)
    assert gain(0.008, 1.0) == pytest.approx(sure)  # a sure stall: as before
    # Stalled once in 21 strokes: the gain is its chance of the stall's.
    p = 1.0 / 11.0
    assert gain(0.008, p) == pytest.approx(p * sure + (1 - p) * none)
    # The sd stretched by 1/sqrt(p) (what the loop did) promised most of a sure stall.
    assert gain(0.008 / np.sqrt(p)) > 0.6 * sure > 3.0 * gain(0.008, p)
    with pytest.raises(ConfigError, match="stall_p"):
        ActionSet(np.array([0]), np.array([1]), one, one, one, direction=one, stall_p=one * 2.0)


def test_a_knobs_turns_are_recorded_by_their_sense_and_apart_from_other_tries():
    from dataclasses import replace  # noqa: PLC0415

    from dofscout.experiments.physical import (  # noqa: PLC0415
        OPPOSITE_TURN_GAIN,
        TURN_KIND,
        record_key,
    )

    pull = 2  # ACTION_KINDS index of a pull
    knob = (np.zeros(3), np.array([0.0, -1.0, 0.0]))  # centre, axis out of the stove's front
    face = dict(normal_world=np.array([0.0, -1.0, 0.0]), direction_world=np.array([0.0, 1.0, 0.0]),
                route=None)  # fmt: skip
    up = np.array([0.0, 0.0, 1.0])
    left = np.array([-1.0, 0.0, 0.0])
    # Two points of the rim, pulled along lines at right angles: the same sense of turn.
    a = Contact(point_world=np.array([0.02, 0.0, 0.0]), **face, turns=(up, -up), pull_world=up)
    b = Contact(point_world=np.array([0.0, 0.0, 0.02]), **face, turns=(left, -left),
                pull_world=left)  # fmt: skip
    key_a, key_b = record_key(a, pull, knob), record_key(b, pull, knob)
    assert key_a[1] == key_b[1] == TURN_KIND
    np.testing.assert_allclose(key_a[0], key_b[0])
    back = record_key(replace(b, pull_world=-left), pull, knob)
    np.testing.assert_allclose(back[0], -key_a[0])
    # A failed turn: the same sense elsewhere fails alike; the knob rests at
    # its stop that way, so the other sense is likelier to turn it.
    failed = [(key_a[0], TURN_KIND, False)]
    np.testing.assert_allclose(contact_record(failed, *key_b), [0.0, 1.0])
    np.testing.assert_allclose(contact_record(failed, *back), [OPPOSITE_TURN_GAIN, 0.0])
    # A turn that moved it says the same of either sense as before.
    moved = [(key_a[0], TURN_KIND, True)]
    np.testing.assert_allclose(contact_record(moved, *back), [0.5, 0.0])
    # A pull out of the knob's face (along its axis) says nothing of its turns, nor they of it.
    out_of_face = [(np.array([0.0, -1.0, 0.0]), pull, False)]
    np.testing.assert_allclose(contact_record(out_of_face, *key_a), [0.0, 0.0])
    np.testing.assert_allclose(contact_record(failed, np.array([0.0, -1.0, 0.0]), pull), [0, 0])
    # Not a knob, or not along a turn: the force and the kind, as before.
    force, kind = record_key(a, pull, None)
    assert kind == pull
    np.testing.assert_allclose(force, up)
    force, kind = record_key(replace(a, pull_world=np.array([0.0, -1.0, 0.0])), pull, knob)
    assert kind == pull


def test_a_gesture_that_fails_where_the_geometry_lets_it_loses_its_odds():
    fresh = gesture_efficacy(np.zeros((1, 2)))
    assert fresh[0] > 0.8  # a way of acting works, a priori
    # Pulls on a lever that pushes swing: failed at odds near 1, six times.
    failed = gesture_efficacy(np.array([[0.0, 6 * 0.95]]))
    assert failed[0] < 0.4
    # Failures the geometry predicted (pressed into a stop) cost the gesture little.
    at_stops = gesture_efficacy(np.array([[0.0, 6 * 0.05]]))
    assert at_stops[0] > 0.75
    # Motions restore it.
    assert gesture_efficacy(np.array([[6.0, 6 * 0.95]]))[0] > 0.55


def test_a_push_predicted_towards_one_limit_that_went_the_other_way_learns_both():
    prior = np.eye(3)
    m = ContractionModel(prior, n_objects=1)
    # Predicted to move up, it moved down: neither limit narrowed.
    m.observe(0, prior, prior * 0.999, obj=0, direction=-1.0, predicted=1.0)
    info = np.diag(np.linalg.inv(m.model().theta_cov[0, 0]))
    type_info = np.diag(np.linalg.inv(m.measurement_covariance()[0]))
    assert np.all(info[:2] < 0.5 * type_info[:2])  # the upper limit, predicted, learned too
    # Predicted as it went: the other side keeps its type's efficiency.
    m2 = ContractionModel(prior, n_objects=1)
    m2.observe(0, prior, prior * 0.999, obj=0, direction=-1.0, predicted=-1.0)
    info2 = np.diag(np.linalg.inv(m2.model().theta_cov[0, 0]))
    assert info2[1] == pytest.approx(np.diag(np.linalg.inv(m2.measurement_covariance()[0]))[1])


def test_a_panels_edge_is_a_poor_place_to_push_or_pull_and_a_good_one_to_swing_it():
    from dofscout.worlds._mj import mujoco  # noqa: PLC0415

    # A lid lying flat (thin along z) and a cube beside it.
    m = mujoco.MjModel.from_xml_string(
        "<mujoco><worldbody>"
        "<geom name='lid' type='box' size='0.15 0.1 0.005'/>"
        "<geom name='cube' type='box' size='0.1 0.1 0.1' pos='1 0 0'/>"
        "</worldbody></mujoco>"
    )
    d = mujoco.MjData(m)
    mujoco.mj_forward(m, d)
    lid, cube = m.geom("lid").id, m.geom("cube").id

    def at(geom, normal, pull=None):
        n = np.asarray(normal, dtype=float)
        return Contact(
            point_world=np.zeros(3), normal_world=n, direction_world=-n, route=None,
            geom=geom, pull_world=None if pull is None else np.asarray(pull, dtype=float),
        )  # fmt: skip

    top, rim = at(lid, [0, 0, 1]), at(lid, [1, 0, 0])
    assert panel_contact(m, d, top, drag=False) == "face"
    assert panel_contact(m, d, rim, drag=False) == "edge"
    assert (
        panel_contact(m, d, at(lid, [1, 0, 0], pull=[0, 0, 1]), drag=True) == "swing"
    )  # up the rim
    assert panel_contact(m, d, at(lid, [1, 0, 0], pull=[0, 1, 0]), drag=True) == "face"  # along it
    assert panel_contact(m, d, at(cube, [1, 0, 0]), drag=False) == "face"  # no panel, no edges
    pull = ACTION_KINDS.index("pull")
    f = np.array([1.0, 0.0, 0.0])
    face = prior_record([], rim, f, pull, drag=False)
    edge = prior_record([], rim, f, pull, drag=False, place="edge")
    assert edge[1] > face[1] and edge[0] == face[0]  # the pull out of the rim: doubtful
    up = at(lid, [1, 0, 0], pull=[0, 0, 1])
    g = np.array([0.0, 0.0, 1.0])
    swing = prior_record([], up, g, pull, drag=True, place="swing")
    np.testing.assert_allclose(swing, face)  # the swing keeps the pull's own prior
    assert prior_record([], up, g, pull, drag=True)[1] > swing[1]  # a mere vertical drag: less


def test_a_one_dof_fit_that_leaves_most_poses_unexplained_reads_as_free(monkeypatch):
    import dofscout.experiments.interpret as interp  # noqa: PLC0415
    from dofscout.observation import Interaction  # noqa: PLC0415

    class _Fit:  # what interpret reads of an ArticulationFit
        joint_type = "revolute"
        probabilities = {"rigid": 0.0, "revolute": 1.0, "prismatic": 0.0, "free": 0.0}
        axis = np.array([0.0, 0.0, 1.0])

        def __init__(self, gamma):
            self.outlier_ratio = gamma

        def project(self, p, quat=None, *, joint_type=None):
            return np.linspace(0.0, 0.5, len(p))

    n = 12
    moved = Interaction(
        object="kettle", t=np.arange(n) / 30.0, p_world=np.zeros((n, 3)),
        quat_world=np.tile([0.0, 0.0, 0.0, 1.0], (n, 1)), moved=True,
        contact_world=np.zeros(3), force_world=np.zeros(3), push_duration=0.1, sim_seconds=1.0,
    )  # fmt: skip
    prior = (np.zeros((2, 3)), np.tile(np.eye(3), (2, 1, 1)))

    def read(gamma, track=None):
        monkeypatch.setattr(interp, "fit", lambda *a, **k: _Fit(gamma))
        monkeypatch.setattr(interp, "infer", _no_inference)
        return interp.interpret(
            0, moved, interp.ObjectTrack() if track is None else track, theta_prior=prior,
            dt=1 / 30, sigma_pos=0.002, sigma_ori=0.01, rng=np.random.default_rng(0),
        )  # fmt: skip

    # A joint that explains every pose (the sim's doors and drawers: γ = 0): its type, whole.
    whole = read(0.0).observation.joint_evidence
    np.testing.assert_allclose(whole, [1.0, 0.0, 0.0])
    # A revolute fit that calls 80 % of the poses outliers (a kettle tipped, then moved): free.
    tipped = read(0.8)
    np.testing.assert_allclose(tipped.observation.joint_evidence, [0.2, 0.0, 0.8])
    assert tipped.observation.theta_joint is None and "explains 20%" in tipped.note
    # Fewer than half of the poses outliers (the sensor's, the contact's): the joint's, whole.
    np.testing.assert_allclose(read(0.3).observation.joint_evidence, [1.0, 0.0, 0.0])
    # More than half: shared out, by the share each explains.
    np.testing.assert_allclose(read(0.6).observation.joint_evidence, [0.4, 0.0, 0.6])
    # A first motion read free recounts nothing; a whole track read free after
    # a motion read as a hinge recounts that motion too.
    assert not tipped.observation.recount_joint
    track = interp.ObjectTrack()
    assert not read(0.0, track).observation.recount_joint
    assert read(0.8, track).observation.recount_joint


def _no_inference(*_, **__):
    from dofscout.errors import DofscoutError  # noqa: PLC0415

    raise DofscoutError("not needed here")


def test_a_stall_where_the_part_was_seen_beyond_before_is_no_stop():
    from dofscout.experiments.interpret import _stop_stall  # noqa: PLC0415
    from dofscout.observation import Interaction  # noqa: PLC0415

    # home's tap lever (0-0.8 rad), started at rest at 0, stroked down: it
    # stalled at 0.144 (the fixed pull turned across its arc) and that was
    # learned as its lower stop.
    t = np.arange(45) / 30.0
    q = np.maximum(0.63 - t * 0.6, 0.144)
    base = dict(
        object="tap_lever", t=t, p_world=np.zeros((45, 3)),
        quat_world=np.tile([0.0, 0.0, 0.0, 1.0], (45, 1)), moved=True,
        contact_world=np.zeros(3), force_world=np.array([-150.0, 0.0, 0.0]), push_duration=1.4,
        sim_seconds=2.0, kind="pull", stroke=True, stalled_from=1.1,
    )  # fmt: skip
    held = Interaction(**base)
    # It started at rest at 0 (and rested at 0.25-0.78 after its pushes).
    assert _stop_stall(held, q, -1.0, (0.0, 0.78, 0.001)) is None
    # Never rested below it (or no earlier rest): the stop, as before.
    assert _stop_stall(held, q, -1.0, (0.15, 0.78, 0.001))[0] == pytest.approx(0.144)
    assert _stop_stall(held, q, -1.0, (0.0, 0.0, 0.0))[0] == pytest.approx(0.144)
    # The other way, the highest place it rested at is what a stall must reach.
    up = 0.8 - q
    assert _stop_stall(held, up, 1.0, (0.0, 0.76, 0.001)) is None
    assert _stop_stall(held, up, 1.0, (0.0, 0.65, 0.001))[0] == pytest.approx(0.656)
