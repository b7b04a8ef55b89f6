"""The learned model: what model.json holds, and that it reads back."""

from __future__ import annotations

import json

import numpy as np
import pytest
from twin_fixtures import synthetic_episode

from dofscout.errors import ConfigError
from dofscout.experiments.records import write_json_atomic
from dofscout.export.model import learned_model, load_learned_model


def test_every_door_and_drawer_is_learned_with_its_axis_zero_pose_and_theta(apartment_episode):
    model = learned_model(apartment_episode, scene="apartment")
    world = apartment_episode.world
    json.dumps(model)  # JSON-able as it is
    by_name = {o["name"]: o for o in model["objects"]}
    assert list(by_name) == list(world.names)
    for name, o in by_name.items():
        gt = world.truth[name]
        assert o["body"] == world.object(name).body
        assert o["identified"], name
        assert o["joint_type"] == gt.kind
        assert sum(o["probabilities"].values()) == pytest.approx(1.0)
        if gt.kind == "static":
            assert o["axis_world"] is None and o["theta_mean"] is None
            np.testing.assert_allclose(o["p_world"], world.pose(name)[0])
            continue
        # the axis within 1°, the zero pose (the first observed pose) within 5 mm
        assert float(np.dot(o["axis_world"], gt.axis_world)) > np.cos(np.radians(1.0))
        np.testing.assert_allclose(o["p_world"], world.pose(name)[0], atol=0.005)
        q0 = world.joint_q(name)
        assert o["theta_mean"]["lower"] == pytest.approx(gt.lower - q0, abs=1e-9)
        assert o["theta_mean"]["upper"] == pytest.approx(gt.upper - q0, abs=1e-9)
        assert o["theta_sd"]["friction"] == pytest.approx(1e-3, rel=1e-6)
        if gt.kind == "revolute":  # the hinge point lies on the true axis
            r = np.asarray(o["anchor_world"]) - gt.anchor_world
            assert np.linalg.norm(r - (r @ gt.axis_world) * gt.axis_world) < 0.01


def test_one_push_is_not_enough_to_identify_a_door(door_run):
    learned = load_learned_model(door_run / "model.json")
    door = learned.object("door")
    assert door.best_type == "prismatic" and not door.identified
    assert door.joint_type == "prismatic"  # still exported with what was learned
    assert learned.object("wall").identified


def test_a_door_without_measured_limits_is_not_identified():
    episode = synthetic_episode("wall-and-door", pushes=4, measured=False)
    door = next(o for o in learned_model(episode)["objects"] if o["name"] == "door")
    assert door["best_type"] == "prismatic"
    assert not door["identified"]  # the limits' sds are still the prior's


def test_a_movable_object_without_a_fit_is_exported_fixed_and_unidentified():
    episode = synthetic_episode("wall-and-door")
    episode.tracks[episode.world.names.index("door")].last_fit = None
    door = next(o for o in learned_model(episode)["objects"] if o["name"] == "door")
    assert door["best_type"] == "prismatic"
    assert door["joint_type"] == "static" and not door["identified"]
    assert "no prismatic model" in door["zero"]


def test_model_json_round_trips(tmp_path, apartment_episode):
    model = learned_model(apartment_episode, scene="apartment")
    write_json_atomic(model, tmp_path / "model.json")
    again = load_learned_model(tmp_path / "model.json")
    assert again.to_dict() == json.loads((tmp_path / "model.json").read_text())


@pytest.mark.parametrize(
    ("edit", "message"),
    [
        (lambda d: d.pop("schema"), "schema"),
        (lambda d: d["objects"][3].pop("axis_world"), "axis_world"),
        (lambda d: d["objects"][3].update(joint_type="ball"), "allowed: static"),
        (lambda d: d["objects"][3].update(theta_mean={"lower": 0}), "theta_mean"),
    ],
)
def test_malformed_model_json_names_the_field(tmp_path, apartment_run, edit, message):
    data = json.loads((apartment_run / "model.json").read_text())
    edit(data)
    (tmp_path / "model.json").write_text(json.dumps(data))
    with pytest.raises(ConfigError, match=message) as info:
        load_learned_model(tmp_path / "model.json")
    assert "\n" not in str(info.value)


