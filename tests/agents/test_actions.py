"""Push and pull at chosen contacts: closed drawers and doors, handles, knobs, errors."""

import numpy as np
import pytest

from dofscout.agents import (
    ACTION_KINDS,
    FlyingBall,
    PushConfig,
    StraightMover,
    act,
    candidate_contacts,
    estimate_action_seconds,
    sphere_clearance,
)
from dofscout.agents.push import Contact, pull_direction
from dofscout.cli import main
from dofscout.errors import ConfigError, SceneError
from dofscout.worlds import load_world
from dofscout.worlds._mj import mujoco
from dofscout.worlds.build import EFFECTOR_GRIP

# A drawer closed in its carcass (slides out along +x from q = 0), a door
# closed in its frame (opens towards +x from q = 0), a 2 cm knob on a panel,
# a purely visual sticker and a part buried inside a solid block.
SCENE = """
<mujoco model="closed">
  <compiler angle="radian"/>
  <option timestep="0.0033333333"/>
  <default>
    <joint damping="1" frictionloss="0.5" solreflimit="-90000 -6"
           solimplimit="0.95 0.99 0.001 0.5 2"/>
    <default class="static"><geom contype="1" conaffinity="1"/></default>
    <default class="moving"><geom contype="2" conaffinity="2"/></default>
  </default>
  <worldbody>
    <geom name="floor" type="plane" size="0 0 0.05" contype="1" conaffinity="1"/>
    <body name="carcass" pos="0 -1 0.5">
      <geom class="static" type="box" size="0.3 0.32 0.02" pos="0 0 0.17"/>
      <geom class="static" type="box" size="0.3 0.32 0.02" pos="0 0 -0.17"/>
      <geom class="static" type="box" size="0.3 0.02 0.19" pos="0 0.3 0"/>
      <geom class="static" type="box" size="0.3 0.02 0.19" pos="0 -0.3 0"/>
      <geom class="static" type="box" size="0.02 0.32 0.19" pos="-0.28 0 0"/>
    </body>
    <body name="drawer" pos="0.02 -1 0.5">
      <joint name="drawer" type="slide" axis="1 0 0" range="0 0.35"/>
      <geom class="moving" type="box" size="0.28 0.27 0.14" mass="2"/>
      <geom class="moving" name="drawer_handle" type="capsule" size="0.012"
            fromto="0.33 -0.08 0 0.33 0.08 0" mass="0.05"/>
      <geom class="moving" type="box" size="0.02 0.01 0.01" pos="0.3 -0.08 0" mass="0.01"/>
      <geom class="moving" type="box" size="0.02 0.01 0.01" pos="0.3 0.08 0" mass="0.01"/>
    </body>
    <body name="frame" pos="0 1 1">
      <geom class="static" type="box" size="0.05 0.05 1.0" pos="0 -0.05 0"/>
      <geom class="static" type="box" size="0.05 0.05 1.0" pos="0 0.85 0"/>
      <geom class="static" type="box" size="0.05 0.5 0.05" pos="0 0.4 1.05"/>
    </body>
    <body name="door" pos="0 1 1">
      <joint name="door" type="hinge" axis="0 0 -1" range="0 1.6"/>
      <geom class="moving" type="box" size="0.02 0.4 0.98" pos="0 0.4 0" mass="8"/>
      <geom class="moving" name="door_handle" type="capsule" size="0.012"
            fromto="0.07 0.7 -0.1 0.07 0.7 0.1" mass="0.05"/>
    </body>
    <body name="panel" pos="0 -2.2 0.9">
      <geom class="static" type="box" size="0.02 0.2 0.2"/>
    </body>
    <body name="knob" pos="0.03 -2.2 0.9">
      <joint name="knob" type="hinge" axis="1 0 0" range="-1 1"/>
      <geom class="moving" type="cylinder" size="0.01 0.01" euler="0 1.5708 0" mass="0.02"/>
    </body>
    <body name="sticker" pos="0.03 -2.2 1.3">
      <geom type="box" size="0.01 0.05 0.05" contype="0" conaffinity="0"/>
    </body>
    <body name="block" pos="2 0 0.5">
      <geom class="static" type="box" size="0.3 0.3 0.3"/>
    </body>
    <body name="buried" pos="2 0 0.5">
      <joint type="slide" axis="1 0 0" range="0 0.1"/>
      <geom class="moving" type="box" size="0.05 0.05 0.05"/>
    </body>
  </worldbody>
</mujoco>
"""


