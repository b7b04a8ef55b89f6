"""Generated scenes of any size: a grid of furnished rooms, a tenth of the objects articulated.

Each room holds :data:`OBJECTS_PER_ROOM` objects: a wall segment, a table
with two chairs, a sofa, a shelf, a box, a low table, a cabinet carcass and
one mechanism, a drawer in the cabinet or a hinged door beside the wall
(alternating by room). Mechanisms have limits and start closed at a limit or
part open (alternating by pairs of rooms); their limits, friction and mass
are drawn from the generator passed in, so one seed gives one scene. Rooms
sit on a square grid :data:`ROOM_PITCH` apart, so the scene grows by rooms
and every room is like the others.

``rooms_scene(rooms, rng)`` gives the raw scene (the TOML tables as dicts);
``write_rooms_scene`` writes it as a TOML scene file that ``load_world`` and
every command read; ``python -m dofscout.worlds.generate ROOMS OUT.toml``
does the same from the shell.
"""

from __future__ import annotations

import argparse
import math
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np

from dofscout.errors import SceneError
from dofscout.worlds.spec import SceneSpec, parse_scene_spec

__all__ = [
    "OBJECTS_PER_ROOM",
    "ROOM_PITCH",
    "articulated_count",
    "rooms_scene",
    "write_rooms_scene",
]

#: Objects in each generated room (one of them articulated).
OBJECTS_PER_ROOM = 10
#: Distance between neighbouring room centres [m].
ROOM_PITCH = 6.0
#: Rooms a generated scene may have.
MAX_ROOMS = 400

# (name, half-extents [m], centre in the room's frame [m], rgba): the static
# furniture, laid out clear of each other and of the mechanisms' sweeps.
_STATIC: tuple[
    tuple[str, tuple[float, float, float], tuple[float, float, float], tuple[float, ...]], ...
] = (
    ("wall", (0.75, 0.05, 1.05), (-1.75, 2.45, 1.05), (0.86, 0.84, 0.78, 1.0)),
    ("table", (0.6, 0.4, 0.375), (-1.2, -0.6, 0.375), (0.55, 0.42, 0.30, 1.0)),
    ("chair_a", (0.2, 0.2, 0.25), (-1.2, 0.2, 0.25), (0.40, 0.30, 0.22, 1.0)),
    ("chair_b", (0.2, 0.2, 0.25), (-1.2, -1.4, 0.25), (0.40, 0.30, 0.22, 1.0)),
    ("sofa", (0.9, 0.35, 0.3), (1.0, -1.9, 0.3), (0.30, 0.35, 0.55, 1.0)),
    ("shelf", (0.15, 0.4, 0.8), (2.1, -0.3, 0.8), (0.50, 0.38, 0.26, 1.0)),
    ("box", (0.25, 0.25, 0.25), (0.6, -0.5, 0.25), (0.30, 0.55, 0.35, 1.0)),
    ("low_table", (0.4, 0.3, 0.2), (0.9, 0.6, 0.2), (0.60, 0.50, 0.40, 1.0)),
    ("cabinet", (0.4, 0.3, 0.45), (1.6, 1.95, 0.45), (0.45, 0.45, 0.48, 1.0)),
)


