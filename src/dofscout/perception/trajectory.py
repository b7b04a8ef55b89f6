"""Pose trajectories: reading text files and validating arrays.

A trajectory file holds one pose a line, whitespace- or comma-separated, in
one of four layouts (``#`` lines are comments, blank lines are skipped):

=======  ===========================
columns  meaning
=======  ===========================
3        x y z
4        t x y z
7        x y z qx qy qz qw
8        t x y z qx qy qz qw
=======  ===========================

Positions in metres, times in seconds, quaternions scalar last — what
``dofscout push`` writes. Fields may be separated by spaces, tabs, commas or
semicolons.

A header line (the first line, all of it non-numeric, or a ``#`` comment line
right before the data) that names the columns picks them by name, in any
order, with other columns ignored: ``t``/``time``/``timestamp``, ``x y z``
(also ``px``, ``pos_x``, ``position.x``, …) and ``qx qy qz qw`` (also
``quat_x``, ``orientation.x``, …). A unit in the name (``x [mm]``, ``x_cm``,
``time_ms``, ``t (ns)``) is converted to metres and seconds. A header that
names no ``x y z`` is skipped and the layout taken from the width.
"""

import re
import warnings
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

from dofscout.errors import DofscoutWarning, TrajectoryError

__all__ = ["MAX_POSITION", "Trajectory", "TrajectoryWarning", "clean_poses", "load_trajectory"]

FloatArray = NDArray[np.float64]
BoolArray = NDArray[np.bool_]

_LAYOUTS: dict[int, tuple[bool, bool]] = {3: (False, False), 4: (True, False), 7: (False, True)}
_LAYOUTS[8] = (True, True)
_SPLIT = re.compile(r"[,;\s]+")
_BRACKET = re.compile(r"\s*[\[(]\s*([^\])\s]*)\s*[\])]")  # "x [mm]" → "x[mm]": one field
_UNIT = re.compile(r"^(.*?)[\s_]*(?:[\[(]\s*([a-zµ]+)\s*[\])]|_(m|cm|mm|s|ms|us|ns))$")
_POSITION = re.compile(r"^(?:p|pos|position|translation|trans)?[_.\- ]?([xyz])$")
_QUATERNION = re.compile(r"^(?:q|quat|quaternion|orientation|rotation|rot)[_.\- ]?([xyzw])$")
_TIME = ("t", "time", "timestamp", "stamp", "sec", "secs", "seconds")
_LENGTH_UNITS = {"m": 1.0, "cm": 1e-2, "mm": 1e-3}
_TIME_UNITS = {"s": 1.0, "sec": 1.0, "ms": 1e-3, "us": 1e-6, "µs": 1e-6, "ns": 1e-9}

#: The farthest a usable position lies from the origin, per axis [m]: a room, not a number
#: whose square overflows in the fits.
MAX_POSITION = 1e6


class TrajectoryWarning(DofscoutWarning):
    """Poses that were dropped or repaired on the way in (NaN rows, for example)."""


@dataclass(frozen=True)
class Trajectory:
    """Poses read from a file.

    Attributes:
        t: shape (n,), sample times [s], or ``None`` when the file has none.
        p_world: shape (n, 3), positions [m]; rows may hold NaN.
        quat_world: shape (n, 4), orientations scalar last, or ``None``.
        source: where the poses came from (a path, for messages).
    """

    t: FloatArray | None
    p_world: FloatArray
    quat_world: FloatArray | None
    source: str = "<array>"


