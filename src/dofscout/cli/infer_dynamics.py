"""``dofscout infer-dynamics``: joint limits and friction from one series q(t).

FILE holds one value a line (q, sampled every ``--dt``) or two (``t q``);
blank lines and ``#`` comments are skipped, ``nan`` marks a missing sample.
With times, samples are placed on the grid of ``dt`` (from ``--dt`` or the
median spacing) and gaps become missing samples.
"""

from __future__ import annotations

import argparse
import json
import math
from pathlib import Path
from typing import Any

import numpy as np

from dofscout.cli.arguments import seed
from dofscout.errors import ConfigError, InferenceError

__all__ = ["read_series", "register"]


def register(sub: Any) -> None:
    """Add the ``infer-dynamics`` sub-command."""
    p = sub.add_parser(
        "infer-dynamics",
        help="infer joint limits and friction from a series q(t) (paper Sec. VI-B, Fig. 5)",
        description=__doc__,
    )
    p.add_argument("file", type=Path, help="series: one value a line, or 't q'")
    p.add_argument("--dt", type=float, default=None, help="sample interval [s]")
    p.add_argument("--json", action="store_true", help="print the summary as JSON")
    p.add_argument("--plot", type=Path, default=None, metavar="PNG", help="draw Fig. 5 to PNG")
    p.add_argument("--truth", type=Path, default=None, help="noise-free series, same format")
    p.add_argument("--samples", type=int, default=None, help="posterior samples to keep")
    p.add_argument("--seed", type=seed, default=0)
    p.add_argument(
        "--noise-max", type=float, default=None, metavar="SD",
        help="upper bound of the uniform prior on the noise sd [rad or m] (default 0.1)",
    )  # fmt: skip
    p.set_defaults(func=_run)


def read_series(path: Path, dt: float | None) -> tuple[np.ndarray, float]:
    """Read a series file; returns (q on a uniform grid, NaN = missing; dt [s]).

    Raises:
        InferenceError: unreadable file, malformed lines, times off the grid, or
            a ``dt`` that is not a finite number > 0.
    """
    if dt is not None and not (math.isfinite(dt) and dt > 0):
        raise InferenceError(f"{path}: dt must be a finite number > 0 [s], got {dt}")
    try:
        text = path.read_text()
    except (OSError, UnicodeDecodeError) as exc:
        raise InferenceError(f"{path}: cannot read ({exc.__class__.__name__})") from None
    rows: list[list[float]] = []
    for number, line in enumerate(text.splitlines(), start=1):
        body = line.split("#", 1)[0].replace(",", " ").split()
        if not body:
            continue
        try:
            values = [float(v) for v in body]
        except ValueError:
            raise InferenceError(
                f"{path}:{number}: expected 1 or 2 numbers ('q' or 't q'), got {line.strip()!r}"
            ) from None
        if len(values) not in (1, 2) or (rows and len(values) != len(rows[0])):
            raise InferenceError(
                f"{path}:{number}: every line needs the same 1 or 2 columns ('q' or 't q')"
            )
        rows.append(values)
    if not rows:
        raise InferenceError(f"{path}: no samples")
    data = np.asarray(rows)
    if data.shape[1] == 1:
        if dt is None:
            raise InferenceError(f"{path}: one column (q) needs --dt [s]")
        return data[:, 0], dt
    return _on_grid(path, data[:, 0], data[:, 1], dt)


def _on_grid(
    path: Path, t: np.ndarray, q: np.ndarray, dt: float | None
) -> tuple[np.ndarray, float]:
    if not np.all(np.isfinite(t)) or np.any(np.diff(t) <= 0):
        raise InferenceError(f"{path}: column t must be finite and strictly increasing")
    if dt is None:
        if t.size < 2:
            raise InferenceError(f"{path}: one sample gives no dt; pass --dt")
        dt = float(np.median(np.diff(t)))
    k = (t - t[0]) / dt
    idx = np.rint(k).astype(int)
    if np.any(np.abs(k - idx) > 0.25) or np.any(np.diff(idx) == 0):
        raise InferenceError(f"{path}: the times are not on a grid of dt = {dt:g} s")
    grid = np.full(idx[-1] + 1, np.nan)
    grid[idx] = q
    return grid, dt


