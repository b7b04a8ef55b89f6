"""The twin joint's physics: the limit law, and θ corrected or refitted for it.

The series here are simulated in the twin's own physics (a one-joint MuJoCo
model with the scene builder's limit constants and time step), and θ is
learned from them by the loop's own dynamics inference, so the learned θ has
the biases the module corrects: limits a shift wide, friction that took the
bounces' losses.
"""

from __future__ import annotations

import numpy as np
import pytest

from dofscout.dynamics import infer
from dofscout.errors import SceneError
from dofscout.export.calibrate import (
    corrected_joint,
    joint_model,
    limit_law,
    refit_joint,
    rollout,
)

TIMESTEP = 1.0 / 300.0
DT = 1.0 / 30.0
#: A drawer like the apartment's drawer_low: range 0.38 m, 0.8 m/s² of friction.
LOWER, UPPER, DECEL = -0.08, 0.30, 0.8


def _series(v0: float, *, samples: int, seed: int) -> np.ndarray:
    model = joint_model(
        "prismatic", lower=LOWER, upper=UPPER, decel=DECEL, damping_rate=0.0, timestep=TIMESTEP
    )
    path = rollout(model, np.array([0.0]), np.array([v0]), samples=samples, sample_steps=10)[0]
    return path + np.random.default_rng(seed).normal(scale=1e-3, size=samples)


@pytest.fixture(scope="module")
def drawer():
    """Two free motions of a drawer bouncing 3–4 times and the point-mass θ learned from them."""
    series = (_series(2.5, samples=90, seed=0), _series(-2.0, samples=90, seed=1))
    post = infer(series[0], DT, rng=np.random.default_rng(0))
    post = infer(series[1], DT, prior=post.as_prior(), rng=np.random.default_rng(1))
    return series, np.asarray(post.mean, dtype=float)


def test_the_limit_law_is_the_stiff_nearly_elastic_bounce_of_the_scene_builder():
    law = limit_law(TIMESTEP)
    # a 300 rad/s spring: the bounce lasts π/ω ≈ 10.5 ms and reflects half of it later
    assert 0.004 < law.shift_per_speed < 0.0055
    assert 0.95 < law.restitution < 0.99
    stiffer = limit_law(TIMESTEP / 4, (-1.44e6, -24.0))
    assert stiffer.shift_per_speed < 0.5 * law.shift_per_speed


def test_one_joint_paths_are_those_of_a_plain_simulation():
    model = joint_model(
        "revolute", lower=-0.5, upper=1.5, decel=0.4, damping_rate=0.1, timestep=TIMESTEP
    )
    paths = rollout(model, np.array([0.0, 0.2]), np.array([2.0, -1.0]), samples=50, sample_steps=10)
    import mujoco  # noqa: PLC0415

    data = mujoco.MjData(model)
    data.qpos[0], data.qvel[0] = 0.2, -1.0
    for j in range(1, 50):
        mujoco.mj_step(model, data, 10)
        assert paths[1, j] == pytest.approx(float(data.qpos[0]), abs=1e-12)
    assert paths[0].max() <= 1.5 + 0.02  # the limit holds, softly


def test_the_point_mass_learns_a_wide_range_and_the_correction_takes_the_shift_off(drawer):
    series, theta = drawer
    # what the module corrects: the learned range is wider than the true one
    assert theta[0] < LOWER - 1e-3 and theta[1] > UPPER + 1e-3
    joint = corrected_joint(series, DT, theta, limit_law(TIMESTEP))
    before = abs(theta[0] - LOWER) + abs(theta[1] - UPPER)
    after = abs(joint.lower - LOWER) + abs(joint.upper - UPPER)
    assert after < 0.4 * before, (theta, joint)
    assert joint.decel < theta[2]  # the restitution's share is taken off the friction


def test_a_learned_restitution_keeps_its_share_of_the_loss_in_the_friction(drawer):
    # The dynamics posterior models restitution at the limits (on by
    # default): a θ learned with the twin's own e carries no bounce loss in
    # its friction, and taking the loss off again would count it twice.
    series, theta = drawer
    law = limit_law(TIMESTEP)
    elastic = corrected_joint(series, DT, theta, law)
    same = corrected_joint(series, DT, theta, law, restitution=law.restitution)
    lossier = corrected_joint(series, DT, theta, law, restitution=law.restitution - 0.05)
    assert elastic.decel < theta[2] - 0.02
    assert same.decel == pytest.approx(theta[2], abs=1e-12)
    assert lossier.decel > theta[2]  # its bounces took more than the twin's: F gets it back
    # The limits still lose their shift.
    assert same.upper < theta[1] - 1e-3 and same.lower > theta[0] + 1e-3
    with pytest.raises(SceneError, match="restitution"):
        corrected_joint(series, DT, theta, law, restitution=1.5)


def test_the_refit_recovers_the_friction_of_the_twin_physics(drawer):
    series, theta = drawer
    start = corrected_joint(series, DT, theta, limit_law(TIMESTEP))
    joint = refit_joint("prismatic", series, DT, start, timestep=TIMESTEP, damping=False)
    assert joint.decel == pytest.approx(DECEL, rel=0.03), joint
    assert abs(joint.decel - DECEL) < abs(theta[2] - DECEL)
    assert (joint.lower, joint.upper) == (start.lower, start.upper)
    assert joint.damping_rate == 0.0


