import numpy as np
import pytest

from dofscout.belief import BeliefConfig, SceneBelief
from dofscout.belief.entropy import hybrid_entropy
from dofscout.belief.kernels import PARALLEL_MIN_OBJECTS
from dofscout.belief.motion import motion_probability
from dofscout.errors import ConfigError
from dofscout.observation import ACTION_KINDS, Observation
from dofscout.strategies import (
    STRATEGIES,
    ActionSet,
    MeasurementModel,
    SelectionContext,
    action_information,
    argmax_random_ties,
    expected_change_of_entropy,
    make_strategy,
)
from dofscout.strategies.information import eig_reference
from dofscout.worlds.toy import make_toy_world


def _explored_belief(measure: str) -> SceneBelief:
    world = make_toy_world("five", noise=0.1, seed=3)
    b = SceneBelief(world.names, BeliefConfig(measure=measure))
    rng = np.random.default_rng(0)
    for _ in range(12):
        b.update(world.observe(int(rng.integers(len(world.names)))))
    return b


@pytest.mark.parametrize("measure", ["paper", "chain"])
def test_eig_equals_brute_force_monte_carlo(measure):
    """Sample observations, update the belief for real, average the entropies.

    Outcomes are sampled stratified (a fixed share per outcome, proportional
    to its predictive probability computed here by hand from the counts and
    the noise model); measured values are random. Under the chain measure an
    outcome moves the entropy by ~18 nats, so plain sampling would need
    millions of draws to resolve 1 %; stratification removes that variance
    without biasing the estimate.
    """
    noise, sd = 0.1, 0.7
    model = MeasurementModel(noise=noise, theta_cov=np.tile(sd**2 * np.eye(3), (2, 1, 1)))
    b = _explored_belief(measure)
    eig = expected_change_of_entropy(b, model)
    rng = np.random.default_rng(1)
    n = 3000
    for i in np.argsort(-np.abs(eig))[:3]:
        ps = b.object_counts[i, 0] / b.object_counts[i].sum()
        pr = b.joint_counts[i, 0] / b.joint_counts[i].sum()
        p = (1 - noise) * np.array([ps, (1 - ps) * pr, (1 - ps) * (1 - pr)]) + noise / 3
        estimate = 0.0
        for o in range(3):
            copies = SceneBelief([f"c{j}" for j in range(n)], b.config)
            copies.object_counts[:] = b.object_counts[i]
            copies.joint_counts[:] = b.joint_counts[i]
            copies.theta_mean[:] = b.theta_mean[i]
            copies.theta_cov[:] = b.theta_cov[i]
            for j in range(n):
                if o == 0:
                    obs = Observation(object=j, moved=False)
                else:
                    obs = Observation(
                        object=j,
                        moved=True,
                        joint_evidence=np.eye(2)[o - 1],
                        theta_joint=o - 1,
                        theta_mean=rng.normal(0, 2, 3),
                        theta_cov=sd**2 * np.eye(3),
                    )
                copies.update(obs)
            estimate += p[o] * copies.entropies().mean()
        mc = b.entropies()[i] - estimate
        assert mc == pytest.approx(eig[i], rel=0.01)


def test_eig_of_a_known_object_is_small_and_of_a_new_one_large():
    # Under the chain measure; under the paper's Ĥ a fresh object's expected
    # change is slightly negative (discovering that θ exists raises its
    # differential entropy above the narrow nil Gaussian's), see the notes.
    b = SceneBelief(["known", "new"], BeliefConfig(measure="chain"))
    for _ in range(30):
        b.update(Observation(object=0, moved=False))
    eig = expected_change_of_entropy(b, MeasurementModel())
    assert eig[1] > 10 * abs(eig[0])


@pytest.mark.parametrize("name", sorted(STRATEGIES))
def test_every_registered_strategy_selects_a_valid_object(name):
    world = make_toy_world("five", noise=0.05, seed=0)
    b = SceneBelief(world.names)
    strategy = make_strategy(name)
    rng = np.random.default_rng(0)
    truth = world.true_types()
    kinds = ("static", "revolute", "prismatic")

    def identified(belief):
        best = np.argmax(belief.p_joint(), axis=1)
        return int(sum(kinds[k] == t for k, t in zip(best, truth, strict=True)))

    for step in range(12):
        ctx = SelectionContext(step=step, peek=world.peek, identified=identified)
        i = strategy.select(b, rng, ctx)
        assert 0 <= i < len(world.names)
        b.update(world.observe(i))


def test_round_robin_cycles_and_ties_are_random():
    b = SceneBelief(["a", "b", "c"])
    rr = make_strategy("round-robin")
    rng = np.random.default_rng(0)
    assert [rr.select(b, rng, SelectionContext(step=s)) for s in range(6)] == [0, 1, 2, 0, 1, 2]
    picks = {argmax_random_ties(np.zeros(3), rng) for _ in range(50)}
    assert picks == {0, 1, 2}  # not always the first object (a fault of the original)


def test_unknown_strategy_lists_allowed():
    with pytest.raises(
        ConfigError, match="allowed: eig, eig-per-second, max-entropy, oracle, oracle-identify"
    ):
        make_strategy("greedy")


def test_oracle_needs_peek():
    with pytest.raises(ConfigError, match="peek"):
        make_strategy("oracle").select(
            SceneBelief(["a"]), np.random.default_rng(0), SelectionContext()
        )


