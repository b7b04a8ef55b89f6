"""A contact drawn on a part moves with it: a safe's dial on its door, swung since."""

import numpy as np
from safe_world import swing_door
from scipy.spatial.transform import Rotation

from dofscout.agents import FlyingBall, StraightMover, act, candidate_contacts


def test_a_contact_of_a_body_at_rest_is_itself(safe):
    ball = FlyingBall(safe)
    contact = candidate_contacts(safe, "dial", np.random.default_rng(0), 2, ball=ball)[0]
    assert contact.body_pose is not None
    assert contact.on_body_now(safe) is contact


def test_a_contact_moves_with_its_body(safe):
    ball = FlyingBall(safe)
    contact = candidate_contacts(safe, "dial", np.random.default_rng(0), 2, ball=ball)[0]
    body = int(safe.model.geom_bodyid[contact.geom])
    p0 = np.array(safe.data.xpos[body])
    r0 = Rotation.from_matrix(safe.data.xmat[body].reshape(3, 3))
    local = r0.inv().apply(contact.point_world - p0)
    swing_door(safe, -1.0)
    moved = contact.on_body_now(safe)
    p1 = np.array(safe.data.xpos[body])
    r1 = Rotation.from_matrix(safe.data.xmat[body].reshape(3, 3))
    # The same point of the dial, where the dial is now; its normal turned along.
    np.testing.assert_allclose(moved.point_world, p1 + r1.apply(local), atol=1e-9)
    np.testing.assert_allclose(moved.normal_world, (r1 * r0.inv()).apply(contact.normal_world),
                               atol=1e-9)  # fmt: skip
    assert np.linalg.norm(moved.point_world - contact.point_world) > 0.1
    assert moved.route is None  # planned again from where the ball is


def test_acting_at_a_contact_drawn_before_the_door_swung(safe):
    ball = FlyingBall(safe, mover=StraightMover())
    rng = np.random.default_rng(0)
    contacts = candidate_contacts(safe, "door", rng, 6, ball=ball)
    contact = next(c for c in contacts if c.handle)
    swing_door(safe, -0.6)
    seen: list[float] = []

    def record(world, t):
        if t >= 0:
            seen.append(world.joint_q("door"))

    inter = act(safe, "door", rng, kind="pull", contact=contact, ball=ball, on_sample=record)
    # The pull gripped the handle where it is now and opened the door further
    # (to its stop, off which it bounces back).
    assert inter.moved
    assert min(seen) < -1.0
