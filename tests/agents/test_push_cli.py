"""``dofscout push``: the text it writes and its errors."""

import numpy as np
import pytest

from dofscout.cli import main


def test_push_writes_the_trajectory_text(tmp_path, capsys):
    out = tmp_path / "door.txt"
    assert (
        main(["push", "apartment", "door_side", "--seed", "4", "--force", "120", "--out", str(out)])
        == 0
    )
    text = out.read_text()
    header = [line for line in text.splitlines() if line.startswith("#")]
    assert "# columns: t x y z qx qy qz qw" in header
    assert "# object: door_side" in header and "# seed: 4" in header
    assert "# moved: true" in header
    rows = np.loadtxt(out, comments="#")
    assert rows.shape[1] == 8 and len(rows) > 10
    assert rows[0, 0] == 0.0
    np.testing.assert_allclose(np.linalg.norm(rows[:, 4:], axis=1), 1.0, atol=1e-6)
    force = next(line for line in header if line.startswith("# force_world_N"))
    assert np.linalg.norm([float(v) for v in force.split(":")[1].split()]) == pytest.approx(
        120.0, rel=1e-5
    )
    assert "moved=true" in capsys.readouterr().err


def test_push_to_stdout_and_errors(capsys):
    assert main(["push", "wall-and-door", "wall"]) == 0
    assert "# moved: false" in capsys.readouterr().out
    assert main(["push", "apartment", "fridge"]) == 2
    err = capsys.readouterr().err
    assert err.startswith("dofscout: error: ") and "unknown object 'fridge'" in err
    assert len(err.strip().splitlines()) == 1
    assert main(["push", "apartment", "door_left", "--force", "-3"]) == 2
    assert "PushConfig.force" in capsys.readouterr().err