def load_trajectory(path: str | Path) -> Trajectory:
    """Read a trajectory file (layouts in the module docstring).

    Args:
        path: the file.

    Returns:
        The poses as read; NaN entries are kept (``fit`` drops those rows).

    Raises:
        TrajectoryError: the file is missing, unreadable, empty, has a
            non-numeric field or rows of different or unsupported widths.
    """
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as exc:
        raise TrajectoryError(f"{path}: cannot read trajectory file ({exc})") from exc
    rows, width, header = _rows(text, path)
    data = np.asarray(rows, dtype=np.float64)
    named = _columns(header, width)
    if named is None:
        has_t, has_quat = _LAYOUTS[width]
        col = 1 if has_t else 0
        t = data[:, 0].copy() if has_t else None
        p_world = data[:, col : col + 3].copy()
        quat_world = data[:, col + 3 : col + 7].copy() if has_quat else None
    else:
        (t_col, t_scale), pos, p_scale, quat_cols = named
        t = None if t_col is None else data[:, t_col] * t_scale
        p_world = data[:, pos] * p_scale
        quat_world = None if quat_cols is None else data[:, quat_cols].copy()
    _warn_of_millimetres(p_world, path)
    return Trajectory(t=t, p_world=p_world, quat_world=quat_world, source=str(path))


#: A track whose positions span more than this [m] is no part of a room moving:
#: most likely millimetres read as metres.
MAX_PLAUSIBLE_SPAN = 20.0


def _warn_of_millimetres(p_world: FloatArray, path: Path) -> None:
    """Warn where the positions span more than a room: units other than metres.

    The fit's priors are metric (a warp's scale, a door's plausible radius):
    a 40 cm drawer stroke written in millimetres, read as 400 m, came out a
    free body at P = 1.0.
    """
    finite = p_world[np.all(np.isfinite(p_world), axis=1)]
    if finite.shape[0] < 2:
        return
    span = float(np.max(np.ptp(finite, axis=0)))
    if span > MAX_PLAUSIBLE_SPAN:
        warnings.warn(
            f"{path}: the positions span {span:.4g} m, more than a room's part moves; "
            "positions are read in metres: for millimetres, name them in a header "
            "line ('t x [mm] y [mm] z [mm]')",
            TrajectoryWarning,
            stacklevel=3,
        )


def _rows(text: str, path: Path) -> tuple[list[list[float]], int, list[str] | None]:
    """The numeric rows of a trajectory file, their width and the header naming them, if any."""
    rows: list[list[float]] = []
    width = 0
    header: list[str] | None = None
    comment: list[str] | None = None
    for lineno, raw in enumerate(text.lstrip("\ufeff").splitlines(), start=1):
        line = raw.strip()
        if not line:
            continue
        if line.startswith("#"):
            if not rows:
                comment = _header_fields(line.lstrip("#"))
            continue
        fields = [f for f in _SPLIT.split(line) if f]
        if not rows and header is None and fields and not any(map(_numeric, fields)):
            header = _header_fields(line)
            continue
        if width == 0:
            width = len(fields)
            if header is None and comment is not None and _columns(comment, width) is not None:
                header = comment
            if _columns(header, width) is None and width not in _LAYOUTS:
                raise TrajectoryError(
                    f"{path}:{lineno}: {width} columns; allowed are 3 (x y z), 4 (t x y z), "
                    "7 (x y z qx qy qz qw) or 8 (t x y z qx qy qz qw), or a header naming "
                    "the columns (t, x, y, z, qx, qy, qz, qw)"
                )
        elif len(fields) != width:
            raise TrajectoryError(
                f"{path}:{lineno}: {len(fields)} columns where earlier rows have {width}"
            )
        try:
            rows.append([float(f) for f in fields])
        except ValueError as exc:
            raise TrajectoryError(f"{path}:{lineno}: non-numeric field ({exc})") from exc
    if not rows:
        raise TrajectoryError(f"{path}: no poses (only comments, a header or blank lines)")
    return rows, width, header


def _header_fields(line: str) -> list[str]:
    return [f for f in _SPLIT.split(_BRACKET.sub(r"[\1]", line.strip())) if f]


def _numeric(field: str) -> bool:
    try:
        float(field)
    except ValueError:
        return False
    return True


_Columns = tuple[tuple[int | None, float], list[int], float, list[int] | None]


