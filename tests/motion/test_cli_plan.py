"""`dofscout plan`: statistics as JSON, one-line errors with exit code 2."""

import json

from dofscout.cli import main


def test_plan_prints_statistics(capsys):
    assert main(["plan", "apartment", "--agent", "ball", "--to", "drawer_low", "--seed", "1",
                 "--json"]) == 0  # fmt: skip
    stats = json.loads(capsys.readouterr().out)
    assert stats["success"] is True
    assert stats["length_optimised"] <= stats["length_raw"] + 1e-9
    assert stats["min_clearance"] >= 0.005 - 1e-9
    for key in ("plan_ms", "optimise_ms", "length_raw", "length_optimised", "min_clearance"):
        assert stats[key] >= 0


def test_plan_errors_exit_2_with_one_line(capsys):
    assert main(["plan", "apartment", "--to", "no_such_object"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("dofscout: error:") and "no_such_object" in err[0]
    assert main(["plan", "apartment", "--to", "table", "--video", "x.avi"]) == 2
    assert "video format" in capsys.readouterr().err


def test_plan_with_the_robot_prints_statistics(capsys):
    assert main(["plan", "apartment", "--agent", "robot", "--to", "drawer_high", "--seed", "2",
                 "--json"]) == 0  # fmt: skip
    stats = json.loads(capsys.readouterr().out)
    assert stats["agent"] == "robot" and stats["success"] is True
    assert len(stats["goal"]) == 11 and len(stats["contact"]) == 3
    assert stats["length_optimised"] <= stats["length_raw"] + 1e-9
    assert stats["min_clearance"] > 0.0
    assert stats["ik_ms"] > 0 and stats["plan_ms"] > 0