@pytest.fixture(scope="module")
def scene_file(tmp_path_factory):
    path = tmp_path_factory.mktemp("actions") / "closed.xml"
    path.write_text(SCENE)
    return path


@pytest.fixture(scope="module")
def world(scene_file):
    return load_world(scene_file)


def _ball(world):
    world.reset()
    return FlyingBall(world, mover=StraightMover())


def _front(world, name, rng, normal):
    """A non-handle contact whose normal is ``normal``."""
    contacts = candidate_contacts(world, name, rng, 12, ball=_ball(world))
    return next(c for c in contacts if not c.handle and np.dot(c.normal_world, normal) > 0.99)


def _no_grip_left(world):
    m, d = world.model, world.data
    eq = m.equality(EFFECTOR_GRIP).id
    assert not d.eq_active[eq]
    assert int(m.eq_obj2id[eq]) == 0
    assert np.all(d.xfrc_applied == 0.0)
    nefc = int(d.nefc)
    assert not np.any((d.efc_type[:nefc] == 0) & (d.efc_id[:nefc] == eq))


def test_pushing_a_closed_drawer_in_is_blocked_pulling_opens_it(world):
    rng = np.random.default_rng(0)
    front = _front(world, "drawer", rng, np.array([1.0, 0.0, 0.0]))
    for kind, opens in (("push", False), ("pull", True)):
        ball = _ball(world)
        it = act(world, "drawer", rng, kind=kind, contact=front, ball=ball)
        assert it.kind == kind and it.q_true is not None
        assert it.moved is opens, kind
        if opens:
            assert it.q_true[-1] > 0.05 and it.q_true.max() > 0.2
            np.testing.assert_allclose(it.force_world, [150.0, 0.0, 0.0], atol=1e-9)
        else:
            assert np.ptp(it.q_true) < 2e-3  # pressed into the stop: < 2 mm
        _no_grip_left(world)


def test_pulling_at_the_handle_opens_drawer_and_door(world):
    for name in ("drawer", "door"):
        for seed in range(3):
            rng = np.random.default_rng(seed)
            contacts = candidate_contacts(world, name, rng, 6, ball=_ball(world))
            handle = contacts[0]
            assert handle.handle
            it = act(world, name, rng, kind="pull", contact=handle, ball=_ball(world))
            assert it.moved and it.q_true is not None, (name, seed)
            assert it.q_true[-1] > (0.3 if name == "door" else 0.05), (name, seed)
            assert world.joint_q(name) == pytest.approx(it.q_true[-1], abs=1e-3)
            _no_grip_left(world)
            # After letting go, nothing pulls: the part stays where it rested.
            q = world.joint_q(name)
            for _ in range(30):
                world.data.mocap_pos[world.effector_mocap] = world.ball_home
                mujoco.mj_step(world.model, world.data)
            assert world.joint_q(name) == pytest.approx(q, abs=2e-3)


def test_pulling_a_static_object_is_blocked(world):
    # The grip joins two bodies that cannot move: MuJoCo emits no rows for it.
    rng = np.random.default_rng(5)
    (c,) = candidate_contacts(world, "frame", rng, 1, ball=_ball(world))
    it = act(world, "frame", rng, kind="pull", contact=c, ball=_ball(world))
    assert not it.moved and it.q_true is None
    _no_grip_left(world)


def test_pushing_the_closed_door_is_blocked(world):
    rng = np.random.default_rng(4)
    face = _front(world, "door", rng, np.array([1.0, 0.0, 0.0]))
    it = act(world, "door", rng, kind="push", contact=face, ball=_ball(world))
    assert not it.moved and it.q_true is not None and np.ptp(it.q_true) < 5e-3


def test_handle_pull_goes_out_of_the_part_whatever_side_of_the_bar(world):
    world.reset()
    for name, out in (("drawer", [1.0, 0.0, 0.0]), ("door", [1.0, 0.0, 0.0])):
        (g,) = world.object(name).handle_geoms
        for normal in ([0.0, 1.0, 0.0], [0.0, 0.0, -1.0], [1.0, 0.0, 0.0]):
            np.testing.assert_allclose(pull_direction(world, g, np.array(normal)), out)
    body_geom = world.object("drawer").geoms[0]
    np.testing.assert_allclose(pull_direction(world, body_geom, np.array([0.0, 1.0, 0.0])),
                               [0.0, 1.0, 0.0])  # fmt: skip


