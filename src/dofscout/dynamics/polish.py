"""The local polish of the MAP search: a compiled Nelder–Mead, many polishes at once.

Two objectives, both the negative log posterior of
:class:`~dofscout.dynamics.logpost.LogPosterior`:

- in a bounce kind's *class coordinates* (:func:`class_rows`): a reached
  limit is described by the log of its gap below the path's free extreme, so
  that a step in F or v0 keeps the bounce, and σ is profiled out;
- in the six coordinates (L, U, F, p0, v0, σ) themselves.

The simplex steps are those of SciPy's ``minimize(method="Nelder-Mead")``
(reflection 1, expansion 2, contraction ½, shrink ½), compiled with the
objective. The search polishes a dozen or more starts; they run in
lock-step, each taking its own steps, and the point each one waits on is
evaluated with all the others' in one call, their paths side by side in the
model's SIMD lanes (:func:`~dofscout.dynamics.model.step_lanes`), which costs
about what one path alone does.

numba's cache keys each compiled function on its own file only: the
compiled kernels here carry copies of the model's (:mod:`~dofscout.dynamics.model`),
and a change there reaches them only once this file changes too or its
``__pycache__/*.nbi`` files are deleted (a stale copy runs the old kernel).
"""

import numba as nb
import numpy as np
from numpy.typing import NDArray

from dofscout.dynamics.gaps import place_limits_kernel
from dofscout.dynamics.logpost import LogPosterior, log_posterior_from_sse, log_posterior_kernel
from dofscout.dynamics.model import lane_paths

__all__ = ["class_row", "class_rows", "polish_in_class", "polish_in_class_many", "polish_row"]

FloatArray = NDArray[np.float64]
BoolArray = NDArray[np.bool_]
PostArgs = tuple[FloatArray, float, int, int, FloatArray, FloatArray, FloatArray, int]

# The polish of a row is done once its simplex spans less than this in every
# coordinate and 1e-4 nats (SciPy's default ``fatol``).
_XATOL_CLASS = 1e-9
_XATOL_ROW = 1e-10
_FATOL = 1e-4
# The negative log posterior outside the support.
_OUTSIDE = 1e300
# Phases of a lane of the lock-step Nelder–Mead: the point it waits on.
_INIT, _REFLECT, _EXPAND, _OUTSIDE_CONTRACT, _INSIDE_CONTRACT, _SHRINK, _DONE = range(7)


@nb.njit(cache=True)
def _class_rows(  # noqa: PLR0917  # a compiled kernel takes flat arguments
    z: FloatArray,
    hit_lo: BoolArray,
    hit_up: BoolArray,
    obs: FloatArray,
    dt: float,
    substeps: int,
    noise_lo: float,
    noise_hi: float,
    damping: float,
    rest: float,
) -> tuple[FloatArray, FloatArray, NDArray[np.intp]]:
    """The rows of class coordinates ``z`` (shape (m, 5)), σ profiled; paths in lanes.

    The reached limits are placed as the population places them
    (:func:`~dofscout.dynamics.gaps.place_limits_kernel`); a third pass
    takes the residuals.

    Returns:
        ``(rows, sse, kinds)``: shape (m, 6), (m,) and (m,), the rows, their
        paths' squared residuals and kinds of bounce.
    """
    m = z.shape[0]
    n = obs.shape[0]
    tau = dt / substeps
    decay = np.exp(-damping * tau)
    rows = np.empty((m, 6))
    gap_lo, gap_up = np.exp(z[:, 0]), np.exp(z[:, 1])
    for i in range(m):
        rows[i, 0], rows[i, 1] = z[i, 0], z[i, 1]
        rows[i, 2], rows[i, 3], rows[i, 4] = abs(z[i, 2]), z[i, 3], z[i, 4]
    place_limits_kernel(rows, hit_lo, hit_up, gap_lo, gap_up, n, tau, substeps, decay, rest)
    # A row outside the model's support (L >= U, p0 outside) is not simulated.
    ok = np.flatnonzero(
        (rows[:, 0] < rows[:, 1]) & (rows[:, 0] <= rows[:, 3]) & (rows[:, 3] <= rows[:, 1])
    )
    fit = lane_paths(rows[ok], obs, n, tau, substeps, 1, decay, rest)
    sse = np.full(m, np.inf)
    kinds = np.full(m, -1, dtype=np.intp)
    sse[ok], kinds[ok] = fit[1][:, 0], fit[2]
    count = 0
    for t in range(n):
        if not np.isnan(obs[t]):
            count += 1
    for i in range(m):
        rows[i, 5] = min(max(np.sqrt(sse[i] / max(count, 1)), noise_lo), noise_hi)
    return rows, sse, kinds


