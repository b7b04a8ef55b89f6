"""The free type: a value of J with no θ, carried through the entropy and Eq. 8."""

import numpy as np
import pytest

from dofscout.belief import BeliefConfig, SceneBelief
from dofscout.errors import ConfigError
from dofscout.observation import Observation
from dofscout.strategies import MeasurementModel, expected_change_of_entropy


@pytest.mark.parametrize("measure", ["paper", "chain"])
def test_eq8_with_free_equals_the_enumerated_updates(measure):
    b = SceneBelief(["a", "b", "c"], BeliefConfig(free_count=0.5, measure=measure))
    b.update(Observation(object=1, moved=True, joint_evidence=np.array([0.0, 1.0, 0.0])))
    b.update(Observation(object=2, moved=True, joint_evidence=np.array([0.1, 0.1, 0.8])))
    b.update(Observation(object=0, moved=False, static_weight=0.6))
    model = MeasurementModel(noise=0.1, theta_cov=np.stack([0.3 * np.eye(3), 0.05 * np.eye(3)]))
    eig = expected_change_of_entropy(b, model)
    h0 = b.entropies()
    for i in range(3):
        outcomes = [Observation(object=i, moved=False)]
        for k in range(3):
            theta = {} if k == 2 else {
                "theta_joint": k, "theta_mean": np.zeros(3), "theta_cov": model.theta_cov[k],
            }  # fmt: skip
            outcomes.append(Observation(object=i, moved=True, joint_evidence=np.eye(3)[k], **theta))
        p = (1 - model.noise) * b.p_joint()[i] + model.noise / 4
        expected = 0.0
        for pk, obs in zip(p, outcomes, strict=True):
            trial = b.copy()
            trial.update(obs)
            expected += pk * trial.entropies()[i]
        assert eig[i] == pytest.approx(h0[i] - expected, abs=1e-9)


def test_a_free_observation_moves_mass_to_free_and_theta_stays_nil():
    b = SceneBelief(["kettle"], BeliefConfig(free_count=0.5, measure="chain"))
    h_before = b.entropies()[0]
    for _ in range(4):
        b.update(Observation(object=0, moved=True, joint_evidence=np.array([0.0, 0.0, 1.0])))
    pj = b.p_joint()[0]
    assert b.motion_types == ("revolute", "prismatic", "free")
    assert pj.shape == (4,) and pj.sum() == pytest.approx(1.0)
    assert pj[3] == pytest.approx((5 / 6) * (4.5 / 6.5)) and pj[3] == pj.max()
    # θ was never measured, yet entropy falls: θ's weight P(J = k) shrinks with P(free).
    assert b.entropies()[0] < h_before
    np.testing.assert_allclose(b.theta_cov[0], SceneBelief(["x"]).theta_cov[0])
    assert b.to_dict()["objects"][0]["p_free"] == pytest.approx(pj[3])


def test_paper_belief_refuses_free_evidence_and_pads_two_weights():
    b = SceneBelief(["a"])
    with pytest.raises(ConfigError, match="no free type"):
        b.update(Observation(object=0, moved=True, joint_evidence=np.array([0.0, 0.0, 1.0])))
    b3 = SceneBelief(["a"], BeliefConfig(free_count=1.0))
    b3.update(Observation(object=0, moved=True, joint_evidence=np.array([1.0, 0.0])))
    np.testing.assert_allclose(b3.joint_counts[0], [2.0, 1.0, 1.0])
    with pytest.raises(ConfigError, match="free_count"):
        BeliefConfig(free_count=0.0)


def test_one_free_motion_decides_free_though_static_keeps_a_third():
    b = SceneBelief(["kettle", "box"], BeliefConfig(free_count=0.5, measure="chain"))
    b.update(Observation(object=0, moved=True, joint_evidence=np.array([0.0, 0.0, 1.0])))
    pj = b.p_joint()[0]
    assert pj[0] > pj[3]  # the marginal's argmax would say static ...
    assert b.most_probable_type().tolist() == [3, 0]  # ... the belief's decision says free


def test_a_whole_track_read_free_recounts_the_motions_read_as_a_hinge():
    # A spoon lifted by one end first turns about it as a hinge would; the fit
    # of its whole track after a second motion says no one-DOF joint explains
    # it. Counted as one more motion, the belief kept "revolute" (2 : 1.5);
    # recounted, both motions say free.
    b = SceneBelief(["spoon"], BeliefConfig(free_count=0.5, measure="chain"))
    b.update(Observation(object=0, moved=True, joint_evidence=np.array([1.0, 0.0, 0.0])))
    added = b.copy()
    free = np.array([0.0, 0.0, 1.0])
    added.update(Observation(object=0, moved=True, joint_evidence=free))
    assert added.most_probable_type()[0] == 1  # revolute: the fault
    b.update(Observation(object=0, moved=True, joint_evidence=free, recount_joint=True))
    np.testing.assert_allclose(b.joint_counts[0], [1.0, 1.0, 2.5])
    assert b.motion_types[b.most_probable_type()[0] - 1] == "free"
    np.testing.assert_allclose(b.object_counts[0], added.object_counts[0])
    # The batched path agrees with the single update.
    rows = SceneBelief(["spoon"], BeliefConfig(free_count=0.5, measure="chain"))
    rows.update(Observation(object=0, moved=True, joint_evidence=np.array([1.0, 0.0, 0.0])))
    rows.update_rows([Observation(object=0, moved=True, joint_evidence=free, recount_joint=True)])
    np.testing.assert_allclose(rows.joint_counts, b.joint_counts)


def test_a_recount_counts_the_motions_not_a_handle_prior():
    # A kettle's handle adds a movable count before anything moved it. After
    # one motion read as a hinge and a whole track read free, two motions say
    # free; the handle's count is no motion and adds no free evidence.
    b = SceneBelief(["kettle"], BeliefConfig(free_count=0.5, measure="chain"))
    b.object_counts[0, 1] += 1.0
    b.update(Observation(object=0, moved=True, joint_evidence=np.array([1.0, 0.0, 0.0])))
    free = np.array([0.0, 0.0, 1.0])
    b.update(Observation(object=0, moved=True, joint_evidence=free, recount_joint=True))
    np.testing.assert_allclose(b.joint_counts[0], [1.0, 1.0, 2.5])
    assert b.motion_counts[0] == 2.0
