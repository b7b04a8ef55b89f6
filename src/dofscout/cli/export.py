"""``dofscout export`` and ``dofscout twin-check``: the learned twin of a run, and its check."""

from __future__ import annotations

import argparse
import json
from pathlib import Path
from typing import Any

from dofscout.cli.arguments import seed

__all__ = ["CORRECTIONS", "register"]

_FORMATS = ("mjcf", "urdf")
#: The twin corrections, kept here so that --help needs no MuJoCo (a test checks them
#: against :data:`dofscout.export.calibrate.CORRECTIONS`).
CORRECTIONS = ("none", "bias", "refit-friction", "refit")
_CORRECTION_HELP = (
    "how learned θ becomes each joint's range, friction loss and damping: none (as learned), "
    "bias (less the soft limit's predicted shift and restitution), refit-friction (that "
    "range, the friction refitted to the run's motions in the twin's physics) or refit "
    "(friction and damping refitted; the default)"
)
_SUFFIXES = {"mjcf": (".xml", ".mjcf"), "urdf": (".urdf",)}


def register(sub: Any) -> None:
    """Add the ``export`` and ``twin-check`` sub-commands."""
    p = sub.add_parser(
        "export",
        help="write a run's scene with every object's learned joint (MJCF or URDF)",
        description="Write the explored scene of RUN_DIR (a dofscout explore --out directory) "
        "with the learned model of every object: its shapes and inertia as in the scene, a "
        "revolute or prismatic joint with the learned axis, anchor, limits and friction, static "
        "objects fixed, free ones free, unidentified ones marked.",
    )
    p.add_argument("run_dir", type=Path, metavar="RUN_DIR")
    p.add_argument("--format", default="mjcf", help=f"one of {', '.join(_FORMATS)}")
    p.add_argument("--out", type=Path, required=True, metavar="FILE")
    p.add_argument("--correction", default="refit", help=_CORRECTION_HELP)
    p.set_defaults(func=_export)

    c = sub.add_parser(
        "twin-check",
        help="replay fresh pushes on the true scene and on a run's twin, and compare",
        description="Push every object of RUN_DIR's scene N times (random surface points, the "
        "agent's force) on the true scene and on the exported twin, both from the scene's "
        "initial state, and report per object the RMS distance of the contact point's "
        "trajectories and the share of pushes predicted within the tolerances.",
    )
    c.add_argument("run_dir", type=Path, metavar="RUN_DIR")
    c.add_argument("--pushes", type=int, default=20, metavar="N", help="pushes per object")
    c.add_argument("--seed", type=seed, default=0, metavar="S")
    c.add_argument("--horizon", type=float, default=4.0, help="seconds observed per push")
    c.add_argument("--correction", default="refit", help=_CORRECTION_HELP)
    c.add_argument("--json", action="store_true", help="print JSON instead of a table")
    c.set_defaults(func=_twin_check)


def _export(args: argparse.Namespace) -> int:
    from dofscout.cli.preflight import check_output_file  # noqa: PLC0415
    from dofscout.errors import ConfigError  # noqa: PLC0415

    if args.format not in _FORMATS:
        raise ConfigError(
            f"--format: unknown format {args.format!r}; allowed: {', '.join(_FORMATS)}"
        )
    _check_correction(args.correction)
    check_output_file(args.out, "--out", suffixes=_SUFFIXES[args.format])
    from dofscout.export import write_twin  # noqa: PLC0415

    twin = write_twin(args.run_dir, args.format, args.out, correction=args.correction)
    marked = [b.name for b in twin.bodies if not b.learned.identified]
    joints = sum(b.joint in ("revolute", "prismatic") for b in twin.bodies)
    print(
        f"wrote {args.out}: {len(twin.bodies)} objects, {joints} learned joints, "
        f"{len(marked)} unidentified{': ' + ', '.join(marked) if marked else ''}"
    )
    return 0


def _check_correction(correction: str) -> None:
    from dofscout.errors import ConfigError  # noqa: PLC0415

    if correction not in CORRECTIONS:
        raise ConfigError(
            f"--correction: unknown {correction!r}; allowed: {', '.join(CORRECTIONS)}"
        )


def _cell(v: float | None, fmt: str) -> str:
    return "-" if v is None else format(v, fmt)


def _twin_check(args: argparse.Namespace) -> int:
    from dofscout.export import TwinCheckConfig, twin_check  # noqa: PLC0415

    _check_correction(args.correction)
    config = TwinCheckConfig(pushes=args.pushes, seed=args.seed, horizon=args.horizon)
    report = twin_check(args.run_dir, config, correction=args.correction)
    if args.json:
        print(json.dumps(report, indent=2))
        return 0
    cfg = report["config"]
    print(
        f"twin-check {report['scene']}: {cfg['pushes']} pushes per object, seed {cfg['seed']}, "
        f"within {100 * cfg['position_tol_m']:g} cm and {cfg['angle_tol_deg']:g}°, "
        f"correction {cfg['correction']}"
    )
    print(
        f"{'name':20s} {'truth':9s} {'twin':9s} {'ident':5s} {'by':6s} {'rms [cm]':>8s} "
        f"{'within':>6s}"
    )
    for r in report["objects"]:
        rms = None if r["rms_m"] is None else 100 * r["rms_m"]
        print(
            f"{r['name'][:20]:20s} {r['truth']:9s} {r['twin_joint']:9s} "
            f"{'yes' if r['identified'] else 'NO':5s} {r['identified_by']:6s} {_cell(rms, '8.2f')} "
            f"{_cell(r['within_share'], '6.2f')}"
        )
    med = report["median_rms_m"]
    print(
        f"median RMS over identified doors and drawers: "
        f"{'-' if med is None else f'{100 * med:.2f} cm'} "
        f"({', '.join(report['identified_one_dof']) or 'none'})"
    )
    left_out = report["one_dof_not_scored"]
    print(f"true doors and drawers left out: {', '.join(left_out) if left_out else 'none'}")
    missing = [r["name"] for r in report["unidentified"]]
    print(f"unidentified: {', '.join(missing) if missing else 'none'}")
    return 0
