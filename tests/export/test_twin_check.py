"""twin-check: a perfect twin predicts the world exactly; the check is deterministic."""

from __future__ import annotations

import pytest
from twin_fixtures import perfect_model

from dofscout.errors import ConfigError
from dofscout.export.check import TwinCheckConfig, twin_check_world
from dofscout.export.model import load_learned_model
from dofscout.worlds import load_world


@pytest.fixture(scope="module")
def apartment():
    return load_world("apartment")


def test_a_twin_built_from_the_true_values_predicts_every_push(apartment):
    report = twin_check_world(apartment, perfect_model(apartment), TwinCheckConfig(pushes=2))
    for row in report["objects"]:
        assert row["pushes"] == 2, row["name"]
        if apartment.truth[row["name"]].damping > 0:
            continue  # the twin has friction loss only: a damped joint is not exact
        assert row["rms_m"] < 1e-5, row
        assert row["within_share"] == 1.0, row
    assert report["median_rms_m"] < 1e-5
    assert report["unidentified"] == [] and report["one_dof_not_scored"] == []
    assert set(report["identified_one_dof"]) == {
        n for n, t in apartment.truth.items() if t.kind in ("revolute", "prismatic")
    }


def test_a_wrong_twin_is_caught(apartment):
    learned = perfect_model(apartment)
    # a door believed static: the twin predicts no motion while the world's door swings
    wrong = type(learned)(
        scene=learned.scene,
        objects=tuple(
            type(o)(
                name=o.name,
                body=o.body,
                probabilities=o.probabilities,
                best_type="static",
                identified=False,
                joint_type="static",
                axis_world=None,
                anchor_world=None,
                p_world=o.p_world,
                quat_world=o.quat_world,
            )  # fmt: skip
            if o.name == "door_left"
            else o
            for o in learned.objects
        ),
    )
    report = twin_check_world(apartment, wrong, TwinCheckConfig(pushes=2))
    row = next(r for r in report["objects"] if r["name"] == "door_left")
    assert row["rms_m"] > 0.05 and row["within_share"] == 0.0
    assert [r["name"] for r in report["unidentified"]] == ["door_left"]
    assert "door_left" not in report["identified_one_dof"]
    assert report["one_dof_not_scored"] == ["door_left"]  # left out of the median, not hidden


def test_the_same_seed_gives_the_same_report_and_another_seed_other_pushes(apartment_run):
    world = load_world("apartment")
    learned = load_learned_model(apartment_run / "model.json")
    cfg = TwinCheckConfig(pushes=2, horizon=1.0)
    # the synthetic explorer's θ is the truth, not a point-mass fit: nothing to correct
    a = twin_check_world(world, learned, cfg, correction="none")
    b = twin_check_world(world, learned, cfg, correction="none")
    c = twin_check_world(
        world, learned, TwinCheckConfig(pushes=2, horizon=1.0, seed=1), correction="none"
    )
    assert a == b
    assert a["objects"] != c["objects"]
    # the synthetic explorer's twin has the true θ and a fitted pose: close to the world
    doors = [r for r in a["objects"] if r["name"] in ("door_left", "door_right")]
    assert all(r["rms_m"] < 0.02 for r in doors), doors


@pytest.mark.parametrize("bad", [{"pushes": 0}, {"horizon": 0.0}, {"position_tol": -1.0}])
def test_bad_settings_are_refused(bad):
    with pytest.raises(ConfigError):
        TwinCheckConfig(**bad)
