"""Physics and rendering speed of the apartment scene.

Prints one JSON line with --json:
``{"scene": "apartment", "realtime_factor": ..., "frame_ms_shadows": ...,
"frame_ms_no_shadows": ...}``: simulated seconds per wall second over whole
pushes (travel, push, free slide and observation sampling, each object of the
scene pushed in turn; target >= 100), and milliseconds per 640x480 offscreen
frame (targets on a CPU: <= 100 with shadows, <= 30 without).
"""

import argparse
import json
import os
import time

os.environ.setdefault("MUJOCO_GL", "egl")

import numpy as np  # noqa: E402

from dofscout.agents import FlyingBall, StraightMover, push  # noqa: E402
from dofscout.viz import make_renderer, render_frame  # noqa: E402
from dofscout.worlds import load_world  # noqa: E402


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--json", action="store_true", help="print one JSON line")
    parser.add_argument("--rounds", type=int, default=3, help="pushes per object")
    parser.add_argument("--frames", type=int, default=30, help="frames timed per setting")
    args = parser.parse_args()

    world = load_world("apartment")
    rng = np.random.default_rng(0)
    # The physics figure: a whole push (approach, force, free slide, sampling)
    # with straight ball legs; the planned figure adds the OMPL planner's
    # wall time for every move of the ball (the default of ``push``).
    straight = FlyingBall(world, mover=StraightMover())
    factors = {}
    for label, ball in (("realtime_factor", straight), ("realtime_factor_planned", None)):
        push(world, world.names[0], rng, ball=ball)  # warm-up
        sim, wall = 0.0, 0.0
        for _ in range(args.rounds):
            world.reset()
            for name in world.names:
                t0 = time.perf_counter()
                it = push(world, name, rng, ball=ball)
                wall += time.perf_counter() - t0
                sim += it.sim_seconds
        factors[label] = round(sim / wall, 1)
    frame_ms = {}
    with make_renderer(world, 640, 480) as renderer:
        for shadows in (True, False):
            render_frame(renderer, world, shadows=shadows)  # warm-up
            t0 = time.perf_counter()
            for _ in range(args.frames):
                render_frame(renderer, world, shadows=shadows)
            frame_ms[shadows] = 1000 * (time.perf_counter() - t0) / args.frames
    result = {
        "scene": "apartment",
        **factors,
        "frame_ms_shadows": round(frame_ms[True], 1),
        "frame_ms_no_shadows": round(frame_ms[False], 1),
    }
    if args.json:
        print(json.dumps(result))
    else:
        for k, v in result.items():
            print(f"{k:22s} {v}")


if __name__ == "__main__":
    main()
