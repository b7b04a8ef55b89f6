"""``dofscout scene check PATH``: list a scene's explorable objects and their ground truth.

It also leaves a copy of the scene alone for a moment and names the parts that
move by themselves (:meth:`~dofscout.worlds.world.World.motion_at_rest`).
"""

import argparse
import json
import math
import warnings
from typing import Any

from dofscout.cli.arguments import add_keep_robots
from dofscout.errors import DofscoutWarning

__all__ = ["register"]


def register(subparsers: "argparse._SubParsersAction[argparse.ArgumentParser]") -> None:
    """Add ``scene check``."""
    scene = subparsers.add_parser("scene", help="inspect scenes")
    sub = scene.add_subparsers(dest="scene_command", required=True, metavar="SUBCOMMAND")
    check = sub.add_parser(
        "check",
        help="list every explorable object with its ground-truth joint",
        description="Read a TOML scene, a shipped scene name, or any MJCF or URDF file and list "
        "every object with its ground truth (limits and initial position q0 in radians or "
        "metres, axes in the world frame).",
    )
    check.add_argument("path", metavar="PATH", help="shipped scene name, .toml, .xml or .urdf file")
    check.add_argument(
        "--exclude", action="append", default=[], metavar="PREFIX",
        help="drop bodies whose name starts with PREFIX, with their subtrees (repeatable)",
    )  # fmt: skip
    add_keep_robots(check)
    check.add_argument("--json", action="store_true", help="print JSON instead of a table")
    check.set_defaults(func=_check)


def _num(v: float) -> float | None:
    return None if math.isnan(v) else v


def _vec(a: Any) -> list[float] | None:
    return None if a is None else [round(float(x), 6) for x in a]


def _show_vec(a: list[float] | None) -> str:
    return "-" if a is None else " ".join(f"{x:6.3f}" for x in a)


def _show_num(v: float | None) -> str:
    return "-" if v is None else f"{v:8.4g}"


def _row(gt: Any) -> dict[str, Any]:
    vec = _vec
    return {
        "name": gt.name,
        "body": gt.body,
        "kind": gt.kind,
        "joint": gt.joint_name or None,
        "axis_world": vec(gt.axis_world),
        "anchor_world": vec(gt.anchor_world),
        # JSON has no infinity: an unlimited joint reports null.
        "lower": None if math.isinf(gt.lower) else _num(gt.lower),
        "upper": None if math.isinf(gt.upper) else _num(gt.upper),
        "q0": _num(gt.q0),
        "damping": _num(gt.damping),
        "frictionloss": _num(gt.frictionloss),
        "inertia": _num(gt.inertia),
        "friction_decel": _num(gt.friction_decel),
        "stiffness": _num(gt.stiffness),
        "springref": _num(gt.springref),
        "locked_by": list(gt.locked_by) or None,
        "coupled_with": list(gt.coupled_with) or None,
        "coupled_by": list(gt.coupled_by) or None,
        # A compound part scored as its chain's dominant joint (``joint``, limits: that joint's).
        "dominant": gt.dominant or None,
    }


def _name_coupled_objects(world: Any, rows: list[dict[str, Any]]) -> None:
    """Each row's ``coupled_with`` joints as the objects they move, where an object has one."""
    owner = {world.model.joint(j).name: gt.name for gt in world.truth.values() for j in gt.joints}
    for r in rows:
        if r["coupled_with"]:
            r["coupled_with"] = [owner.get(j, j) for j in r["coupled_with"]]


def _check(args: argparse.Namespace) -> int:
    from dofscout.worlds import load_world  # noqa: PLC0415  (MuJoCo loads only when used)
    from dofscout.worlds.world import REST_CHECK_SECONDS  # noqa: PLC0415

    world = load_world(args.path, exclude=args.exclude, keep_robots=args.keep_robots)
    rows = [_row(world.truth[o.name]) for o in world.objects]
    _name_coupled_objects(world, rows)
    # Where each part that moves by itself, untouched, is after a short while (else null).
    moved = world.motion_at_rest()
    for r in rows:
        r["q_at_rest"] = _num(moved[r["name"]]) if r["name"] in moved else None
    if moved:
        named = ", ".join(f"{n} ({world.truth[n].q0:.3g} -> {q:.3g})" for n, q in moved.items())
        warnings.warn(
            f"{world.source}: parts that move by themselves in the first {REST_CHECK_SECONDS:g} s, "
            "untouched (gravity, a spring, a coupling or a contact at the initial state; q0 "
            f"is not where they rest; JSON field q_at_rest): {named}",
            DofscoutWarning,
            stacklevel=2,
        )
    if args.json:
        print(
            json.dumps(
                {"scene": world.name, "source": str(world.source), "objects": rows}, indent=2
            )
        )
        return 0
    joints = sum(r["kind"] in ("revolute", "prismatic") for r in rows)
    print(f"scene {world.name}: {len(rows)} objects, {joints} one-DOF joints")
    head = f"{'name':20s} {'body':>4s} {'kind':9s} {'axis_world':>20s} {'anchor_world':>22s} "
    tail = f"{'lower':>8s} {'upper':>8s} {'q0':>8s} {'damping':>8s} {'friction':>8s} {'decel':>7s}"
    print(head + tail)
    for r in rows:
        cells = [
            f"{r['name'][:20]:20s}",
            f"{r['body']:4d}",
            f"{r['kind']:9s}",
            f"{_show_vec(r['axis_world']):>20s}",
            f"{_show_vec(r['anchor_world']):>22s}",
            *(
                f"{_show_num(r[k]):>8s}"
                for k in ("lower", "upper", "q0", "damping", "frictionloss")
            ),
            f"{_show_num(r['friction_decel']):>7s}",
        ]
        print(" ".join(cells))
    for r in rows:
        if r["dominant"]:
            print(
                f"{r['name']} moves in the world with {r['joint']} (its chain's dominant joint): "
                f"scored as {r['dominant']} in that joint's coordinate"
            )
        if r["coupled_with"]:
            print(
                f"{r['name']} is coupled to {', '.join(r['coupled_with'])} "
                f"({', '.join(r['coupled_by'])}): moving one moves the others"
            )
    return 0
