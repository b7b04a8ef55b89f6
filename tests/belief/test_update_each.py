"""The vectorized update and the row subsets of the scene belief."""

import numpy as np

from dofscout.belief import SceneBelief
from dofscout.observation import Observation
from dofscout.worlds.toy import make_toy_world


def test_update_each_is_one_update_per_object():
    world = make_toy_world("random:60", noise=0.3, seed=1)
    rng = np.random.default_rng(0)
    each, one = SceneBelief(world.names), SceneBelief(world.names)
    for _ in range(3):
        o = world.observe_each(rng)
        each.update_each(o.outcome - 1, o.theta_mean, o.theta_sd**2 * np.eye(3))
        for i, k in enumerate((o.outcome - 1).tolist()):
            one.update(
                Observation(object=i, moved=False)
                if k < 0
                else Observation(
                    object=i, moved=True, joint_evidence=np.eye(2)[k], theta_joint=k,
                    theta_mean=o.theta_mean[i], theta_cov=o.theta_sd**2 * np.eye(3),
                )
            )  # fmt: skip
    assert {int(k) for k in o.outcome} == {0, 1, 2}
    for name in (
        "object_counts",
        "joint_counts",
        "theta_mean",
        "theta_cov",
        "no_motion_counts",
        "motion_counts",
    ):
        np.testing.assert_allclose(getattr(each, name), getattr(one, name), rtol=1e-12, atol=1e-12)


def test_rows_are_independent_copies_of_the_chosen_objects():
    world = make_toy_world("five", noise=0.0, seed=0)
    belief = SceneBelief(world.names)
    belief.update(world.observe(3))
    sub = belief.rows(np.array([3, 3, 0]))
    assert sub.names == (world.names[3], world.names[3], world.names[0])
    np.testing.assert_allclose(sub.entropies(), belief.entropies()[[3, 3, 0]])
    sub.update(Observation(object=0, moved=False))
    np.testing.assert_allclose(sub.entropies()[1:], belief.entropies()[[3, 0]])
    assert sub.object_counts[0, 0] == belief.object_counts[3, 0] + 1.0


def test_update_rows_is_one_update_per_row_for_every_kind_of_observation():
    world = make_toy_world("random:40", noise=0.4, seed=2)
    belief = SceneBelief(world.names)
    for i in range(40):
        belief.update(world.observe(i))
    observations = [world.peek(i) for i in range(40)]
    # Others than the toy world's plain outcomes go through update() itself.
    observations[3] = Observation(object=3, moved=False, static_weight=0.3, action_kind=1)
    observations[5] = Observation(object=5, moved=False, blocked=True)
    observations[7] = Observation(object=7, moved=True, joint_evidence=np.array([0.2, 0.8]))
    observations[9] = Observation(
        object=9, moved=True, joint_evidence=np.array([1.0, 0.0]), retract_no_motion=True
    )
    rows, one = belief.rows(np.arange(40)), belief.copy()
    rows.update_rows(observations)
    for obs in observations:
        one.update(obs)
    names = ("object_counts", "joint_counts", "theta_mean", "theta_cov", "action_outcomes")
    for name in (*names, "no_motion_counts", "motion_counts"):
        np.testing.assert_allclose(getattr(rows, name), getattr(one, name), rtol=1e-12, atol=1e-12)
