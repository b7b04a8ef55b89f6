"""A knob's geometry and its give: what cannot turn it, and a turn that only pressed into its stop.

On the Franka-style kitchen fixture (seed 0, 40 ``eig`` steps) two of the four
stove knobs ended with neither limit right: each one's first turn pressed it
into its stop (it gave by 0.08 rad and sprang back), the loop then pushed it
towards its centre (no moment about its axis) and read the no-motion as its
other stop, and turned it into the first stop again, predicted to move it at
0.85.
"""

from pathlib import Path

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from dofscout.belief import SceneBelief
from dofscout.experiments.config import SceneWorldConfig
from dofscout.experiments.environment import make_environment
from dofscout.experiments.physical import knob_alignment, knob_give
from dofscout.observation import ACTION_KINDS, JOINT_TYPES, Interaction

KITCHEN = Path(__file__).parents[1] / "worlds/fixtures/kitchen.xml"


def test_a_force_through_a_knobs_axis_has_no_moment_and_a_tangent_a_whole_one():
    knob = (np.array([0.0, 0.1, 1.0]), np.array([0.0, -1.0, 0.0]))
    rim = np.array([0.02, 0.1, 1.0])  # 2 cm to the side of the axis
    to_centre = knob[0] - rim
    assert knob_alignment(knob, rim, to_centre / np.linalg.norm(to_centre)) == pytest.approx(0.0)
    assert knob_alignment(knob, rim, np.array([0.0, 1.0, 0.0])) == pytest.approx(0.0)  # into it
    up = knob_alignment(knob, rim, np.array([0.0, 0.0, 1.0]))
    assert abs(up) == pytest.approx(1.0)
    assert knob_alignment(knob, rim, np.array([0.0, 0.0, -1.0])) == pytest.approx(-up)
    assert knob_alignment(knob, knob[0], np.array([0.0, 0.0, 1.0])) == 0.0  # no arm


def _turn(angles, noise, seed=0, before=0):
    axis = np.array([0.0, -1.0, 0.0])
    n = len(angles)
    rng = np.random.default_rng(seed)
    rot = Rotation.from_rotvec(np.outer(angles, axis))
    rot = Rotation.from_rotvec(rng.normal(0.0, noise, (n, 3))) * rot
    quat = rot.as_quat()
    still = Rotation.from_rotvec(rng.normal(0.0, noise, (before, 3))).as_quat()
    t = np.arange(n) / 30.0
    inter = Interaction(
        object="knob", t=t, p_world=np.zeros((n, 3)), quat_world=quat, moved=True,
        contact_world=np.zeros(3), force_world=np.zeros(3), push_duration=0.1, sim_seconds=1.0,
        kind="pull", quat_before=still if before else None,
    )  # fmt: skip
    return inter, axis


def test_a_turn_that_sprang_back_to_where_it_started_gave_into_a_stop():
    # The kitchen knob's give: out to +0.082 rad within the impulse, back to -0.006.
    give = np.concatenate([[0.0, 0.04, 0.082, 0.06, 0.02], np.full(14, -0.006)])
    hits = [knob_give(*_turn(give, 0.01, seed), 0.01) for seed in range(20)]
    # Its sense and size, in (nearly) every noise draw, with the noise's sd.
    assert sum(h[0] == 1.0 for h in hits) >= 17
    assert all(0.04 < h[1] < 0.13 for h in hits if h[0])
    # Measured from where it rested before contact (30 samples), every draw, more closely.
    hits = [knob_give(*_turn(give, 0.01, seed, before=30), 0.01) for seed in range(20)]
    assert all(h[0] == 1.0 and 0.06 < h[1] < 0.11 for h in hits)
    sense, _ = knob_give(*_turn(-give, 0.01), 0.01)
    assert sense == -1.0
    # A turn that went somewhere (-1.2 rad) and one that did not move beyond noise: no give.
    opened = np.concatenate([np.linspace(0.0, -1.2, 8), np.full(12, -1.2)])
    assert knob_give(*_turn(opened, 0.01), 0.01) == (0.0, 0.0)
    assert knob_give(*_turn(np.zeros(20), 0.01), 0.01) == (0.0, 0.0)


@pytest.fixture(scope="module")
def knob_turns():
    """Each sense of an impulse's turn of knob 2 from the kitchen's initial state, acted."""
    out = {}
    for sense in (0, 1):
        config = SceneWorldConfig(scene=str(KITCHEN), exclude=("panda0_",), planner="straight")
        env = make_environment(config, seed=0, run=0)
        belief = SceneBelief(list(env.names))
        actions = env.candidate_actions(belief)
        i = env.names.index("knob 2")
        pull = ACTION_KINDS.index("pull")
        rows = [
            a for a in range(len(actions.object))
            if actions.object[a] == i and actions.kind[a] == pull and not env._stroke[a]
            and (c := env._object_contacts(i)[int(env._contact_index[a])]) is not None
            and c.turns and float(c.pull_direction_world @ c.turns[sense]) > 0.999
        ]  # fmt: skip
        a = rows[0]
        outcome = env.act(actions, a, belief)
        out[sense] = (env, belief, actions, a, outcome, i)
    return out


def test_a_knob_turned_into_its_stop_measures_it_and_is_not_turned_that_way_again(knob_turns):
    revolute = JOINT_TYPES.index("revolute")
    gave = [s for s, v in knob_turns.items() if v[0].tracks[v[5]].stop_sides]
    assert len(gave) == 1, "exactly one sense of turn presses knob 2 (resting at 0) into its stop"
    env, belief, actions, a, outcome, i = knob_turns[gave[0]]
    obs = outcome.observation
    assert obs.moved and obs.theta_joint == revolute and not obs.theta_is_posterior
    (side,) = env.tracks[i].stop_sides
    k = 1 if side > 0 else 0
    # The stop lies where the knob rested, the zero of its coordinate, within a few sds.
    sd = float(np.sqrt(obs.theta_cov[k, k]))
    assert abs(float(obs.theta_mean[k])) < max(4.0 * sd, 0.02) and sd < 0.02
    assert obs.theta_cov[1 - k, 1 - k] > 1e3 and obs.theta_cov[2, 2] > 1e3  # nothing else
    # That turn is remembered as a failure where the knob rests, not as a try that moved it.
    assert env.tracks[i].stuck and not any(m for _, _, m in env.tracks[i].tried)
    belief.update(obs)
    again = env.candidate_actions(belief)
    same = [
        b for b in range(len(again.object))
        if again.object[b] == i and again.kind[b] == actions.kind[a]
        and float(again.direction[b]) == side and not env._stroke[b]
    ]  # fmt: skip
    other = [
        b for b in range(len(again.object))
        if again.object[b] == i and again.kind[b] == actions.kind[a]
        and float(again.direction[b]) == -side and not env._stroke[b]
    ]  # fmt: skip
    assert same and other
    # The same sense is all but ruled out (it was 0.85); the other one is about an even bet.
    assert max(again.p_move[same]) < 0.1 and min(again.p_move[other]) > 0.3
    # The other sense opened the knob: a motion, no give, no stop measured.
    env2, _, _, _, outcome2, _ = knob_turns[1 - gave[0]]
    assert outcome2.observation.moved and not env2.tracks[i].stop_sides