def test_contacts_handles_first_on_the_object_with_room_for_the_ball(world):
    ball = _ball(world)
    for name in ("drawer", "door", "carcass", "knob"):
        obj = world.object(name)
        contacts = candidate_contacts(world, name, np.random.default_rng(1), 8, ball=ball)
        assert 1 <= len(contacts) <= 8
        flags = [c.handle for c in contacts]
        assert flags == sorted(flags, reverse=True)  # handles first
        assert any(flags) == bool(obj.handle_geoms)
        for c in contacts:
            assert c.geom in obj.geoms and c.route is None
            assert c.handle == (c.geom in obj.handle_geoms)
            np.testing.assert_allclose(np.linalg.norm(c.normal_world), 1.0, atol=1e-9)
            # The ball's pre-contact centre is off the surface, outside the object.
            centre = c.point_world + (world.ball_radius + 0.02) * c.normal_world
            assert sphere_clearance(world, centre) > 0.0
    # Not every contact on the drawer is on its handle: the other geoms are sampled too.
    contacts = candidate_contacts(world, "drawer", np.random.default_rng(1), 8, ball=ball)
    assert {c.geom for c in contacts} - set(world.object("drawer").handle_geoms)


def test_a_small_knob_is_reached_in_a_few_tries(world):
    ball = _ball(world)
    knob = world.object("knob")
    centre = world.data.geom_xpos[knob.geoms[0]]
    for seed in range(5):
        contacts = candidate_contacts(world, "knob", np.random.default_rng(seed), 3, ball=ball)
        for c in contacts:
            assert np.linalg.norm(c.point_world - centre) <= np.sqrt(2) * 0.01 + 1e-6
            assert c.normal_world[0] > -1e-9  # its face and side, never behind the panel


def test_routes_planned_on_request_and_reused(world):
    ball = _ball(world)
    rng = np.random.default_rng(2)
    (c,) = candidate_contacts(world, "door", rng, 1, ball=ball, routes=True)
    assert c.route is not None and c.route.shape[1] == 3
    np.testing.assert_allclose(c.route[0], ball.position)
    it = act(world, "door", rng, kind="pull", contact=c, ball=ball)
    assert it.moved


def test_estimate_of_the_action_time(world):
    ball = _ball(world)
    config = PushConfig()
    rng = np.random.default_rng(3)
    face = _front(world, "drawer", rng, np.array([1.0, 0.0, 0.0]))
    ball = _ball(world)
    estimate = estimate_action_seconds(world, ball, face, config)
    it = act(world, "drawer", rng, config, kind="push", contact=face, ball=ball)
    assert not it.moved
    assert it.agent_seconds == it.sim_seconds
    # The route is unobstructed; the blocked push rests within a few sensor periods.
    assert estimate == pytest.approx(it.agent_seconds, rel=0.1)
    # Farther is longer, by the distance over the speed.
    ball.place(world.ball_home + np.array([0.0, 3.0, 0.0]))
    farther = estimate_action_seconds(world, ball, face, config)
    assert farther == pytest.approx(estimate + 3.0 / ball.speed, abs=0.5)
    assert farther > estimate + 1.0


def test_same_seed_same_contacts_and_action(world):
    runs = []
    for _ in range(2):
        ball = _ball(world)
        cs = candidate_contacts(world, "door", np.random.default_rng(7), 5, ball=ball)
        it = act(world, "door", np.random.default_rng(8), kind="pull", contact=cs[1], ball=ball)
        runs.append((np.stack([c.point_world for c in cs]), it.p_world))
    np.testing.assert_array_equal(runs[0][0], runs[1][0])
    np.testing.assert_array_equal(runs[0][1], runs[1][1])


def test_bad_actions_are_one_line_errors(world):
    ball = _ball(world)
    rng = np.random.default_rng(0)
    with pytest.raises(ConfigError, match=r"'shove' unknown; allowed: push, pull") as exc:
        act(world, "door", rng, kind="shove", ball=ball)
    assert "\n" not in str(exc.value) and ACTION_KINDS == ("push", "pull")
    with pytest.raises(SceneError, match="'sticker' cannot be gripped") as exc:
        act(world, "sticker", rng, kind="pull", ball=ball)
    assert "\n" not in str(exc.value)
    # A push on the sticker is fine: no grip needed.
    assert not act(world, "sticker", rng, kind="push", ball=ball).moved
    # Unreachable, for one of two reasons depending on the rays drawn: none
    # reaches it, or some start inside the block around it (ray origins lie
    # on a sphere about the part, and mj_multiRay does not see the block
    # from inside) and the ball has no room at any point they hit.
    with pytest.raises(
        SceneError, match=r"'buried': (no ray|none of \d+ visible surface points has room)"
    ) as exc:
        candidate_contacts(world, "buried", rng, 4, ball=ball)
    assert "\n" not in str(exc.value)
    with pytest.raises(ConfigError, match="n must be >= 1"):
        candidate_contacts(world, "door", rng, 0, ball=ball)
    door = world.object("door")
    drawer_geom = world.object("drawer").geoms[0]
    wrong = Contact(np.zeros(3), np.array([1.0, 0, 0]), np.array([-1.0, 0, 0]), None,
                    geom=drawer_geom)  # fmt: skip
    with pytest.raises(SceneError, match="belongs to another body"):
        act(world, door.name, rng, kind="pull", contact=wrong, ball=ball)


