"""Scenes nobody in this project wrote: a Franka-kitchen-style MJCF and PartNet-style URDFs.

The fixtures under ``fixtures/`` are hand-written stand-ins for what users
bring (see their header comments): frame bodies without geoms, hinged
children of carcass bodies, handles modelled as bodies of their own,
visual-only shells beside collision geoms, invisible collision geoms, a
robot to exclude, a joint posed at its ``ref``, a free kettle whose geoms
live in a child body; URDFs with an empty base link, a fixed joint that turns
a Y-up part Z-up, no inertials, unnamed collisions, a ``continuous`` dial
with a mesh, joints without ``<dynamics>``.
"""

import math
import warnings
from pathlib import Path

import numpy as np
import pytest

from dofscout.agents import FlyingBall, PushConfig, StraightMover, act, candidate_contacts
from dofscout.errors import DofscoutWarning, SceneError
from dofscout.worlds import load_world
from dofscout.worlds._mj import mujoco

FIXTURES = Path(__file__).parent / "fixtures"
KITCHEN = FIXTURES / "kitchen.xml"
PARTNET = FIXTURES / "partnet"
KNOBS = ("knob 1", "knob 2", "knob 3", "knob 4")
BURNERS = ("Burner 1", "Burner 2", "Burner 3", "Burner 4")


@pytest.fixture(scope="module")
def kitchen():
    return load_world(KITCHEN, exclude=["panda0_"])


def _body(world, name):
    return mujoco.mj_name2id(world.model, mujoco.mjtObj.mjOBJ_BODY, name)


def test_kitchen_objects_are_its_rigid_parts(kitchen):
    kinds = {name: gt.kind for name, gt in kitchen.truth.items()}
    assert kinds == {
        "counters1": "static", "backwall": "static", "ovenroot": "static",
        **dict.fromkeys(KNOBS, "revolute"), **dict.fromkeys(BURNERS, "prismatic"),
        "lightswitchroot": "revolute", "lightblock_hinge": "prismatic",
        "slidecabinet": "static", "slidelink": "prismatic", "hingecabinet": "static",
        "hingeleftdoor": "revolute", "hingerightdoor": "revolute", "microroot": "static",
        "microdoorroot": "revolute", "kettleroot": "free",
    }  # fmt: skip
    assert not any(name.startswith("panda0_") for name in kitchen.names)
    # Bodies without a joint of their own are parts of their parent's object.
    assert _body(kitchen, "rightdoorhandle") in kitchen.object("hingerightdoor").bodies
    assert _body(kitchen, "microhandle") in kitchen.object("microdoorroot").bodies
    assert _body(kitchen, "lightswitchbaseroot") in kitchen.object("ovenroot").bodies
    assert _body(kitchen, "slide") in kitchen.object("slidecabinet").bodies
    # The kettle's free joint is on a body without geoms; its geoms' body is the object.
    kettle = kitchen.object("kettleroot")
    assert kettle.bodies == (_body(kitchen, "kettleroot"), _body(kitchen, "kettle"))
    assert kitchen.truth["kettleroot"].joint_name == "kettle_freejoint"


def test_kitchen_joints_limits_and_start_closed(kitchen):
    truth = kitchen.truth
    for knob in KNOBS:
        gt = truth[knob]
        assert (gt.lower, gt.upper, gt.q0) == pytest.approx((-1.57, 0.0, 0.0))
        # Horizontal axis, out of the oven's front (radians: no degree conversion).
        np.testing.assert_allclose(gt.axis_world, [0.0, -1.0, 0.0], atol=1e-5)
    # The switch is posed at its ref: it starts at q = ref = its lower limit.
    switch = truth["lightswitchroot"]
    assert (switch.lower, switch.upper, switch.q0) == pytest.approx((-0.7, 0.0, -0.7))
    assert truth["microdoorroot"].lower == pytest.approx(-2.094)
    assert truth["hingeleftdoor"].damping == pytest.approx(2.0)
    assert truth["knob 1"].frictionloss == pytest.approx(0.02)  # the knob class's
    for name, gt in truth.items():
        if gt.kind in ("revolute", "prismatic"):
            assert min(abs(gt.q0 - gt.lower), abs(gt.q0 - gt.upper)) < 1e-9, name
    assert math.isnan(truth["kettleroot"].lower)


