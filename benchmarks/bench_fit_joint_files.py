"""``dofscout fit-joint FILE --json`` on files that mimic real recorded furniture tracks.

The project is judged on real tracked-marker recordings of doors and drawers
(positions only, three columns, 80–110 poses). This benchmark writes a set of
files of that kind, runs the CLI on each at its default settings (in
process, through ``dofscout.cli.main``, so the code path is the command's)
and reports type accuracy, confident errors (P > 0.9 on a wrong type), the
Brier score and log loss of the type probabilities, by kind and overall.

Each track (``--n`` of them, about 65 % doors), drawn from ``--seed``:

- a door: marker radius 0.2–0.6 m, an arc of 20–110°; a drawer: a stroke of
  10–45 cm; 80–110 poses; the push eased, with pauses before and after, out
  and back, or jerky (the sampling rate varies with it: the same motion
  takes more or fewer of the poses);
- a smooth warp of the sensor's space (a bend along one direction, a lens's
  radial distortion about a sensor 1–2 m away, or a random quadratic field)
  that bows a straight 45 cm segment through the track by 3–8 mm (a shorter
  track bows less, as under any smooth warp; for a third of the tracks the
  warp is scaled on the track's own extent instead, at least 20 cm, which is
  harsher on short strokes);
- AR(1) noise of 1–3 mm with lag-1 correlation 0.8–0.96 per pose, plus
  0–0.5 mm white noise;
- for 30 %, the marker 2–5 cm off the moving body, which wobbles by
  0.5–1.5°; for 25 %, a dropout (5–15 % of the poses missing, as missing
  rows or as NaN rows); for 20 %, 1–3 outlier poses 2–8 cm off.

A trial is *identifiable* by the rule of ``bench_articulation.py --real-like``
with the bow this track's warp gives its own chord: a drawer when the circle
through its bowed track would have a radius over 2 m, a door when its sagitta
exceeds three times bow plus noise.

Usage: ``python benchmarks/bench_fit_joint_files.py --json [--dir DIR] [--seed S]``
(``--keep`` leaves the files and a ``truth.json`` in DIR).
"""

import argparse
import contextlib
import io
import json
import os
import tempfile
import time
from pathlib import Path

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import numpy as np  # noqa: E402 - after the thread setting
from bench_articulation import _ar1_times, _max_bow, _profile  # noqa: E402

from dofscout.cli import main as cli_main  # noqa: E402
from dofscout.perception.rotations import (  # noqa: E402
    cross,
    quat_from_axis_angle,
    quat_multiply,
)
from dofscout.perception.synthetic import random_unit  # noqa: E402

KINDS = ("rigid", "prismatic", "revolute", "free")


def _warp_field(rng, centre, along, ref_len, mag):
    """A smooth warp of space (a callable on (m, 3) points) bowing a ref_len line by mag."""
    line = centre + np.linspace(-0.5, 0.5, 60)[:, None] * ref_len * along
    shape = rng.choice(["bend", "radial", "field"])
    if shape == "bend":
        normal = cross(along, random_unit(rng))
        normal /= np.linalg.norm(normal)
        axis = along + 0.3 * random_unit(rng)
        axis /= np.linalg.norm(axis)

        def raw(x):
            u = (x - centre) @ axis
            return x + (u * u)[:, None] * normal

    elif shape == "radial":
        eye = centre + rng.uniform(1.0, 2.0) * random_unit(rng)

        def raw(x):
            d = x - eye
            return eye + d * (1.0 + np.sum(d * d, axis=1))[:, None]

    else:
        a = rng.normal(size=(3, 3, 3))

        def raw(x):
            d = x - centre
            return x + np.einsum("ijk,nj,nk->ni", a, d, d)

    # the field's bow of the line, measured small (where it is linear in the field's scale)
    step = raw(line) - line
    eps = 1e-4 / max(float(np.max(np.linalg.norm(step, axis=1))), 1e-15)
    k = mag * eps / max(_max_bow(line + eps * step), 1e-15)
    return lambda x: x + k * (raw(x) - x)


