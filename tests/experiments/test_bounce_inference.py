"""World, perception and dynamics together on a drawer that bounces off both limits.

The regression test of an integration fault: with soft joint limits (a ~30 ms
bounce) the point-mass model missed this series by 1.7 cm RMS at the true
parameters and the sampler settled on a lower limit of −0.75 m (truth −0.08).
"""

import numpy as np
import pytest

from dofscout.agents import FlyingBall, StraightMover, push
from dofscout.dynamics import infer
from dofscout.perception import fit
from dofscout.worlds import load_world


@pytest.mark.parametrize("seed", [0, 1])
def test_bouncing_drawer_limits_and_friction_are_recovered(seed):
    world = load_world("apartment")
    truth = world.truth["drawer_low"]
    ball = FlyingBall(world, mover=StraightMover())
    it = push(world, "drawer_low", np.random.default_rng(seed), ball=ball)
    assert it.q_true is not None
    assert it.q_true.min() < truth.lower + 0.01 and it.q_true.max() > truth.upper - 0.01
    art = fit(it.p_world, it.quat_world, sigma_pos=0.002, sigma_ori=0.01,
              rng=np.random.default_rng(seed))  # fmt: skip
    assert art.joint_type == "prismatic"
    free = it.t >= it.push_duration
    q = art.project(it.p_world[free], it.quat_world[free])
    post = infer(q, 1 / 30, rng=np.random.default_rng(seed))
    # truth in the fit's coordinate: q = s·(q_true − q_true[0])
    s = 1.0 if np.dot(art.axis, truth.axis_world) > 0 else -1.0
    lo, hi = sorted((s * (truth.lower - it.q_true[0]), s * (truth.upper - it.q_true[0])))
    assert post.mean[0] == pytest.approx(lo, abs=0.02)
    assert post.mean[1] == pytest.approx(hi, abs=0.02)
    assert post.mean[2] == pytest.approx(truth.friction_decel, rel=0.2)