def test_kitchen_robot_stays_where_its_keyframe_holds_it(kitchen):
    m, d = kitchen.model, kitchen.data
    kitchen.reset()
    arm = [m.jnt_qposadr[mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, f"panda0_joint{i}")]
           for i in range(1, 8)]  # fmt: skip
    q0 = d.qpos[arm].copy()
    np.testing.assert_allclose(q0, [0, -0.5, 0, -2.4, 0, 1.9, 0.8])
    mujoco.mj_step(m, d, 500)
    np.testing.assert_allclose(d.qpos[arm], q0, atol=1e-3)
    kitchen.reset()


def test_visual_only_geoms_are_no_contact_targets(kitchen):
    m = kitchen.model
    knob = kitchen.object("knob 1")
    # The knob's collision geoms are drawn invisible (alpha 0), its shell is visual only.
    assert len(knob.geoms) == 3
    assert knob.contact_geoms == knob.geoms[:2]
    assert all(m.geom_rgba[g, 3] == 0.0 for g in knob.contact_geoms)
    alpha, matid = m.geom_rgba[:, 3].copy(), m.geom_matid.copy()
    with kitchen.physical_rays():
        assert np.array_equal(m.geom_rgba[:, 3] > 0, kitchen.physical_geoms)
    np.testing.assert_array_equal(m.geom_rgba[:, 3], alpha)
    np.testing.assert_array_equal(m.geom_matid, matid)


def test_candidate_contacts_reach_the_knobs_switch_and_handles(kitchen):
    kitchen.reset()
    ball = FlyingBall(kitchen)
    m = kitchen.model
    for name in (*KNOBS, "lightswitchroot", "hingerightdoor", "microdoorroot", "kettleroot"):
        # Straight routes only: the arm standing in front of knob 4 leaves it few.
        contacts = candidate_contacts(kitchen, name, np.random.default_rng(0), 6, ball=ball)
        obj = kitchen.object(name)
        assert contacts, name
        for c in contacts:
            assert c.geom in obj.contact_geoms, name
            assert m.geom_contype[c.geom] or m.geom_conaffinity[c.geom]
    # Handles: a named geom, and unnamed geoms of a body called *handle*.
    for name in ("hingeleftdoor", "hingerightdoor", "microdoorroot", "kettleroot"):
        assert kitchen.object(name).handle_geoms, name
        rng = np.random.default_rng(0)
        assert candidate_contacts(kitchen, name, rng, 6, ball=ball)[0].handle, name


def test_burners_under_the_hood_need_a_planned_route(kitchen):
    kitchen.reset()
    rng = np.random.default_rng(0)
    with pytest.raises(SceneError, match="'Burner 1'.*or a route there") as info:
        candidate_contacts(kitchen, "Burner 1", rng, 4, ball=FlyingBall(kitchen))
    assert "\n" not in str(info.value)
    from dofscout.motion import OmplMover  # noqa: PLC0415

    ball = FlyingBall(kitchen, mover=OmplMover(np.random.default_rng(1)))
    contacts = candidate_contacts(kitchen, "Burner 1", rng, 4, ball=ball)
    assert contacts
    config = PushConfig()
    for c in contacts:
        # The hood leaves no room for the full approach above the plate.
        assert c.approach == config.short_approach
        assert c.route is not None and np.allclose(c.route[0], ball.position)


def test_a_visual_only_body_is_pushed_but_not_gripped(kitchen):
    kitchen.reset()
    lamp = kitchen.object("lightblock_hinge")
    assert lamp.contact_geoms == lamp.geoms
    ball = FlyingBall(kitchen)
    with pytest.raises(SceneError, match="cannot be gripped"):
        act(kitchen, "lightblock_hinge", np.random.default_rng(0), kind="pull", ball=ball)