def test_a_body_believed_free_is_exported_free(tmp_path):
    from dofscout.belief import BeliefConfig, SceneBelief  # noqa: PLC0415
    from dofscout.export import write_twin  # noqa: PLC0415
    from dofscout.observation import Observation  # noqa: PLC0415
    from dofscout.worlds import load_world  # noqa: PLC0415

    episode = synthetic_episode("wall-and-door")
    belief = SceneBelief(episode.world.names, BeliefConfig(free_count=1.0))
    for _ in range(4):
        belief.update(Observation(object=1, moved=True, joint_evidence=np.array([0.0, 0.0, 1.0])))
    episode.belief = belief
    model = learned_model(episode, scene="wall-and-door")
    door = model["objects"][1]
    assert door["best_type"] == "free" and door["joint_type"] == "free" and door["identified"]
    assert set(door["probabilities"]) == {"static", "revolute", "prismatic", "free"}
    write_json_atomic(model, tmp_path / "model.json")
    write_twin(tmp_path, "mjcf", tmp_path / "twin.xml")
    assert load_world(tmp_path / "twin.xml").truth["door"].kind == "free"


def test_the_series_of_each_moving_push_are_kept_in_the_joint_coordinate(apartment_episode):
    model = learned_model(apartment_episode, scene="apartment")
    for o, track in zip(model["objects"], apartment_episode.tracks, strict=True):
        if o["joint_type"] not in ("revolute", "prismatic"):
            assert o["series"] is None
            continue
        assert o["series"]["dt"] == pytest.approx(1 / 30)
        (q,) = o["series"]["q"]  # one moving push, from the end of its force
        inter = track.moving[0]
        assert len(q) == int(np.sum(inter.t >= inter.push_duration - 1e-9))
        # the fit's own coordinate: the first pose is q = 0, the series starts after the push
        fit = track.last_fit
        expected = fit.project(inter.p_world, inter.quat_world, joint_type=o["joint_type"])
        np.testing.assert_allclose(q, expected[-len(q) :], atol=1e-12)


def test_export_and_twin_check_identify_as_the_loop_scored(tmp_path, apartment_run):
    from dofscout.export.run import load_run  # noqa: PLC0415

    run = tmp_path / "run"
    run.mkdir()
    (run / "model.json").write_text((apartment_run / "model.json").read_text())
    names = [o["name"] for o in json.loads((run / "model.json").read_text())["objects"]]
    # the loop scored door_left not identified (a limit off by more than 5 %) and did
    # not score the box (as for a type its belief does not hold)
    rows = [{"name": n, "identified": n != "door_left"} for n in names if n != "box"]
    (run / "summary.json").write_text(json.dumps({"accuracy": rows}))
    _, learned = load_run(run)
    door, box, drawer = (learned.object(n) for n in ("door_left", "box", "drawer_low"))
    assert (door.identified, door.identified_by) == (False, "loop")
    assert (drawer.identified, drawer.identified_by) == (True, "loop")
    assert box.identified_by == "belief"
    (run / "summary.json").write_text(json.dumps({"accuracy": [{"name": "box"}]}))
    with pytest.raises(ConfigError, match="accuracy: must be a list"):
        load_run(run)


def test_a_body_seen_moving_once_as_free_is_exported_free_not_static():
    from dofscout.belief import BeliefConfig, SceneBelief  # noqa: PLC0415
    from dofscout.observation import Observation  # noqa: PLC0415

    episode = synthetic_episode("wall-and-door")
    belief = SceneBelief(episode.world.names, BeliefConfig(free_count=0.5))
    belief.update(Observation(object=1, moved=True, joint_evidence=np.array([0.0, 0.0, 1.0])))
    episode.belief = belief
    door = learned_model(episode, scene="wall-and-door")["objects"][1]
    # P(static) = 1/3 tops the marginal, yet the loop's decision is free ...
    assert door["probabilities"]["static"] > door["probabilities"]["free"]
    assert door["best_type"] == "free" and door["joint_type"] == "free"
    # ... at probability 0.29: exported as free, marked not identified.
    assert not door["identified"]
