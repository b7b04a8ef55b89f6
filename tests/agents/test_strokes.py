"""Strokes: an action held until the part stalls, the stall measuring the stop it met.

On the Franka-style kitchen fixture the impulse (150 N for 0.1 s) of a pull at
a handle opens a damped door about half way (0.87 of 1.57 rad), and no
sequence of impulses in 40 eig steps measured either door's open stop.
"""

from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from dofscout.agents import FlyingBall, PushConfig, StraightMover, act, candidate_contacts
from dofscout.worlds import load_world

KITCHEN = Path(__file__).parents[1] / "worlds/fixtures/kitchen.xml"


def _world(planned=False):
    world = load_world(KITCHEN, exclude=("panda0_",))
    if planned:  # under the hood: a straight flight finds no way in
        from dofscout.motion import OmplMover  # noqa: PLC0415

        return world, FlyingBall(world, mover=OmplMover(np.random.default_rng(0)))
    return world, FlyingBall(world, mover=StraightMover())


def _limits(world, name):
    return world.model.jnt_range[world.truth[name].joint]


def _held_q(out):
    """The true joint coordinate over the stall's hold."""
    hold = (out.t >= out.stalled_from - 1e-9) & (out.t <= out.push_duration + 1e-9)
    return out.q_true[hold]


def test_a_stroke_opens_a_closed_door_to_its_stop_where_an_impulse_does_not():
    ends = {}
    for stroke in (False, True):
        world, ball = _world()
        rng = np.random.default_rng(0)
        handle = next(
            c for c in candidate_contacts(world, "hingeleftdoor", rng, 8, ball=ball) if c.handle
        )
        config = replace(PushConfig(), stroke=stroke)
        out = act(world, "hingeleftdoor", np.random.default_rng(1), config, ball=ball,
                  kind="pull", contact=handle)  # fmt: skip
        assert out.moved and out.stroke == stroke
        ends[stroke] = out
    lower, _ = _limits(world, "hingeleftdoor")  # the door opens towards -1.57
    impulse, stroke = ends[False], ends[True]
    assert impulse.stalled_from is None
    assert impulse.q_true.min() > lower + 0.3  # half way, no more
    assert stroke.stalled_from is not None
    # It ended at the stall: its drive (all but the ease and the hold) well
    # within the timeout, as when the ease took 0.15 s and the whole stroke 3 s.
    c = PushConfig()
    assert stroke.push_duration - c.stall_ease - c.stall_hold < c.stroke_timeout - 0.55
    # Held at the stop while it is measured, within 1 % of the range.
    np.testing.assert_allclose(_held_q(stroke), lower, atol=0.016)
    # Pulled again, it is blocked there, and the stroke ends within a second.
    handle = next(
        c for c in candidate_contacts(world, "hingeleftdoor", np.random.default_rng(0), 8,
                                      ball=ball) if c.handle
    )  # fmt: skip
    config = replace(PushConfig(), stroke=True)
    again = act(world, "hingeleftdoor", np.random.default_rng(2), config, ball=ball, kind="pull",
                contact=handle)  # fmt: skip
    assert not again.moved
    assert again.push_duration < 1.0


def test_a_stalled_stroke_eases_off_onto_the_stop_of_a_light_part():
    # A stove burner: a 1 cm slide up, which falls back when let go. At the
    # whole 150 N it sank 8 mm past its stop; the hold's eased force rests it there.
    world, ball = _world(planned=True)
    _, upper = _limits(world, "Burner 2")
    contacts = candidate_contacts(world, "Burner 2", np.random.default_rng(0), 8, ball=ball)
    config = replace(PushConfig(), stroke=True)
    for c in contacts:
        out = act(world, "Burner 2", np.random.default_rng(1), config, ball=ball, kind="pull",
                  contact=c.on_body_now(world))  # fmt: skip
        if out.moved and out.q_true.max() > 0.5 * upper:
            break
    else:
        pytest.fail("no pull moved the burner up")
    assert out.stalled_from is not None
    assert out.q_true.max() > upper + 0.003  # pressed past the soft stop by the whole force
    np.testing.assert_allclose(_held_q(out), upper, atol=0.001)
    assert out.q_true[-1] < 0.3 * upper  # let go, it fell back


