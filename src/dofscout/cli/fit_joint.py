"""``dofscout fit-joint FILE``: joint type, axis and range of a pose trajectory."""

import argparse
import json
import math
from pathlib import Path
from typing import Any

from dofscout.cli.arguments import seed

__all__ = ["register"]

# The noise sds a fit can use [m or rad]: beyond them its likelihoods overflow.
_SIGMA_MIN, _SIGMA_MAX = 1e-9, 1e3
# The fewest usable poses a fit with an estimated noise reads (see the handler).
_LEAST_POSES_AUTO = 4


def register(subparsers: Any) -> None:
    """Add the ``fit-joint`` command to the CLI's sub-parsers."""
    p = subparsers.add_parser(
        "fit-joint",
        help="fit rigid / prismatic / revolute / free models to a pose trajectory file",
        description=(
            "Read one pose a line (3: x y z, 4: t x y z, 7: x y z qx qy qz qw, "
            "8: t x y z qx qy qz qw; or any columns under a header line naming "
            "t, x, y, z, qx, qy, qz, qw, units such as 'x [mm]' converted; '#' lines "
            "are comments) and report the joint "
            "type (rigid, prismatic, revolute or free), its axis and the observed range. "
            "The noise is estimated from the track unless --sigma-pos/--sigma-ori fix it."
        ),
    )
    p.add_argument("file", metavar="FILE", help="trajectory file, e.g. written by `dofscout push`")
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.add_argument(
        "--sigma-pos", type=_sigma, default="auto",
        help="position noise per axis [m], or 'auto' to estimate it from the track (auto)",
    )  # fmt: skip
    p.add_argument(
        "--sigma-ori", type=_sigma, default="auto",
        help="orientation noise per axis [rad], or 'auto' (auto)",
    )  # fmt: skip
    p.add_argument(
        "--ignore-orientation", action="store_true", help="fit positions only, even if present"
    )
    p.add_argument("--seed", type=seed, default=0, help="seed of the sample consensus (0)")
    p.add_argument(
        "--q-out",
        type=Path,
        default=None,
        metavar="FILE",
        help="write the chosen model's joint coordinate as 't q' lines (what infer-dynamics reads)",
    )
    p.add_argument(
        "--q-from",
        type=float,
        default=0.0,
        metavar="T",
        help="with --q-out: only samples at t >= T, e.g. the push duration [s] (0)",
    )
    p.set_defaults(func=handler)


def _sigma(text: str) -> float | str:
    """``auto`` or a number (validated by the library, which names the field)."""
    if text == "auto":
        return text
    try:
        return float(text)
    except ValueError as exc:
        raise argparse.ArgumentTypeError(f"{text!r}: must be a number [m or rad] or auto") from exc


def handler(args: argparse.Namespace) -> int:
    """Run the command; returns the exit code."""
    import numpy as np  # noqa: PLC0415 - heavy imports stay out of `dofscout --help`

    from dofscout.cli.preflight import check_output_file  # noqa: PLC0415
    from dofscout.errors import ConfigError, TrajectoryError  # noqa: PLC0415
    from dofscout.perception import (  # noqa: PLC0415 - lazy, as above
        PrismaticModel,
        RevoluteModel,
        fit,
        load_trajectory,
    )

    for option, value, unit in (("--sigma-pos", args.sigma_pos, "m"),
                                ("--sigma-ori", args.sigma_ori, "rad")):  # fmt: skip
        if value != "auto" and not _SIGMA_MIN <= value <= _SIGMA_MAX:
            raise ConfigError(
                f"{option}: must lie in [{_SIGMA_MIN:g}, {_SIGMA_MAX:g}] {unit}, got {value}"
            )
    if not math.isfinite(args.q_from):
        raise ConfigError(f"--q-from: must be a finite time [s], got {args.q_from}")
    if args.q_out is not None:
        check_output_file(args.q_out, "--q-out")
    traj = load_trajectory(args.file)
    quat = None if args.ignore_orientation else traj.quat_world
    result = fit(
        traj.p_world,
        quat,
        sigma_pos=args.sigma_pos,
        sigma_ori=args.sigma_ori,
        rng=np.random.default_rng(args.seed),
        t=traj.t,
    )
    estimated = [option for option, value, used in (
        ("--sigma-pos", args.sigma_pos, True), ("--sigma-ori", args.sigma_ori, quat is not None),
    ) if value == "auto" and used]  # fmt: skip
    if result.n < _LEAST_POSES_AUTO and estimated:
        # three points lie on a circle exactly: with the noise estimated
        # from them, any three poses would read as a door with certainty
        raise TrajectoryError(
            f"{args.file}: {result.n} usable poses; at least {_LEAST_POSES_AUTO} are needed "
            f"with the noise estimated (or give {' and '.join(estimated)})"
        )
    out: dict[str, Any] = {
        "type": result.joint_type,
        "probabilities": result.probabilities,
        "bic": result.bic,
        "axis": None,
        "limits": list(result.q_range),
        "rms": result.residual_rms,
        "outlier_ratio": result.outlier_ratio,
        "n": result.n,
    }
    if args.q_out is not None:
        _write_q(args.q_out, traj.t, result.q, args.q_from)
    model = result.model
    if isinstance(model, PrismaticModel):
        out["axis"] = model.direction.tolist()
        out["origin"] = model.origin.tolist()
    elif isinstance(model, RevoluteModel):
        out["axis"] = model.axis.tolist()
        out["center"] = model.center.tolist()
        out["radius"] = model.radius
    else:
        out["limits"] = [0.0, 0.0]
    if args.json:
        print(json.dumps(_finite(out)))
        return 0
    unit = "rad" if result.joint_type == "revolute" else "m"
    print(f"type: {out['type']}  (n = {out['n']})")
    print("probabilities: " + "  ".join(f"{k} {v:.3f}" for k, v in result.probabilities.items()))
    print("bic: " + "  ".join(f"{k} {v:.1f}" for k, v in result.bic.items()))
    if out["axis"] is not None:
        print("axis: " + " ".join(f"{x:+.4f}" for x in out["axis"]))
        key = "center" if "center" in out else "origin"
        print(f"{key}: " + " ".join(f"{x:+.4f}" for x in out[key]) + " m")
        if "radius" in out:
            print(f"radius: {out['radius']:.4f} m")
        print(f"limits: {out['limits'][0]:+.4f} .. {out['limits'][1]:+.4f} {unit}")
    print(f"rms: {out['rms'] * 1e3:.2f} mm  outlier ratio: {out['outlier_ratio']:.3f}")
    return 0


def _write_q(path: Path, t: Any, q: Any, t_from: float) -> None:
    """Write 't q' lines (or 'q' lines without times) atomically."""
    import numpy as np  # noqa: PLC0415

    keep = np.isfinite(q)
    if t is not None:
        keep &= t >= t_from
        rows = np.column_stack([t[keep] - t_from, q[keep]])
        header = f"t q  (joint coordinate; t from {t_from:g} s of the input)"
    else:
        rows = q[keep][:, None]
        header = "q  (joint coordinate, one sample a line)"
    tmp = path.with_name(f".{path.name}.tmp")
    np.savetxt(tmp, rows, fmt="%.7f", header=header)
    tmp.replace(path)


def _finite(value: Any) -> Any:
    """JSON has no inf/NaN: write them as null."""
    if isinstance(value, float):
        return value if math.isfinite(value) else None
    if isinstance(value, dict):
        return {k: _finite(v) for k, v in value.items()}
    if isinstance(value, list):
        return [_finite(v) for v in value]
    return value