def _marker_off_the_body(rng, p, q, axis):
    """Positions p, the marker 2-5 cm off the body, which wobbles 0.5-1.5° (q: a door's angle)."""
    n = p.shape[0]
    wob = np.deg2rad(rng.uniform(0.5, 1.5)) * np.sin(
        2 * np.pi * rng.uniform(1, 3) * np.linspace(0, 1, n) + rng.uniform(0, 2 * np.pi)
    )
    turn = quat_from_axis_angle(np.broadcast_to(random_unit(rng), (n, 3)), wob)
    if q is not None:
        turn = quat_multiply(quat_from_axis_angle(np.broadcast_to(axis, (n, 3)), q), turn)
    off = np.concatenate([rng.uniform(0.02, 0.05) * random_unit(rng), [0.0]])
    conj = np.array([-1.0, -1.0, -1.0, 1.0])
    moved = quat_multiply(quat_multiply(turn, np.broadcast_to(off, (n, 4))), turn * conj)
    return p + moved[:, :3] - moved[0, :3]


def _outliers_and_dropout(rng, p):
    """(p, outlier count, dropout kind): 20 %: 1-3 poses 2-8 cm off; 25 %: 5-15 % missing."""
    n = p.shape[0]
    outliers = 0
    if rng.random() < 0.2:
        outliers = int(rng.integers(1, 4))
        idx = rng.choice(n, outliers, replace=False)
        p[idx] += rng.uniform(0.02, 0.08, (outliers, 1)) * np.array(
            [random_unit(rng) for _ in range(outliers)]
        )
    dropout = None
    if rng.random() < 0.25:
        m = int(n * rng.uniform(0.05, 0.15))
        start = int(rng.integers(1, n - m - 1))
        dropout = "nan" if rng.random() < 0.5 else "missing"
        if dropout == "nan":
            p[start : start + m] = np.nan
        else:
            p = np.delete(p, np.s_[start : start + m], axis=0)
    return p, outliers, dropout


def make_track(rng, kind):  # noqa: PLR0914 - one track, read top to bottom
    """(positions (n, 3) with NaN rows possible, truth dict) of one track."""
    n = int(rng.integers(80, 111))
    profile = rng.choice(["ease", "pauses", "outback", "jerky"], p=[0.4, 0.3, 0.15, 0.15])
    s = _profile(rng, n, str(profile))
    axis, point = random_unit(rng), rng.uniform(-1.0, 1.0, 3)
    if kind == "prismatic":
        stroke, radius = float(rng.uniform(0.10, 0.45)), None
        q = stroke * s
        p = point + q[:, None] * axis
        chord = stroke
    else:
        stroke, radius = float(np.deg2rad(rng.uniform(20.0, 110.0))), float(rng.uniform(0.2, 0.6))
        q = stroke * s
        u = cross(axis, random_unit(rng))
        u /= np.linalg.norm(u)
        p = point + radius * (np.cos(q)[:, None] * u + np.sin(q)[:, None] * cross(axis, u))
        chord = 2.0 * radius * np.sin(0.5 * stroke)
    offset = rng.random() < 0.3
    if offset:
        p = _marker_off_the_body(rng, p, q if kind == "revolute" else None, axis)
    centre = p.mean(axis=0)
    along = np.linalg.svd(p - centre, full_matrices=False)[2][0]
    own = rng.random() < 1.0 / 3.0
    mag = float(rng.uniform(0.003, 0.008))
    warp = _warp_field(rng, centre, along, max(chord, 0.2) if own else 0.45, mag)
    chord_line = centre + np.linspace(-0.5, 0.5, 60)[:, None] * chord * along
    bow = _max_bow(warp(chord_line))  # what the warp does to this track's chord
    p = warp(p)
    sigma, rho = float(rng.uniform(0.001, 0.003)), float(rng.uniform(0.8, 0.96))
    p = p + _ar1_times(rng, np.arange(n, dtype=float), sigma, rho)
    p = p + rng.normal(scale=rng.uniform(0.0, 0.0005), size=p.shape)
    p, outliers, dropout = _outliers_and_dropout(rng, p)
    if kind == "prismatic":
        ident = stroke**2 / (8.0 * (bow + 2.0 * sigma)) > 2.0
    else:
        ident = radius * (1.0 - np.cos(0.5 * stroke)) > 3.0 * (bow + sigma)
    truth = {
        "kind": kind, "n": n, "stroke": stroke, "radius": radius, "profile": str(profile),
        "warp_mm_45cm_or_own": mag * 1e3, "warp_scaled_on_own_extent": bool(own),
        "bow_mm": bow * 1e3, "sigma_mm": sigma * 1e3, "rho": rho, "marker_offset": bool(offset),
        "outliers": outliers, "dropout": dropout, "identifiable": bool(ident),
    }  # fmt: skip
    return p, truth