def test_a_stroke_turns_a_knob_to_its_stop_and_not_through_it():
    world, ball = _world()
    lower, upper = _limits(world, "knob 2")  # [-1.57, 0], resting at 0
    contacts = [
        c for c in candidate_contacts(world, "knob 2", np.random.default_rng(0), 6, ball=ball)
        if c.turns
    ]  # fmt: skip
    assert contacts
    config = replace(PushConfig(), stroke=True)
    outs = []
    for t in contacts[0].turns:
        world.reset()
        ball.place(np.asarray(world.ball_home, dtype=float))
        outs.append(act(world, "knob 2", np.random.default_rng(1), config, ball=ball,
                        kind="pull", contact=replace(contacts[0], pull_world=t)))  # fmt: skip
    turned = min(outs, key=lambda o: o.q_true.min())
    assert turned.stalled_from is not None
    np.testing.assert_allclose(_held_q(turned), lower, atol=0.03)
    for out in outs:  # held for seconds, neither sense throws it through a stop
        assert lower - 0.1 < out.q_true.min() and out.q_true.max() < upper + 0.1


def test_the_loop_offers_strokes_and_reads_a_stall_as_the_stop():
    from dofscout.belief import SceneBelief  # noqa: PLC0415
    from dofscout.experiments.config import EpisodeConfig, SceneWorldConfig  # noqa: PLC0415
    from dofscout.experiments.environment import make_environment  # noqa: PLC0415
    from dofscout.experiments.episode import Exploration  # noqa: PLC0415
    from dofscout.observation import ACTION_KINDS  # noqa: PLC0415

    config = SceneWorldConfig(scene=str(KITCHEN), exclude=("panda0_",), planner="straight")
    env = make_environment(config, seed=0, run=0)
    ex = Exploration(env, SceneBelief(env.names, EpisodeConfig(world=config).belief_config()))
    i = env.names.index("hingeleftdoor")
    pull = ACTION_KINDS.index("pull")

    def handle_pull(stroke):
        contacts = env._object_contacts(i)
        rows = np.flatnonzero((ex.actions.object == i) & (ex.actions.kind == pull))
        return next(
            int(r) for r in rows
            if contacts[env._contact_index[r]].handle and env._stroke[r] == stroke
            and ex.actions.family[r] == 0
        )  # fmt: skip

    # Every action is offered as an impulse and as a stroke.
    assert env._stroke.any() and (~env._stroke).any()
    assert np.all(np.isfinite(ex.actions.stroke_sd[env._stroke]))
    assert np.all(np.isinf(ex.actions.stroke_sd[~env._stroke]))
    first = ex.step(handle_pull(stroke=False))  # opens it part way, types it
    assert first.moved and not first.stroke and first.stalled is None
    second = ex.step(handle_pull(stroke=True))
    assert second.stroke and second.stalled and second.lower is None  # no dynamics inferred
    door = next(o for o in env.score(ex.belief).objects if o["name"] == "hingeleftdoor")
    # The stop it stalled at is learned (truth 1.57 rad from closed), the other is not yet.
    errors = sorted([door["lower_error"], door["upper_error"]])
    assert errors[0] < 0.02 and errors[1] > 0.2
    # Resting at that stop, an action pressing into it again measures it again
    # and no further: none is offered as a measurement, and a re-press leaves θ.
    side = next(iter(env.tracks[i].stop_sides))
    into = (ex.actions.object == i) & (np.sign(ex.actions.direction) == side)
    assert into.any() and np.all(np.isinf(ex.actions.stop_sd[into]))
    theta = (ex.belief.theta_mean[i].copy(), ex.belief.theta_cov[i].copy())
    again = ex.step(handle_pull(stroke=False))
    assert not again.moved
    np.testing.assert_array_equal(ex.belief.theta_mean[i], theta[0])
    np.testing.assert_array_equal(ex.belief.theta_cov[i], theta[1])
    # Strokes that ran out of time without a stall (a joint with no limits)
    # promise less: the same stall, with a chance of 1 in 4 (Laplace's rule).
    seen = (0.0, 1.5)
    sure = env._stroke_sd(ex.belief, i, seen)
    env._stalls[i] = [0.0, 3.0]
    np.testing.assert_allclose(env._stroke_sd(ex.belief, i, seen), sure)
    actions = env.candidate_actions(ex.belief)
    assert actions.stall_p is not None
    np.testing.assert_allclose(actions.stall_p[actions.object == i], 0.25)
    # The paper's actions have no strokes.
    paper = make_environment(
        SceneWorldConfig(scene=str(KITCHEN), exclude=("panda0_",), planner="straight",
                         actions=("push",)), seed=0, run=0,
    )  # fmt: skip
    belief = SceneBelief(paper.names, EpisodeConfig(world=config).belief_config())
    paper.candidate_actions(belief)
    assert not paper._stroke.any()


