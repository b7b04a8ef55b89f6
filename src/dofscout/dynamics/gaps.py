"""A reached limit described by its *gap*: how far inside the path's free extreme it lies.

The MAP search (:mod:`~dofscout.dynamics.population`,
:mod:`~dofscout.dynamics.polish`) describes a limit that the path reaches by
its gap below the extreme the path would reach without it (``M_up − U``,
``L − m_lo``), so that a step in F or v0 keeps the bounce. Without limits the
path is monotone in the direction of v0, so that side's limit is met first:
its gap is measured on the free path, the other limit's on the path that
bounces off the first. These kernels convert between the two descriptions,
one path at a time, compiled.

numba's cache keys each compiled function on its own file only: the
compiled kernels here carry copies of the model's (:mod:`~dofscout.dynamics.model`),
and a change there reaches them only once this file changes too or its
``__pycache__/*.nbi`` files are deleted (a stale copy runs the old kernel).
"""

import numba as nb
import numpy as np
from numpy.typing import NDArray

from dofscout.dynamics.model import advance_step, decay_factor, lane_paths, restitution_value

__all__ = [
    "gaps_from_limits",
    "limits_from_gaps",
    "place_limits_kernel",
    "reference_extremes",
]

FloatArray = NDArray[np.float64]
BoolArray = NDArray[np.bool_]


@nb.njit(cache=True)
def _free_extreme(  # noqa: PLR0913, PLR0917  # a compiled kernel takes flat arguments
    lo: float,
    hi: float,
    f: float,
    p: float,
    v: float,
    n: int,
    tau: float,
    substeps: int,
    decay: float,
    rest: float,
) -> tuple[float, float]:
    """(min, max) over the samples of one path."""
    p_min, p_max = p, p
    for _ in range(n - 1):
        p, v = advance_step(p, v, f, lo, hi, tau, substeps, decay, rest)
        p_min = min(p_min, p)
        p_max = max(p_max, p)
    return p_min, p_max


@nb.njit(cache=True)
def reference_extremes(  # noqa: PLR0917  # a compiled kernel takes flat arguments
    lo: float,
    hi: float,
    f: float,
    p0: float,
    v0: float,
    hit_lo: bool,
    hit_up: bool,
    gap_lo: float,
    gap_up: float,
    n: int,
    tau: float,
    substeps: int,
    from_gaps: bool,
    decay: float,
    rest: float = 1.0,
) -> tuple[float, float, float, float]:
    """``(lo, hi, gap_lo, gap_up)`` with the reached limits (``from_gaps``) or their gaps set."""
    up_first = v0 >= 0
    first_lo, first_hi = -np.inf, np.inf
    if up_first and hit_up:
        top = _free_extreme(-np.inf, np.inf, f, p0, v0, n, tau, substeps, decay, rest)[1]
        if from_gaps:
            hi = top - gap_up
        else:
            gap_up = top - hi
        first_hi = hi
    if not up_first and hit_lo:
        bottom = _free_extreme(-np.inf, np.inf, f, p0, v0, n, tau, substeps, decay, rest)[0]
        if from_gaps:
            lo = bottom + gap_lo
        else:
            gap_lo = lo - bottom
        first_lo = lo
    if up_first and hit_lo:
        bottom = _free_extreme(-np.inf, first_hi, f, p0, v0, n, tau, substeps, decay, rest)[0]
        if from_gaps:
            lo = bottom + gap_lo
        else:
            gap_lo = lo - bottom
    if not up_first and hit_up:
        top = _free_extreme(first_lo, np.inf, f, p0, v0, n, tau, substeps, decay, rest)[1]
        if from_gaps:
            hi = top - gap_up
        else:
            gap_up = top - hi
    return lo, hi, gap_lo, gap_up


@nb.njit(cache=True)
def place_limits_kernel(  # noqa: PLR0917  # a compiled kernel takes flat arguments
    rows: FloatArray,
    hit_lo: BoolArray,
    hit_up: BoolArray,
    gap_lo: FloatArray,
    gap_up: FloatArray,
    n: int,
    tau: float,
    substeps: int,
    decay: float,
    rest: float,
) -> None:
    """Set the reached limits of ``rows`` (m, >= 5) from their gaps, in place; paths in lanes.

    Two passes over all rows at once: the free paths (for the limit each
    meets first), then the paths off that limit (for the other); the
    arithmetic of :func:`reference_extremes`, so the same limits.
    """
    m = rows.shape[0]
    first = np.empty((m, 5))
    up_first = np.empty(m, dtype=np.bool_)
    for i in range(m):
        first[i, 0], first[i, 1] = -np.inf, np.inf
        first[i, 2:] = rows[i, 2:5]
        up_first[i] = rows[i, 4] >= 0
    for second in (False, True):
        need = np.flatnonzero(
            (up_first & hit_lo) | (~up_first & hit_up)
            if second
            else (up_first & hit_up) | (~up_first & hit_lo)
        )
        ext = lane_paths(first[need], np.empty(0), n, tau, substeps, 3, decay, rest)[1]
        for a, j in enumerate(need):
            if up_first[j] != second:
                rows[j, 1] = ext[a, 1] - gap_up[j]
                first[j, 1] = rows[j, 1]
            else:
                rows[j, 0] = ext[a, 0] + gap_lo[j]
                first[j, 0] = rows[j, 0]


