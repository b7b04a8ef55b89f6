"""`dofscout export` and `dofscout twin-check` from the command line."""

from __future__ import annotations

import json

import mujoco
import pytest

from dofscout.cli import main


def test_export_writes_a_twin_mujoco_compiles(tmp_path, apartment_run, capsys):
    out = tmp_path / "twin.xml"
    assert main(["export", str(apartment_run), "--format", "mjcf", "--out", str(out)]) == 0
    assert "16 objects, 6 learned joints, 0 unidentified" in capsys.readouterr().out
    assert mujoco.MjModel.from_xml_path(str(out)).njnt == 6


def test_scene_check_reads_the_exported_joint(tmp_path, door_run, capsys):
    out = tmp_path / "twin.xml"
    assert main(["export", str(door_run), "--out", str(out), "--correction", "none"]) == 0
    assert "1 unidentified: door" in capsys.readouterr().out
    assert main(["scene", "check", str(out), "--json"]) == 0
    rows = {r["name"]: r for r in json.loads(capsys.readouterr().out)["objects"]}
    assert rows["door"]["kind"] == "prismatic" and rows["wall"]["kind"] == "static"
    assert rows["door"]["lower"] == pytest.approx(-0.6, abs=1e-6)
    assert rows["door"]["friction_decel"] == pytest.approx(0.4, rel=1e-5)


def test_twin_check_json(door_run, capsys):
    assert main(["twin-check", str(door_run), "--pushes", "2", "--seed", "3", "--json"]) == 0
    report = json.loads(capsys.readouterr().out)
    assert report["config"]["pushes"] == 2 and report["config"]["seed"] == 3
    assert [r["name"] for r in report["unidentified"]] == ["door"]
    assert report["median_rms_m"] is None  # no identified door or drawer
    assert report["pooled_within_share"] is None
    assert all(r["pushes"] == 2 for r in report["objects"])
    # no summary.json in this run: the belief's rule applies, and says so
    assert {r["identified_by"] for r in report["objects"]} == {"belief"}
    rows = {r["name"]: r for r in report["objects"]}
    assert rows["wall"]["twin_params"] is None
    door = rows["door"]["twin_params"]
    assert door["lower"] < door["upper"] and door["frictionloss"] >= 0 and door["damping"] >= 0
    assert "refitted in the twin's physics" in door["note"]


def test_the_cli_knows_the_twin_corrections():
    from dofscout.cli import export as cli_export  # noqa: PLC0415 - the CLI's own copy
    from dofscout.export.calibrate import CORRECTIONS  # noqa: PLC0415

    assert cli_export.CORRECTIONS == CORRECTIONS


def test_twin_check_table_lists_the_unidentified(door_run, capsys):
    assert main(["twin-check", str(door_run), "--pushes", "1"]) == 0
    out = capsys.readouterr().out
    assert "unidentified: door" in out and "median RMS over identified doors and drawers: -" in out


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["export", "{empty}", "--out", "{tmp}/t.xml"], "missing model.json"),
        (["export", "{tmp}/nope", "--out", "{tmp}/t.xml"], "no such run directory"),
        (["export", "{run}", "--format", "sdf", "--out", "{tmp}/t.sdf"], "allowed: mjcf, urdf"),
        (["export", "{run}", "--format", "urdf", "--out", "{tmp}/t.xml"], "allowed: .urdf"),
        (["twin-check", "{empty}"], "missing model.json"),
        (["twin-check", "{run}", "--pushes", "0"], "--pushes must be ≥ 1"),
        (["twin-check", "{run}", "--correction", "x"], "none, bias, refit-friction, refit"),
        (["export", "{run}", "--out", "{tmp}/t.xml", "--correction", "x"], "--correction: unknown"),
    ],
)
def test_bad_input_is_one_line_and_exit_2(tmp_path, door_run, capsys, argv, message):
    empty = tmp_path / "empty"
    empty.mkdir()
    fill = {"{empty}": str(empty), "{run}": str(door_run), "{tmp}": str(tmp_path)}
    args = []
    for arg in argv:
        filled = arg
        for k, v in fill.items():
            filled = filled.replace(k, v)
        args.append(filled)
    assert main(args) == 2
    err = capsys.readouterr().err.strip()
    assert message in err and len(err.splitlines()) == 1, err