def test_a_stroke_of_a_light_part_ramps_and_stalls_at_its_stops():
    # A faucet's spout (0.2 kg, 9 cm arm, free between ±0.6 rad): at once the
    # whole force threw its point past 3 m/s, which ended every stroke short of
    # a stop; at the whole force held it rattled 8 mm at the stop, no stall.
    faucet = Path(__file__).parents[1] / "worlds/fixtures/foreign/faucet/faucet.urdf"
    world = load_world(faucet)
    ball = FlyingBall(world, mover=StraightMover())
    lower, upper = _limits(world, "spout")
    rng = np.random.default_rng(0)
    contacts = candidate_contacts(world, "spout", rng, 6, ball=ball)
    config = replace(PushConfig(), stroke=True)
    stalls = []
    for c in contacts[:3]:
        out = act(world, "spout", rng, config, ball=ball, kind="pull", contact=c.on_body_now(world))
        if out.moved:
            assert out.stalled_from is not None
            stalls.append(float(np.mean(_held_q(out))))
    assert stalls
    for q in stalls:  # each at one of the stops
        assert min(abs(q - lower), abs(q - upper)) < 0.02


def test_a_limit_a_stall_measured_keeps_no_bounce_shift():
    # The evaluator takes the simulator's soft-limit bounce off limits learned
    # from impulses; a stall is at rest, and its limit has no bounce in it.
    from dofscout.belief import SceneBelief  # noqa: PLC0415
    from dofscout.experiments.config import EpisodeConfig, SceneWorldConfig  # noqa: PLC0415
    from dofscout.experiments.environment import make_environment  # noqa: PLC0415
    from dofscout.experiments.episode import Exploration  # noqa: PLC0415

    faucet = Path(__file__).parents[1] / "worlds/fixtures/foreign/faucet/faucet.urdf"
    config = SceneWorldConfig(scene=str(faucet), planner="straight")
    env = make_environment(config, seed=0, run=0)
    ex = Exploration(env, SceneBelief(env.names, EpisodeConfig(world=config).belief_config()))
    i = env.names.index("spout")
    impulses = np.flatnonzero((ex.actions.object == i) & ~env._stroke)
    first = ex.step(int(impulses[0]))
    assert first.moved
    for _ in range(6):  # strokes until one stalls
        strokes = np.flatnonzero((ex.actions.object == i) & env._stroke)
        if ex.step(int(strokes[0])).stalled:
            break
    else:
        pytest.fail("no stroke of the spout stalled")
    spout = next(o for o in env.score(ex.belief).objects if o["name"] == "spout")
    side = "upper" if 1.0 in env.tracks[i].rest_sides else "lower"
    assert spout[f"{side}_learned"] == spout[f"{side}_learned_raw"]
    # Impulses until one bounces off that stop, into MuJoCo's soft limit
    # (which impulse does depends on the contacts drawn): the limit, measured
    # at rest, keeps no shift for its bounce.
    truth = env.world.truth["spout"]
    stop, sign = (truth.upper, 1.0) if side == "upper" else (truth.lower, -1.0)
    for _ in range(8):
        impulses = np.flatnonzero((ex.actions.object == i) & ~env._stroke)
        ex.step(int(impulses[-1]))
        last = env.tracks[i].moving[-1]
        if last.q_true is not None and np.max(sign * (last.q_true - stop)) > 0.0:
            break
    else:
        pytest.fail(f"no impulse of the spout bounced off its {side} stop")
    spout = next(o for o in env.score(ex.belief).objects if o["name"] == "spout")
    assert spout[f"{side}_learned"] == spout[f"{side}_learned_raw"]
    # The bounce shift would have moved it.
    env.tracks[i].rest_sides.clear()
    shifted = next(o for o in env.score(ex.belief).objects if o["name"] == "spout")
    assert shifted[f"{side}_learned"] != pytest.approx(shifted[f"{side}_learned_raw"], abs=1e-3)


