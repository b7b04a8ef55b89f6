"""Decision time of each strategy against the number of objects; JSON lines.

    python benchmarks/bench_strategies.py --objects 1,10,100,1000,10000 --json

Also times the whole paper toy experiment (20 runs, 30 steps, 5 strategies,
one noise level) as a fresh process, start-up and figures included.
"""

import argparse
import json
import subprocess
import sys
import tempfile
import time

import numpy as np

from dofscout.belief import BeliefConfig, SceneBelief
from dofscout.strategies import SelectionContext, make_strategy
from dofscout.worlds.toy import make_toy_world


def explored_belief(n: int, measure: str) -> tuple[SceneBelief, object]:
    world = make_toy_world(f"random:{n}", noise=0.05, seed=0)
    belief = SceneBelief(world.names, BeliefConfig(measure=measure))
    rng = np.random.default_rng(0)
    for i in rng.integers(n, size=min(3 * n, 3000)):
        belief.update(world.observe(int(i)))
    return belief, world


def time_decision(name: str, n: int, measure: str, budget_s: float = 0.5) -> float:
    belief, world = explored_belief(n, measure)
    strategy = make_strategy(name)
    rng = np.random.default_rng(1)
    ctx = SelectionContext(step=0, peek=world.peek)  # type: ignore[attr-defined]
    strategy.select(belief, rng, ctx)  # warm caches (the mixture table)
    reps, start = 0, time.perf_counter()
    while True:
        strategy.select(belief, rng, ctx)
        reps += 1
        elapsed = time.perf_counter() - start
        if elapsed > budget_s or reps >= 2000:
            return elapsed / reps


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--objects", default="1,10,100,1000,10000")
    ap.add_argument("--strategies", default="random,round-robin,max-entropy,eig,oracle")
    ap.add_argument("--entropy", default="paper")
    ap.add_argument("--json", action="store_true")
    ap.add_argument("--no-experiment", action="store_true")
    args = ap.parse_args()
    sizes = [int(s) for s in args.objects.split(",")]
    for name in args.strategies.split(","):
        for n in sizes:
            if name == "oracle" and n > 100:
                continue  # a reference that loops over objects; not meant to scale
            sec = time_decision(name, n, args.entropy)
            row = {
                "strategy": name,
                "objects": n,
                "entropy": args.entropy,
                "us_per_decision": round(sec * 1e6, 2),
                "us_per_object": round(sec * 1e6 / n, 4),
            }
            print(json.dumps(row) if args.json else row, flush=True)
    if not args.no_experiment:
        with tempfile.TemporaryDirectory() as tmp:
            start = time.perf_counter()
            subprocess.run(
                [
                    sys.executable,
                    "-m",
                    "dofscout",
                    "toy",
                    "--noise",
                    "0.05",
                    "--quiet",
                    "--out",
                    tmp,
                ],
                check=True,
            )
            wall = time.perf_counter() - start
        row = {"experiment": "toy wall-and-door 20x30x5", "seconds_wall": round(wall, 2)}
        print(json.dumps(row) if args.json else row)


if __name__ == "__main__":
    main()
