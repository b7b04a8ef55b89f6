"""Actions benchmark: contact sampling cost and reach, and push versus pull on closed parts.

Prints one JSON line per scene with ``--json``:

* ``contacts_ms_median`` / ``contacts_ms_p95``: wall time of one
  ``candidate_contacts(n=8)`` call over every object and seed;
* ``objects_reached``: objects with at least one contact from
  ``candidate_contacts`` (rays at every geom) and from the paper's
  ``sample_contact`` (rays at the centre of mass, ``max_tries`` draws);
* ``handles_first``: share of calls on objects with handles whose first
  contact is on a handle;
* ``moved_push`` / ``moved_pull``: per one-DOF object, in how many seeds an
  action at the first candidate contact moved it from the initial state;
  ``actions_without_route``: those whose contact passed the ray check of the
  route but that the ball's mover could not reach.
"""

import argparse
import json
import time

import numpy as np

from dofscout.agents import (
    FlyingBall,
    PushConfig,
    StraightMover,
    act,
    candidate_contacts,
    sample_contact,
)
from dofscout.errors import SceneError
from dofscout.worlds import load_world


def _bench(scene: str, seeds: int) -> dict[str, object]:
    world = load_world(scene)
    config = PushConfig()
    ms: list[float] = []
    reached_new, reached_old = 0, 0
    first_handle, with_handles = 0, 0
    for name in world.names:
        obj = world.object(name)
        got = False
        for seed in range(seeds):
            world.reset()
            ball = FlyingBall(world, mover=StraightMover())
            t0 = time.perf_counter()
            try:
                contacts = candidate_contacts(
                    world, name, np.random.default_rng(seed), 8, ball=ball, config=config
                )
            except SceneError:
                contacts = []
            ms.append(1e3 * (time.perf_counter() - t0))
            got = got or bool(contacts)
            if obj.handle_geoms and contacts:
                with_handles += 1
                first_handle += int(contacts[0].handle)
        reached_new += int(got)
        world.reset()
        try:
            sample_contact(world, name, np.random.default_rng(0), FlyingBall(world), config)
            reached_old += 1
        except SceneError:
            pass
    moved: dict[str, dict[str, int]] = {}
    no_route = 0
    for name, gt in world.truth.items():
        if gt.kind not in ("revolute", "prismatic"):
            continue
        moved[name] = {}
        for kind in ("push", "pull"):
            count = 0
            for seed in range(seeds):
                world.reset()
                ball = FlyingBall(world, mover=StraightMover())
                rng = np.random.default_rng(seed)
                (contact,) = candidate_contacts(world, name, rng, 1, ball=ball, config=config)
                try:
                    count += int(act(world, name, rng, config, ball=ball, kind=kind,
                                     contact=contact).moved)  # fmt: skip
                except SceneError:  # a contact that passed the ray check but has no route
                    no_route += 1
            moved[name][kind] = count
    return {
        "scene": scene,
        "objects": len(world.names),
        "seeds": seeds,
        "contacts_ms_median": float(np.median(ms)),
        "contacts_ms_p95": float(np.percentile(ms, 95)),
        "objects_reached": {"candidate_contacts": reached_new, "sample_contact": reached_old},
        "handles_first": first_handle / with_handles if with_handles else None,
        "moved_push": {k: v["push"] for k, v in moved.items()},
        "moved_pull": {k: v["pull"] for k, v in moved.items()},
        "actions_without_route": no_route,
    }


def main() -> None:
    """Run the benchmark on the shipped scenes."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--scenes", default="apartment,home")
    parser.add_argument("--seeds", type=int, default=5)
    parser.add_argument("--json", action="store_true", help="one JSON line per scene")
    args = parser.parse_args()
    for scene in args.scenes.split(","):
        row = _bench(scene, args.seeds)
        print(json.dumps(row) if args.json else json.dumps(row, indent=2))


if __name__ == "__main__":
    main()