@nb.njit(cache=True)
def _objective(  # noqa: PLR0913, PLR0917  # a compiled kernel takes flat arguments
    z: FloatArray,
    in_class: bool,
    hit_lo: BoolArray,
    hit_up: BoolArray,
    noise: tuple[float, float],
    post_args: PostArgs,
) -> tuple[FloatArray, FloatArray]:
    """Negative log posterior of every row of ``z`` and its row (L, U, F, p0, v0, σ).

    ``z`` is in class coordinates (shape (m, 5), each row with its flags) or
    ``in_class`` False, the rows themselves (shape (m, 6)).
    """
    obs, dt, substeps = post_args[0], post_args[1], post_args[2]
    if in_class:
        rows, sse, kinds = _class_rows(
            z, hit_lo, hit_up, obs, dt, substeps, noise[0], noise[1], post_args[6][6],
            post_args[6][7],
        )  # fmt: skip
        value = log_posterior_from_sse(
            rows, sse, kinds, obs, post_args[3], post_args[4], post_args[5], post_args[6],
            post_args[7],
        )  # fmt: skip
    else:
        rows = z.copy()
        value = log_posterior_kernel(rows, *post_args)
    out = np.empty(z.shape[0])
    for i in range(z.shape[0]):
        out[i] = -value[i] if np.isfinite(value[i]) else _OUTSIDE
    return out, rows


@nb.njit(cache=True)
def _sort_simplex(sim: FloatArray, fsim: FloatArray, vrow: FloatArray) -> None:
    order = np.argsort(fsim)
    sim[:] = sim[order]
    fsim[:] = fsim[order]
    vrow[:] = vrow[order]