def test_a_fast_light_part_is_let_go(kitchen):
    kitchen.reset()
    ball = FlyingBall(kitchen, mover=StraightMover())
    rng = np.random.default_rng(0)
    contacts = candidate_contacts(kitchen, "kettleroot", rng, 6, ball=ball)
    contact = next(c for c in contacts if not c.handle)
    durations = []
    for config in (PushConfig(), PushConfig(max_contact_speed=math.inf)):
        kitchen.reset()
        ball.place(kitchen.ball_home)
        inter = act(kitchen, "kettleroot", np.random.default_rng(1), config, ball=ball,
                    kind="pull", contact=contact)  # fmt: skip
        durations.append(inter.push_duration)
    assert durations[0] < durations[1] == pytest.approx(0.1, abs=0.002)
    kitchen.reset()


def test_partnet_objects_in_a_scene(recwarn):
    with pytest.warns(DofscoutWarning, match="cab_joint_1.*mw_joint_0"):
        world = load_world(PARTNET / "room.toml")
    truth = world.truth
    assert {n: gt.kind for n, gt in truth.items()} == {
        "back_wall": "static", "table": "static", "cab_link_2": "static",
        "cab_link_0": "revolute", "cab_link_1": "prismatic", "mw_link_2": "static",
        "mw_link_0": "revolute", "mw_link_1": "revolute",
    }  # fmt: skip
    # The drawer's handle is a link of its own on a fixed joint: part of the drawer.
    assert _body(world, "cab_link_3") in world.object("cab_link_1").bodies
    # The part's Y-up frame is turned Z-up: the door's hinge and the drawer's slide.
    np.testing.assert_allclose(truth["cab_link_0"].axis_world, [0, 0, -1], atol=1e-9)
    np.testing.assert_allclose(truth["cab_link_1"].axis_world, [0, -1, 0], atol=1e-9)
    assert (truth["cab_link_1"].lower, truth["cab_link_1"].upper) == pytest.approx((0, 0.35))
    dial = truth["mw_link_1"]  # continuous: a revolute joint without limits
    assert (dial.lower, dial.upper) == (-math.inf, math.inf)
    assert truth["cab_link_1"].frictionloss == pytest.approx(1.0)  # the scene default
    assert truth["cab_link_0"].frictionloss == pytest.approx(1.0)  # its own <dynamics>
    assert truth["cab_link_0"].damping == pytest.approx(0.3)
    ball = FlyingBall(world)
    for name in ("cab_link_0", "cab_link_1", "mw_link_0", "mw_link_1"):
        assert candidate_contacts(world, name, np.random.default_rng(0), 4, ball=ball), name


@pytest.mark.parametrize("name", ["cabinet.urdf", "microwave.urdf"])
def test_a_lone_partnet_urdf_rests_on_the_floor(name):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", DofscoutWarning)
        world = load_world(PARTNET / name)
    low = min(float(o.aabb_world[0, 2]) for o in world.objects)
    assert low == pytest.approx(0.0, abs=1e-6)
    assert sum(gt.kind in ("revolute", "prismatic") for gt in world.truth.values()) == 2


def test_scene_check_lists_the_kitchen(capsys):
    import json  # noqa: PLC0415

    from dofscout.cli import main  # noqa: PLC0415

    assert main(["scene", "check", str(KITCHEN), "--exclude", "panda0_", "--json"]) == 0
    rows = {r["name"]: r for r in json.loads(capsys.readouterr().out)["objects"]}
    assert len(rows) == 21
    assert (rows["knob 1"]["lower"], rows["knob 1"]["upper"], rows["knob 1"]["q0"]) == (
        pytest.approx(-1.57),
        pytest.approx(0.0),
        pytest.approx(0.0),
    )
    assert rows["lightswitchroot"]["q0"] == pytest.approx(-0.7)
    assert rows["kettleroot"]["kind"] == "free"
    assert "rightdoorhandle" not in rows and "panda0_link0" not in rows
