"""The twin files: MuJoCo compiles them, and scene check reads the learned values back."""

from __future__ import annotations

import re
import warnings

import mujoco
import numpy as np
import pytest

from dofscout.errors import ConfigError
from dofscout.export import load_learned_model, write_twin
from dofscout.worlds import load_world
from dofscout.worlds.truth import ground_truth


def _assert_reads_back(truth, learned) -> None:
    """The ground truth of a twin's body is the learned model of its object."""
    assert truth.kind == learned.joint_type, learned.name
    if learned.joint_type not in ("revolute", "prismatic"):
        return
    np.testing.assert_allclose(truth.axis_world, learned.axis_world, atol=1e-7)
    np.testing.assert_allclose(truth.anchor_world, learned.anchor_world, atol=1e-7)
    lower, upper, friction = learned.theta_mean
    assert truth.lower == pytest.approx(lower, abs=1e-7)
    assert truth.upper == pytest.approx(upper, abs=1e-7)
    assert truth.damping == 0.0
    # frictionloss / inertia about the axis: the learned deceleration
    assert truth.friction_decel == pytest.approx(friction, rel=1e-6)


def test_mjcf_twin_compiles_and_scene_check_reads_back_the_learned_model(tmp_path, apartment_run):
    out = tmp_path / "twin.xml"
    write_twin(apartment_run, "mjcf", out, correction="none")
    learned = load_learned_model(apartment_run / "model.json")
    twin = load_world(out)  # what `dofscout scene check` reads
    true = load_world("apartment")
    assert twin.names == true.names
    for o in learned.objects:
        _assert_reads_back(twin.truth[o.name], o)
        # the same shapes, mass and inertia as the explored scene's body
        a, b = twin.object(o.name), true.object(o.name)
        assert twin.model.body_mass[a.body] == pytest.approx(true.model.body_mass[b.body])
        np.testing.assert_allclose(
            twin.model.geom_size[list(a.geoms)], true.model.geom_size[list(b.geoms)]
        )
        if o.joint_type == "revolute":  # the inertia about the hinge is the scene's
            assert twin.truth[o.name].inertia == pytest.approx(true.truth[o.name].inertia, rel=0.02)


def test_urdf_twin_is_read_by_mujocos_importer_with_the_learned_model(tmp_path, apartment_run):
    out = tmp_path / "twin.urdf"
    write_twin(apartment_run, "urdf", out, correction="none")
    learned = load_learned_model(apartment_run / "model.json")
    model = mujoco.MjModel.from_xml_path(str(out))
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    for o in learned.objects:
        body = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, o.name)
        assert body > 0, o.name  # static links are not fused into the world
        _assert_reads_back(ground_truth(model, data, body, o.name), o)
        # the body's geometry sits where the learned zero pose puts it
        np.testing.assert_allclose(
            data.xipos[body], load_world("apartment").data.xipos[o.body], atol=0.01
        )


def test_scene_check_reads_the_urdf_twin_back(tmp_path, apartment_run):
    out = tmp_path / "twin.urdf"
    write_twin(apartment_run, "urdf", out, correction="none")
    learned = load_learned_model(apartment_run / "model.json")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # MuJoCo's note that both time steps agree
        twin = load_world(out)
    assert set(twin.names) == {o.name for o in learned.objects}
    for o in learned.objects:
        _assert_reads_back(twin.truth[o.name], o)


@pytest.mark.parametrize(("fmt", "suffix"), [("mjcf", "xml"), ("urdf", "urdf")])
def test_an_unidentified_object_is_marked_with_its_probabilities(tmp_path, door_run, fmt, suffix):
    out = tmp_path / f"twin.{suffix}"
    write_twin(door_run, fmt, out)
    text = out.read_text()
    assert re.search(
        r"<!-- door: NOT identified \(the belief's thresholds\) as prismatic, exported prismatic; "
        r"p_static=0\.333",
        text,
    )
    assert "wall: NOT" not in text
    if fmt == "mjcf":
        model = mujoco.MjModel.from_xml_path(str(out))
        i = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_NUMERIC, "dofscout_p_door")
        adr = model.numeric_adr[i]
        np.testing.assert_allclose(model.numeric_data[adr : adr + 3], [1 / 3, 2 / 9, 4 / 9])
        assert mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_TEXT, "dofscout_unidentified_door") >= 0
        assert mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_TEXT, "dofscout_unidentified_wall") < 0
    else:
        assert 'name="door" dofscout_identified="false"' in text
        mujoco.MjModel.from_xml_path(str(out))


def test_unknown_format_lists_the_allowed_ones(tmp_path, door_run):
    with pytest.raises(ConfigError, match="allowed: mjcf, urdf"):
        write_twin(door_run, "sdf", tmp_path / "twin.sdf")
