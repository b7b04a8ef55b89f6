"""The local polish of the MAP search: a compiled Nelder–Mead.

Two objectives, both the negative log posterior of
:class:`~dofscout.dynamics.logpost.LogPosterior`:

- in a bounce kind's *class coordinates* (:func:`class_row`): a reached
  limit is described by the log of its gap below the path's free extreme, so
  that a step in F or v0 keeps the bounce, and σ is profiled out;
- in the six coordinates (L, U, F, p0, v0, σ) themselves.

The simplex steps are those of SciPy's ``minimize(method="Nelder-Mead")``
(reflection 1, expansion 2, contraction ½, shrink ½), compiled with the
objective, so that one polish of a few hundred evaluations costs about a
millisecond instead of SciPy's ~15 (Python calls per evaluation dominated).
"""

import numba as nb
import numpy as np
from numpy.typing import NDArray

from dofscout.dynamics.gaps import reference_extremes
from dofscout.dynamics.logpost import LogPosterior, log_posterior_kernel
from dofscout.dynamics.model import sse_kernel

__all__ = ["class_row", "polish_in_class", "polish_row"]

FloatArray = NDArray[np.float64]

# The polish of a row is done once its simplex spans less than this in every
# coordinate and 1e-4 nats (SciPy's default ``fatol``).
_XATOL_CLASS = 1e-9
_XATOL_ROW = 1e-10
_FATOL = 1e-4
# The negative log posterior outside the support.
_OUTSIDE = 1e300


@nb.njit(cache=True)
def _class_row(  # noqa: PLR0917  # a compiled kernel takes flat arguments
    z: FloatArray,
    hit_lo: bool,
    hit_up: bool,
    obs: FloatArray,
    dt: float,
    substeps: int,
    noise_lo: float,
    noise_hi: float,
) -> FloatArray:
    """The row (L, U, F, p0, v0, σ) of class coordinates ``z``, σ profiled."""
    n = obs.shape[0]
    tau = dt / substeps
    f, p0, v0 = abs(z[2]), z[3], z[4]
    lo, hi, _, _ = reference_extremes(
        -np.inf if hit_lo else z[0], np.inf if hit_up else z[1], f, p0, v0, hit_lo, hit_up,
        np.exp(z[0]), np.exp(z[1]), n, tau, substeps, True,
    )  # fmt: skip
    sse, count = sse_kernel(obs, p0, v0, f, lo, hi, tau, substeps)  # σ profiled: its best value
    sigma = min(max(np.sqrt(sse / max(count, 1)), noise_lo), noise_hi)
    return np.array([lo, hi, f, p0, v0, sigma])


@nb.njit(cache=True)
def _objective(  # noqa: PLR0913, PLR0917  # a compiled kernel takes flat arguments
    z: FloatArray,
    in_class: bool,
    hit_lo: bool,
    hit_up: bool,
    noise: tuple[float, float],
    post_args: tuple[FloatArray, float, int, int, FloatArray, FloatArray, FloatArray, int],
) -> tuple[float, FloatArray]:
    """Negative log posterior of ``z`` and its row (L, U, F, p0, v0, σ)."""
    obs, dt, substeps = post_args[0], post_args[1], post_args[2]
    if in_class:
        row = _class_row(z, hit_lo, hit_up, obs, dt, substeps, noise[0], noise[1])
    else:
        row = z.copy()
    value = log_posterior_kernel(
        row.reshape(1, 6),
        obs,
        dt,
        substeps,
        post_args[3],
        post_args[4],
        post_args[5],
        post_args[6],
        post_args[7],
    )[0]
    return (-value if np.isfinite(value) else _OUTSIDE), row


