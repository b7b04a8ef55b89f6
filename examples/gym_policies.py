r"""Run a random and an ``eig`` policy through ``dofscout/Explore-v0`` and print their returns.

Nothing is trained: the random policy samples the action mask, the ``eig``
policy is the registry strategy choosing the action (object, kind) it would
take in the loop (:meth:`dofscout.gym.ExploreEnv.policy_action`). One JSON
line per (policy, seed), then one line of means::

    .venv/bin/python examples/gym_policies.py --scene toy:five --steps 20 --seeds 0,1,2
    MUJOCO_GL=egl .venv/bin/python examples/gym_policies.py --scene apartment \\
        --planner straight --steps 10 --seeds 0
"""

from __future__ import annotations

import argparse
import json
import os
from collections.abc import Callable, Sequence
from typing import Any, cast

os.environ.setdefault("MUJOCO_GL", "egl")

import gymnasium  # noqa: E402  (after MUJOCO_GL)
import numpy as np  # noqa: E402

from dofscout.gym import ExploreEnv  # noqa: E402  (the import registers dofscout/Explore-v0)

Policy = Callable[[gymnasium.Env[Any, Any], dict[str, Any], np.random.Generator], int]


def random_policy(
    env: gymnasium.Env[Any, Any], info: dict[str, Any], rng: np.random.Generator
) -> int:
    """A uniformly random available action."""
    return int(rng.choice(np.flatnonzero(info["action_mask"])))


def eig_policy(env: gymnasium.Env[Any, Any], info: dict[str, Any], rng: np.random.Generator) -> int:
    """The (object, kind) the expected-information-gain strategy would act on."""
    return cast(ExploreEnv, env.unwrapped).policy_action("eig")


POLICIES: dict[str, Policy] = {"random": random_policy, "eig": eig_policy}


def episode_return(env: gymnasium.Env[Any, Any], policy: Policy, seed: int) -> dict[str, Any]:
    """One episode of ``policy`` from ``reset(seed=seed)``: its return and what it identified."""
    rng = np.random.default_rng(seed)
    _, info = env.reset(seed=seed)
    total, steps, done = 0.0, 0, False
    while not done:
        _, reward, terminated, truncated, info = env.step(policy(env, info, rng))
        total += float(reward)
        steps += 1
        done = terminated or truncated
    record = info["record"]
    return {
        "return": total,
        "steps": steps,
        "final_entropy": record["total_entropy"],
        "dof_identified": record["dof_identified"],
        "dof_total": record["dof_total"],
    }


def main(argv: Sequence[str] | None = None) -> list[dict[str, Any]]:
    """Parse the arguments, run every policy on every seed, print and return the rows."""
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--scene", default="toy:five", help="toy:NAME, a scene name or a path")
    p.add_argument("--steps", type=int, default=20, help="max_steps of each episode")
    p.add_argument("--seeds", default="0,1,2", help="comma-separated episode seeds")
    p.add_argument("--reward", default="entropy", help="entropy or identified")
    p.add_argument("--planner", default=None, help="scenes: ompl or straight")
    p.add_argument("--actions", default=None, help="scenes: push or push,pull")
    p.add_argument("--policies", default="random,eig", help="comma-separated: random, eig")
    p.add_argument("--fast-inference", action="store_true", help="scenes: a short sampler")
    args = p.parse_args(argv)
    options: dict[str, Any] = {}
    if args.planner is not None:
        options["planner"] = args.planner
    if args.actions is not None:
        options["actions"] = tuple(args.actions.split(","))
    if args.fast_inference:
        options["inference"] = {
            "n_walkers": 16, "n_burn": 40, "n_steps": 40, "n_candidates": 300, "n_rounds": 2,
        }  # fmt: skip
    env = gymnasium.make(
        "dofscout/Explore-v0", scene=args.scene, max_steps=args.steps, reward=args.reward,
        **options,
    )  # fmt: skip
    seeds = [int(s) for s in args.seeds.split(",")]
    rows = []
    try:
        for name in args.policies.split(","):
            if name not in POLICIES:
                p.error(f"unknown policy {name!r}; allowed: {', '.join(POLICIES)}")
            for seed in seeds:
                row = {"policy": name, "seed": seed, **episode_return(env, POLICIES[name], seed)}
                rows.append(row)
                print(json.dumps(row))
    finally:
        env.close()
    means = {
        name: float(np.mean([r["return"] for r in rows if r["policy"] == name]))
        for name in dict.fromkeys(r["policy"] for r in rows)
    }
    print(json.dumps({"scene": args.scene, "steps": args.steps, "mean_return": means}))
    return rows


if __name__ == "__main__":
    main()