@pytest.mark.parametrize("measure", ["paper", "chain"])
def test_compiled_kernels_match_numpy_reference(measure):
    world = make_toy_world("random:300", noise=0.2, seed=5)
    b = SceneBelief(world.names, BeliefConfig(measure=measure))
    rng = np.random.default_rng(2)
    for i in rng.integers(300, size=900):
        b.update(world.observe(int(i)))
    ref = hybrid_entropy(
        b.p_static(), b.p_joint_given_movable(), b.theta_sd(), measure=measure, delta=0.01
    )
    np.testing.assert_allclose(b.entropies(), ref, atol=1e-10)
    model = MeasurementModel(noise=0.2, theta_cov=np.tile(0.3 * np.eye(3), (2, 1, 1)))
    np.testing.assert_allclose(
        expected_change_of_entropy(b, model), eig_reference(b, model), atol=1e-10
    )


def test_parallel_eig_matches_serial_reference():
    n = PARALLEL_MIN_OBJECTS + 123  # not a multiple of the chunk size
    world = make_toy_world(f"random:{n}", noise=0.1, seed=9)
    b = SceneBelief(world.names, BeliefConfig(measure="paper"))
    rng = np.random.default_rng(4)
    for i in rng.integers(n, size=2 * n):
        b.update(world.observe(int(i)))
    model = MeasurementModel(noise=0.1, theta_cov=np.tile(0.5 * np.eye(3), (2, 1, 1)))
    np.testing.assert_allclose(
        expected_change_of_entropy(b, model), eig_reference(b, model), atol=1e-10
    )


def test_action_information_equals_eq8_for_sure_actions_and_shrinks_when_blocked():
    world = make_toy_world("five", noise=0.0, seed=0)
    b = SceneBelief(world.names)
    for i in (1, 3):
        b.update(world.observe(i))
    model = MeasurementModel(noise=0.05)
    sure = ActionSet.one_per_object(len(b))
    eq8 = expected_change_of_entropy(b, model)
    np.testing.assert_allclose(action_information(b, sure, model), eq8)
    # The same actions through the general path (p_move just below one) agree closely.
    general = ActionSet(
        object=sure.object, kind=sure.kind, p_move=np.full(5, 1 - 1e-9),
        static_weight=np.ones(5), seconds=np.ones(5),
    )  # fmt: skip
    np.testing.assert_allclose(action_information(b, general, model), eq8, atol=1e-6)
    # A push predicted to be blocked, whose no-motion says nothing, is worth less.
    blocked = ActionSet(
        object=sure.object, kind=sure.kind, p_move=np.full(5, 0.05),
        static_weight=np.zeros(5), seconds=np.ones(5),
    )  # fmt: skip
    assert np.all(action_information(b, blocked, model) < 0.2 * eq8 + 1e-9)


def test_an_action_on_a_part_seen_moving_moves_it_with_its_own_odds():
    world = make_toy_world("five", noise=0.0, seed=0)
    b = SceneBelief(world.names)
    b.update(world.observe(1))  # object 1 moved: P(static) is 1/3 by the counts
    assert b.p_static()[1] == pytest.approx(1.0 / 3.0)
    model = MeasurementModel(noise=0.05)
    m = 2
    common = dict(
        object=np.array([1, 1]), kind=np.zeros(m, dtype=np.intp), p_move=np.full(m, 0.6),
        static_weight=np.zeros(m), seconds=np.ones(m),
    )  # fmt: skip
    counts = action_information(b, ActionSet(**common), model)
    seen = action_information(b, ActionSet(**common, movable=np.ones(m, dtype=bool)), model)
    # The gain is the motion's: P(moved) 0.6 instead of 2/3 · 0.6 of the same reading.
    np.testing.assert_allclose(seen, counts * 1.5, rtol=0.05)
    with pytest.raises(ConfigError, match="movable must have shape"):
        ActionSet(**common, movable=np.ones(3, dtype=bool))


def test_motion_probability_predicts_blocked_push_and_free_pull():
    b = SceneBelief(["drawer"])
    k = 1  # prismatic
    b.theta_mean[0, k] = (0.0, 0.4, 1.0)
    b.theta_cov[0, k] = np.diag([0.004**2, 0.004**2, 0.1])
    b.joint_q[0] = 0.0  # closed, at the lower limit
    push, pull = ACTION_KINDS.index("push"), ACTION_KINDS.index("pull")
    p = motion_probability(
        b, np.array([0, 0]), np.array([push, pull]), np.array([-1.0, 1.0]), np.array([k, k])
    )
    assert p[0] < 0.01 and p[1] > 0.99
    # Unknown geometry: the kind's prior, then its own record.
    b2 = SceneBelief(["door"])
    p0 = motion_probability(b2, np.array([0]), np.array([push]), np.zeros(1), np.zeros(1, int))
    for _ in range(4):
        b2.update(Observation(object=0, moved=False, action_kind=push, static_weight=0.5))
    p1 = motion_probability(b2, np.array([0]), np.array([push]), np.zeros(1), np.zeros(1, int))
    assert p1 < p0
    np.testing.assert_allclose(b2.object_counts[0], [1.0 + 4 * 0.5, 1.0])
