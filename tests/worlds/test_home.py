"""The shipped ``home`` scene: closed mechanisms in carcasses, clearances, handles, pushes."""

import copy

import numpy as np
import pytest

from dofscout.agents.push import PushConfig
from dofscout.worlds import load_world
from dofscout.worlds._mj import mujoco
from dofscout.worlds.spec import load_scene_spec
from dofscout.worlds.world import scene_path

ONE_DOF = ("revolute", "prismatic")


@pytest.fixture(scope="module")
def home():
    return load_world("home")


def _mechanisms(world):
    return [n for n, gt in world.truth.items() if gt.kind in ONE_DOF]


def test_home_has_what_the_issue_asks(home):
    truth = home.truth
    assert len(home.objects) >= 20
    mechanisms = _mechanisms(home)
    assert len(mechanisms) >= 8
    doors = [n for n in mechanisms if truth[n].kind == "revolute"]
    # Left- and right-hinged: the hinge on either side of the door's centre
    # along its width, with opening as +q or -q either way.
    sides = set()
    for name in doors:
        obj = home.object(name)
        centre = obj.aabb_world.mean(axis=0)
        gt = truth[name]
        lever = np.cross(gt.axis_world, centre - gt.anchor_world)
        sides.add(bool(np.sign(lever @ [1, 1, 0]) > 0))
    assert sides == {True, False}
    drawers = [n for n in mechanisms if "drawer" in n and truth[n].kind == "prismatic"]
    stack = [n for n in drawers if n.startswith("drawer_")]
    assert len(stack) == 3
    xs = {round(float(home.object(n).p_world[0]), 3) for n in stack}
    assert len(xs) == 1  # one above the other
    assert truth["patio_door"].kind == "prismatic"
    assert (
        home.object("fridge_door").aabb_world[1, 2] - home.object("fridge_door").aabb_world[0, 2]
        > 1.5
    )
    lever = truth["tap_lever"]
    assert lever.upper - lever.lower < 1.0
    for name in mechanisms:
        assert home.object(name).handle_geoms, f"{name} has no handle"
    free = [n for n, gt in truth.items() if gt.kind == "free"]
    assert "kettle" in free
    assert home.object("kettle").handle_geoms


def test_every_mechanism_starts_closed_at_a_limit(home):
    spec = {o.name: o for o in load_scene_spec(scene_path("home")).objects}
    for name in _mechanisms(home):
        gt = home.truth[name]
        assert gt.q0 in (gt.lower, gt.upper), name
        assert home.joint_q(name) == gt.q0 == spec[name].q0


def _all_colliding(world, margin):
    """A copy of the model in which every geom collides with every other, parents included."""
    m = copy.deepcopy(world.model)
    ball = m.body_geomadr[world.effector_body]
    m.geom_contype[:] = 1
    m.geom_conaffinity[:] = 1
    m.geom_contype[ball] = m.geom_conaffinity[ball] = 0
    m.geom_margin[:] = margin
    m.opt.disableflags |= int(mujoco.mjtDisableBit.mjDSBL_FILTERPARENT)
    d = mujoco.MjData(m)
    d.qpos[:] = world.data.qpos
    return m, d


def _contacts(m, d, bodies):
    """(body a, body b, distance) of each contact that involves one of ``bodies``."""
    mujoco.mj_forward(m, d)
    out = []
    for c in d.contact[: d.ncon]:
        b1, b2 = int(m.geom_bodyid[c.geom[0]]), int(m.geom_bodyid[c.geom[1]])
        if b1 in bodies or b2 in bodies:
            out.append((b1, b2, float(c.dist)))
    return out


def test_closed_mechanisms_clear_their_carcasses(home):
    """At q0 every moving part keeps >= 2 mm from everything; free objects rest, not sunk."""
    m, d = _all_colliding(home, margin=0.002)
    mech = {home.object(n).body for n in _mechanisms(home)}
    assert _contacts(m, d, mech) == []
    free = {home.object(n).body for n, gt in home.truth.items() if gt.kind == "free"}
    resting = _contacts(m, d, free)
    assert resting, "the free objects should touch what they stand on"
    assert min(dist for *_, dist in resting) > -1e-4


def test_mechanisms_sweep_their_range_without_touching(home):
    m, d = _all_colliding(home, margin=0.0005)
    for name in _mechanisms(home):
        gt = home.truth[name]
        adr = m.jnt_qposadr[gt.joint]
        body = home.object(name).body
        for q in np.linspace(gt.lower, gt.upper, 33):
            d.qpos[:] = home.data.qpos
            d.qpos[adr] = q
            hits = _contacts(m, d, {body})
            assert hits == [], f"{name} at q = {q:.3f} touches {hits}"


#: Every mechanism of the scene, read from its file (cheap: no MuJoCo).
MECHANISMS = [o.name for o in load_scene_spec(scene_path("home")).objects if o.kind in ONE_DOF]


@pytest.mark.parametrize("name", MECHANISMS)
def test_a_pull_at_the_handle_opens_it_and_it_rests_in_time(home, name):
    """The push's force and duration along the opening direction, at the handle."""
    cfg = PushConfig()
    home.reset()
    m, d = home.model, home.data
    gt = home.truth[name]
    obj = home.object(name)
    dof, adr = int(m.jnt_dofadr[gt.joint]), int(m.jnt_qposadr[gt.joint])
    opening = 1.0 if gt.q0 == gt.lower else -1.0
    point = np.array(d.geom_xpos[obj.handle_geoms[0]])
    jacp = np.zeros((3, m.nv))
    mujoco.mj_jac(m, d, jacp, None, point, obj.body)
    direction = opening * jacp[:, dof] / np.linalg.norm(jacp[:, dof])
    torque = np.cross(point - d.xipos[obj.body], direction)
    d.xfrc_applied[obj.body] = np.concatenate([cfg.force * direction, cfg.force * torque])
    push_steps = round(cfg.duration / m.opt.timestep)
    mujoco.mj_step(m, d, push_steps)
    d.xfrc_applied[obj.body] = 0.0
    farthest, still, t = 0.0, 0, cfg.duration
    window = round(cfg.rest_window / m.opt.timestep)
    while still < window and t < cfg.timeout:
        mujoco.mj_step(m, d)
        t += m.opt.timestep
        farthest = max(farthest, abs(float(d.qpos[adr]) - gt.q0))
        still = still + 1 if abs(float(d.qvel[dof])) < 1e-3 else 0
    home.reset()
    assert farthest > 0.3 * (gt.upper - gt.lower)
    assert t < cfg.timeout - 2.0, f"{name} still moving after {t:.1f} s"


def test_no_two_mechanisms_touch_anywhere_in_their_ranges(home):
    """Jointed parts collide with each other in the simulation: keep them apart."""
    m, d = _all_colliding(home, margin=0.0005)
    names = _mechanisms(home)
    grid = {n: np.linspace(home.truth[n].lower, home.truth[n].upper, 5) for n in names}
    adr = {n: int(m.jnt_qposadr[home.truth[n].joint]) for n in names}
    body = {n: home.object(n).body for n in names}
    for i, a in enumerate(names):
        for b in names[i + 1 :]:
            for qa in grid[a]:
                for qb in grid[b]:
                    d.qpos[:] = home.data.qpos
                    d.qpos[adr[a]], d.qpos[adr[b]] = qa, qb
                    hits = [h for h in _contacts(m, d, {body[a]}) if body[b] in h[:2]]
                    assert hits == [], f"{a} at {qa:.2f} touches {b} at {qb:.2f}"
