"""Loading shipped and TOML scenes: physics sanity, ground truth, state, bouncing limits."""

import json
import subprocess
import sys

import numpy as np
import pytest

from dofscout.cli import main
from dofscout.errors import SceneError
from dofscout.worlds import load_world
from dofscout.worlds._mj import mujoco
from dofscout.worlds.spec import load_scene_spec
from dofscout.worlds.world import SHIPPED_SCENES, scene_path


@pytest.fixture(scope="module")
def apartment():
    return load_world("apartment")


@pytest.mark.parametrize("name", SHIPPED_SCENES)
def test_shipped_scenes_compile_and_step_without_nans(name):
    world = load_world(name)
    m, d = world.model, world.data
    rng = np.random.default_rng(0)
    d.qvel[:] = rng.normal(scale=2.0, size=m.nv)
    mujoco.mj_step(m, d, 1500)  # 5 s, with limit hits at 2 rad/s or m/s
    assert np.all(np.isfinite(d.qpos))
    assert np.all(np.isfinite(d.qvel))
    for name_, gt in world.truth.items():
        if gt.kind in ("revolute", "prismatic"):
            q = world.joint_q(name_)
            # Soft limits overshoot a little, never far.
            assert gt.lower - 0.05 <= q <= gt.upper + 0.05


def test_truth_reproduces_the_toml_spec(apartment):
    spec = load_scene_spec(scene_path("apartment"))
    assert apartment.names == tuple(o.name for o in spec.objects)
    for obj in spec.objects:
        gt = apartment.truth[obj.name]
        assert gt.kind == obj.kind
        if obj.kind == "static":
            assert gt.joint is None
            assert gt.axis_world is None
            continue
        axis = np.asarray(obj.axis) / np.linalg.norm(obj.axis)
        np.testing.assert_allclose(gt.axis_world, axis, atol=1e-9)
        assert (gt.lower, gt.upper) == pytest.approx((obj.lower, obj.upper), abs=1e-12)
        assert gt.damping == pytest.approx(obj.damping)
        assert gt.frictionloss == pytest.approx(obj.frictionloss)
        a, b, _ = obj.size
        if obj.kind == "revolute":
            np.testing.assert_allclose(gt.anchor_world, obj.anchor, atol=1e-9)
            # A slab about a vertical edge hinge: m (a^2 + b^2) / 3 + m d^2, d the hinge offset.
            offset = np.asarray(obj.pos[:2]) - np.asarray(obj.anchor[:2])
            inertia = obj.mass * (a**2 + b**2) / 3 + obj.mass * float(offset @ offset)
            assert gt.inertia == pytest.approx(inertia, rel=1e-6)
        else:
            assert gt.inertia == pytest.approx(obj.mass, rel=1e-9)
        assert gt.friction_decel == pytest.approx(obj.frictionloss / gt.inertia)


def test_perceived_table_has_no_joint_information(apartment):
    door = apartment.object("door_left")
    fields = set(type(door).__dataclass_fields__)
    assert not fields & {"kind", "joint", "axis_world", "lower", "upper", "frictionloss"}
    assert door.shape == "box"
    np.testing.assert_allclose(door.size, [0.43, 0.02, 1.0])
    np.testing.assert_allclose(door.p_world, [-1.55, 2.5, 1.01])
    np.testing.assert_allclose(
        door.aabb_world, [[-1.98, 2.48, 0.01], [-1.12, 2.52, 2.01]], atol=1e-9
    )


def test_state_persists_until_reset(apartment):
    apartment.reset()
    gt = apartment.truth["door_left"]
    dof = apartment.model.jnt_dofadr[gt.joint]
    apartment.data.qvel[dof] = 1.0
    mujoco.mj_step(apartment.model, apartment.data, 600)
    q = apartment.joint_q("door_left")
    assert q is not None and abs(q) > 0.1
    p, quat = apartment.pose("door_left")
    assert apartment.joint_q("door_left") == q  # reading does not move it
    apartment.reset()
    assert apartment.joint_q("door_left") == 0.0
    p0, quat0 = apartment.pose("door_left")
    np.testing.assert_allclose(p0, [-1.55, 2.5, 1.01], atol=1e-12)
    np.testing.assert_allclose(quat0, [0, 0, 0, 1], atol=1e-12)
    assert not np.allclose(p, p0)
    assert apartment.joint_q("table") is None


def _restitution(world, name, speed):
    """Speed after one limit bounce over speed before it, friction switched off."""
    world.reset()
    m, d = world.model, world.data
    gt = world.truth[name]
    dof = int(m.jnt_dofadr[gt.joint])
    saved = float(m.dof_frictionloss[dof]), float(m.dof_damping[dof])
    m.dof_frictionloss[dof] = 0.0
    m.dof_damping[dof] = 0.0
    try:
        d.qvel[dof] = speed
        before = None
        for _ in range(9000):
            v = float(d.qvel[dof])
            mujoco.mj_step(m, d)
            if before is None and np.sign(d.qvel[dof]) != np.sign(speed):
                before = abs(v)
            if (
                before is not None
                and abs(world.joint_q(name) - np.clip(world.joint_q(name), gt.lower, gt.upper)) == 0
            ):
                return abs(float(d.qvel[dof])) / speed
        raise AssertionError("no bounce")
    finally:
        m.dof_frictionloss[dof], m.dof_damping[dof] = saved
        world.reset()


