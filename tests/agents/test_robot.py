"""Pushing and pulling with the Fetch robot: doors and drawers move, static objects do not."""

import numpy as np
import pytest

from dofscout.agents import FlyingBall, PushConfig, candidate_contacts
from dofscout.agents.robot import PlanTimer, RobotConfig, make_robot_pusher, push_with_robot
from dofscout.cli import main
from dofscout.errors import ConfigError, SceneError
from dofscout.motion.fetch import ROBOT_GROUP
from dofscout.motion.fetch_robot import has_fetch, load_fetch_world
from dofscout.worlds import load_world
from dofscout.worlds.build import EFFECTOR_GRIP

MOVABLE = ("door_left", "door_right", "door_side", "sliding_door", "drawer_low", "drawer_high")


@pytest.fixture(scope="module")
def pusher_timer():
    world = load_fetch_world("apartment")
    return make_robot_pusher(world, rng=np.random.default_rng(0))


@pytest.mark.slow
@pytest.mark.parametrize("name", MOVABLE)
def test_every_door_and_drawer_moves_in_17_of_20_seeds(pusher_timer, name):
    pusher, timer = pusher_timer
    world = pusher.agent.world
    moved = 0
    for seed in range(20):
        world.reset()
        pusher.agent.robot.place(pusher.agent.robot.stow(np.zeros(3)))
        timer.seconds = 0.0
        interaction = pusher(name, np.random.default_rng([seed, 5]))
        moved += int(interaction.moved)
        assert timer.seconds > 0.0
    print(f"robot push {name}: moved in {moved} of 20")
    assert moved >= 17, f"{name}: moved in {moved} of 20 pushes"


@pytest.mark.parametrize("name", ["table", "wall_back_mid", "box"])
def test_static_objects_do_not_move(pusher_timer, name):
    pusher, _ = pusher_timer
    for seed in range(2):
        interaction = pusher(name, np.random.default_rng([seed, 9]))
        assert not interaction.moved
        assert interaction.q_true is None


def test_push_is_the_configured_force_and_reports_simulated_time(pusher_timer):
    pusher, _ = pusher_timer
    agent = pusher.agent
    assert isinstance(pusher.config, PushConfig)
    interaction = pusher("drawer_low", np.random.default_rng(3))
    assert np.linalg.norm(interaction.force_world) == pytest.approx(pusher.config.force)
    assert interaction.push_duration == pytest.approx(pusher.config.duration, abs=0.01)
    steps = agent.last_steps
    assert steps["reach"] > 0 and steps["approach"] > 0 and steps["withdraw"] > 0
    travel = steps["escape"] + steps["reach"] + steps["approach"]
    # Travel, then the observed push; the withdrawal overlaps the observation.
    assert interaction.sim_seconds >= travel + steps["push"] - 1e-9
    assert interaction.sim_seconds <= travel + steps["push"] + steps["withdraw"] + 1e-9
    # The gripper touched the contact point while pushing: it is back at the pre-contact pose.
    tip = agent.robot.tip()
    assert np.linalg.norm(tip - interaction.contact_world) < agent.config.offset + 0.01


def test_a_world_without_the_robot_gets_a_companion(pusher_timer):
    world = load_world("apartment")
    assert not has_fetch(world)
    pusher, timer = make_robot_pusher(world, rng=np.random.default_rng(1))
    assert pusher.agent.robot.world is not world
    q0 = world.joint_q("door_right")
    interaction = pusher("door_right", np.random.default_rng(2))
    assert isinstance(timer, PlanTimer) and timer.seconds > 0
    # The physics happened in the given world.
    assert interaction.moved and world.joint_q("door_right") != q0


def test_unknown_object_and_wrong_world_raise(pusher_timer):
    pusher, _ = pusher_timer
    with pytest.raises(SceneError, match="unknown object"):
        pusher("no_such_thing", np.random.default_rng(0))
    with pytest.raises(SceneError, match="another world"):
        push_with_robot(load_world("apartment"), pusher.agent, "table", np.random.default_rng(0))