def test_a_limit_measured_at_rest_keeps_its_learned_value(drawer):
    # A stroke's stall (or a blocked action) measured the upper stop at rest:
    # no bounce is in it, and only the lower limit is corrected.
    series, theta = drawer
    law = limit_law(TIMESTEP)
    both = corrected_joint(series, DT, theta, law)
    upper_at_rest = corrected_joint(series, DT, theta, law, at_rest=frozenset({"upper"}))
    assert upper_at_rest.upper == theta[1] and both.upper < theta[1] - 1e-3
    assert upper_at_rest.lower == both.lower


def test_the_learned_model_keeps_its_limits_at_rest_and_refuses_others():
    from dofscout.errors import ConfigError  # noqa: PLC0415
    from dofscout.export.model import LearnedObject  # noqa: PLC0415

    obj = LearnedObject(
        name="drawer", body=1, probabilities={"static": 0.0, "prismatic": 1.0},
        best_type="prismatic", identified=True, joint_type="prismatic",
        axis_world=np.array([1.0, 0.0, 0.0]), anchor_world=np.zeros(3), p_world=np.zeros(3),
        quat_world=np.array([0.0, 0.0, 0.0, 1.0]), theta_mean=np.array([LOWER, UPPER, DECEL]),
        theta_sd=np.full(3, 0.01), rest_limits=("upper",),
    )  # fmt: skip
    assert LearnedObject.from_dict(obj.to_dict()).rest_limits == ("upper",)
    bad = {**obj.to_dict(), "rest_limits": ["middle"]}
    with pytest.raises(ConfigError, match="rest_limits"):
        LearnedObject.from_dict(bad)


def test_without_series_the_learned_theta_stands():
    theta = np.array([LOWER, UPPER, DECEL])
    joint = corrected_joint((), DT, theta, limit_law(TIMESTEP))
    assert (joint.lower, joint.upper, joint.decel) == (LOWER, UPPER, DECEL)


def test_the_refit_finds_the_damping_the_point_mass_model_folds_into_friction():
    # door_side of the apartment: friction 0.27 rad/s² and damping 0.068 /s per unit inertia
    lower, upper, decel, rate = -0.4, 1.2, 0.27, 0.068
    model = joint_model(
        "revolute", lower=lower, upper=upper, decel=decel, damping_rate=rate, timestep=TIMESTEP
    )
    path = rollout(model, np.array([0.0]), np.array([2.0]), samples=150, sample_steps=10)[0]
    q = path + np.random.default_rng(2).normal(scale=2e-3, size=path.size)
    theta = np.asarray(infer(q, DT, rng=np.random.default_rng(0)).mean, dtype=float)
    assert theta[2] > 1.1 * decel  # the damping taken as friction
    start = corrected_joint((q,), DT, theta, limit_law(TIMESTEP))
    joint = refit_joint("revolute", (q,), DT, start, timestep=TIMESTEP, damping=True)
    assert joint.damping_rate == pytest.approx(rate, rel=0.5), joint
    assert joint.decel == pytest.approx(decel, rel=0.15), joint


def test_the_belief_carries_the_learned_restitution_to_the_exported_object():
    from dofscout.belief.scene import SceneBelief  # noqa: PLC0415
    from dofscout.errors import ConfigError  # noqa: PLC0415
    from dofscout.export.model import LearnedObject  # noqa: PLC0415
    from dofscout.observation import Observation  # noqa: PLC0415

    belief = SceneBelief(["door", "drawer"])
    assert np.all(belief.theta_restitution == 1.0)
    obs = Observation(
        object=1, moved=True, joint_evidence=np.array([0.0, 1.0]), theta_joint=1,
        theta_mean=np.array([LOWER, UPPER, DECEL]), theta_cov=np.eye(3) * 1e-4,
        theta_is_posterior=True, theta_restitution=0.96,
    )  # fmt: skip
    belief.update(obs)
    assert belief.theta_restitution[1, 1] == 0.96 and belief.theta_restitution[0, 0] == 1.0
    assert belief.copy().theta_restitution[1, 1] == 0.96
    assert belief.rows(np.array([1, 1])).theta_restitution[1, 1] == 0.96
    with pytest.raises(ConfigError, match="theta_restitution"):
        belief.update(Observation(**{**obs.__dict__, "theta_restitution": 0.0}))
    obj = LearnedObject(
        name="drawer", body=1, probabilities={"static": 0.0, "prismatic": 1.0},
        best_type="prismatic", identified=True, joint_type="prismatic",
        axis_world=np.array([1.0, 0.0, 0.0]), anchor_world=np.zeros(3), p_world=np.zeros(3),
        quat_world=np.array([0.0, 0.0, 0.0, 1.0]), theta_mean=np.array([LOWER, UPPER, DECEL]),
        theta_sd=np.full(3, 0.01), restitution=0.96,
    )  # fmt: skip
    assert LearnedObject.from_dict(obj.to_dict()).restitution == 0.96
    old = {k: v for k, v in obj.to_dict().items() if k != "restitution"}
    assert LearnedObject.from_dict(old).restitution == 1.0  # a model.json written before
    with pytest.raises(ConfigError, match="restitution"):
        LearnedObject.from_dict({**obj.to_dict(), "restitution": 1.2})
