"""The JointModel protocol, checked for every registered joint model."""

import dataclasses

import numpy as np
import pytest

from dofscout.perception.articulation import JOINT_MODEL_TYPES, MODEL_TYPES
from dofscout.perception.likelihood import COMPLEXITY_SCHEMES
from dofscout.perception.models import JOINT_MODELS, FreeModel, JointModel, RevoluteModel
from dofscout.perception.synthetic import synthetic_trajectory


def _score(e_p, e_o):
    return -np.sum(e_p**2, axis=-1) / 0.005**2


def test_registry_names_the_joint_types_in_order():
    assert tuple(m.name for m in JOINT_MODELS) == JOINT_MODEL_TYPES
    assert MODEL_TYPES[: len(JOINT_MODELS)] == JOINT_MODEL_TYPES
    # the free body is one more registered model, the last: it has a path
    # coordinate but no joint coordinate to report or project
    assert JOINT_MODELS[-1] is FreeModel and not FreeModel.joint_coordinate
    assert all(m.joint_coordinate for m in JOINT_MODELS[:-1])


@pytest.mark.parametrize("model_type", JOINT_MODELS, ids=lambda m: m.name)
def test_parameter_counts_follow_the_schemes(model_type: type[JointModel]):
    for ori in (False, True):
        counts = {
            s: model_type.parameter_count(s, with_orientation=ori) for s in COMPLEXITY_SCHEMES
        }
        # the reference notes' 6 / 8 / 9; free parameters 3 / 4 / 6 from
        # positions, 6 / 7 / 9 with orientations (derived in each model's file);
        # the free body's line (4 / 7) and five Legendre coefficients of its
        # path per channel (2 / 5 channels), which the notes do not count
        sturm = {"rigid": 6, "prismatic": 8, "revolute": 9, "free": 14}
        assert counts["sturm"] == sturm[model_type.name]
        positions, orientations = {
            "rigid": (3, 6), "prismatic": (4, 7), "revolute": (6, 9), "free": (14, 32)
        }[model_type.name]  # fmt: skip
        free = orientations if ori else positions
        assert counts["free"] == counts["bic"] == free
        assert counts["laplace"] == counts["free"] + 2 * model_type.dof


@pytest.mark.parametrize("model_type", JOINT_MODELS, ids=lambda m: m.name)
@pytest.mark.parametrize("with_ori", [False, True])
def test_every_model_keeps_the_protocol(model_type: type[JointModel], with_ori: bool):
    rng = np.random.default_rng(3)
    tr = synthetic_trajectory(model_type.name, rng=rng, n=60, noise_pos=0.002, noise_ori=0.01)
    p, quat = tr.p_world, tr.quat_world if with_ori else None
    m = model_type.best_hypothesis(
        p, quat, rng=rng, h=64, score=_score, sigma_pos=0.002, sigma_ori=0.01
    )
    assert isinstance(m, model_type) and dataclasses.is_dataclass(m)
    with pytest.raises(dataclasses.FrozenInstanceError):
        m.__setattr__(dataclasses.fields(m)[0].name, None)
    e_p, e_o, q = m.errors(p, quat)
    assert e_p.shape == q.shape == (60,) and (e_o is None) == (not with_ori)
    pos, ori, q_res = m.residuals(p, quat)
    assert pos.shape[0] == 60 and q_res.shape == (60,) and (ori is None) == (not with_ori)
    # the refit is a weighted least-squares step: positions-only, it cannot
    # move further from the poses than the hypothesis it starts from
    w = np.ones(60)
    refit = m.refit(p, None, w, 10)
    assert isinstance(refit, model_type)
    assert np.sum(refit.errors(p)[0] ** 2) <= np.sum(m.errors(p)[0] ** 2) + 1e-12
    # the canonical frame changes no error, puts q = 0 at the reference pose
    # and the weighted q on the positive side
    c = refit.canonical(p, None, weights=w, reference=5, hint=None)
    ce_p, _, cq = c.errors(p)
    np.testing.assert_allclose(ce_p, refit.errors(p)[0], atol=1e-9)
    assert abs(cq[5]) < 1e-9 and w @ cq >= 0.0
    axis = c.joint_axis
    assert (axis is None) == (model_type.dof == 0 or not model_type.joint_coordinate)
    # a hint pointing either way changes no error either
    for hint in (np.array([1.0, 2.0, 3.0]), -np.array([1.0, 2.0, 3.0])):
        h = refit.canonical(p, None, weights=w, reference=5, hint=hint)
        np.testing.assert_allclose(h.errors(p)[0], ce_p, atol=1e-9)
        assert abs(h.errors(p)[2][5]) < 1e-9
    if axis is not None:
        assert np.linalg.norm(axis) == pytest.approx(1.0)
        flipped = refit.canonical(p, None, weights=w, reference=5, hint=-axis)
        assert flipped.joint_axis @ axis == pytest.approx(-1.0)
    assert (
        model_type.dof in (0, 1) and c.q_sigma(sigma_pos=0.002, sigma_ori=0.01, with_ori=False) > 0
    )


