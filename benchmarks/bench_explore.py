"""Wall time of the exploration loop's stages on a scene; one JSON line.

python benchmarks/bench_explore.py --json [--scene apartment] [--steps 15]
"""

import argparse
import json
import time

from dofscout.experiments.config import EpisodeConfig, SceneWorldConfig
from dofscout.experiments.episode import run_episode
from dofscout.experiments.explore_job import stage_seconds


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--scene", default="apartment")
    ap.add_argument("--agent", default="ball")
    ap.add_argument("--planner", default="ompl")
    ap.add_argument("--strategy", default="eig")
    ap.add_argument("--actions", type=lambda t: t.split(","), default=["push", "pull"])
    ap.add_argument("--steps", type=int, default=15)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--json", action="store_true")
    args = ap.parse_args()
    world = SceneWorldConfig(
        scene=args.scene, agent=args.agent, planner=args.planner, actions=tuple(args.actions),
    )  # fmt: skip
    config = EpisodeConfig(world=world, strategy=args.strategy, steps=args.steps, seed=args.seed)
    start = time.perf_counter()
    episode = run_episode(config)
    wall = time.perf_counter() - start
    speed = stage_seconds(episode.rows)
    row = {
        "scene": args.scene,
        "agent": args.agent,
        "planner": args.planner,
        "steps": speed["steps"],
        "seconds_per_step_median": speed["seconds_per_step_median"],
        "stage_seconds": speed["stage_seconds"],
        "stage_seconds_mean": speed["stage_seconds_mean"],
        "episode_seconds": round(wall, 2),
    }
    print(json.dumps(row) if args.json else row)


if __name__ == "__main__":
    main()