def _columns(header: list[str] | None, width: int) -> _Columns | None:
    """Column indices (and unit scales) a header names, or ``None`` if it names no x y z.

    Returns:
        ``((time column or None, its scale to s), [x, y, z columns], their
        scale to m, [qx, qy, qz, qw columns] or None)``.
    """
    if header is None or len(header) != width:
        return None
    found: dict[str, int] = {}
    scales: dict[str, float] = {}
    for i, raw in enumerate(header):
        name, unit = raw.lower(), ""
        m = _UNIT.match(name)
        if m is not None:
            name, unit = m.group(1), m.group(2) or m.group(3)
        if (pm := _POSITION.match(name)) is not None and unit in ("", *_LENGTH_UNITS):
            found.setdefault(pm.group(1), i)
            scales.setdefault("p", _LENGTH_UNITS.get(unit, 1.0))
        elif (qm := _QUATERNION.match(name)) is not None and not unit:
            found.setdefault("q" + qm.group(1), i)
        elif name in _TIME and unit in ("", *_TIME_UNITS):
            found.setdefault("t", i)
            scales.setdefault("t", _TIME_UNITS.get(unit, 1.0))
    if not {"x", "y", "z"} <= set(found):
        return None
    quat = [found[k] for k in ("qx", "qy", "qz", "qw") if k in found]
    return (
        (found.get("t"), scales.get("t", 1.0)),
        [found["x"], found["y"], found["z"]],
        scales.get("p", 1.0),
        quat if len(quat) == 4 else None,
    )


def clean_poses(
    p_world: object, quat_world: object | None = None, *, source: str = "p_world"
) -> tuple[FloatArray, FloatArray | None, BoolArray]:
    """Check shapes and drop unusable rows.

    A row is dropped, with one :class:`TrajectoryWarning` for all of them,
    when a position is not finite or lies beyond :data:`MAX_POSITION` of the
    origin, or a quaternion is not finite or has a
    norm below 1e-9; quaternions are normalised.

    Args:
        p_world: array-like, shape (n, 3), [m].
        quat_world: array-like, shape (n, 4), scalar last, or ``None``.
        source: named in messages.

    Returns:
        ``(p, quat, valid)``: the kept positions shape (m, 3), the kept unit
        quaternions shape (m, 4) or ``None``, and the mask shape (n,) of kept
        rows in the input.

    Raises:
        TrajectoryError: a non-numeric array, a wrong shape, or no usable row.
    """
    p = _as_float(p_world, f"{source}: positions")
    if p.ndim != 2 or p.shape[1] != 3:
        raise TrajectoryError(f"{source}: positions must have shape (n, 3), got {p.shape}")
    if p.shape[0] == 0:
        raise TrajectoryError(f"{source}: no poses")
    with np.errstate(invalid="ignore"):
        valid: BoolArray = np.all(np.abs(p) <= MAX_POSITION, axis=1)
    quat: FloatArray | None = None
    if quat_world is not None:
        quat = _as_float(quat_world, f"{source}: quaternions")
        if quat.shape != (p.shape[0], 4):
            raise TrajectoryError(
                f"{source}: quaternions must have shape ({p.shape[0]}, 4) to match the "
                f"positions, got {quat.shape}"
            )
        with np.errstate(all="ignore"):
            norm = np.linalg.norm(quat, axis=1)
        valid &= np.all(np.isfinite(quat), axis=1) & np.isfinite(norm) & (norm > 1e-9)
    dropped = int(np.count_nonzero(~valid))
    if dropped == p.shape[0]:
        raise TrajectoryError(
            f"{source}: none of the {dropped} poses is finite and within {MAX_POSITION:g} m"
        )
    if dropped:
        warnings.warn(
            f"{source}: dropped {dropped} of {p.shape[0]} poses with NaN, infinite, "
            f"beyond {MAX_POSITION:g} m or zero-norm entries",
            TrajectoryWarning,
            stacklevel=3,
        )
    p = p[valid]
    if quat is not None:
        q = quat[valid]
        q = q / np.linalg.norm(q, axis=1, keepdims=True)
        quat = np.where(q[:, 3:4] < 0.0, -q, q)
    return p, quat, valid


def _as_float(value: object, what: str) -> FloatArray:
    try:
        arr: FloatArray = np.array(value, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise TrajectoryError(f"{what} are not numeric ({exc})") from exc
    return arr
