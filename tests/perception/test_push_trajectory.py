"""fit-joint on a trajectory written by `dofscout push` (the physical world)."""

import json

from dofscout.cli import main


def test_fit_joint_reads_a_push_of_the_prismatic_door(tmp_path, capsys):
    out = tmp_path / "door.txt"
    assert main(["push", "wall-and-door", "door", "--seed", "0", "--out", str(out)]) == 0
    capsys.readouterr()
    # the push command's sensor noise: 2 mm, 0.01 rad per axis
    assert main(["fit-joint", str(out), "--json", "--sigma-pos", "0.002",
                 "--sigma-ori", "0.01"]) == 0  # fmt: skip
    res = json.loads(capsys.readouterr().out)
    assert res["type"] == "prismatic"
    assert abs(res["axis"][0]) > 0.98  # the scene's door slides along world x
    assert res["limits"][1] - res["limits"][0] > 0.01