def write_set(directory, n, seed):
    """Write n track files and truth.json into directory; returns the truth list."""
    rng = np.random.default_rng(seed)
    kinds = ["revolute"] * round(0.65 * n) + ["prismatic"] * (n - round(0.65 * n))
    rng.shuffle(kinds)
    truths = []
    for i, kind in enumerate(kinds):
        p, truth = make_track(rng, kind)
        path = Path(directory) / f"track_{i:03d}.txt"
        sep = "," if i % 3 == 2 else " "
        head = "# x y z [m], tracked marker\n" if i % 2 else ""
        body = "\n".join(sep.join(f"{v:.6f}" for v in row) for row in p)
        path.write_text(head + body + "\n", encoding="utf-8")
        truths.append(truth | {"file": path.name})
    (Path(directory) / "truth.json").write_text(json.dumps(truths, indent=1), encoding="utf-8")
    return truths


def run_cli(path):
    """``dofscout fit-joint PATH --json`` in process: (exit code, parsed output or None, s)."""
    out, err = io.StringIO(), io.StringIO()
    t0 = time.process_time()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        code = cli_main(["fit-joint", str(path), "--json"])
    cpu = time.process_time() - t0
    return code, (json.loads(out.getvalue()) if code == 0 else None), cpu


def summarise(rows, label):
    """One JSON-able summary of (truth, output) rows."""
    hits = [r["type"] == r["kind"] for r in rows]
    ident = [h for h, r in zip(hits, rows, strict=True) if r["identifiable"]]
    brier = [sum((r["p"][k] - (k == r["kind"])) ** 2 for k in KINDS) for r in rows]
    ll = [-np.log(max(r["p"][r["kind"]], 1e-12)) for r in rows]
    confident = [r for r in rows if r["type"] != r["kind"] and max(r["p"].values()) > 0.9]
    return {
        "set": label, "tracks": len(rows), "type_accuracy": float(np.mean(hits)),
        "identifiable": len(ident),
        "type_accuracy_identifiable": float(np.mean(ident)) if ident else None,
        "confident_errors": len(confident), "brier": float(np.mean(brier)),
        "log_loss": float(np.mean(ll)),
    }  # fmt: skip


def main():
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--json", action="store_true", help="print JSON lines")
    ap.add_argument("--n", type=int, default=100, help="tracks (100)")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--dir", type=Path, default=None, help="where to write the files (a temp dir)")
    ap.add_argument("--keep", action="store_true", help="keep the files (with --dir)")
    ap.add_argument("--per-track", action="store_true", help="also print one line per track")
    args = ap.parse_args()
    with contextlib.ExitStack() as stack:
        directory = args.dir
        if directory is None or not args.keep:
            directory = Path(stack.enter_context(tempfile.TemporaryDirectory(dir=args.dir)))
        directory.mkdir(parents=True, exist_ok=True)
        truths = write_set(directory, args.n, args.seed)
        run_cli(Path(directory) / truths[0]["file"])  # compile (or load) the kernels untimed
        rows, cpu = [], 0.0
        for truth in truths:
            code, out, sec = run_cli(Path(directory) / truth["file"])
            cpu += sec
            if out is None:
                raise SystemExit(f"{truth['file']}: fit-joint exited {code}")
            row = truth | {"type": out["type"], "p": out["probabilities"]}
            rows.append(row)
            if args.per_track:
                print(json.dumps(row) if args.json else row, flush=True)
    summaries = [summarise(rows, "all")]
    for kind in ("revolute", "prismatic"):
        summaries.append(summarise([r for r in rows if r["kind"] == kind], kind))
    summaries[0] |= {"seed": args.seed, "ms_per_file": 1e3 * cpu / len(rows)}
    for s in summaries:
        print(json.dumps(s) if args.json else s, flush=True)


if __name__ == "__main__":
    main()