@pytest.mark.parametrize("name", ["door_left", "drawer_low", "sliding_door"])
@pytest.mark.parametrize("speed", [0.3, 1.0, 3.0])
def test_limits_bounce_nearly_elastically(apartment, name, speed):
    e = _restitution(apartment, name, speed)
    # Damping ratio 0.01 of the limit spring: exp(-0.01 pi) ~ 0.97.
    assert 0.93 <= e <= 1.0


def test_worlds_package_imports_without_mujoco():
    code = "import sys, dofscout.worlds; assert 'mujoco' not in sys.modules, 'mujoco imported'"
    subprocess.run([sys.executable, "-c", code], check=True)


def test_unknown_scene_and_format(tmp_path):
    with pytest.raises(SceneError, match="shipped scene: apartment, home, wall-and-door"):
        load_world("kitchen")
    bad = tmp_path / "scene.obj"
    bad.write_text("x")
    with pytest.raises(SceneError, match="unknown scene format"):
        load_world(bad)


def test_scene_check_json_matches_truth(capsys, apartment):
    assert main(["scene", "check", "apartment", "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    rows = {r["name"]: r for r in doc["objects"]}
    assert set(rows) == set(apartment.names)
    assert rows["door_right"]["kind"] == "revolute"
    assert rows["door_right"]["lower"] == pytest.approx(-1.3)
    assert rows["drawer_low"]["axis_world"] == [0.0, -1.0, 0.0]
    assert rows["table"]["lower"] is None
    assert main(["scene", "check", "apartment", "--exclude", "wall"]) == 0
    out = capsys.readouterr().out
    assert "wall_back_left" not in out
    assert "door_left" in out


def test_toml_shapes_and_a_free_object(tmp_path):
    path = tmp_path / "shapes.toml"
    path.write_text(
        """
[scene]
name = "shapes"
[[objects]]
name = "post"
shape = "cylinder"
size = [0.1, 0.5]
pos = [0.0, 0.0, 0.5]
kind = "static"
[[objects]]
name = "bar"
shape = "capsule"
size = [0.05, 0.3]
pos = [1.0, 0.0, 0.5]
euler = [0.0, 1.5707963, 0.0]
kind = "prismatic"
axis = [1.0, 0.0, 0.0]
lower = -0.2
upper = 0.2
mass = 1.0
[[objects]]
name = "ball"
shape = "sphere"
size = [0.1]
pos = [-1.0, 0.0, 0.1]
kind = "free"
mass = 0.5
"""
    )
    world = load_world(path)
    assert {n: gt.kind for n, gt in world.truth.items()} == {
        "post": "static",
        "bar": "prismatic",
        "ball": "free",
    }
    assert world.object("post").shape == "cylinder"
    # The capsule lies along x after the Euler turn: its box reaches 0.35 m either side.
    np.testing.assert_allclose(world.object("bar").aabb_world[:, 0], [0.65, 1.35], atol=1e-6)
    np.testing.assert_allclose(world.truth["bar"].axis_world, [1, 0, 0], atol=1e-12)
    mujoco.mj_step(world.model, world.data, 300)
    assert world.pose("ball")[0][2] == pytest.approx(0.1, abs=0.01)  # rests on the floor


@pytest.mark.parametrize("name", ["door_left", "door_right", "sliding_door", "drawer_low"])
def test_friction_is_the_coulomb_deceleration_of_the_truth(apartment, name):
    """A free slide stops after v^2 / (2 F), F = frictionloss / inertia (the point-mass model)."""
    apartment.reset()
    m, d = apartment.model, apartment.data
    gt = apartment.truth[name]
    adr, dof = m.jnt_qposadr[gt.joint], m.jnt_dofadr[gt.joint]
    d.qpos[adr] = gt.lower + 0.1 * (gt.upper - gt.lower)  # clear of both limits
    q0, v0 = float(d.qpos[adr]), 0.2
    d.qvel[dof] = v0
    for _ in range(3000):
        mujoco.mj_step(m, d)
        if d.qvel[dof] < 1e-4:
            break
    assert float(d.qpos[adr]) - q0 == pytest.approx(v0**2 / (2 * gt.friction_decel), rel=0.03)
    apartment.reset()


@pytest.mark.parametrize(
    ("joint", "shown"),
    [('type="slide" range="1 0"', "1 > 0"), ('type="hinge" range="90 -90"', "90 > -90")],
)
def test_a_range_with_its_lower_end_above_the_upper_is_refused(tmp_path, capsys, joint, shown):
    # MuJoCo compiles it as an unlimited joint: the drawer would fall out.
    path = tmp_path / "inverted.xml"
    path.write_text(
        '<mujoco><worldbody><body name="drawer" pos="0 0 1">'
        f'<joint name="slide_j" {joint}/><geom type="box" size=".1 .1 .1"/>'
        "</body></worldbody></mujoco>"
    )
    with pytest.raises(SceneError, match=f"joint 'slide_j'.*lower end above the upper.*{shown}"):
        load_world(path)
    assert main(["scene", "check", str(path)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "lower < upper" in err[0]
