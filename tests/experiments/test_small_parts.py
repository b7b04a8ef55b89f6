"""Parts whose range is a few sensor sds: a stove burner's 1 cm slide under a 2 mm sensor.

On the Franka-style kitchen fixture (40 ``eig`` steps, seeds 0 and 1) none of
the four burners was identified (both limits within 5 % of the range, 0.5 mm):
the zero of each one's coordinate was the first pose of its first motion, a
single sample, and both learned limits came out shifted alike by its noise
(1.7 mm, 2.2 mm, 5 mm); a push down into the lower stop measured that stop at
the median of the last motion's five resting samples, 1.1 mm of noise.
"""

from pathlib import Path

import numpy as np
import pytest

from dofscout.belief import SceneBelief
from dofscout.experiments.config import EpisodeConfig, SceneWorldConfig
from dofscout.experiments.environment import make_environment
from dofscout.observation import ACTION_KINDS, JOINT_TYPES

KITCHEN = Path(__file__).parents[1] / "worlds/fixtures/kitchen.xml"


def _vertical(env, belief, i, kind, sign):
    """Candidate actions and an impulse of ``kind`` on object i whose force points up or down.

    Contacts are drawn anew until one offers it (they are random points).
    """
    k = ACTION_KINDS.index(kind)
    for _ in range(20):
        actions = env.candidate_actions(belief)
        for a in range(len(actions.object)):
            if actions.object[a] != i or actions.kind[a] != k or env._stroke[a]:
                continue
            contact = env._object_contacts(i)[int(env._contact_index[a])]
            force = contact.pull_direction_world if kind == "pull" else contact.direction_world
            if sign * float(force[2]) > 0.95:
                return actions, a
        env._contacts.pop(i, None)
    raise AssertionError(f"no {kind} along {sign:+} z")


def _lifted_burner(run):
    """The kitchen's Burner 1 pulled up once (it falls back onto its lower stop): env, belief, i."""
    # The planner's routes: straight lines from the ball's home hit the hood.
    config = SceneWorldConfig(scene=str(KITCHEN), exclude=("panda0_",))
    env = make_environment(config, seed=0, run=run)
    belief = SceneBelief(env.names, EpisodeConfig(world=config).belief_config())
    i = env.names.index("Burner 1")
    outcome = env.act(*_vertical(env, belief, i, "pull", +1.0), belief)
    assert outcome.observation.moved
    belief.update(outcome.observation)
    return env, belief, i


def _lower_stop(run):
    """A burner pulled up once, then pushed down into its lower stop: what that measures."""
    env, belief, i = _lifted_burner(run)
    track = env.tracks[i]
    assert track.start is not None and len(track.start[0]) == 60  # two seconds watched before
    # A push down, into the stop it rests on: blocked, and a measurement of that stop.
    actions, a = _vertical(env, belief, i, "push", -1.0)
    assert actions.direction[a] == -1.0
    obs = env.act(actions, a, belief).observation
    assert obs.blocked and obs.theta_joint == JOINT_TYPES.index("prismatic")
    return float(obs.theta_mean[0]), float(np.sqrt(obs.theta_cov[0, 0]))


def test_a_burners_lower_stop_is_measured_to_a_tenth_of_its_centimetre():
    # The burner rests on its lower stop from the start: the stop is the zero
    # of its coordinate. Before, the errors were about 2 mm (the zero's sample
    # and the five resting ones); now about 0.5 mm, each within its sd.
    lower, sd = np.array([_lower_stop(run) for run in range(5)]).T
    assert np.sqrt(np.mean(lower**2)) < 6e-4
    assert np.all(np.abs(lower) < 3.0 * sd) and np.all(sd < 2e-3)


def _upper_stop(run):
    """A burner pulled up once, then stroked up into its upper stop: what the stall measures."""
    env, belief, i = _lifted_burner(run)
    k = ACTION_KINDS.index("pull")
    for _ in range(20):
        actions = env.candidate_actions(belief)
        up = [
            a for a in range(len(actions.object))
            if actions.object[a] == i and actions.kind[a] == k and env._stroke[a]
            and env._object_contacts(i)[int(env._contact_index[a])].pull_direction_world[2] > 0.95
        ]  # fmt: skip
        if up:
            break
        env._contacts.pop(i, None)
    outcome = env.act(actions, up[0], belief)
    obs = outcome.observation
    assert outcome.record["stalled"] and obs.theta_joint == JOINT_TYPES.index("prismatic")
    # The stroke held its stall longer than the default's 0.4 s: a 1 cm part.
    assert env._hold_now > 1.0
    # The fit's coordinate may run either way along the slide: the stop met is 1 cm from zero.
    side = int(np.argmin(np.diag(obs.theta_cov)[:2]))
    return abs(float(obs.theta_mean[side])) - 0.01, float(np.sqrt(obs.theta_cov[side, side]))


def test_a_burners_upper_stop_is_measured_by_a_long_stall_to_half_a_millimetre():
    # Before, the stall averaged 8 samples (0.7 mm) from a zero of 30 (0.37
    # mm): errors of 0.3-1.2 mm over these runs, RMS 0.88 mm. Now the hold lasts
    # until 1.5 % of the seen range (up to 3 s) and the zero is 2 s of samples.
    err, sd = np.array([_upper_stop(run) for run in range(5)]).T
    assert np.sqrt(np.mean(err**2)) < 6e-4
    assert np.all(sd < 6e-4)


def test_a_stall_is_held_longer_only_on_a_part_of_a_few_sensor_sds():
    from dofscout.experiments.physical import MAX_STALL_HOLD, stall_hold_seconds  # noqa: PLC0415

    assert stall_hold_seconds(1.5, 0.002, 30.0, 0.4) == 0.4  # a door's radians: the default
    assert stall_hold_seconds(0.01, 0.002, 30.0, 0.4) == MAX_STALL_HOLD  # a 1 cm burner
    mid = stall_hold_seconds(0.03, 0.002, 30.0, 0.4)  # 3 cm: 1.5 × 20 samples / 30 Hz
    assert 0.4 < mid < MAX_STALL_HOLD
    assert mid == pytest.approx(1.5 * (0.002 / (0.015 * 0.03)) ** 2 / 30.0)
    for span in (np.inf, np.nan, 0.0, -1.0):  # nothing seen: the default
        assert stall_hold_seconds(span, 0.002, 30.0, 0.4) == 0.4
