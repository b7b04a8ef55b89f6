"""The revolute refit's twist-consistency residual: its Jacobian and what it fits."""

import numpy as np
import pytest
from perception_reference import revolute_system

from dofscout.perception.circle_lm import revolute_lm
from dofscout.perception.hypotheses import perpendicular
from dofscout.perception.models import RevoluteModel
from dofscout.perception.rotations import (
    cross,
    quat_from_axis_angle,
    quat_multiply,
    quat_normalize,
    quat_twist_angle,
)
from dofscout.perception.synthetic import synthetic_trajectory

SP, SO = 0.005, 0.02


def _moved(x, *, center, axis, radius, r0):
    """The system's parameters after a step x, shape (9,), as the LM applies it."""
    e1 = perpendicular(axis)
    a = axis + x[3] * e1 + x[4] * cross(axis, e1)
    ang = float(np.linalg.norm(x[6:]))
    turn = quat_from_axis_angle(x[6:] / ang, np.asarray(ang)) if ang > 0 else np.eye(4)[3]
    return dict(center=center + x[:3], axis=a / np.linalg.norm(a), radius=radius + x[5],
                r0=quat_normalize(quat_multiply(turn, r0)))  # fmt: skip


@pytest.mark.parametrize("seed", [0, 1])
def test_jacobian_matches_central_differences(seed):
    rng = np.random.default_rng(seed)
    tr = synthetic_trajectory("revolute", rng=rng, n=30, noise_pos=SP, noise_ori=SO)
    sw = np.sqrt(rng.uniform(0.2, 1.0, 30))
    tilt = tr.axis + 0.1 * perpendicular(tr.axis)
    start = dict(center=tr.point + 0.02, axis=tilt / np.linalg.norm(tilt),
                 radius=tr.radius * 0.9, r0=quat_normalize(tr.quat_world[0] + 0.05))  # fmt: skip
    kw = dict(reference=rng.normal(size=3), sp=SP, so=SO)  # a reference off the plane, too
    res, jac = revolute_system(tr.p_world, tr.quat_world, sw, **start, **kw)
    eps = 1e-7
    fd = np.empty_like(jac)
    for k in range(9):
        step = np.zeros(9)
        step[k] = eps
        hi = revolute_system(tr.p_world, tr.quat_world, sw, **_moved(step, **start), **kw,
                              with_jac=False)[0]  # fmt: skip
        lo = revolute_system(tr.p_world, tr.quat_world, sw, **_moved(-step, **start), **kw,
                              with_jac=False)[0]  # fmt: skip
        fd[:, k] = (hi - lo) / (2.0 * eps)
    twist = slice(5 * 30, 6 * 30)  # the last n rows
    assert np.any(jac[twist, 6:] != 0.0)  # r0's turn about the axis is now seen
    scale = np.abs(fd).max(axis=0)
    assert np.all(np.abs(jac[twist] - fd[twist]).max(axis=0) <= 1e-5 * scale + 1e-6)
    assert np.all(np.abs(jac - fd).max(axis=0) <= 1e-5 * scale + 1e-6)


def test_lm_cost_is_the_scored_mahalanobis_sum():
    rng = np.random.default_rng(3)
    tr = synthetic_trajectory("revolute", rng=rng, n=80, noise_pos=SP, noise_ori=SO)
    w = rng.uniform(0.5, 1.0, 80)
    u0 = tr.p_world[0] - tr.point
    u0 = u0 - (u0 @ tr.axis) * tr.axis
    u0 /= np.linalg.norm(u0)
    twisted = quat_multiply(quat_from_axis_angle(tr.axis, np.asarray(0.05)), tr.quat_world[0])
    c, a, r, r0, cost = revolute_lm(tr.p_world, tr.quat_world, w, center=tr.point, axis=tr.axis,
                                    radius=tr.radius, r0=twisted, reference=u0, sigma_pos=SP,
                                    sigma_ori=SO, max_steps=50)  # fmt: skip
    ref = u0 - (u0 @ a) * a
    model = RevoluteModel(c, a, abs(r), ref / np.linalg.norm(ref), r0, SP, SO)
    e_p, e_o, _ = model.errors(tr.p_world, tr.quat_world)
    scored = w @ ((e_p / SP) ** 2 + (e_o / SO) ** 2)
    assert cost == pytest.approx(scored, rel=1e-3)  # equal to second order in the errors
    # the refit removes the 0.05 rad twist of the start: ψ − φ averages out
    v = tr.p_world - c
    phi = np.arctan2(v @ cross(a, model.reference), v @ model.reference)
    psi = quat_twist_angle(quat_multiply(tr.quat_world, r0 * [-1, -1, -1, 1]), a)
    assert abs(w @ (psi - phi) / w.sum()) < 3.0 * SO / np.sqrt(80)