def _loop_stroke(scene, name, q, axis):
    """The loop's stroke of ``name`` of ``scene`` set at ``q``, pulled along world ``axis``.

    Returns the step's record and where the part rests after it, with its limits.
    """
    import mujoco  # noqa: PLC0415

    from dofscout.belief import SceneBelief  # noqa: PLC0415
    from dofscout.experiments.config import EpisodeConfig, SceneWorldConfig  # noqa: PLC0415
    from dofscout.experiments.environment import make_environment  # noqa: PLC0415
    from dofscout.experiments.episode import Exploration  # noqa: PLC0415
    from dofscout.experiments.physical import action_force  # noqa: PLC0415
    from dofscout.observation import ACTION_KINDS  # noqa: PLC0415

    config = SceneWorldConfig(scene=scene)
    env = make_environment(config, seed=0, run=0)
    ex = Exploration(env, SceneBelief(env.names, EpisodeConfig(world=config).belief_config()))
    world, i = env.world, env.names.index(name)
    adr = world.model.jnt_qposadr[world.truth[name].joint]
    world.data.qpos[adr] = q
    mujoco.mj_forward(world.model, world.data)
    actions = ex.actions

    def along(a):
        contact = env._object_contacts(i)[int(env._contact_index[a])]
        kind = ACTION_KINDS[int(actions.kind[a])]
        return kind == "pull" and float(action_force(contact, kind) @ axis) > 0.99

    a = next(a for a in np.flatnonzero(actions.object == i) if env._stroke[a] and along(a))
    record = ex.step(int(a))
    return record, float(world.data.qpos[adr]), _limits(world, name)


@pytest.mark.slow
def test_a_stroke_onto_a_stop_that_bounces_presses_on_and_stalls_there():
    # home's sliding patio door (0-1.3 m), open 0.955 m, pulled further open
    # (+y): it runs onto its stop at the stroke's top speed and bounces.
    # Eased by its speed as it ran back onto the stop, the stroke let it go at
    # each bounce, in a cycle that never stalled for the stroke's 3 s.
    record, q, (_, upper) = _loop_stroke("home", "patio_door", 0.955, np.array([0.0, 1.0, 0.0]))
    assert record.moved and record.note == "stroke: stalled at a stop"
    assert abs(q - upper) < 0.013  # it rests at the stop, within 1 % of the range


@pytest.mark.slow
def test_a_stall_on_a_stop_that_springs_eases_off_slowly_and_stays_there():
    # apartment's upper drawer (-0.08-0.25 m, a stop of MuJoCo's undamped
    # kind), pulled open from 0: its stroke stalls at the stop under 60 N.
    # Eased off in 0.15 s, it sprang 2 cm back off the stop and the stall
    # measured nothing.
    record, q, (_, upper) = _loop_stroke("apartment", "drawer_high", 0.0, np.array([0, -1.0, 0]))
    assert record.moved and record.note == "stroke: stalled at a stop"
    assert abs(q - upper) < 0.0033  # within 1 % of the range
