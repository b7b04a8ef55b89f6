import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from dofscout.belief import BeliefConfig, SceneBelief
from dofscout.errors import ConfigError
from dofscout.observation import Observation

observations = st.lists(
    st.tuples(
        st.integers(0, 2),
        st.booleans(),
        st.integers(0, 1),
        st.floats(0.01, 3.0),
        st.floats(-2, 2),
    ),
    max_size=25,
)


def _obs(i, moved, k, var, z):
    if not moved:
        return Observation(object=i, moved=False)
    return Observation(
        object=i,
        moved=True,
        joint_evidence=np.eye(2)[k],
        theta_joint=k,
        theta_mean=np.full(3, z),
        theta_cov=var * np.eye(3),
    )


@settings(max_examples=60, deadline=None)
@given(observations)
def test_probabilities_with_nil_sum_to_one_and_covariances_shrink(seq):
    b = SceneBelief(["a", "b", "c"])
    prev_var = np.diagonal(b.theta_cov, axis1=-2, axis2=-1).copy()
    for item in seq:
        b.update(_obs(*item))
        pj = b.p_joint()
        np.testing.assert_allclose(pj.sum(axis=1), 1.0)
        assert np.all(pj >= 0)
        np.testing.assert_allclose(pj[:, 0], b.p_static())
        var = np.diagonal(b.theta_cov, axis1=-2, axis2=-1)
        assert np.all(var <= prev_var + 1e-12)  # conjugate updates never widen
        prev_var = var.copy()
        for measure in ("paper", "chain"):
            h = b.entropies(measure)
            assert np.all(np.isfinite(h))
        assert np.all(b.entropies("chain") >= 0)


def test_counts_follow_observations():
    b = SceneBelief(["wall", "door"])
    b.update(Observation(object=0, moved=False))
    b.update(_obs(1, True, 1, 1.0, 0.5))
    np.testing.assert_allclose(b.object_counts, [[2, 1], [1, 2]])
    np.testing.assert_allclose(b.joint_counts, [[1, 1], [1, 2]])
    assert b.p_static()[0] == pytest.approx(2 / 3)
    # the prismatic θ moved towards the measurement, the revolute one did not
    assert b.theta_mean[1, 1, 0] > -1.0
    np.testing.assert_allclose(b.theta_mean[1, 0], [-1.0, 2.0, 0.0])


def test_posterior_replaces_theta():
    b = SceneBelief(["door"])
    cov = np.diag([0.01, 0.02, 0.03])
    b.update(
        Observation(
            object=0,
            moved=True,
            joint_evidence=np.array([0.9, 0.1]),
            theta_joint=0,
            theta_mean=np.array([0.0, 1.5, 0.2]),
            theta_cov=cov,
            theta_is_posterior=True,
        )
    )
    np.testing.assert_allclose(b.theta_cov[0, 0], cov)
    np.testing.assert_allclose(b.joint_counts[0], [1.9, 1.1])


def test_copy_is_independent():
    b = SceneBelief(["a"])
    c = b.copy()
    c.update(Observation(object=0, moved=False))
    assert b.object_counts[0, 0] == 1.0


def test_static_observations_lower_entropy_of_a_wall():
    b = SceneBelief(["wall"])
    for measure in ("paper", "chain"):
        h = [b.entropies(measure)[0]]
        c = b.copy()
        for _ in range(5):
            c.update(Observation(object=0, moved=False))
            h.append(c.entropies(measure)[0])
        assert np.all(np.diff(h) < 0)


@pytest.mark.parametrize(
    "bad",
    [
        {"measure": "shannon"},
        {"theta_sd": (1.0, 0.0, 1.0)},
        {"object_counts": (0.0, 1.0)},
    ],
)
def test_bad_config_is_refused(bad):
    with pytest.raises(ConfigError):
        BeliefConfig(**bad)


def test_bad_observation_is_refused():
    b = SceneBelief(["a"])
    with pytest.raises(ConfigError, match="object 3"):
        b.update(Observation(object=3, moved=False))
    with pytest.raises(ConfigError, match="joint_evidence"):
        b.update(Observation(object=0, moved=True, joint_evidence=np.array([np.nan, 1.0])))


def test_a_blocked_push_changes_nothing():
    b = SceneBelief(["door"])
    b.update(_obs(0, True, 0, 0.5, 0.3))
    before = (b.object_counts.copy(), b.joint_counts.copy(), b.theta_cov.copy())
    b.update(Observation(object=0, moved=False, blocked=True))
    np.testing.assert_array_equal(b.object_counts, before[0])
    np.testing.assert_array_equal(b.joint_counts, before[1])
    np.testing.assert_array_equal(b.theta_cov, before[2])
