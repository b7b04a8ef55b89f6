"""Fuzzed trajectory and series files, read alone and through ``fit-joint`` / ``infer-dynamics``."""

import tempfile
import warnings
from pathlib import Path

import numpy as np
from hypothesis import example, given, settings
from hypothesis import strategies as st

from dofscout.cli.infer_dynamics import read_series
from dofscout.errors import DofscoutWarning, InferenceError, TrajectoryError
from dofscout.perception import Trajectory, load_trajectory

FUZZ = settings(max_examples=120, deadline=10_000, derandomize=True, database=None)

_numbers = st.one_of(
    st.floats(min_value=-2.0, max_value=2.0),
    st.floats(allow_nan=True, allow_infinity=True),
    st.sampled_from([0.0, 1e-300, 1e300, -1e300, float("nan"), float("inf")]),
)
_tokens = st.one_of(
    _numbers.map(repr),
    st.sampled_from(["nan", "-inf", "1_0", "0x10", "", "#", "e", "--1", "1e999", "١٢"]),
    st.text(max_size=4),
)
_separators = st.sampled_from([" ", ",", "\t", ", ", "  "])


@st.composite
def _garbage_text(draw):
    lines = draw(st.lists(st.lists(_tokens, max_size=9), max_size=12))
    sep = draw(_separators)
    return "\n".join(sep.join(line) for line in lines)


@st.composite
def _pose_text(draw):
    """A well-formed layout (3, 4, 7 or 8 columns) with fuzzed numbers in it."""
    width = draw(st.sampled_from([3, 4, 7, 8]))
    n = draw(st.integers(min_value=1, max_value=40))
    rng = np.random.default_rng(draw(st.integers(min_value=0, max_value=2**32 - 1)))
    rows = rng.normal(scale=draw(st.sampled_from([1e-6, 0.01, 1.0, 1e3])), size=(n, width))
    if width in (4, 8):
        rows[:, 0] = np.cumsum(rng.uniform(0.0, 0.1, size=n))
    for _ in range(draw(st.integers(min_value=0, max_value=4))):
        i, j = draw(st.integers(0, n - 1)), draw(st.integers(0, width - 1))
        rows[i, j] = draw(_numbers)
    return "\n".join(" ".join(repr(float(x)) for x in row) for row in rows)


def _in_tmp(name, content, call, listing):
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / name
        if isinstance(content, bytes):
            path.write_bytes(content)
        else:
            path.write_text(content, encoding="utf-8")
        result = call(path)
        files = listing(Path(tmp))
    return result, files


@FUZZ
@given(content=_garbage_text() | _pose_text() | st.binary(max_size=120))
def test_load_trajectory(content, outcome, listing):
    # A warning on a file read as given (positions spanning more than a room,
    # likely millimetres) is a result; each must be the library's, on one line.
    with warnings.catch_warnings(record=True) as said:
        warnings.simplefilter("always")
        result, _ = _in_tmp(
            "traj.txt", content, lambda p: outcome(lambda: load_trajectory(p)), listing
        )
    for w in said:
        assert issubclass(w.category, DofscoutWarning), (w.category, str(w.message))
        assert "\n" not in str(w.message), str(w.message)
    assert isinstance(result, Trajectory | TrajectoryError), type(result)
    if isinstance(result, Trajectory):
        assert result.p_world.ndim == 2 and result.p_world.shape[1] == 3


@FUZZ
@given(content=_garbage_text() | _pose_text() | st.binary(max_size=120), dt=_numbers | st.none())
def test_read_series(content, dt, outcome, listing):
    result, _ = _in_tmp("q.txt", content, lambda p: outcome(lambda: read_series(p, dt)), listing)
    assert isinstance(result, tuple | InferenceError), type(result)


@settings(max_examples=60, deadline=None, derandomize=True, database=None)
@example(content="1e300 -1e300 1e300\n" * 10, sigma="0.005", ignore_orientation=True)
@example(content="0 0 0 0 0 0 0\n" * 5, sigma="0.005", ignore_orientation=False)
@given(
    content=_pose_text() | _garbage_text(),
    sigma=st.sampled_from(["0.005", "0", "-1", "nan", "inf", "1e-300", "1e300"]),
    ignore_orientation=st.booleans(),
)
def test_fit_joint_cli(content, sigma, ignore_orientation, cli, listing):
    def run(path):
        q_out = path.with_name("q.txt")
        argv = ["fit-joint", str(path), "--json", "--q-out", str(q_out), "--sigma-pos", sigma]
        if ignore_orientation:
            argv.append("--ignore-orientation")
        return cli(argv)

    (code, _, err), files = _in_tmp("traj.txt", content, run, listing)
    # The joint coordinate is written whole or not at all.
    assert files == (["q.txt", "traj.txt"] if code == 0 else ["traj.txt"]), (files, err)