@nb.njit(cache=True)
def _rows(  # noqa: PLR0917  # a compiled kernel takes flat arguments
    x: FloatArray,
    hit_lo: BoolArray,
    hit_up: BoolArray,
    gap_lo: FloatArray,
    gap_up: FloatArray,
    n: int,
    tau: float,
    substeps: int,
    from_gaps: bool,
    decay: float,
    rest: float,
) -> None:
    for i in range(x.shape[0]):
        lo, hi, g_lo, g_up = reference_extremes(
            x[i, 0], x[i, 1], x[i, 2], x[i, 3], x[i, 4], hit_lo[i], hit_up[i],
            gap_lo[i], gap_up[i], n, tau, substeps, from_gaps, decay, rest,
        )  # fmt: skip
        x[i, 0], x[i, 1], gap_lo[i], gap_up[i] = lo, hi, g_lo, g_up


def _convert(  # noqa: PLR0913, PLR0917  # the candidates' fields and the series' timing
    x: FloatArray,
    hit_lo: BoolArray,
    hit_up: BoolArray,
    gap_lo: FloatArray,
    gap_up: FloatArray,
    n: int,
    dt: float,
    substeps: int,
    *,
    from_gaps: bool,
    damping: float = 0.0,
    restitution: float = 1.0,
) -> tuple[FloatArray, FloatArray, FloatArray]:
    """Copies of rows ``x[:, :5]`` and of the gaps, converted one way by :func:`_rows`."""
    rows = np.array(x[:, :5], dtype=np.float64)
    lo, up = np.array(gap_lo, dtype=np.float64), np.array(gap_up, dtype=np.float64)
    tau = float(dt) / substeps
    decay, rest = decay_factor(damping, tau), restitution_value(restitution)
    _rows(rows, hit_lo, hit_up, lo, up, int(n), tau, int(substeps), from_gaps, decay, rest)
    return rows, lo, up


def limits_from_gaps(  # noqa: PLR0913  # the candidates' fields and the series' timing
    x: FloatArray,
    *,
    hit_lo: BoolArray,
    hit_up: BoolArray,
    gap_lo: FloatArray,
    gap_up: FloatArray,
    n: int,
    dt: float,
    substeps: int,
    damping: float = 0.0,
    restitution: float = 1.0,
) -> None:
    """Set each reached limit of rows ``x`` (L, U, F, p0, v0, ...) from its gap, in place.

    Args:
        x: shape (m, >= 5); unreached limits are kept.
        hit_lo: shape (m,), rows whose path reaches L.
        hit_up: shape (m,), rows whose path reaches U.
        gap_lo: shape (m,), the gaps of L [rad or m].
        gap_up: shape (m,), the gaps of U [rad or m].
        n: number of samples.
        dt: sample interval [s].
        substeps: model steps per sample.
        damping: viscous damping rate [1/s] (:func:`~dofscout.dynamics.model.simulate`).
        restitution: the limits' restitution coefficient (likewise).
    """
    rows = np.array(x[:, :5], dtype=np.float64)
    k = max(int(substeps), 1)
    tau = float(dt) / k
    place_limits_kernel(
        rows, np.asarray(hit_lo, dtype=np.bool_), np.asarray(hit_up, dtype=np.bool_),
        np.asarray(gap_lo, dtype=np.float64), np.asarray(gap_up, dtype=np.float64),
        int(n), tau, k, decay_factor(damping, tau), restitution_value(restitution),
    )  # fmt: skip
    x[:, :2] = rows[:, :2]


def gaps_from_limits(  # noqa: PLR0913  # the candidates' fields and the series' timing
    x: FloatArray,
    *,
    hit_lo: BoolArray,
    hit_up: BoolArray,
    gap_lo: FloatArray,
    gap_up: FloatArray,
    n: int,
    dt: float,
    substeps: int,
    damping: float = 0.0,
    restitution: float = 1.0,
) -> None:
    """Set the gaps of the reached limits of rows ``x`` from their values, in place.

    The inverse of :func:`limits_from_gaps`; ``gap_lo`` and ``gap_up``
    (shape (m,)) are written, unreached limits' gaps kept.
    """
    _, lo, up = _convert(
        x, hit_lo, hit_up, gap_lo, gap_up, n, dt, substeps, from_gaps=False, damping=damping,
        restitution=restitution,
    )  # fmt: skip
    gap_lo[:], gap_up[:] = lo, up
