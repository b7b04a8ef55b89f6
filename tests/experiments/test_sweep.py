"""Sweeps: resumption after SIGKILL, identical results on every backend, refusals."""

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from dofscout.errors import ConfigError
from dofscout.experiments.config import ToyWorldConfig
from dofscout.experiments.sweep import SweepConfig, all_tasks, run_sweep

SMALL = SweepConfig(
    world=ToyWorldConfig(world="five", noise=0.05), strategies=("random", "round-robin", "eig"),
    runs=3, steps=8,
)  # fmt: skip


def _sweep_cmd(out: Path, *extra: str) -> list[str]:
    return [
        sys.executable, "-m", "dofscout", "sweep", "toy:random:120",
        "--strategies", "random,round-robin,max-entropy,eig", "--runs", "4", "--steps", "60",
        "--workers", "1", "--quiet", "--out", str(out), *extra,
    ]  # fmt: skip


def test_sigkill_then_rerun_gives_one_part_per_task_and_the_same_summary(tmp_path):
    killed, clean = tmp_path / "killed", tmp_path / "clean"
    proc = subprocess.Popen(_sweep_cmd(killed), start_new_session=True)
    deadline = time.monotonic() + 120
    while time.monotonic() < deadline:
        if (
            len(list((killed / "parts").glob("*.parquet"))) >= 3
            if (killed / "parts").exists()
            else False
        ):
            break
        time.sleep(0.05)
    os.killpg(proc.pid, signal.SIGKILL)
    proc.wait()
    parts_before = len(list((killed / "parts").glob("*.parquet")))
    assert 3 <= parts_before < 16, "the sweep must be killed mid-way"
    assert not (killed / "summary.json").exists()
    subprocess.run(_sweep_cmd(killed), check=True)
    subprocess.run(_sweep_cmd(clean), check=True)
    parts = sorted(p.name for p in (killed / "parts").iterdir())
    assert len(parts) == 16 and all(p.endswith(".parquet") for p in parts)
    assert (killed / "summary.json").read_bytes() == (clean / "summary.json").read_bytes()


def test_same_summary_in_process_pool_and_ray(tmp_path):
    os.environ["RAY_USAGE_STATS_ENABLED"] = "0"
    results = {}
    for name, kwargs in {
        "inprocess": {"workers": 1},
        "pool": {"workers": 2},
        "ray": {"workers": 2, "backend": "ray"},
    }.items():
        run_sweep(SMALL, tmp_path / name, quiet=True, **kwargs)
        results[name] = (tmp_path / name / "summary.json").read_bytes()
    assert results["inprocess"] == results["pool"] == results["ray"]
    summary = json.loads(results["pool"])
    assert summary["strategies"]["eig"]["final_type_accuracy"] >= 0.0
    for fig in ("fig8_entropy.png", "fig8_accuracy.png", "report.md"):
        assert (tmp_path / "pool" / fig).exists()
    paired = summary["paired_vs_round_robin"]["eig"]["auc"]
    assert paired["ci95"][0] <= paired["mean"] <= paired["ci95"][1]


def test_rerun_skips_finished_tasks(tmp_path):
    run_sweep(SMALL, tmp_path / "a", workers=1, quiet=True)
    part = tmp_path / "a" / "parts" / f"{all_tasks(SMALL)[0].key}.parquet"
    mtime = part.stat().st_mtime_ns
    run_sweep(SMALL, tmp_path / "a", workers=1, quiet=True)
    assert part.stat().st_mtime_ns == mtime


def test_a_changed_configuration_is_refused(tmp_path):
    run_sweep(SMALL, tmp_path / "a", workers=1, quiet=True)
    changed = SweepConfig(**{**SMALL.__dict__, "steps": 9})
    with pytest.raises(ConfigError, match="steps differ"):
        run_sweep(changed, tmp_path / "a", workers=1, quiet=True)


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [({"backend": "dask"}, "unknown backend 'dask'"), ({"workers": 0}, "--workers must be ≥ 1")],
)
def test_bad_execution_options(tmp_path, kwargs, message):
    with pytest.raises(ConfigError, match=message):
        run_sweep(SMALL, tmp_path / "x", quiet=True, **kwargs)
    assert not (tmp_path / "x").exists()