def test_robot_config_rejects_bad_values():
    with pytest.raises(ConfigError, match="offset"):
        RobotConfig(offset=0.0)
    with pytest.raises(ConfigError, match="heights"):
        RobotConfig(heights=(1.0, 0.5))


def test_push_cli_with_the_robot(tmp_path, capsys):
    out = tmp_path / "push.txt"
    assert main(["push", "apartment", "door_left", "--agent", "robot", "--seed", "1",
                 "--out", str(out)]) == 0  # fmt: skip
    assert "moved=true" in capsys.readouterr().err
    lines = [line for line in out.read_text().splitlines() if not line.startswith("#")]
    assert len(lines) > 5 and len(lines[0].split()) == 8
    assert main(["push", "apartment", "nothing", "--agent", "robot"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("dofscout: error:")


def test_robot_pulls_a_closed_drawer_open_at_a_given_handle_contact():
    world = load_fetch_world("home")
    pusher, _ = make_robot_pusher(world, rng=np.random.default_rng(0))
    groups = np.ones(6, dtype=np.uint8)
    groups[ROBOT_GROUP] = 0  # the rays see the scene through the robot
    rng = np.random.default_rng(1)
    contacts = candidate_contacts(
        world, "drawer_top", rng, 4, ball=FlyingBall(world), groups=groups
    )
    assert contacts[0].handle
    blocked = pusher("drawer_top", rng, kind="push", contact=contacts[0])
    assert not blocked.moved and blocked.kind == "push"
    world.reset()
    pusher.agent.robot.place(pusher.agent.robot.stow(np.zeros(3)))
    opened = pusher("drawer_top", rng, kind="pull", contact=contacts[0])
    assert opened.moved and opened.kind == "pull" and opened.q_true is not None
    assert opened.q_true[-1] > 0.1
    assert opened.agent_seconds == opened.sim_seconds > opened.t[-1]
    eq = world.model.equality(EFFECTOR_GRIP).id
    assert not world.data.eq_active[eq]
    with pytest.raises(ConfigError, match="allowed: push, pull"):
        pusher("drawer_top", rng, kind="yank")


def test_a_robot_added_inside_furniture_starts_at_the_nearest_free_spot():
    import warnings  # noqa: PLC0415
    from pathlib import Path  # noqa: PLC0415

    from dofscout.errors import DofscoutWarning  # noqa: PLC0415

    kitchen = Path(__file__).parents[1] / "worlds/fixtures/foreign/mjkitchen/kitchen.xml"
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", DofscoutWarning)
        world = load_fetch_world(str(kitchen), exclude=("robot_",))
    # The robot is added at the origin, inside the kitchen's counter.
    pusher, _ = make_robot_pusher(world, rng=np.random.default_rng(0))
    robot = pusher.agent.robot
    q = robot.q
    assert np.linalg.norm(q[:2]) > 0.2
    assert robot.checker(margin=pusher.agent.config.margin).valid(q)
    groups = np.ones(6, dtype=np.uint8)
    groups[ROBOT_GROUP] = 0  # the rays see the scene through the robot
    rng = np.random.default_rng(1)
    contacts = candidate_contacts(world, "drawer", rng, 4, ball=FlyingBall(world), groups=groups)
    assert pusher("drawer", rng, kind="pull", contact=contacts[0]).moved


def test_the_robots_companion_world_says_the_scenes_warnings_no_second_time():
    import warnings  # noqa: PLC0415
    from pathlib import Path  # noqa: PLC0415

    from dofscout.errors import DofscoutWarning  # noqa: PLC0415

    scene = Path(__file__).parents[1] / "worlds" / "fixtures" / "foreign" / "ros_cabinet.urdf"
    with warnings.catch_warnings(record=True) as said:
        warnings.simplefilter("always")
        world = load_world(scene)
        assert not has_fetch(world)
        make_robot_pusher(world, rng=np.random.default_rng(0))
    lower_upper = [w for w in said if "lower = upper" in str(w.message)]
    assert len(lower_upper) == 1 and lower_upper[0].category is DofscoutWarning