@nb.njit(cache=True)
def _nelder_mead(  # noqa: PLR0912, PLR0913, PLR0915, PLR0917  # one compiled loop
    z0: FloatArray,
    steps: FloatArray,
    maxfev: int,
    xatol: float,
    in_class: bool,
    hit_lo: bool,
    hit_up: bool,
    noise: tuple[float, float],
    post_args: tuple[FloatArray, float, int, int, FloatArray, FloatArray, FloatArray, int],
) -> FloatArray:
    """Nelder–Mead from the simplex ``z0, z0 + diag(steps)``; the best row found."""
    d = z0.shape[0]
    sim = np.empty((d + 1, d))
    fsim = np.empty(d + 1)
    for k in range(d + 1):
        sim[k] = z0
        if k > 0:
            sim[k, k - 1] += steps[k - 1]
        fsim[k] = _objective(sim[k], in_class, hit_lo, hit_up, noise, post_args)[0]
    fcalls = d + 1
    order = np.argsort(fsim)
    sim, fsim = sim[order], fsim[order]
    while fcalls < maxfev:
        if (
            np.max(np.abs(sim[1:] - sim[0])) <= xatol
            and np.max(np.abs(fsim[0] - fsim[1:])) <= _FATOL
        ):
            break
        xbar = np.zeros(d)
        for k in range(d):
            xbar += sim[k]
        xbar /= d
        worst = sim[d].copy()
        xr = 2.0 * xbar - worst
        fxr = _objective(xr, in_class, hit_lo, hit_up, noise, post_args)[0]
        fcalls += 1
        shrink = False
        if fxr < fsim[0]:
            xe = 3.0 * xbar - 2.0 * worst
            fxe = _objective(xe, in_class, hit_lo, hit_up, noise, post_args)[0]
            fcalls += 1
            if fxe < fxr:
                sim[d], fsim[d] = xe, fxe
            else:
                sim[d], fsim[d] = xr, fxr
        elif fxr < fsim[d - 1]:
            sim[d], fsim[d] = xr, fxr
        elif fxr < fsim[d]:
            xc = 1.5 * xbar - 0.5 * worst
            fxc = _objective(xc, in_class, hit_lo, hit_up, noise, post_args)[0]
            fcalls += 1
            if fxc <= fxr:
                sim[d], fsim[d] = xc, fxc
            else:
                shrink = True
        else:
            xcc = 0.5 * xbar + 0.5 * worst
            fxcc = _objective(xcc, in_class, hit_lo, hit_up, noise, post_args)[0]
            fcalls += 1
            if fxcc < fsim[d]:
                sim[d], fsim[d] = xcc, fxcc
            else:
                shrink = True
        if shrink:
            for k in range(1, d + 1):
                sim[k] = sim[0] + 0.5 * (sim[k] - sim[0])
                fsim[k] = _objective(sim[k], in_class, hit_lo, hit_up, noise, post_args)[0]
                fcalls += 1
        order = np.argsort(fsim)
        sim, fsim = sim[order], fsim[order]
    f_start, row_start = _objective(z0, in_class, hit_lo, hit_up, noise, post_args)
    f_best, row_best = _objective(sim[0], in_class, hit_lo, hit_up, noise, post_args)
    return row_best if f_best < f_start else row_start


def _post_args(
    post: LogPosterior,
) -> tuple[FloatArray, float, int, int, FloatArray, FloatArray, FloatArray, int]:
    args: tuple[FloatArray, float, int, int, FloatArray, FloatArray, FloatArray, int]
    args = getattr(post, "_args")  # noqa: B009  # set in __post_init__ of a frozen class
    return args


def class_row(post: LogPosterior, z: FloatArray, *, hit_lo: bool, hit_up: bool) -> FloatArray:
    """The row (L, U, F, p0, v0, σ) of class coordinates ``z`` (shape (5,)), σ profiled.

    ``z`` holds (L or log gap, U or log gap, F, p0, v0): a reached limit's
    entry is the log of its gap below the free extreme of the path (the
    extreme without that limit; for the limit met second, of the path that
    bounced off the first), an unreached one's its value.
    """
    arr = np.ascontiguousarray(z, dtype=np.float64)
    return np.asarray(
        _class_row(
            arr, hit_lo, hit_up, post.obs, post.dt, post.substeps, post.noise_lo, post.noise_hi
        )
    )


def _polish(  # noqa: PLR0913, PLR0917  # the compiled polish's inputs
    post: LogPosterior,
    z0: FloatArray,
    steps: FloatArray,
    maxfev: int,
    xatol: float,
    in_class: bool,
    hit_lo: bool,
    hit_up: bool,
) -> FloatArray:
    return np.asarray(
        _nelder_mead(
            np.ascontiguousarray(z0, dtype=np.float64),
            np.ascontiguousarray(steps, dtype=np.float64),
            int(maxfev),
            xatol,
            in_class,
            hit_lo,
            hit_up,
            (float(post.noise_lo), float(post.noise_hi)),
            _post_args(post),
        )
    )


def polish_in_class(  # noqa: PLR0913  # the polish's inputs, all needed
    post: LogPosterior,
    z0: FloatArray,
    steps: FloatArray,
    *,
    hit_lo: bool,
    hit_up: bool,
    maxfev: int,
) -> FloatArray:
    """Nelder–Mead in class coordinates (see :func:`class_row`) from ``z0``.

    Returns:
        shape (6,), the row (L, U, F, p0, v0, σ) of the best point found (or
        of ``z0`` if none is better).
    """
    return _polish(post, z0, steps, maxfev, _XATOL_CLASS, True, hit_lo, hit_up)


def polish_row(post: LogPosterior, x0: FloatArray, steps: FloatArray, *, maxfev: int) -> FloatArray:
    """Nelder–Mead on the six coordinates (L, U, F, p0, v0, σ) from ``x0``; shape (6,)."""
    return _polish(post, x0, steps, maxfev, _XATOL_ROW, False, False, False)