def _room_origin(r: int, rooms: int) -> tuple[float, float]:
    cols = math.ceil(math.sqrt(rooms))
    return (r % cols) * ROOM_PITCH, (r // cols) * ROOM_PITCH


def _mechanism(r: int, ox: float, oy: float, rng: np.random.Generator) -> dict[str, Any]:
    closed = (r // 2) % 2 == 0
    mass = float(rng.uniform(4.0, 8.0))
    if r % 2 == 0:  # a drawer of the cabinet, sliding out along -y
        upper = float(rng.uniform(0.25, 0.35))
        return {
            "name": f"room{r:03d}_drawer",
            "shape": "box",
            "size": [0.36, 0.27, 0.18],
            "pos": [ox + 1.6, oy + 1.82, 0.5],
            "rgba": [0.75, 0.30, 0.25, 1.0],
            "kind": "prismatic",
            "axis": [0.0, -1.0, 0.0],
            "lower": 0.0,
            "upper": upper,
            "q0": 0.0 if closed else round(0.4 * upper, 4),
            "frictionloss": round(float(rng.uniform(2.0, 4.0)), 3),
            "mass": round(mass, 3),
        }
    # A door hinged at the wall's end, closed at its upper limit, opening into the room (-q).
    lower = -float(rng.uniform(1.2, 1.5))
    return {
        "name": f"room{r:03d}_door",
        "shape": "box",
        "size": [0.43, 0.02, 1.0],
        "pos": [ox - 0.55, oy + 2.45, 1.01],
        "rgba": [0.60, 0.40, 0.22, 1.0],
        "kind": "revolute",
        "axis": [0.0, 0.0, 1.0],
        "anchor": [ox - 0.98, oy + 2.45, 1.01],
        "lower": round(lower, 4),
        "upper": 0.0,
        "q0": 0.0 if closed else round(0.3 * lower, 4),
        "frictionloss": round(float(rng.uniform(0.8, 1.5)), 3),
        "mass": round(2.0 * mass, 3),
    }


def rooms_scene(rooms: int, rng: np.random.Generator) -> dict[str, Any]:
    """The raw scene (TOML tables as dicts) of ``rooms`` furnished rooms.

    Args:
        rooms: number of rooms, in [1, MAX_ROOMS]; the scene has
            ``OBJECTS_PER_ROOM × rooms`` objects, ``rooms`` of them articulated.
        rng: draws each mechanism's limits, friction and mass.

    Raises:
        SceneError: ``rooms`` out of range.
    """
    if not 1 <= rooms <= MAX_ROOMS:
        raise SceneError(f"generated scene: rooms must be in [1, {MAX_ROOMS}], got {rooms}")
    objects: list[dict[str, Any]] = []
    for r in range(rooms):
        ox, oy = _room_origin(r, rooms)
        for name, size, (x, y, z), rgba in _STATIC:
            objects.append(
                {
                    "name": f"room{r:03d}_{name}",
                    "shape": "box",
                    "size": list(size),
                    "pos": [ox + x, oy + y, z],
                    "rgba": list(rgba),
                    "kind": "static",
                }
            )
        objects.append(_mechanism(r, ox, oy, rng))
    cols = math.ceil(math.sqrt(rooms))
    rows = math.ceil(rooms / cols)
    centre = [0.5 * (cols - 1) * ROOM_PITCH, 0.5 * (rows - 1) * ROOM_PITCH, 2.6]
    return {"scene": {"name": f"rooms-{rooms}", "ball_start": centre}, "objects": objects}


def articulated_count(raw: Mapping[str, Any]) -> int:
    """Objects of a raw scene with a joint (revolute or prismatic)."""
    return sum(o.get("kind") in ("revolute", "prismatic") for o in raw["objects"])


def _toml_value(v: Any) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, int | float):
        return repr(float(v)) if isinstance(v, float) else str(v)
    if isinstance(v, str):
        return '"' + v.replace("\\", "\\\\").replace('"', '\\"') + '"'
    if isinstance(v, list | tuple):
        return "[" + ", ".join(_toml_value(x) for x in v) + "]"
    raise TypeError(f"no TOML form for {type(v).__name__}")


def scene_toml(raw: Mapping[str, Any]) -> str:
    """A raw scene (scalars, lists and one level of ``objects`` tables) as TOML text."""
    lines = ["# Generated by dofscout.worlds.generate.", "", "[scene]"]
    lines += [f"{k} = {_toml_value(v)}" for k, v in raw["scene"].items()]
    for obj in raw["objects"]:
        lines += ["", "[[objects]]"]
        lines += [f"{k} = {_toml_value(v)}" for k, v in obj.items()]
    return "\n".join(lines) + "\n"


def write_rooms_scene(path: Path, rooms: int, *, seed: int = 0) -> SceneSpec:
    """Write a scene of ``rooms`` rooms to ``path`` (TOML) and return it validated.

    Args:
        path: the ``.toml`` file to write (its directory must exist).
        rooms: see :func:`rooms_scene`.
        seed: the mechanisms' parameters.

    Raises:
        SceneError: ``rooms`` out of range, or a path that does not end in ``.toml``.
    """
    if path.suffix != ".toml":
        raise SceneError(f"{path}: a generated scene is written as .toml")
    raw = rooms_scene(rooms, np.random.default_rng(seed))
    spec = parse_scene_spec(raw, str(path))
    tmp = path.with_name(f".{path.name}.tmp")
    tmp.write_text(scene_toml(raw))
    tmp.replace(path)
    return spec


def main(argv: list[str] | None = None) -> int:
    """``python -m dofscout.worlds.generate ROOMS OUT.toml [--seed S]``."""
    parser = argparse.ArgumentParser(prog="python -m dofscout.worlds.generate")
    parser.add_argument("rooms", type=int)
    parser.add_argument("out", type=Path)
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args(argv)
    try:
        spec = write_rooms_scene(args.out, args.rooms, seed=args.seed)
    except (SceneError, OSError) as exc:
        parser.exit(2, f"error: {exc}\n")
    n_art = sum(o.kind in ("revolute", "prismatic") for o in spec.objects)
    print(f"{args.out}: {len(spec.objects)} objects, {n_art} articulated")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