@pytest.mark.parametrize("with_ori", [False, True])
def test_the_compiled_free_errors_are_the_numpy_residuals(with_ori: bool):
    rng = np.random.default_rng(5)
    tr = synthetic_trajectory("free", rng=rng, n=80, noise_pos=0.003, noise_ori=0.02)
    p, quat = tr.p_world, tr.quat_world if with_ori else None
    m = FreeModel.best_hypothesis(
        p, quat, rng=rng, h=64, score=_score, sigma_pos=0.003, sigma_ori=0.02
    )
    assert m is not None
    m = m.refit(p, quat, np.ones(80), 1)  # a bent path, not the straight start
    assert np.abs(m.path).max() > 1e-4
    pos, ori, q_res = m.residuals(p, quat)
    e_p, e_o, q = m.errors(p, quat)
    np.testing.assert_allclose(e_p, np.linalg.norm(pos, axis=1), rtol=1e-10, atol=1e-12)
    np.testing.assert_allclose(q, q_res, rtol=1e-12, atol=1e-12)
    if with_ori:
        assert e_o is not None and ori is not None
        np.testing.assert_allclose(e_o, np.linalg.norm(ori, axis=1), rtol=1e-10, atol=1e-12)
    # clamped to the middle half of the stretch: poses beyond it are as far
    # as the distance to its end along the line, the path held there
    lo, hi = np.quantile(q, [0.25, 0.75])
    c_p, _ = m.clamped_errors(p, quat, q, (0.5 * (lo + hi), 0.5 * (hi - lo)))
    inside = (q >= lo) & (q <= hi)
    np.testing.assert_allclose(c_p[inside], e_p[inside], rtol=1e-10, atol=1e-12)
    beyond = ~inside
    assert np.all(c_p[beyond] >= np.minimum(np.abs(q - lo), np.abs(q - hi))[beyond] - 1e-12)


def test_a_circles_reading_by_position_carries_the_polar_jacobian():
    # the reading takes a pose's offset ⊥ the axis to (ρ − R, R·φ): the
    # positions' density is the channels' times R/ρ a pose, about 1 on the
    # circle, far below it for a circle of millimetres through a track that
    # strays by centimetres
    rng = np.random.default_rng(0)
    axis, u = np.array([0.0, 0.0, 1.0]), np.array([1.0, 0.0, 0.0])
    angle = rng.uniform(0.0, 1.0, 50)
    on = np.c_[0.4 * np.cos(angle), 0.4 * np.sin(angle), rng.normal(0.0, 0.01, 50)]
    door = RevoluteModel(np.zeros(3), axis, 0.4, u, None, 0.0025, 0.02)
    assert abs(door.reading_log_jacobian(on, by_twist=False)) < 1e-12
    tiny = RevoluteModel(np.zeros(3), axis, 0.004, u, None, 0.0025, 0.02)
    off = on * np.array([0.1, 0.1, 1.0])  # 4 cm from the axis, ten radii
    assert tiny.reading_log_jacobian(off, by_twist=False) == pytest.approx(50 * np.log(0.1))
    assert tiny.reading_log_jacobian(off, by_twist=True) == 0.0
