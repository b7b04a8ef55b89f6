"""``dofscout render SCENE --out scene.png``: an offscreen picture, optionally a push video."""

import argparse
import sys
from pathlib import Path

from dofscout.cli.arguments import add_keep_robots, seed

__all__ = ["register"]


def register(subparsers: "argparse._SubParsersAction[argparse.ArgumentParser]") -> None:
    """Add ``render``."""
    p = subparsers.add_parser(
        "render",
        help="render a scene offscreen, objects as transparent as they are unknown",
        description="Render SCENE offscreen (MUJOCO_GL=egl, else osmesa). With --belief, each "
        "object's transparency shows its entropy (schema: dofscout.viz.belief). With --video "
        "and --object, also write a video of the flying ball pushing that object.",
    )
    p.add_argument("scene", metavar="SCENE", help="shipped scene name, .toml or .xml file")
    p.add_argument("--out", type=Path, required=True, help="image file (.png)")
    p.add_argument("--belief", type=Path, default=None, help="belief JSON file")
    p.add_argument("--video", type=Path, default=None, help="video file (.mp4 or .gif)")
    p.add_argument("--object", default=None, help="object to push in the video")
    p.add_argument("--seed", type=seed, default=0, help="random seed of the push (default 0)")
    p.add_argument("--width", type=int, default=640, help="width [pixels] (default 640)")
    p.add_argument("--height", type=int, default=480, help="height [pixels] (default 480)")
    p.add_argument("--no-shadows", action="store_true", help="draw without shadows (faster)")
    p.add_argument("--exclude", action="append", default=[], metavar="PREFIX",
                   help="drop bodies by name prefix (repeatable)")  # fmt: skip
    add_keep_robots(p)
    p.set_defaults(func=_render)


def _render(args: argparse.Namespace) -> int:
    import numpy as np  # noqa: PLC0415  (heavy imports only when the command runs)

    from dofscout.cli.preflight import (  # noqa: PLC0415
        IMAGE_SUFFIXES,
        VIDEO_SUFFIXES,
        check_output_file,
    )
    from dofscout.errors import ConfigError  # noqa: PLC0415

    if (args.video is None) != (args.object is None):
        raise ConfigError("render: --video and --object go together")
    # Outputs first: a bad path fails before the heavy imports and the work.
    check_output_file(args.out, "--out", suffixes=IMAGE_SUFFIXES)
    if args.video is not None:
        check_output_file(args.video, "--video", suffixes=VIDEO_SUFFIXES)

    from dofscout.viz import load_belief, render_push_video, render_scene  # noqa: PLC0415
    from dofscout.worlds import load_world  # noqa: PLC0415

    belief = load_belief(args.belief) if args.belief is not None else None
    world = load_world(args.scene, exclude=args.exclude, keep_robots=args.keep_robots)
    if args.object is not None:
        world.object(args.object)
    size = {"width": args.width, "height": args.height}
    render_scene(world, belief, args.out, shadows=not args.no_shadows, **size)
    print(f"{args.out}: {args.width}x{args.height}", file=sys.stderr)
    if args.video is not None:
        it = render_push_video(world, args.object, np.random.default_rng(args.seed), args.video,
                               belief=belief, **size)  # fmt: skip
        print(
            f"{args.video}: push of {args.object}, moved={str(it.moved).lower()}", file=sys.stderr
        )
    return 0