@nb.njit(cache=True)
def _nelder_mead(  # noqa: PLR0912, PLR0913, PLR0915, PLR0917  # one compiled loop
    z0: FloatArray,
    steps: FloatArray,
    in_class: bool,
    hit_lo: BoolArray,
    hit_up: BoolArray,
    maxfev: int,
    xatol: float,
    noise: tuple[float, float],
    post_args: PostArgs,
) -> FloatArray:
    """Nelder–Mead from the simplex ``z0[j], z0[j] + diag(steps[j])`` of every row ``j``.

    The polishes advance in lock-step: each takes its own steps, and every
    round evaluates the point each one waits on in one :func:`_objective`
    call. Each stops where SciPy's would: converged, or at the evaluation
    past ``maxfev``. Returns the best row found by each (or its start's, if
    none is better), shape (k, 6).
    """
    k, d = z0.shape
    sim = np.empty((k, d + 1, d))
    fsim = np.empty((k, d + 1))
    vrow = np.empty((k, d + 1, 6))
    pend = z0.copy()
    phase = np.full(k, _INIT)
    vertex = np.zeros(k, dtype=np.intp)
    fcalls = np.zeros(k, dtype=np.intp)
    xbar = np.empty((k, d))
    xr = np.empty((k, d))
    fxr = np.empty(k)
    row_r = np.empty((k, 6))
    f_start = np.empty(k)
    row_start = np.empty((k, 6))
    active = np.arange(k)
    while active.size:
        fval, rows = _objective(
            pend[active], in_class, hit_lo[active], hit_up[active], noise, post_args
        )
        for a in range(active.size):
            j = active[a]
            f, row, x = fval[a], rows[a], pend[j].copy()
            fcalls[j] += 1
            top = False
            shrink = False
            if phase[j] == _INIT:
                v = vertex[j]
                sim[j, v], fsim[j, v], vrow[j, v] = x, f, row
                if v == 0:
                    f_start[j], row_start[j] = f, row
                if v < d:
                    vertex[j] = v + 1
                    pend[j] = z0[j]
                    pend[j, v] += steps[j, v]
                else:
                    _sort_simplex(sim[j], fsim[j], vrow[j])
                    top = True
            elif phase[j] == _REFLECT:
                xr[j], fxr[j], row_r[j] = x, f, row
                if f < fsim[j, 0]:
                    pend[j] = 3.0 * xbar[j] - 2.0 * sim[j, d]
                    phase[j] = _EXPAND
                elif f < fsim[j, d - 1]:
                    sim[j, d], fsim[j, d], vrow[j, d] = x, f, row
                    _sort_simplex(sim[j], fsim[j], vrow[j])
                    top = True
                elif f < fsim[j, d]:
                    pend[j] = 1.5 * xbar[j] - 0.5 * sim[j, d]
                    phase[j] = _OUTSIDE_CONTRACT
                else:
                    pend[j] = 0.5 * xbar[j] + 0.5 * sim[j, d]
                    phase[j] = _INSIDE_CONTRACT
            elif phase[j] == _EXPAND:
                if f < fxr[j]:
                    sim[j, d], fsim[j, d], vrow[j, d] = x, f, row
                else:
                    sim[j, d], fsim[j, d], vrow[j, d] = xr[j], fxr[j], row_r[j]
                _sort_simplex(sim[j], fsim[j], vrow[j])
                top = True
            elif phase[j] == _OUTSIDE_CONTRACT or phase[j] == _INSIDE_CONTRACT:
                better = f <= fxr[j] if phase[j] == _OUTSIDE_CONTRACT else f < fsim[j, d]
                if better:
                    sim[j, d], fsim[j, d], vrow[j, d] = x, f, row
                    _sort_simplex(sim[j], fsim[j], vrow[j])
                    top = True
                else:
                    shrink = True
                    vertex[j] = 1
            else:  # _SHRINK
                v = vertex[j]
                sim[j, v], fsim[j, v], vrow[j, v] = x, f, row
                if v < d:
                    vertex[j] = v + 1
                    shrink = True
                else:
                    _sort_simplex(sim[j], fsim[j], vrow[j])
                    top = True
            if shrink:
                v = vertex[j]
                pend[j] = sim[j, 0] + 0.5 * (sim[j, v] - sim[j, 0])
                phase[j] = _SHRINK
            if not top and fcalls[j] >= maxfev:
                # SciPy stops at the call past ``maxfev``, keeping the simplex
                # as it was (vertices never evaluated count as +inf).
                if phase[j] == _INIT:
                    for v in range(vertex[j], d + 1):
                        sim[j, v] = z0[j]
                        sim[j, v, v - 1] += steps[j, v - 1]
                        fsim[j, v] = np.inf
                    _sort_simplex(sim[j], fsim[j], vrow[j])
                phase[j] = _DONE
            if top:
                spread_x = np.max(np.abs(sim[j, 1:] - sim[j, 0]))
                spread_f = np.max(np.abs(fsim[j, 0] - fsim[j, 1:]))
                if fcalls[j] >= maxfev or (spread_x <= xatol and spread_f <= _FATOL):
                    phase[j] = _DONE
                else:
                    acc = np.zeros(d)
                    for v in range(d):
                        acc += sim[j, v]
                    acc /= d
                    xbar[j] = acc
                    pend[j] = 2.0 * acc - sim[j, d]
                    phase[j] = _REFLECT
        active = np.flatnonzero(phase != _DONE)
    out = np.empty((k, 6))
    for j in range(k):
        out[j] = vrow[j, 0] if fsim[j, 0] < f_start[j] else row_start[j]
    return out


def _post_args(post: LogPosterior) -> PostArgs:
    args: PostArgs = getattr(post, "_args")  # noqa: B009  # set in __post_init__ of a frozen class
    return args


