"""Throughput of a physical sweep on each backend; one JSON line per backend.

python benchmarks/bench_sweep.py --json [--tasks 16] [--steps 15]

The same sweep (``apartment``, the flying ball, ``--tasks`` (strategy, run)
tasks) runs in-process, on the process pool with 2 workers and on Ray with 2
CPUs, each into a fresh directory; efficiency is the speed-up over the
in-process run divided by the number of workers. The summaries must agree.
"""

import argparse
import json
import os
import tempfile
import time
from pathlib import Path

from dofscout.experiments.config import world_config
from dofscout.experiments.sweep import SweepConfig, run_sweep

STRATEGIES = ("random", "round-robin", "max-entropy", "eig")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--tasks", type=int, default=16)
    ap.add_argument("--steps", type=int, default=15)
    ap.add_argument("--scene", default="apartment")
    ap.add_argument("--json", action="store_true")
    args = ap.parse_args()
    os.environ.setdefault("RAY_USAGE_STATS_ENABLED", "0")
    runs = -(-args.tasks // len(STRATEGIES))
    config = SweepConfig(
        world=world_config(args.scene), strategies=STRATEGIES, runs=runs, steps=args.steps,
        entropy="chain",
    )  # fmt: skip
    n_tasks = runs * len(STRATEGIES)
    base = None
    summaries = []
    with tempfile.TemporaryDirectory() as tmp:
        for backend, workers in (("inprocess", 1), ("pool", 2), ("ray", 2)):
            out = Path(tmp) / backend
            start = time.perf_counter()
            run_sweep(
                config, out, workers=workers, quiet=True,
                backend="ray" if backend == "ray" else "local",
            )  # fmt: skip
            seconds = time.perf_counter() - start
            base = base or seconds
            summaries.append((out / "summary.json").read_bytes())
            row = {
                "backend": backend,
                "workers": workers,
                "tasks": n_tasks,
                "seconds": round(seconds, 2),
                "tasks_per_minute": round(60 * n_tasks / seconds, 2),
                "efficiency": round(base / seconds / workers, 3),
                "same_summary": summaries[-1] == summaries[0],
            }
            print(json.dumps(row) if args.json else row, flush=True)


if __name__ == "__main__":
    main()
