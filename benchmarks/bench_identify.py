r"""Pushes to the true model: identification per strategy on a scene; one JSON line per arm.

python benchmarks/bench_identify.py --json --scene home --runs 10 --steps 60 \\
    [--strategies random,round-robin,max-entropy,eig-per-second,eig] [--push-only eig] \\
    [--out runs/bench-identify] [--workers 2]

Each arm is a resumable sweep (``--out``/SCENE-ACTIONS): the strategies with
``--actions push,pull``, and the ``--push-only`` strategies again with the
paper's ``--actions push``. Every line reports the median (over runs) first
step from which every object stays identified (type right; a joint's two
learned limits within 5 % of its range), the share of runs that got there,
the mean number identified at the last step, and the agent's time.
"""

import argparse
import json
import time
from pathlib import Path

from dofscout.experiments.config import world_config
from dofscout.experiments.sweep import SweepConfig, run_sweep


def _csv(text: str) -> tuple[str, ...]:
    return tuple(s for s in text.split(",") if s)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--scene", default="home")
    ap.add_argument("--runs", type=int, default=10)
    ap.add_argument("--steps", type=int, default=60)
    ap.add_argument(
        "--strategies", type=_csv, default=("random", "round-robin", "max-entropy",
                                            "eig-per-second", "eig"),
    )  # fmt: skip
    ap.add_argument("--push-only", type=_csv, default=("eig",))
    ap.add_argument("--out", type=Path, default=Path("runs/bench-identify"))
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--json", action="store_true")
    ap.add_argument("--no-strokes", action="store_true", help="impulses only (no strokes)")
    ap.add_argument(
        "--structure-prior", type=float, default=None,
        help="static counts of the room's walls (default: the config's; 0: the paper's prior)",
    )  # fmt: skip
    args = ap.parse_args()
    arms = [(("push", "pull"), args.strategies)]
    if args.push_only:
        arms.append((("push",), args.push_only))
    for actions, strategies in arms:
        config = SweepConfig(
            world=world_config(
                args.scene, actions=actions, strokes=False if args.no_strokes else None,
                structure_prior=args.structure_prior,
            ),
            strategies=strategies,
            runs=args.runs, steps=args.steps, entropy="chain", seed=args.seed,
        )  # fmt: skip
        suffix = "-nostrokes" if args.no_strokes else ""
        if args.structure_prior is not None:
            suffix += f"-structure{args.structure_prior:g}"
        out = args.out / f"{Path(args.scene).stem}-{'+'.join(actions)}{suffix}"
        start = time.perf_counter()
        summary = run_sweep(config, out, workers=args.workers, quiet=True)
        seconds = time.perf_counter() - start
        for name, s in summary["strategies"].items():
            row = {
                "scene": args.scene,
                "actions": ",".join(actions),
                "strokes": config.world.strokes and actions != ("push",),  # type: ignore[union-attr]
                "strategy": name,
                "runs": args.runs,
                "steps": args.steps,
                "pushes_to_identify": s["pushes_to_identify"],
                "pushes_to_identify_runs": s["pushes_to_identify_runs"],
                "identified_share": s["identified_share"],
                "pushes_to_identify_runs_raw": s.get("pushes_to_identify_runs_raw"),
                "final_dof_identified_mean": s["dof_identified_mean"][-1],
                "dof_total": s["dof_total"],
                "final_type_accuracy": s["final_type_accuracy"],
                "agent_seconds_per_run": round(s["agent_seconds_per_run"], 1),
                "sweep_seconds": round(seconds, 1),
                "out": str(out),
            }
            print(json.dumps(row) if args.json else row, flush=True)


if __name__ == "__main__":
    main()
