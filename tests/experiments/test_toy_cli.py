import json
import subprocess
import sys

import pyarrow.parquet as pq
import pytest

from dofscout.cli import main

ARGS = ["toy", "--runs", "3", "--steps", "8", "--quiet", "--noise", "0.05"]


def test_toy_writes_records_summary_and_figures(tmp_path):
    assert main([*ARGS, "--out", str(tmp_path / "a")]) == 0
    out = tmp_path / "a"
    table = pq.read_table(out / "steps.parquet")
    for col in ("run", "strategy", "step", "object", "total_entropy", "type_accuracy"):
        assert col in table.column_names
    assert table.num_rows == 3 * 5 * 9
    summary = json.loads((out / "summary.json").read_text())
    for name in ("random", "round-robin", "max-entropy", "eig", "oracle"):
        s = summary["strategies"][name]
        assert {"auc", "final_entropy", "object_share"} <= s.keys()
        assert sum(s["object_share"].values()) == pytest.approx(1.0)
    assert summary["config"]["seed"] == 0
    for fig in ("fig6_belief.png", "fig7_entropy.png"):
        assert (out / fig).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_same_seed_same_bytes_other_seed_other_numbers(tmp_path):
    for d, seed in (("a", "0"), ("b", "0"), ("c", "1")):
        assert main([*ARGS, "--seed", seed, "--out", str(tmp_path / d)]) == 0
    a, b, c = ((tmp_path / d / "summary.json").read_bytes() for d in "abc")
    assert a == b
    assert a != c
    ta = pq.read_table(tmp_path / "a" / "steps.parquet")
    tb = pq.read_table(tmp_path / "b" / "steps.parquet")
    assert ta.equals(tb)


@pytest.mark.parametrize(
    ("extra", "message"),
    [
        (["--strategies", "eig,greedy"], "unknown strategy 'greedy'; allowed:"),
        (["--world", "kitchen"], "unknown toy world 'kitchen'; allowed:"),
        (["--entropy", "renyi"], "unknown entropy measure 'renyi'; allowed: paper, chain"),
        (["--noise", "1.5"], "--noise must be in [0, 1]"),
        (["--runs", "0"], "--runs must be ≥ 1"),
    ],
)
def test_bad_input_exits_2_with_one_line(tmp_path, extra, message):
    out = tmp_path / "never"
    proc = subprocess.run(
        [sys.executable, "-m", "dofscout", *ARGS, *extra, "--out", str(out)],
        capture_output=True,
        text=True,
        check=False,
    )
    assert proc.returncode == 2
    assert message in proc.stderr
    assert len(proc.stderr.strip().splitlines()) == 1
    assert "Traceback" not in proc.stderr
    assert not out.exists()  # nothing half-written