def class_rows(
    post: LogPosterior, z: FloatArray, *, hit_lo: BoolArray, hit_up: BoolArray
) -> FloatArray:
    """The rows (L, U, F, p0, v0, σ) of class coordinates ``z`` (shape (m, 5)), σ profiled.

    Row ``i`` of ``z`` holds (L or log gap, U or log gap, F, p0, v0), with
    ``hit_lo[i]``, ``hit_up[i]`` saying which limits its path reaches: a
    reached limit's entry is the log of its gap below the free extreme of
    the path (the extreme without that limit; for the limit met second, of
    the path that bounced off the first), an unreached one's its value.

    Returns:
        shape (m, 6).
    """
    return np.asarray(
        _class_rows(
            np.ascontiguousarray(z, dtype=np.float64), np.asarray(hit_lo, dtype=np.bool_),
            np.asarray(hit_up, dtype=np.bool_), post.obs, post.dt, post.substeps,
            post.noise_lo, post.noise_hi, float(post.damping), float(post.restitution),
        )[0]
    )  # fmt: skip


def class_row(post: LogPosterior, z: FloatArray, *, hit_lo: bool, hit_up: bool) -> FloatArray:
    """:func:`class_rows` of one row ``z`` (shape (5,)); shape (6,)."""
    flags = (np.array([hit_lo]), np.array([hit_up]))
    return np.asarray(class_rows(post, np.asarray(z)[None, :], hit_lo=flags[0], hit_up=flags[1])[0])


def _polish(  # noqa: PLR0913, PLR0917  # the compiled polish's inputs
    post: LogPosterior,
    z0: FloatArray,
    steps: FloatArray,
    maxfev: int,
    xatol: float,
    in_class: bool,
    hit_lo: BoolArray,
    hit_up: BoolArray,
) -> FloatArray:
    if z0.shape[0] == 0:
        return np.empty((0, 6))
    return np.asarray(
        _nelder_mead(
            np.ascontiguousarray(z0, dtype=np.float64),
            np.ascontiguousarray(steps, dtype=np.float64),
            in_class, np.asarray(hit_lo, dtype=np.bool_), np.asarray(hit_up, dtype=np.bool_),
            int(maxfev), xatol, (float(post.noise_lo), float(post.noise_hi)), _post_args(post),
        )
    )  # fmt: skip


def polish_in_class_many(  # noqa: PLR0913  # the polish's inputs, all needed
    post: LogPosterior,
    z0: FloatArray,
    steps: FloatArray,
    *,
    hit_lo: BoolArray,
    hit_up: BoolArray,
    maxfev: int,
) -> FloatArray:
    """Nelder–Mead in class coordinates (see :func:`class_rows`) from every row of ``z0``.

    Args:
        post: the log posterior.
        z0: shape (k, 5), the starts.
        steps: shape (k, 5), each start's simplex steps.
        hit_lo: shape (k,), each start's flag "reaches L".
        hit_up: shape (k,), each start's flag "reaches U".
        maxfev: evaluations of each polish (it stops earlier once converged).

    Returns:
        shape (k, 6), the row (L, U, F, p0, v0, σ) of the best point each
        polish found (or of its start if none is better).
    """
    return _polish(post, z0, steps, maxfev, _XATOL_CLASS, True, hit_lo, hit_up)


def polish_in_class(  # noqa: PLR0913  # the polish's inputs, all needed
    post: LogPosterior,
    z0: FloatArray,
    steps: FloatArray,
    *,
    hit_lo: bool,
    hit_up: bool,
    maxfev: int,
) -> FloatArray:
    """:func:`polish_in_class_many` from one start ``z0`` (shape (5,)); shape (6,)."""
    rows = polish_in_class_many(
        post, np.asarray(z0)[None, :], np.asarray(steps)[None, :], hit_lo=np.array([hit_lo]),
        hit_up=np.array([hit_up]), maxfev=maxfev,
    )  # fmt: skip
    return np.asarray(rows[0])


def polish_row(post: LogPosterior, x0: FloatArray, steps: FloatArray, *, maxfev: int) -> FloatArray:
    """Nelder–Mead on the six coordinates (L, U, F, p0, v0, σ) from ``x0``; shape (6,)."""
    none = np.zeros(1, dtype=np.bool_)
    x = np.asarray(x0, dtype=np.float64)[None, :]
    rows = _polish(post, x, np.asarray(steps)[None, :], maxfev, _XATOL_ROW, False, none, none)
    return np.asarray(rows[0])
