import warnings

import numpy as np
import pytest

from dofscout.errors import TrajectoryError
from dofscout.perception import TrajectoryWarning, clean_poses, load_trajectory

P = np.array([[0.0, 0.1, 0.2], [0.01, 0.1, 0.2], [0.02, 0.1, 0.2]])
Q = np.array([[0.0, 0.0, 0.0, 1.0]] * 3)


@pytest.mark.parametrize("cols", [3, 4, 7, 8])
@pytest.mark.parametrize("sep", [" ", ",", "\t", ", "])
def test_layouts(tmp_path, cols, sep):
    t = np.arange(3) * 0.1
    data = {3: P, 4: np.c_[t, P], 7: np.c_[P, Q], 8: np.c_[t, P, Q]}[cols]
    lines = ["# a comment", ""] + [sep.join(f"{v:.6f}" for v in row) for row in data]
    f = tmp_path / "traj.txt"
    f.write_text("\n".join(lines) + "\n")
    traj = load_trajectory(f)
    assert np.allclose(traj.p_world, P)
    assert (traj.t is not None) == (cols in (4, 8))
    assert (traj.quat_world is not None) == (cols in (7, 8))


@pytest.mark.parametrize(
    ("text", "match"),
    [
        ("1 2\n", "2 columns; allowed are 3"),
        ("1 2 3\n1 2 3 4\n", "4 columns where earlier rows have 3"),
        ("1 2 x\n", "non-numeric"),
        ("# only\n\n", "no poses"),
    ],
)
def test_bad_files(tmp_path, text, match):
    f = tmp_path / "bad.txt"
    f.write_text(text)
    with pytest.raises(TrajectoryError, match=match):
        load_trajectory(f)


@pytest.mark.parametrize(
    ("header", "data", "t_scale", "quat"),
    [
        ("t,x,y,z", lambda t: np.c_[t, P], 1.0, False),
        ("time;x;y;z", lambda t: np.c_[t, P], 1.0, False),
        ("x y z", lambda t: P, None, False),
        ("frame\ttimestamp\tpos_x\tpos_y\tpos_z", lambda t: np.c_[np.arange(3), t, P], 1.0,
         False),
        ("time_ms, x [mm], y [mm], z [mm]", lambda t: np.c_[1e3 * t, 1e3 * P], 1e-3, False),
        ("# frame t(ns) z y x", lambda t: np.c_[np.arange(3), 1e9 * t, P[:, ::-1]], 1e-9,
         False),
        ("t x y z qx qy qz qw id", lambda t: np.c_[t, P, Q, np.ones(3)], 1.0, True),
        ("position.x,position.y,position.z,orientation.x,orientation.y,orientation.z,"
         "orientation.w", lambda t: np.c_[P, Q], None, True),
    ],
)  # fmt: skip
def test_a_header_names_the_columns(tmp_path, header, data, t_scale, quat):
    # what a user's recording may look like: a header line naming the columns
    # in any order, other columns beside them, units in the names
    t = np.arange(3) * 0.1
    f = tmp_path / "traj.csv"
    sep = ";" if ";" in header else "\t" if "\t" in header else ","
    rows = [sep.join(f"{v:.9g}" for v in row) for row in data(t)]
    f.write_text("\ufeff" + header + "\n" + "\n".join(rows) + "\n", encoding="utf-8")
    traj = load_trajectory(f)
    np.testing.assert_allclose(traj.p_world, P, atol=1e-9)
    assert (traj.t is None) == (t_scale is None)
    if traj.t is not None:
        np.testing.assert_allclose(traj.t, t, atol=1e-9)
    assert (traj.quat_world is not None) == quat


@pytest.mark.parametrize("header", ["a b c", "# a b c"])
def test_a_header_that_names_no_position_is_skipped(tmp_path, header):
    f = tmp_path / "traj.txt"
    f.write_text(header + "\n" + "\n".join(" ".join(map(str, r)) for r in P) + "\n")
    traj = load_trajectory(f)
    np.testing.assert_allclose(traj.p_world, P)
    assert traj.t is None and traj.quat_world is None


def test_missing_file(tmp_path):
    with pytest.raises(TrajectoryError, match="cannot read"):
        load_trajectory(tmp_path / "nope.txt")


def test_clean_poses_drops_nan_rows_with_a_warning():
    p = P.copy()
    p[1, 0] = np.nan
    q = Q.copy()
    q[2] = 0.0  # zero norm
    with pytest.warns(TrajectoryWarning, match="dropped 2 of 3"):
        kept, kq, valid = clean_poses(p, q)
    assert valid.tolist() == [True, False, False] and kept.shape == (1, 3) and kq.shape == (1, 4)


@pytest.mark.parametrize(
    ("p", "q", "match"),
    [
        (np.zeros((3, 2)), None, "shape \\(n, 3\\)"),
        (np.zeros((0, 3)), None, "no poses"),
        (np.zeros((3, 3)), np.zeros((2, 4)), "must have shape \\(3, 4\\)"),
        ([["a", "b", "c"]], None, "not numeric"),
        (np.full((2, 3), np.nan), None, "none of the 2 poses"),
    ],
)
def test_clean_poses_rejects(p, q, match):
    with pytest.raises(TrajectoryError, match=match):
        clean_poses(p, q)


def test_positions_spanning_more_than_a_room_are_warned_of_as_likely_millimetres(tmp_path):
    s = np.linspace(0.0, 400.0, 30)  # a 40 cm drawer stroke written in mm
    path = tmp_path / "drawer_mm.txt"
    np.savetxt(path, np.column_stack([s, np.zeros_like(s), np.zeros_like(s)]))
    with pytest.warns(TrajectoryWarning, match=r"span 400 m.*x \[mm\]"):
        load_trajectory(path)
    np.savetxt(path, np.column_stack([s, np.zeros_like(s), np.zeros_like(s)]) / 1000.0)
    with warnings.catch_warnings():
        warnings.simplefilter("error", TrajectoryWarning)
        load_trajectory(path)
