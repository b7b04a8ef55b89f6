import numpy as np
import pytest

from dofscout.errors import ConfigError
from dofscout.worlds.toy import make_toy_world


def test_noise_free_observations_tell_the_truth():
    w = make_toy_world("five", noise=0.0, seed=1)
    for i, kind in enumerate(w.true_types()):
        obs = w.observe(i)
        assert obs.moved == (kind != "static")
        if obs.moved:
            assert obs.theta_joint == ("revolute", "prismatic").index(kind)


def test_noise_rate_is_respected():
    w = make_toy_world("wall-and-door", noise=0.3, seed=2)
    moved = [w.observe(0).moved for _ in range(3000)]
    # a static wall is reported movable when the uniform replacement picks
    # one of the two movable outcomes: 0.3 · 2/3 = 0.2
    assert np.mean(moved) == pytest.approx(0.2, abs=0.025)


def test_peek_does_not_consume_and_streams_are_per_object():
    a = make_toy_world("five", noise=0.5, seed=7)
    b = make_toy_world("five", noise=0.5, seed=7)
    peeked = a.peek(2)
    obs = a.observe(2)
    np.testing.assert_array_equal(peeked.theta_mean, obs.theta_mean)
    # exploring other objects first does not change object 2's next outcome
    for i in (0, 1, 3):
        b.observe(i)
    np.testing.assert_array_equal(b.observe(2).theta_mean, obs.theta_mean)


@pytest.mark.parametrize("name", ["door", "random:0", "random:x"])
def test_unknown_world(name):
    with pytest.raises(ConfigError, match="allowed"):
        make_toy_world(name, noise=0.0)


def test_random_world_size():
    assert len(make_toy_world("random:12", noise=0.0).names) == 12
