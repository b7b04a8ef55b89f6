import json

import numpy as np
import pytest

from dofscout.cli import main
from dofscout.perception.synthetic import synthetic_trajectory


def _write(path, data, sep=" "):
    path.write_text("# header\n" + "\n".join(sep.join(f"{v:.7f}" for v in r) for r in data) + "\n")


@pytest.mark.parametrize("cols", [3, 4, 7, 8])
def test_fit_joint_json_on_each_layout(tmp_path, capsys, cols):
    tr = synthetic_trajectory("revolute", rng=np.random.default_rng(cols), n=60, noise_pos=0.003)
    t = np.arange(60) / 30.0
    data = {3: tr.p_world, 4: np.c_[t, tr.p_world], 7: np.c_[tr.p_world, tr.quat_world],
            8: np.c_[t, tr.p_world, tr.quat_world]}[cols]  # fmt: skip
    f = tmp_path / "traj.csv"
    _write(f, data, sep="," if cols % 2 else " ")
    assert main(["fit-joint", str(f), "--json", "--sigma-pos", "0.003"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["type"] == "revolute" and out["n"] == 60
    assert set(out["probabilities"]) == {"rigid", "prismatic", "revolute", "free"}
    assert abs(np.dot(out["axis"], tr.axis)) > np.cos(np.radians(5.0))
    assert out["radius"] == pytest.approx(tr.radius, abs=0.03)
    assert len(out["center"]) == 3 and len(out["limits"]) == 2
    assert {"bic", "rms", "outlier_ratio"} <= set(out)


def test_fit_joint_text_output(tmp_path, capsys):
    tr = synthetic_trajectory("prismatic", rng=np.random.default_rng(1), n=40, noise_pos=0.002)
    f = tmp_path / "traj.txt"
    _write(f, tr.p_world)
    assert main(["fit-joint", str(f), "--sigma-pos", "0.002"]) == 0
    text = capsys.readouterr().out
    assert "type: prismatic" in text and "origin:" in text


@pytest.mark.parametrize(
    ("content", "match"), [("1 2\n", "columns; allowed are"), ("1 2 zz\n", "non-numeric")]
)
def test_fit_joint_bad_file_exits_2(tmp_path, capsys, content, match):
    f = tmp_path / "bad.txt"
    f.write_text(content)
    assert main(["fit-joint", str(f)]) == 2
    err = capsys.readouterr().err
    assert err.startswith("dofscout: error: ") and match in err and err.count("\n") == 1


def test_fit_joint_writes_the_joint_coordinate_for_infer_dynamics(tmp_path, capsys):
    tr = synthetic_trajectory("prismatic", rng=np.random.default_rng(5), n=60, noise_pos=0.002)
    t = np.arange(60) / 30.0
    f = tmp_path / "traj.txt"
    _write(f, np.c_[t, tr.p_world, tr.quat_world])
    q_file = tmp_path / "q.txt"
    args = ["fit-joint", str(f), "--sigma-pos", "0.002", "--q-out", str(q_file), "--q-from", "0.1"]
    assert main(args) == 0
    rows = np.loadtxt(q_file)
    assert rows.shape == (57, 2)  # the samples at t >= 0.1 s (3 dropped)
    np.testing.assert_allclose(rows[:, 0], t[3:] - 0.1, atol=1e-6)
    assert np.ptp(rows[:, 1]) > 0.01  # the drawer moved along the fitted axis
    capsys.readouterr()
    assert main(["infer-dynamics", str(q_file), "--json"]) == 0
    assert {"F", "L", "U"} <= set(json.loads(capsys.readouterr().out))


def test_fit_joint_warns_in_one_line_on_dropped_rows(tmp_path, capsys):
    tr = synthetic_trajectory("prismatic", rng=np.random.default_rng(2), n=40, noise_pos=0.002)
    data = tr.p_world.copy()
    data[7] = np.nan
    f = tmp_path / "traj.txt"
    _write(f, data)
    assert main(["fit-joint", str(f), "--json", "--sigma-pos", "0.002"]) == 0
    captured = capsys.readouterr()
    assert json.loads(captured.out)["n"] == 39
    assert captured.err.startswith("dofscout: warning: p_world: dropped 1 of 40 poses")
    assert captured.err.count("\n") == 1 and ".py" not in captured.err


def test_fit_joint_reads_a_csv_with_a_header_in_millimetres(tmp_path, capsys):
    tr = synthetic_trajectory("prismatic", rng=np.random.default_rng(3), n=80, noise_pos=0.002,
                              opening_m=(0.3, 0.3))  # fmt: skip
    t = np.arange(80) / 30.0
    f = tmp_path / "drawer.csv"
    mm = 1e3 * tr.p_world
    rows = "\n".join(f"{i},{t[i]:.4f},{x:.3f},{y:.3f},{z:.3f}" for i, (x, y, z) in enumerate(mm))
    f.write_text("frame,time,x_mm,y_mm,z_mm\n" + rows + "\n")
    assert main(["fit-joint", str(f), "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["type"] == "prismatic" and out["n"] == 80
    assert np.ptp(out["limits"]) == pytest.approx(0.3, abs=0.02)  # metres, not millimetres


def test_fit_joint_needs_four_poses_to_estimate_the_noise(tmp_path, capsys):
    # three points lie on a circle exactly: read with the noise estimated
    # from them, they said revolute with P = 1.0
    a = np.linspace(0.0, 1.2, 3)
    f = tmp_path / "three.txt"
    _write(f, np.c_[0.4 * np.cos(a), 0.4 * np.sin(a), 0.0 * a])
    assert main(["fit-joint", str(f), "--json"]) == 2
    err = capsys.readouterr().err
    assert err.startswith("dofscout: error: ") and err.count("\n") == 1
    assert "3 usable poses; at least 4" in err and "--sigma-pos" in err
    assert "--sigma-ori" not in err  # positions only: no orientation noise to give
    assert main(["fit-joint", str(f), "--json", "--sigma-pos", "0.002"]) == 0
    assert json.loads(capsys.readouterr().out)["n"] == 3
