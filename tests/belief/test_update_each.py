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
    for name in ("object_counts", "joint_counts", "theta_mean", "theta_cov"):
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