def test_push_cli_kind(scene_file, capsys):
    assert main(["push", str(scene_file), "drawer", "--kind", "pull", "--seed", "1"]) == 0
    out = capsys.readouterr().out
    assert "# object: drawer" in out and "# kind: pull" in out and "# moved: true" in out
    assert main(["push", str(scene_file), "drawer", "--kind", "shove"]) == 2
    err = capsys.readouterr().err
    assert err.startswith("dofscout: error: ") and "allowed: push, pull" in err
    assert len(err.strip().splitlines()) == 1
    assert main(["push", str(scene_file), "sticker", "--kind", "pull"]) == 2
    err = capsys.readouterr().err
    assert "cannot be gripped" in err and len(err.strip().splitlines()) == 1


def test_pulls_open_the_closed_mechanisms_of_home():
    world = load_world("home")
    ball = FlyingBall(world, mover=StraightMover())
    for name in ("drawer_top", "cabinet_door_left", "fridge_door"):
        world.reset()
        rng = np.random.default_rng(0)
        contacts = candidate_contacts(world, name, rng, 4, ball=ball)
        assert contacts[0].handle
        blocked = act(world, name, rng, kind="push", contact=contacts[0], ball=ball)
        assert not blocked.moved
        world.reset()
        opened = act(world, name, rng, kind="pull", contact=contacts[0], ball=ball)
        assert opened.moved and opened.q_true is not None
        assert abs(opened.q_true[-1]) > 0.1, name


def test_a_lever_tip_inside_its_bar_pulls_along_the_normal():
    world = load_world("home")
    (tip,) = world.object("tap_lever").handle_geoms
    normal = np.array([-1.0, 0.0, 0.0])
    np.testing.assert_allclose(pull_direction(world, tip, normal), normal)
    ball = FlyingBall(world, mover=StraightMover())
    rng = np.random.default_rng(0)
    (c,) = candidate_contacts(world, "tap_lever", rng, 1, ball=ball)
    assert c.handle and c.geom == tip
    assert act(world, "tap_lever", rng, kind="pull", contact=c, ball=ball).moved


def test_an_action_that_makes_the_simulation_unstable_is_undone():
    from pathlib import Path  # noqa: PLC0415

    from dofscout.agents.push import simulate_action  # noqa: PLC0415

    kitchen = Path(__file__).parents[1] / "worlds" / "fixtures" / "kitchen.xml"
    world = load_world(kitchen, exclude=["panda0_"])
    ball = FlyingBall(world, mover=StraightMover())
    contact = candidate_contacts(world, "hingeleftdoor", np.random.default_rng(0), 1, ball=ball)[0]
    m, d = world.model, world.data
    qpos = d.qpos.copy()
    kettle = m.jnt_dofadr[mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, "kettle_freejoint")]
    d.qvel[kettle : kettle + 6] = 1e30  # MuJoCo resets the state at the first step
    speeds = d.qvel.copy()
    with pytest.raises(SceneError, match="went unstable during a push") as info:
        simulate_action(
            world, body=world.object("hingeleftdoor").body, contact=contact, qadr=-1,
            config=PushConfig(), on_sample=None,
        )  # fmt: skip
    assert "\n" not in str(info.value)
    # Put back as it was before the action, not left at MuJoCo's reset state.
    np.testing.assert_array_equal(d.qpos, qpos)
    np.testing.assert_array_equal(d.qvel, speeds)


@pytest.mark.parametrize("field", ["max_contact_speed", "short_approach", "planned_contacts"])
def test_new_push_settings_are_checked(field):
    with pytest.raises(ConfigError, match=f"PushConfig.{field}"):
        PushConfig(**{field: 0})
