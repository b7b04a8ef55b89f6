"""How one exploration step scales with the number of objects; one JSON line per size.

python benchmarks/bench_scale.py --json [--toy 1000,10000,100000] [--rooms 5,10]
    [--toy-steps 30] [--physical-steps 4] [--strategy eig]

Toy worlds ``random:N`` and physical scenes: ``apartment`` and generated
rooms (:mod:`dofscout.worlds.generate`, ten objects a room, one of them
articulated). Each size runs in its own process, one after the other, so
that its peak resident memory is its own; the stages of every step are
timed by wrapping the environment's and the belief's methods:

- ``setup``: building the world, the agent and the first candidate actions
  (for scenes: every object's contacts sampled once);
- per step: ``select`` (the strategy's decision), ``act`` (the action; for
  scenes split into ``plan``, ``push``, ``fit``, ``infer`` as recorded),
  ``update`` (the belief), ``record`` (entropies and score of the record),
  ``candidates`` (the next decision's actions and their predictions).

``overhead`` is everything but ``act``: what the loop adds per step around
the action, the part that must not grow faster than the objects.
"""

from __future__ import annotations

import argparse
import json
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

import numpy as np

STAGES = ("select", "act", "update", "record", "candidates")


class _Timer:
    def __init__(self) -> None:
        self.seconds: dict[str, float] = {}

    def wrap(self, obj: Any, method: str, stage: str) -> None:
        inner = getattr(obj, method)

        def timed(*args: Any, **kwargs: Any) -> Any:
            t0 = time.perf_counter()
            try:
                return inner(*args, **kwargs)
            finally:
                self.seconds[stage] = self.seconds.get(stage, 0.0) + time.perf_counter() - t0

        setattr(obj, method, timed)

    def take(self) -> dict[str, float]:
        out, self.seconds = self.seconds, {}
        return out


def _one(spec: str, steps: int, strategy_name: str) -> dict[str, Any]:
    """Run one size in this process: setup, then ``steps`` timed steps."""
    from dofscout.belief import SceneBelief  # noqa: PLC0415
    from dofscout.experiments.config import (  # noqa: PLC0415
        EpisodeConfig,
        SceneWorldConfig,
        ToyWorldConfig,
    )
    from dofscout.experiments.environment import make_environment  # noqa: PLC0415
    from dofscout.experiments.episode import Exploration, strategy_rng  # noqa: PLC0415
    from dofscout.strategies import make_strategy  # noqa: PLC0415

    kind, _, target = spec.partition(":")
    world: Any = ToyWorldConfig(world=target) if kind == "toy" else SceneWorldConfig(scene=target)
    config = EpisodeConfig(world=world, strategy=strategy_name, steps=steps)
    timer = _Timer()
    t0 = time.perf_counter()
    env = make_environment(world, seed=0, run=0)
    belief = SceneBelief(env.names, config.belief_config())
    for method, stage in (("act", "act"), ("candidate_actions", "candidates"), ("score", "record")):
        timer.wrap(env, method, stage)
    timer.wrap(belief, "update", "update")
    timer.wrap(belief, "entropies", "record")
    ex = Exploration(env, belief)
    setup = time.perf_counter() - t0
    timer.take()
    strategy = make_strategy(strategy_name)
    rng = strategy_rng(0, 0, strategy_name)
    per_step: list[dict[str, float]] = []
    for _ in range(steps):
        if ex.done:
            break
        t0 = time.perf_counter()
        ctx, index = ex.context(strategy)
        a = int(index[strategy.select_action(ex.belief, rng, ctx)])
        select = time.perf_counter() - t0
        timer.take()  # the strategy's own entropy calls are part of its decision
        t1 = time.perf_counter()
        record = ex.step(a, wall_select=select)
        total = time.perf_counter() - t1 + select
        stages = timer.take()
        stages["select"] = select
        for k in ("plan", "push", "fit", "infer"):
            v = getattr(record, f"wall_{k}")
            if v is not None:
                stages[k] = float(v)
        stages["total"] = total
        per_step.append(stages)
    objects = len(env.names)
    articulated = None
    truth = getattr(env, "truth", None)
    if truth is not None:
        articulated = sum(t.kind in ("revolute", "prismatic") for t in truth.values())
    env.close()

    def mean(key: str) -> float:
        return float(np.mean([s.get(key, 0.0) for s in per_step])) if per_step else 0.0

    stage_means = {k: round(mean(k), 5) for k in (*STAGES, "plan", "push", "fit", "infer")}
    totals = [s["total"] for s in per_step]
    overhead = [s["total"] - s.get("act", 0.0) for s in per_step]
    return {
        "world": spec,
        "objects": objects,
        "articulated": articulated,
        "strategy": strategy_name,
        "steps": len(per_step),
        "setup_seconds": round(setup, 4),
        "seconds_per_step": round(float(np.mean(totals)), 5) if totals else None,
        "seconds_per_step_median": round(float(np.median(totals)), 5) if totals else None,
        "overhead_seconds_per_step": round(float(np.mean(overhead)), 5) if overhead else None,
        "overhead_us_per_object_step": (
            round(1e6 * float(np.mean(overhead)) / objects, 3) if overhead else None
        ),
        "stage_seconds_per_step": stage_means,
        "peak_rss_mb": round(resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0, 1),
    }


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--toy", default="1000,10000,100000", help="toy sizes (random:N), or ''")
    ap.add_argument("--rooms", default="5,10", help="generated scenes' rooms, or ''")
    ap.add_argument("--no-apartment", action="store_true")
    ap.add_argument("--toy-steps", type=int, default=30)
    ap.add_argument("--physical-steps", type=int, default=4)
    ap.add_argument("--strategy", default="eig")
    ap.add_argument("--json", action="store_true")
    ap.add_argument("--one", help=argparse.SUPPRESS)
    ap.add_argument("--steps", type=int, help=argparse.SUPPRESS)
    args = ap.parse_args()
    if args.one:
        print(json.dumps(_one(args.one, args.steps, args.strategy)))
        return
    from dofscout.worlds.generate import OBJECTS_PER_ROOM, write_rooms_scene  # noqa: PLC0415

    jobs = [(f"toy:random:{n}", args.toy_steps) for n in args.toy.split(",") if n]
    with tempfile.TemporaryDirectory() as tmp:
        if not args.no_apartment:
            jobs.append(("scene:apartment", args.physical_steps))
        for r in (int(x) for x in args.rooms.split(",") if x):
            path = Path(tmp) / f"rooms-{r * OBJECTS_PER_ROOM}.toml"
            write_rooms_scene(path, r, seed=0)
            jobs.append((f"scene:{path}", args.physical_steps))
        for spec, steps in jobs:
            cmd = [sys.executable, __file__, "--one", spec, "--steps", str(steps)]
            cmd += ["--strategy", args.strategy]
            out = subprocess.run(cmd, check=True, capture_output=True, text=True).stdout
            row = json.loads(out.strip().splitlines()[-1])
            row["world"] = row["world"].replace(tmp + "/", "generated:")
            print(json.dumps(row) if args.json else row, flush=True)


if __name__ == "__main__":
    main()