def _summary(posterior: Any) -> dict[str, Any]:
    out: dict[str, Any] = {}
    for key, j in (("F", 2), ("L", 0), ("U", 1)):
        out[key] = {
            "mean": float(posterior.mean[j]),
            "sd": float(posterior.sd[j]),
            "q05": float(posterior.quantiles[0, j]),
            "q95": float(posterior.quantiles[-1, j]),
        }
    out["ess_min"] = posterior.ess_min
    out["acceptance"] = posterior.acceptance
    out["r_hat"] = posterior.r_hat
    out["limit_hit_prob"] = {
        "L": float(posterior.limit_hit_prob[0]),
        "U": float(posterior.limit_hit_prob[1]),
    }
    out["n_obs"] = posterior.n_obs
    out["samples"] = int(posterior.samples.shape[0])
    out["seconds"] = posterior.seconds
    # Which sampler answered (``seen_range:<reason>``: the model could not be
    # trusted with the series) and the viscous damping rate read [1/s].
    out["sampler"] = posterior.sampler
    out["damping"] = {"mean": float(posterior.damping), "sd": float(posterior.damping_sd)}
    return out


def _run(args: argparse.Namespace) -> int:
    from dataclasses import replace  # noqa: PLC0415

    from dofscout.cli.preflight import PLOT_SUFFIXES, check_output_file  # noqa: PLC0415

    # Outputs first: a bad path fails before the heavy imports and the work.
    if args.plot is not None:
        check_output_file(args.plot, "--plot", suffixes=PLOT_SUFFIXES)

    from dofscout.dynamics import InferenceConfig, infer  # noqa: PLC0415

    if args.dt is not None and not (math.isfinite(args.dt) and args.dt > 0):
        raise ConfigError(f"--dt: must be a finite number > 0 [s], got {args.dt}")
    q, dt = read_series(args.file, args.dt)
    truth = None if args.truth is None else read_series(args.truth, dt)[0]
    config = InferenceConfig()
    if args.noise_max is not None:
        low = config.noise_sd_range[0]
        if not (math.isfinite(args.noise_max) and args.noise_max > low):
            raise ConfigError(
                f"--noise-max: must be a finite number > {low:g}, got {args.noise_max}"
            )
        config = replace(config, noise_sd_range=(low, float(args.noise_max)))
    if args.samples is not None:
        if args.samples < 100:
            raise ConfigError(f"--samples: need at least 100, got {args.samples}")
        config = replace(config, n_draws=args.samples)
    posterior = infer(q, dt, rng=np.random.default_rng(args.seed), config=config)
    summary = _summary(posterior)
    if args.plot is not None:
        from dofscout.dynamics.plots import save_fit_figure  # noqa: PLC0415

        finite = np.flatnonzero(np.isfinite(q))
        # The fit starts at the first finite sample; trim the same way.
        save_fit_figure(args.plot, q[finite[0] : finite[-1] + 1], posterior, truth=truth)
    if args.json:
        print(json.dumps(summary))
    else:
        print(f"{'':3} {'mean':>9} {'sd':>9} {'q05':>9} {'q95':>9}")
        for key in ("L", "U", "F"):
            s = summary[key]
            print(f"{key:3} {s['mean']:9.4f} {s['sd']:9.4f} {s['q05']:9.4f} {s['q95']:9.4f}")
        print(
            f"ess_min {summary['ess_min']:.0f}  acceptance {summary['acceptance']:.2f}  "
            f"r_hat {summary['r_hat']:.3f}  {summary['seconds']:.2f} s  {summary['sampler']}"
        )
        if summary["damping"]["mean"] > 0.0:
            d = summary["damping"]
            print(f"damping {d['mean']:.2f} ± {d['sd']:.2f} /s")
        if args.plot is not None:
            print(f"figure: {args.plot}")
    return 0
