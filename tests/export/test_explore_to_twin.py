"""A real exploration run leaves a model.json that exports and checks."""

from __future__ import annotations

import json

import mujoco
import pytest

from dofscout.cli import main


@pytest.mark.slow
def test_explore_then_export_both_formats_and_twin_check(tmp_path, capsys):
    run = tmp_path / "run"
    argv = ["explore", "wall-and-door", "--steps", "3", "--actions", "push", "--quiet"]
    assert main([*argv, "--out", str(run)]) == 0
    model = json.loads((run / "model.json").read_text())
    assert [o["name"] for o in model["objects"]] == ["wall", "door"]
    door = model["objects"][1]
    assert door["best_type"] in ("static", "revolute", "prismatic")
    for fmt, name in (("mjcf", "twin.xml"), ("urdf", "twin.urdf")):
        assert main(["export", str(run), "--format", fmt, "--out", str(tmp_path / name)]) == 0
        model_mj = mujoco.MjModel.from_xml_path(str(tmp_path / name))
        assert mujoco.mj_name2id(model_mj, mujoco.mjtObj.mjOBJ_BODY, "door") > 0
    capsys.readouterr()
    assert main(["twin-check", str(run), "--pushes", "2", "--json"]) == 0
    report = json.loads(capsys.readouterr().out)
    assert [r["name"] for r in report["objects"]] == ["wall", "door"]
    assert report["objects"][0]["rms_m"] == 0.0  # a wall stays a wall
