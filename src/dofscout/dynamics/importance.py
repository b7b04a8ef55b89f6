"""The default sampler: mode-wise Laplace proposals and adaptive importance sampling.

The posterior over (L, U, F, p0, v0, σ) is a handful of narrow modes, one per
kind of bounce the data allow (:func:`~dofscout.dynamics.model.bounce_kinds`),
with a limit the path never reaches flat at its prior. The compiled model
evaluates thousands of parameter sets per call, so instead of a chain this
sampler draws them all at once from a proposal built around the modes and
weighs them by ``posterior / proposal``. The kinds' shares then come out of
the weights: no separate evidence is needed.

Stages, each a function below (:class:`LaplaceImportanceSampler` switches the
optional ones off for the benchmark's ablations):

1. :func:`search_modes`: the best point of each plausible kind, found on a
   coarse model step (:func:`~dofscout.dynamics.search.find_modes`), and
   searched again when the best one, refined, fits the series badly;
2. :func:`refine_mode` (optional): Newton steps with a finite-difference
   gradient and Hessian on the full model, from the coarse optimum;
3. :func:`laplace_component`: a Student-t over the curved coordinates with
   the Laplace covariance, and each flat one (an unreached limit, the
   friction of a joint that hardly moves) from its prior truncated to where
   the data leave it flat; plus a defensive component three times as wide
   (optional) so that the weights stay bounded in the tails;
4. :func:`importance_round`: draws from the mixture and their log weights;
5. :func:`adapt_components` (optional): each kind's component refitted to
   its weighted draws (a kind that only the draws found gets one of its
   own), the kinds' shares set by their weighted mass, and a second, larger
   round drawn (up to four more while fewer than 300 draws are effective);
   all rounds are weighed against the mixture of their proposals (the
   balance heuristic), so every draw counts;
6. :func:`resample`: systematic resampling to equally weighted draws.

A series the undamped model fits worse than the noise (best σ above 1.1
times the robust noise estimate) is also weighed under viscous damping
(:func:`damped_fits`: a few damping rates, each with stages 1–5, mixed with
the undamped model by their importance-sampling evidence, :func:`weigh`),
once a cheap probe (:func:`damping_helps`) finds a rate that gains 5 nats;
one whose best σ exceeds 1.15 times the noise also under limits that lose
speed at a bounce (:func:`restitution_fits`: a quadrature over the
restitution coefficient about the peak of its profile), once a fit at the
bounces' speed ratio gains 5 nats. Where the
weights still concentrate on fewer than ``fallback_ess`` draws, the proposal
missed the posterior's shape; where the series' scatter exceeds the noise
prior the model would bend its path to the noise; and where even the best
model's best fit leaves residuals eight times the noise, the model does not
follow the series and its narrow posterior sits wherever the misfit puts
it. All three answer with the range the series covers
(:func:`seen_range_posterior`, milliseconds), or with the plain reference
(:mod:`~dofscout.dynamics.reference`, seconds) for ``fallback="emcee"``.

Coordinates: z = (L, U, log F, p0, v0/√F, log σ), with the Jacobian
``F^1.5·σ`` in the target. For a joint that stops within a few samples the
data fix the distance ``v0²/(2F)`` far better than F or v0, so the
posterior is a long ridge ``v0 ∝ √F`` with a tail to large F; in these
coordinates that ridge is straight and axis-aligned, which a Student-t
covers, and F and σ stay positive.

Diagnostics (see :class:`~dofscout.dynamics.posterior.DynamicsPosterior`):
``ess`` is Kish's effective sample size of the weights, ``acceptance`` the
efficiency ``ess / draws``, and ``r_hat`` the Gelman–Rubin statistic over four
random batches of the weighted draws, each batch taken as a chain of its own
effective size: it flags weights that one batch's few heavy draws dominate.
"""

import functools
from dataclasses import dataclass, replace

import numba as nb
import numpy as np
from numpy.typing import NDArray
from scipy.special import gammaln, ndtr

from dofscout.dynamics.config import InferenceConfig
from dofscout.dynamics.horizon import MANY_REVERSALS, horizon_fit, reversals
from dofscout.dynamics.logpost import LogPosterior
from dofscout.dynamics.model import simulate
from dofscout.dynamics.posterior import DynamicsPosterior, from_draws
from dofscout.dynamics.priors import GaussianPrior, ThetaPrior
from dofscout.dynamics.reference import EmceeReferenceSampler
from dofscout.dynamics.search import find_modes
from dofscout.errors import ConfigError

__all__ = [
    "DAMPING_GRID",
    "DAMPING_NODES",
    "SEEN_RANGE",
    "Component",
    "LaplaceImportanceSampler",
    "Weighted",
    "adapt_components",
    "damped_fits",
    "damping_quadrature",
    "damping_helps",
    "importance_round",
    "laplace_component",
    "refine_mode",
    "resample",
    "restitution_estimate",
    "restitution_fits",
    "restitution_profile",
    "stops_dead",
    "search_modes",
    "seen_range_posterior",
    "to_z",
    "turn_bounds",
    "weigh",
    "x_from_z",
]

FloatArray = NDArray[np.float64]
BoolArray = NDArray[np.bool_]
IntArray = NDArray[np.intp]

# Degrees of freedom and scale (× the covariance's sd) of the main and the
# defensive components.
_DF_MAIN, _SCALE_MAIN = 5.0, 1.3
_DF_DEFENSIVE, _SCALE_DEFENSIVE = 3.0, 3.0
# Share of each kind's draws that its defensive component takes.
_DEFENSIVE_SHARE = 0.2
# Below this share a component still gets this share of the second round's draws.
_MIN_KIND_SHARE = 0.05
# A kind found only by the draws gets a component above this weighted mass.
_NEW_KIND_MASS = 0.01
# Fewest effective draws a refit covariance is trusted with.
_MIN_FIT_ESS = 30.0
# First-round share of a component with F from its prior, against its mode's main one.
_FLAT_F_SHARE = 0.3
# Fewer effective draws than this after the second round call for another,
# up to this many rounds in all.
_GOOD_ESS = 300.0
_MAX_ROUNDS = 6
# A freed mode further below the best than this is not added [nats].
_FREE_WINDOW = 60.0
# A refined best mode whose noise sd exceeds the data's robust estimate by
# this factor fits the series badly (a bounce too many or too few): search
# again, up to this many searches in all.
_MISFIT = 1.15
_SEARCHES = 3
# Beyond this factor the model does not follow the series at all (a tracking
# fault, a joint the model cannot describe) or the search ended bounces off
# the path: one more search, no third.
_UNFIT = 5.0
# Beyond this factor even the best model's best fit is not trusted: the answer
# is the range seen (LaplaceImportanceSampler.misfit_limit's default).
_UNTRUSTED = 8.0
# A search that found nothing better is followed by another only below this
# factor: above it the misfit is mostly the model's (real joints: 2.5-4).
_CLOSE = 2.0
# Another search's modes join only if its best is better by this much [nats]:
# a different path, not the same one polished a little further.
_BETTER = 5.0
# Batches of the R-hat over weighted draws.
_BATCHES = 4
# A best undamped fit whose noise sd exceeds the robust estimate by this
# factor is weighed against damped models (:func:`damped_fits`), once the
# probe (:func:`damping_helps`) finds 5 nats. At 1.5 a damped door of 45
# samples (σ 1.15-1.47 σ̂ undamped) was read undamped, F 9.5 for a truth of
# 1, at 8 of 12 noise seeds. The probe (9 ms) passes none of the bench's
# 100 series; at 1.0 it ran on 37 of them (the median 2-5 ms up), at 1.1 on 13.
_DAMPED_MISFIT = 1.1
#: Damping rates [1/s] of the coarse search for the best one: a factor of 2
#: apart, from a slight loss (1.5 /s: a third of the speed in 0.7 s) to a
#: heavy one (48 /s: gone in a few samples at 30 Hz). A factor of 3 (four
#: rates) read the kitchen door's 12.4 /s as 13.2 instead of 12.4.
DAMPING_GRID: tuple[float, ...] = (1.5, 3.0, 6.0, 12.0, 24.0, 48.0)
# A best elastic fit whose noise sd exceeds the robust estimate by this
# factor is weighed against limits that lose speed (:func:`restitution_fits`).
_RESTITUTION_MISFIT = 1.15
# The restitution coefficients allowed, and how far from the speed ratio
# read off the bounces the profile walks (:func:`restitution_profile`).
_RESTITUTION_BOUNDS = (0.02, 1.0)
# Where a series stops dead at a limit (:func:`stops_dead`), the profile
# starts at this coefficient.
_DEAD_STOP = 0.1
_RESTITUTION_SPAN = 0.04
# Samples on either side of a bounce that :func:`restitution_estimate` reads.
_BOUNCE_SIDE = 3
# The profile's first spacing, its uphill steps and halvings at most, and
# how far below the peak a neighbour still joins the quadrature [nats].
_RESTITUTION_STEP = 0.005
_RESTITUTION_WALK = 8
_RESTITUTION_HALVINGS = 4
_RESTITUTION_KEEP = 10.0
# The probe's grid (:func:`damping_helps`): friction and initial velocity as
# multiples of the undamped mode's.
_PROBE_F = np.concatenate([[0.0], np.geomspace(0.02, 1.5, 11)])
_PROBE_V = np.geomspace(0.6, 2.0, 12)
# Rates weighed around the best one: this factor apart, two either side.
_RATE_STEP = 2.0 ** (1.0 / 3.0)
# Importance rounds of a damped model at most.
_DAMPED_ROUNDS = 3
#: Nodes of the quadrature over the damping rate [1/s]
#: (:func:`damping_quadrature`): a factor of 2 apart, from 0.05 /s (5 %
#: of the speed gone in a second) to 12.8 /s.
DAMPING_NODES: tuple[float, ...] = tuple(0.05 * 2.0**k for k in range(9))
# The walk up the nodes stops where the Laplace evidence falls this far below
# the best so far [nats]; a node is weighed where its Laplace weight is at
# least this share of the largest (the undamped fit's at least), with this
# many particles, this many nodes at most.
_NODE_DROP = 6.0
_NODE_KEEP = 1e-2
_NODE_PARTICLES = 300
_NODE_WEIGHED = 3
# A node is added halfway between the best one and a neighbour more than
# this far below it [nats], this many times at most.
_NODE_SPLIT = 3.0
_NODE_HALVINGS = 8
# The grid about the ridge's continuation at the next node: friction and
# start speed as multiples of the predicted and the last node's.
_RIDGE_F = np.geomspace(0.7, 1.4, 11)
_RIDGE_V = 1.0 + np.linspace(-0.1, 0.1, 9)
# An end rate whose evidence is within this of the best calls for the next
# rate beyond it [nats], up to this many more rates.
_RATE_EDGE = 3.0
_RATE_EXTRA = 6
#: Sampler name (before ``:reason``) of :func:`seen_range_posterior`'s results.
SEEN_RANGE = "seen_range"
# Smallest friction the log-F coordinate represents [rad/s² or m/s²].
F_TINY = 1e-12


def to_z(x: FloatArray) -> FloatArray:
    """Rows (L, U, F, p0, v0, σ) -> (L, U, log F, p0, v0/√F, log σ); shape (m, 6)."""
    z = np.array(x, dtype=np.float64)
    f = np.maximum(z[:, 2], F_TINY)
    z[:, 2] = np.log(f)
    z[:, 4] = z[:, 4] / np.sqrt(f)
    with np.errstate(divide="ignore"):
        z[:, 5] = np.log(z[:, 5])
    return z


@nb.njit(cache=True)
def _x_from_z_kernel(z: FloatArray) -> FloatArray:
    x = z.copy()
    for i in range(z.shape[0]):
        x[i, 2] = np.exp(z[i, 2])
        x[i, 4] = z[i, 4] * np.exp(0.5 * z[i, 2])
        x[i, 5] = np.exp(z[i, 5])
    return x


def x_from_z(z: FloatArray) -> FloatArray:
    """Inverse of :func:`to_z`; shape (m, 6)."""
    return np.asarray(_x_from_z_kernel(np.ascontiguousarray(z, dtype=np.float64)))


@nb.njit(cache=True)
def _with_jacobian(lp: FloatArray, z: FloatArray) -> FloatArray:
    """``lp + 1.5 log F + log σ`` at rows ``z``, NaN as −inf."""
    out = np.empty(lp.size)
    for i in range(lp.size):
        v = lp[i] + 1.5 * z[i, 2] + z[i, 5]
        out[i] = -np.inf if np.isnan(v) else v
    return out


def _log_target(post: LogPosterior, z: FloatArray) -> tuple[FloatArray, IntArray]:
    """Log posterior density in z (with the Jacobian F^1.5·σ) and each row's kind of bounce."""
    z = np.ascontiguousarray(z, dtype=np.float64)
    lp, kinds = post.with_kinds(_x_from_z_kernel(z))
    return np.asarray(_with_jacobian(lp, z)), kinds


def _steps(post: LogPosterior, x: FloatArray) -> FloatArray:
    """Finite-difference steps in z at ``x``: a fraction of the noise for positions."""
    s = post.sigma_hat
    root_f = np.sqrt(max(float(x[2]), 1e-6))
    return np.array([0.3 * s, 0.3 * s, 0.01, 0.3 * s, 0.3 * s / (post.dt * root_f), 0.02])


# Index pairs (a < b) of k coordinates, k = 0..6, shape (k(k-1)/2, 2).
_PAIRS = [
    np.array([(a, b) for a in range(k) for b in range(a + 1, k)], dtype=np.intp).reshape(-1, 2)
    for k in range(7)
]
_SIGNS = np.array([(1.0, 1.0), (1.0, -1.0), (-1.0, 1.0), (-1.0, -1.0)])


@nb.njit(cache=True)
def _stencil(z: FloatArray, basis: FloatArray, idx: IntArray, pairs: IntArray) -> FloatArray:
    """The centre, ± each column of ``basis`` and the four sign pairs of each two, in z rows."""
    k = idx.size
    pts = np.empty((1 + 2 * k + 4 * pairs.shape[0], z.size))
    for r in range(pts.shape[0]):
        pts[r] = z
    for a in range(k):
        for j in range(k):
            pts[1 + 2 * a, idx[j]] = z[idx[j]] + basis[j, a]
            pts[2 + 2 * a, idx[j]] = z[idx[j]] + -basis[j, a]
    base = 1 + 2 * k
    for p in range(pairs.shape[0]):
        a, b = pairs[p, 0], pairs[p, 1]
        for q in range(4):
            for j in range(k):
                off = _SIGNS[q, 0] * basis[j, a] + _SIGNS[q, 1] * basis[j, b]
                pts[base + 4 * p + q, idx[j]] = z[idx[j]] + off
    return pts


def _derivatives(
    post: LogPosterior, z: FloatArray, basis: FloatArray, idx: IntArray
) -> tuple[float, FloatArray, FloatArray]:
    """Value, gradient and Hessian of the log target along the columns of ``basis``, one call.

    ``basis`` is shape (k, k): column ``a`` is the step, in the coordinates
    ``idx`` of z, of the a-th direction. Central differences; a stencil
    point outside the support counts as 50 nats below the centre, so a kink
    of the model cannot break the Hessian. The support's edge ``L <= p0 <=
    U`` is the exception: a start at a limit (a drawer knocked open from
    shut) puts the mode on it, the likelihood goes on smoothly past it (a
    path that starts a little below L and moves up), and the posterior is
    that smooth density cut by the edge, so the stencil takes the density
    past it as it is: ``post`` is the posterior with
    ``LogPosterior.start_within`` off. Counted as 50 nats down, the edge
    read the apartment's bouncing drawer 3-6 times too narrow (log σ's sd
    0.015 for 0.085), and its importance weights left 3-45 draws of
    750-8250 effective.
    """
    k = idx.size
    pairs = _PAIRS[k]
    stencil = _stencil(z, np.ascontiguousarray(basis), idx, pairs)
    f, _ = _log_target(post, stencil)
    if not np.isfinite(f[0]):
        # A centre outside the support (σ at a bound of its prior): no slope,
        # unit curvature along the current axes.
        return float(f[0]), np.zeros(k), -np.eye(k)
    grad, hess = _differences(f, k, pairs)
    return float(f[0]), grad, hess


_CROSS = np.array([0.25, -0.25, -0.25, 0.25])


@nb.njit(cache=True)
def _differences(f: FloatArray, k: int, pairs: IntArray) -> tuple[FloatArray, FloatArray]:
    """Gradient and Hessian from the stencil's values ``f`` (:func:`_stencil`'s rows), compiled.

    A value outside the support counts as 50 nats below the centre's.
    """
    f = np.where(np.isfinite(f), f, f[0] - 50.0)
    plus, minus = f[1 : 1 + 2 * k : 2], f[2 : 2 + 2 * k : 2]
    grad = 0.5 * (plus - minus)
    hess = np.diag(plus - 2 * f[0] + minus)
    base = 1 + 2 * k
    quad = np.ascontiguousarray(f[base:]).reshape(-1, 4) @ _CROSS
    for p in range(pairs.shape[0]):
        hess[pairs[p, 0], pairs[p, 1]] = quad[p]
        hess[pairs[p, 1], pairs[p, 0]] = quad[p]
    return grad, hess


def _floored_inverse(hess: FloatArray, floor: float) -> FloatArray:
    """Inverse of |−Hessian|: eigenvalues by magnitude, floored (positive definite).

    A negative curvature (a saddle, far from the mode) keeps its scale
    instead of being read as a flat direction.
    """
    vals, vecs = np.linalg.eigh(-0.5 * (hess + hess.T))
    return np.asarray((vecs / np.maximum(np.abs(vals), floor)) @ vecs.T)


@nb.njit(cache=True)
def _pass_axes(
    hess: FloatArray, basis: FloatArray, floor: float
) -> tuple[FloatArray, FloatArray, FloatArray]:
    """One pass's linear algebra in :func:`_local_fit`, compiled: ``(cov_u, cov, next basis)``.

    ``cov_u`` is :func:`_floored_inverse` of ``hess`` (in ``basis``'
    coordinates), ``cov`` the same in z, and the next basis its principal
    axes one sd long. The same operations as NumPy's, in the same order
    (LAPACK's ``eigh`` and BLAS's products both ways): the same numbers.
    """
    vals, vecs = np.linalg.eigh(-0.5 * (hess + hess.T))
    cov_u = (vecs / np.maximum(np.abs(vals), floor)) @ vecs.T
    cov = basis @ cov_u @ basis.T
    vals, vecs = np.linalg.eigh(0.5 * (cov + cov.T))
    return cov_u, cov, vecs * np.sqrt(np.maximum(vals, 1e-300))


def _curved_mask(post: LogPosterior, x: FloatArray) -> tuple[BoolArray, int]:
    """Coordinates the likelihood bends in at ``x``: reached limits, and the rest; its kind."""
    kind = int(post.bounce_kinds(x[None, :])[0])
    return np.array([bool(kind & 1), bool(kind & 2), True, True, True, True]), kind


def _walls(curved: BoolArray) -> FloatArray:
    """The start's walls at the reached limits, rows ``a`` with ``a·z >= 0`` inside; shape (w, 6).

    ``p0 - L >= 0`` where the lower limit is reached, ``U - p0 >= 0`` where
    the upper is (an unreached limit lies beyond the whole path).
    """
    rows = []
    if curved[0]:
        rows.append([-1.0, 0.0, 0.0, 1.0, 0.0, 0.0])
    if curved[1]:
        rows.append([0.0, 1.0, 0.0, -1.0, 0.0, 0.0])
    return np.asarray(rows, dtype=np.float64).reshape(-1, 6)


def _held_step(
    z: FloatArray,
    cov_u: FloatArray,
    grad: FloatArray,
    basis: FloatArray,
    idx: IntArray,
    *,
    walls: FloatArray,
) -> FloatArray:
    """The Newton step ``cov_u @ grad`` (in ``basis``' coordinates), held at the walls it crosses.

    A start at a reached limit is a mode on the support's edge (a drawer
    knocked open from shut: the likelihood would have the start below the
    limit): the step that would cross a wall (rows of ``walls``, see
    :func:`_walls`) is the quadratic model's best step that ends on it
    (Lagrange multipliers), so the point moves along the wall. (Compiled,
    the products of two walls' rows came out an ulp or two apart from
    NumPy's: it stays in NumPy.)
    """
    step = cov_u @ grad
    if walls.shape[0] == 0:
        return np.asarray(step)
    normals = walls[:, idx] @ basis
    gaps = walls @ z
    crossed = gaps + normals @ step < 0.0
    if not np.any(crossed):
        return np.asarray(step)
    a, c = normals[crossed], -gaps[crossed]
    lam = np.linalg.solve(a @ cov_u @ a.T, a @ step - c)
    return np.asarray(cov_u @ (grad - a.T @ lam))


@nb.njit(cache=True)
def _trial_rows(
    z: FloatArray, basis: FloatArray, step: FloatArray, idx: IntArray, curved: BoolArray
) -> FloatArray:
    """Four points along the Newton ``step``: 1, 1/2, 1/4 and 1/10 of it; shape (4, 6).

    The step is at most 10 z units long. A point whose start lies past a
    reached limit is moved onto it: only rounding puts a held step's point
    (:func:`_held_step`) past its wall. Compiled.
    """
    step = step * min(1.0, 10.0 / max(np.abs(step).max(), 1e-300))
    move = basis @ step
    trial = np.empty((4, z.size))
    fractions = np.array([1.0, 0.5, 0.25, 0.1])
    for r in range(4):
        trial[r] = z
        for j in range(idx.size):
            trial[r, idx[j]] += fractions[r] * move[j]
    if curved[0]:
        trial[:, 3] = np.maximum(trial[:, 3], trial[:, 0])
    if curved[1]:
        trial[:, 3] = np.minimum(trial[:, 3], trial[:, 1])
    return trial


def _local_fit(
    post: LogPosterior, x: FloatArray, *, newton: int, passes: int
) -> tuple[FloatArray, FloatArray, BoolArray, int]:
    """Newton steps and Hessian passes in the posterior's own axes.

    The posterior at a bounce is a thin ridge (correlations of 0.99+), so
    each pass takes its finite differences along the principal axes of the
    previous pass's covariance, one sd long: the first along the coordinates
    with steps of a fraction of the noise. A Newton pass also moves to the
    best of four step lengths along the (damped) Newton step; once none
    improves by 0.01 nats the passes stop, that pass's Hessian being at the
    final point along axes already to scale. A step that would carry the
    start past a reached limit is held on it (:func:`_held_step`).

    Returns:
        ``(x, cov, curved, kind)``: the final point shape (6,); the
        covariance over the curved coordinates in z; the mask of those; the
        kind of bounce at ``x``.
    """
    curved, kind = _curved_mask(post, x)
    x = _park_flat_limits(post, x, curved)
    # A σ at a bound of its prior (a series the model cannot follow) would
    # leave the centre outside the support after the round trip through log σ.
    x[5] = np.clip(x[5], post.noise_lo * (1 + 1e-6), post.noise_hi * (1 - 1e-6))
    idx = np.flatnonzero(curved)
    walls = _walls(curved)
    past_edge = replace(post, start_within=False)
    basis = np.diag(_steps(post, x)[idx])
    z = to_z(x[None, :])[0]
    cov = basis @ basis.T
    moves = 0
    for it in range(newton + passes):
        f0, grad, hess = _derivatives(past_edge, z, basis, idx)
        cov_u, cov, next_basis = _pass_axes(hess, np.ascontiguousarray(basis), 1e-2)
        # The first pass only finds the axes: its steps are not yet to scale.
        if it > 0 and moves < newton:
            moves += 1
            step = _held_step(z, cov_u, grad, basis, idx, walls=walls)
            trial = _trial_rows(z, basis, step, idx, curved)
            f_trial, _ = _log_target(post, trial)
            best = int(np.argmax(f_trial))
            if f_trial[best] > f0 + 1e-2:
                z = trial[best]
            elif it >= 2:
                # Converged: this pass measured the Hessian at the final
                # point along axes already twice refined.
                break
        basis = next_basis
    x_new = x_from_z(z[None, :])[0]
    new_curved, new_kind = _curved_mask(post, x_new)
    if new_kind != kind:
        # A step carried the point into another kind: keep the start's.
        return _local_fit(post, x, newton=0, passes=passes) if newton else (x, cov, curved, kind)
    return x_new, cov, new_curved, new_kind


def _park_flat_limits(post: LogPosterior, x: FloatArray, curved: BoolArray) -> FloatArray:
    """``x`` with each unreached limit well beyond the path, so no stencil step meets it."""
    low, high = _path_bounds(post, x)
    margin = max(20.0 * post.sigma_hat, 0.01)
    out = x.copy()
    if not curved[0]:
        out[0] = min(out[0], low - margin)
    if not curved[1]:
        out[1] = max(out[1], high + margin)
    return out


def with_free_mode(post: LogPosterior, modes: FloatArray) -> FloatArray:
    """``modes`` (shape (k, 6)) and, if none of them reaches no limit, the best one freed.

    The search ranks kinds by density, but a path that reaches no limit
    leaves both limits flat over their prior, which can outweigh a denser
    bounce many times over (two samples that a bounce also explains). The
    best mode with both limits moved beyond its path stands for that kind,
    unless it is more than 60 nats below the best.
    """
    kinds = post.bounce_kinds(modes)
    if np.any(kinds == 0):
        return modes
    free = _park_flat_limits(post, modes[0], np.zeros(6, dtype=np.bool_))
    lp = post(np.vstack([modes[:1], free[None, :]]))
    if not lp[1] >= lp[0] - _FREE_WINDOW:
        return modes
    return np.vstack([modes, free[None, :]])


def search_modes(
    post: LogPosterior,
    *,
    rng: np.random.Generator,
    config: InferenceConfig,
    polish_full: bool,
    refine: bool,
) -> FloatArray:
    """:func:`~dofscout.dynamics.search.find_modes`, run again if its best mode misfits.

    A search that ends a bounce off the path (a drawer bouncing several
    times, the best mode one bounce short or over) leaves residuals above
    the noise: at the best mode, Newton-refined on the full model
    (``refine``, :func:`refine_mode`), σ exceeds the robust estimate ``σ̂``
    by 15 % or more, which a good fit seldom does. Another search from a
    fresh population then runs (three searches in all); one whose best mode
    is 5 nats better puts its modes first, before the earlier ones. After
    one that finds nothing better, another runs only while σ < 2 σ̂ (a real
    joint's series, which the model follows less well, stops there). Beyond five
    times ``σ̂`` either the model does not follow the series whatever the
    search or the search ended bounces off the path (a drawer knocked open
    at 1.7 m/s, bouncing four times: σ 8 σ̂ and 200 nats below the truth's
    mode in one search of five): one more search runs, no third.
    Before those, a series whose best mode lies above 1.15 σ̂ or that
    reverses three times or more (:func:`~dofscout.dynamics.horizon.reversals`)
    is fitted again over a growing horizon
    (:func:`~dofscout.dynamics.horizon.horizon_fit`): on a drawer knocked
    open hard, bouncing 5-12 times, the population search's best ended
    4-850 nats below the truth's mode in 85 of 180 series (one at 1.1 σ̂,
    58 nats below), the horizon's in none; its row, if 5 nats better, goes
    first.
    Rows as :func:`~dofscout.dynamics.search.find_modes`' (the first refined).
    """
    best = find_modes(post, rng=rng, config=config, polish_full=polish_full)
    if refine:
        best[0] = refine_mode(post, best[0])
    if (
        best[0, 5] / post.sigma_hat > _MISFIT
        or reversals(post.obs, post.sigma_hat) >= MANY_REVERSALS
    ):
        # A misfit or many bounces: the fit over a growing horizon reaches the
        # mode that the population's candidates, placed all at once, land beside.
        grown = horizon_fit(post, refine_mode)
        if grown is not None and post(grown[None, :])[0] > post(best[:1])[0] + _BETTER:
            best = np.vstack([grown[None, :], best])
    # Searches past the first draw from a generator seeded by the first's
    # result, so that the sampler's own stream is the same whether or not
    # they run.
    extra = np.random.default_rng(np.frombuffer(best.tobytes(), dtype=np.uint32))
    stalled = False
    for again in range(_SEARCHES - 1):
        ratio = best[0, 5] / post.sigma_hat
        if ratio <= _MISFIT or (again and ratio >= _UNFIT) or (stalled and ratio >= _CLOSE):
            break
        modes = find_modes(post, rng=extra, config=config, polish_full=polish_full)
        if refine:
            modes[0] = refine_mode(post, modes[0])
        stalled = not post(modes[:1])[0] > post(best[:1])[0] + _BETTER
        if not stalled:
            # The earlier modes stay as components too: the weights decide.
            best = np.vstack([modes, best])
    return best


def refine_mode(post: LogPosterior, x_mode: FloatArray, *, newton: int = 4) -> FloatArray:
    """Newton steps on the full model from ``x_mode`` (shape (6,)); the best point, shape (6,)."""
    return _local_fit(post, x_mode, newton=newton, passes=0)[0]


@dataclass(frozen=True)
class Component:
    """One component of the proposal, in z coordinates.

    Attributes:
        centre: shape (6,), z of the centre (flat coordinates: unused).
        curved: shape (6,), the coordinates the Student-t covers.
        chol: shape (k, k), Cholesky factor of the t's scale, k = curved.sum().
        df: the t's degrees of freedom.
        lower_below: a flat L is drawn from its prior below this [rad or m].
        upper_above: a flat U is drawn from its prior above this [rad or m].
        kind: the kind of bounce the component stands for.
        defensive: a wide component that only bounds the weights.
    """

    centre: FloatArray
    curved: BoolArray
    chol: FloatArray
    df: float
    lower_below: float
    upper_above: float
    kind: int
    defensive: bool = False

    def widened(self, factor: float, df: float, slack: float) -> "Component":
        """The same component with the t's scale × ``factor`` and flat bounds moved by ``slack``."""
        return Component(
            self.centre, self.curved, self.chol * factor, df,
            self.lower_below + slack, self.upper_above - slack, self.kind, defensive=True,
        )  # fmt: skip


def _marginal_logpdf(
    prior: ThetaPrior, index: int, values: FloatArray, above: float, below: float
) -> FloatArray:
    """Log density of θ[index]'s prior marginal truncated to (above, below); shape (m,)."""
    if isinstance(prior, GaussianPrior):
        mu, s = float(prior.mean[index]), float(prior.sd[index])
        a, b = (above - mu) / s, (below - mu) / s
        log_mass = float(np.log(max(float(ndtr(b) - ndtr(a)), 1e-300)))
        dens = -0.5 * ((values - mu) / s) ** 2 - np.log(s) - 0.5 * np.log(2 * np.pi) - log_mass
    else:
        lo, hi = max(float(prior.low[index]), above), min(float(prior.high[index]), below)
        dens = np.full(values.shape, -np.log(max(hi - lo, 1e-300)))
    inside = (values > above) & (values < below)
    return np.asarray(np.where(inside, dens, -np.inf))


def _t_draws(
    rng: np.random.Generator, centre: FloatArray, chol: FloatArray, df: float, n: int
) -> FloatArray:
    z = np.einsum("nk,jk->nj", rng.standard_normal((n, centre.size)), chol)
    return np.asarray(centre + z * np.sqrt(df / rng.chisquare(df, size=n))[:, None])


@nb.njit(cache=True)
def _t_quad(x: FloatArray, centre: FloatArray, chol: FloatArray) -> FloatArray:
    """Squared Mahalanobis lengths of rows ``x`` (m, k): forward substitution in ``chol``."""
    m, k = x.shape
    out = np.empty(m)
    r = np.empty(k)
    for i in range(m):
        quad = 0.0
        for a in range(k):
            acc = x[i, a] - centre[a]
            for b in range(a):
                acc -= chol[a, b] * r[b]
            r[a] = acc / chol[a, a]
            quad += r[a] * r[a]
        out[i] = quad
    return out


def _t_logpdf(x: FloatArray, centre: FloatArray, chol: FloatArray, df: float) -> FloatArray:
    d = centre.size
    quad = _t_quad(np.ascontiguousarray(x), centre, np.ascontiguousarray(chol))
    log_norm = (
        gammaln(0.5 * (df + d)) - gammaln(0.5 * df) - 0.5 * d * np.log(df * np.pi)
        - float(np.sum(np.log(np.diag(chol))))
    )  # fmt: skip
    return np.asarray(log_norm - 0.5 * (df + d) * np.log1p(quad / df))


def _draw(comp: Component, prior: ThetaPrior, rng: np.random.Generator, n: int) -> FloatArray:
    """``n`` draws of one component; shape (n, 6) in z."""
    z = np.tile(comp.centre, (n, 1))
    z[:, comp.curved] = _t_draws(rng, comp.centre[comp.curved], comp.chol, comp.df, n)
    if not comp.curved[0]:
        z[:, 0] = prior.marginal_sample(rng, 0, n, below=comp.lower_below)
    if not comp.curved[1]:
        z[:, 1] = prior.marginal_sample(rng, 1, n, above=comp.upper_above)
    if not comp.curved[2]:
        z[:, 2] = np.log(prior.marginal_sample(rng, 2, n, above=0.0))
    # A truncated marginal without mass gives NaN: the target rejects such rows.
    return np.asarray(np.where(np.isnan(z), np.inf, z))


def _log_density(comp: Component, prior: ThetaPrior, z: FloatArray) -> FloatArray:
    """Log density of one component at rows ``z`` shape (m, 6); shape (m,)."""
    out = _t_logpdf(z[:, comp.curved], comp.centre[comp.curved], comp.chol, comp.df)
    if not comp.curved[0]:
        out += _marginal_logpdf(prior, 0, z[:, 0], -np.inf, comp.lower_below)
    if not comp.curved[1]:
        out += _marginal_logpdf(prior, 1, z[:, 1], comp.upper_above, np.inf)
    if not comp.curved[2]:
        with np.errstate(over="ignore"):
            f = np.exp(z[:, 2])
        out += _marginal_logpdf(prior, 2, f, 0.0, np.inf) + z[:, 2]
    return np.asarray(np.where(np.isnan(out), -np.inf, out))


def _path_bounds(post: LogPosterior, x: FloatArray) -> tuple[float, float]:
    path = simulate(
        x[None, :],
        post.obs.shape[0],
        post.dt,
        substeps=post.substeps,
        damping=post.damping,
        restitution=post.restitution,
    )[0]
    return float(path.min()), float(path.max())


def _psd_cholesky(cov: FloatArray) -> FloatArray:
    """Cholesky factor of a covariance that rounding may have left a little indefinite.

    A mode at a bound (F at its floor under a heavy damping: eigenvalues
    from 1e-3 to 7e12) can give a floored inverse whose smallest eigenvalue
    rounds below zero; those are raised to 1e-13 of the largest (a wider
    proposal there, which the weights correct).
    """
    sym = 0.5 * (cov + cov.T)
    try:
        return np.asarray(np.linalg.cholesky(sym))
    except np.linalg.LinAlgError:
        vals, vecs = np.linalg.eigh(sym)
        vals = np.maximum(vals, 1e-13 * float(np.max(np.abs(vals))))
        return np.asarray(np.linalg.cholesky((vecs * vals) @ vecs.T))


def laplace_component(
    post: LogPosterior, x_mode: FloatArray, *, newton: int = 0
) -> tuple[Component, ...]:
    """The Student-t at a mode with its Laplace covariance; flat coordinates from the prior.

    Args:
        post: the log posterior.
        x_mode: shape (6,), the mode (L, U, F, p0, v0, σ).
        newton: Newton steps first (:func:`refine_mode`'s stage, sharing its
            Hessians).

    Returns:
        The main component (scale 1.3× the Laplace sd, 5 dof) and a second
        one drawing F from its prior and the rest from their Laplace
        conditional given F: a joint that hardly moves leaves F at its
        prior, and one that stops at once leaves a ridge up to the prior's
        bound, which no t in log F covers (a finite-difference Hessian next
        to that bound reads it as narrow); the weights choose between the two.
    """
    x, cov, curved, kind = _local_fit(post, x_mode, newton=newton, passes=2)
    z = to_z(x[None, :])[0]
    low, high = _path_bounds(post, x)
    chol = np.asarray(_psd_cholesky(cov) * _SCALE_MAIN, dtype=np.float64)
    out = [Component(z, curved, chol, _DF_MAIN, low, high, kind)]
    idx = np.flatnonzero(curved)
    f_pos = int(np.flatnonzero(idx == 2)[0])
    flat = curved.copy()
    flat[2] = False
    keep = np.flatnonzero(idx != 2)
    cond = (
        cov[np.ix_(keep, keep)] - np.outer(cov[keep, f_pos], cov[f_pos, keep]) / cov[f_pos, f_pos]
    )
    chol_c = _psd_cholesky(cond) * _SCALE_MAIN
    out.append(Component(z, flat, chol_c, _DF_MAIN, low, high, kind))
    return tuple(out)


def _defensive(comp: Component, post: LogPosterior) -> Component:
    return comp.widened(_SCALE_DEFENSIVE / _SCALE_MAIN, _DF_DEFENSIVE, 5.0 * post.sigma_hat)


def _allocation(shares: FloatArray, total: int) -> IntArray:
    """Largest-remainder split of ``total`` draws by ``shares`` (which sum to 1)."""
    raw = np.asarray(shares, dtype=np.float64) * total
    counts = np.floor(raw).astype(np.intp)
    order = np.argsort(-(raw - counts), kind="stable")
    counts[order[: total - int(counts.sum())]] += 1
    return counts


@dataclass(frozen=True)
class Round:
    """The draws of one importance round and what they need later.

    Attributes:
        z: shape (m, 6), the draws in z.
        log_target: shape (m,), the log target at them [nats].
        kinds: shape (m,), their kinds of bounce (−1 outside the support).
        components: the proposal's components.
        shares: shape (c,), each component's share of the draws.
        origin: shape (m,), the component each draw came from.
        log_q: shape (m,), the proposal's log density at the draws.
        mixture: the proposal packed for its log density.
    """

    z: FloatArray
    log_target: FloatArray
    kinds: IntArray
    components: tuple[Component, ...]
    shares: FloatArray
    origin: IntArray
    log_q: FloatArray
    mixture: "Mixture"


def _logsumexp0(a: FloatArray) -> FloatArray:
    """Log-sum-exp over axis 0 of shape (c, m) -> (m,); −inf where a column is all −inf."""
    top = np.max(a, axis=0)
    safe = np.where(np.isfinite(top), top, 0.0)
    with np.errstate(divide="ignore"):
        return np.asarray(safe + np.log(np.sum(np.exp(a - safe), axis=0)))


def _log_mixture_numpy(
    components: tuple[Component, ...], shares: FloatArray, prior: ThetaPrior, z: FloatArray
) -> FloatArray:
    """The mixture's log density at rows ``z`` in NumPy (the reference :class:`Mixture` follows)."""
    parts = np.array([_log_density(c, prior, z) for c in components])
    with np.errstate(divide="ignore"):
        return _logsumexp0(parts + np.log(shares)[:, None])


# Per flat coordinate of a component (L, U, F) in :class:`Mixture`'s table:
# Gaussian or not, mean, sd, log sd, log √(2π), log of the truncated mass,
# the uniform's log density, and the open interval (above, below).
_GAUSS, _MU, _SD, _LOG_SD, _LOG_ROOT_2PI, _LOG_MASS, _UNIFORM, _ABOVE, _BELOW = range(9)


def _flat_row(prior: ThetaPrior, index: int, above: float, below: float) -> FloatArray:
    """The constants of :func:`_marginal_logpdf` for θ[index] on (above, below); shape (9,)."""
    row = np.zeros(9)
    row[_ABOVE], row[_BELOW] = above, below
    if isinstance(prior, GaussianPrior):
        mu, s = float(prior.mean[index]), float(prior.sd[index])
        a, b = (above - mu) / s, (below - mu) / s
        row[_GAUSS], row[_MU], row[_SD] = 1.0, mu, s
        row[_LOG_SD], row[_LOG_ROOT_2PI] = np.log(s), 0.5 * np.log(2 * np.pi)
        row[_LOG_MASS] = float(np.log(max(float(ndtr(b) - ndtr(a)), 1e-300)))
    else:
        lo, hi = max(float(prior.low[index]), above), min(float(prior.high[index]), below)
        row[_UNIFORM] = -np.log(max(hi - lo, 1e-300))
    return row


@nb.njit(cache=True)
def _flat_logpdf(v: float, row: FloatArray) -> float:
    """:func:`_marginal_logpdf` at one value from its :func:`_flat_row`, the same operations."""
    if not (v > row[_ABOVE] and v < row[_BELOW]):
        return -np.inf
    if row[_GAUSS] > 0.0:
        t = (v - row[_MU]) / row[_SD]
        return float(-0.5 * (t * t) - row[_LOG_SD] - row[_LOG_ROOT_2PI] - row[_LOG_MASS])
    return float(row[_UNIFORM])


@nb.njit(cache=True)
def _mixture_kernel(  # noqa: PLR0913, PLR0917  # the mixture's packed arrays
    z: FloatArray,
    idx: IntArray,
    dims: IntArray,
    centre: FloatArray,
    chol: FloatArray,
    df: FloatArray,
    log_norm: FloatArray,
    flat: BoolArray,
    table: FloatArray,
    log_share: FloatArray,
) -> FloatArray:
    """Log density of the mixture at rows ``z`` (m, 6): each component's, then log-sum-exp.

    The operations and their order are :func:`_log_mixture_numpy`'s, so the
    result is the same to the bit.
    """
    m = z.shape[0]
    c = dims.size
    parts = np.empty((c, m))
    r = np.empty(6)
    for j in range(c):
        k = dims[j]
        power = 0.5 * (df[j] + k)
        for i in range(m):
            quad = 0.0
            for a in range(k):
                acc = z[i, idx[j, a]] - centre[j, a]
                for b in range(a):
                    acc -= chol[j, a, b] * r[b]
                r[a] = acc / chol[j, a, a]
                quad += r[a] * r[a]
            out = log_norm[j] - power * np.log1p(quad / df[j])
            if flat[j, 0]:
                out += _flat_logpdf(z[i, 0], table[j, 0])
            if flat[j, 1]:
                out += _flat_logpdf(z[i, 1], table[j, 1])
            if flat[j, 2]:
                out += _flat_logpdf(np.exp(z[i, 2]), table[j, 2]) + z[i, 2]
            parts[j, i] = -np.inf if np.isnan(out) else out + log_share[j]
    res = np.empty(m)
    for i in range(m):
        top = parts[0, i]
        for j in range(1, c):
            top = max(top, parts[j, i])
        safe = top if np.isfinite(top) else 0.0
        total = 0.0
        for j in range(c):
            total += np.exp(parts[j, i] - safe)
        res[i] = safe + np.log(total)
    return res


@functools.lru_cache(maxsize=64)
def _t_norm(df: float, d: int) -> float:
    """The Student-t's log normaliser in ``d`` dimensions at unit scale (:func:`_t_logpdf`'s)."""
    return float(gammaln(0.5 * (df + d)) - gammaln(0.5 * df) - 0.5 * d * np.log(df * np.pi))


@dataclass(frozen=True)
class Mixture:
    """A proposal's components and shares packed once for its compiled log density.

    Attributes:
        components: the components.
        shares: shape (c,), their shares.
        arrays: the packed arrays of :func:`_mixture_kernel` (curved
            coordinates, their count, centres, Cholesky factors, degrees of
            freedom, the t's log normalisers, the flat coordinates and their
            prior constants, the log shares), each with a leading axis c.
    """

    components: tuple[Component, ...]
    shares: FloatArray
    arrays: tuple[
        IntArray,
        IntArray,
        FloatArray,
        FloatArray,
        FloatArray,
        FloatArray,
        BoolArray,
        FloatArray,
        FloatArray,
    ]

    @classmethod
    def pack(
        cls, components: tuple[Component, ...], shares: FloatArray, prior: ThetaPrior
    ) -> "Mixture":
        """Pack ``components`` (with ``shares``, shape (c,)) under ``prior``."""
        c = len(components)
        idx = np.zeros((c, 6), dtype=np.intp)
        dims = np.zeros(c, dtype=np.intp)
        centre = np.zeros((c, 6))
        chol = np.zeros((c, 6, 6))
        df = np.zeros(c)
        log_norm = np.zeros(c)
        flat = np.zeros((c, 3), dtype=np.bool_)
        table = np.zeros((c, 3, 9))
        f_row = None
        for j, comp in enumerate(components):
            cur = np.flatnonzero(comp.curved)
            d = cur.size
            idx[j, :d], dims[j] = cur, d
            centre[j, :d] = comp.centre[cur]
            chol[j, :d, :d] = comp.chol
            df[j] = comp.df
            log_norm[j] = _t_norm(comp.df, d) - float(np.sum(np.log(np.diag(comp.chol))))
            flat[j] = ~comp.curved[:3]
            if flat[j, 0]:
                table[j, 0] = _flat_row(prior, 0, -np.inf, comp.lower_below)
            if flat[j, 1]:
                table[j, 1] = _flat_row(prior, 1, comp.upper_above, np.inf)
            if flat[j, 2]:
                if f_row is None:
                    f_row = _flat_row(prior, 2, 0.0, np.inf)
                table[j, 2] = f_row
        with np.errstate(divide="ignore"):
            log_share = np.log(np.asarray(shares, dtype=np.float64))
        arrays = (idx, dims, centre, chol, df, log_norm, flat, table, log_share)
        return cls(components, np.asarray(shares, dtype=np.float64), arrays)

    def log_pdf(self, z: FloatArray) -> FloatArray:
        """Log density at rows ``z`` shape (m, 6); shape (m,)."""
        return np.asarray(_mixture_kernel(np.ascontiguousarray(z, dtype=np.float64), *self.arrays))


def with_defensive(
    post: LogPosterior, components: tuple[Component, ...], shares: FloatArray
) -> tuple[tuple[Component, ...], FloatArray]:
    """Each component with F in its t gives a fifth of its share to a defensive copy.

    A component drawing F from its prior is wide along the ridges already.
    """
    shares = np.asarray(shares, dtype=np.float64)
    wide = [i for i, c in enumerate(components) if c.curved[2]]
    out = shares.copy()
    out[wide] *= 1 - _DEFENSIVE_SHARE
    extra = tuple(_defensive(components[i], post) for i in wide)
    return components + extra, np.concatenate([out, _DEFENSIVE_SHARE * shares[wide]])


def importance_round(
    post: LogPosterior,
    components: tuple[Component, ...],
    shares: FloatArray,
    n: int,
    rng: np.random.Generator,
) -> Round:
    """``n`` draws from the mixture (stratified by ``shares``), evaluated in one call."""
    counts = _allocation(shares, n)
    z = np.vstack(
        [_draw(c, post.prior, rng, int(k)) for c, k in zip(components, counts, strict=True)]
    )
    with np.errstate(invalid="ignore", over="ignore"):
        lt, kinds = _log_target(post, z)
    origin = np.repeat(np.arange(len(components)), counts)
    mixture = Mixture.pack(components, counts / n, post.prior)
    return Round(z, lt, kinds, components, counts / n, origin, mixture.log_pdf(z), mixture)


def combined_log_weights(post: LogPosterior, rounds: list[Round]) -> FloatArray:
    """Log weights of all rounds' draws against the mixture of all their proposals."""
    lt = np.concatenate([r.log_target for r in rounds])
    sizes = np.array([r.z.shape[0] for r in rounds], dtype=np.float64)
    # Row s: proposal s at every round's draws (its own draws' densities cached).
    log_q = np.array(
        [
            np.concatenate([r.log_q if r is s else s.mixture.log_pdf(r.z) for r in rounds])
            for s in rounds
        ]
    )
    with np.errstate(divide="ignore"):
        log_q_all = _logsumexp0(log_q + np.log(sizes / sizes.sum())[:, None])
    with np.errstate(invalid="ignore"):
        log_w = lt - log_q_all
    return np.asarray(np.where(np.isfinite(log_w), log_w, -np.inf))


def _normalised(log_w: FloatArray) -> FloatArray:
    top = float(np.max(log_w))
    if not np.isfinite(top):
        return np.full(log_w.shape, 1.0 / log_w.size)
    w = np.exp(log_w - top)
    return np.asarray(w / w.sum())


def _kish(w: FloatArray) -> float:
    total = float(w.sum())
    return total * total / float(np.sum(w * w)) if total > 0 else 0.0


def _refit(comp: Component, z: FloatArray, w: FloatArray) -> Component:
    """``comp`` moved to the weighted mean and covariance (× 1.3²) of draws ``z``.

    With fewer than 30 effective draws only the centre moves.
    """
    if not w.sum() > 0:
        return comp
    w = w / w.sum()
    zk = z[:, comp.curved]
    mean = np.einsum("n,nk->k", w, zk)
    if _kish(w) < _MIN_FIT_ESS:
        # Too few to fit a covariance, enough to say where the mass is.
        centre = comp.centre.copy()
        centre[comp.curved] = mean
        return replace(comp, centre=centre)
    d = zk - mean
    cov = np.einsum("n,nj,nk->jk", w, d, d)
    cov = 0.5 * (cov + cov.T) + np.diag(1e-12 * np.diag(cov) + 1e-300)
    try:
        chol = np.linalg.cholesky(cov) * _SCALE_MAIN
    except np.linalg.LinAlgError:
        return comp
    centre = comp.centre.copy()
    centre[comp.curved] = mean
    return Component(
        centre, comp.curved, chol, _DF_MAIN, comp.lower_below, comp.upper_above, comp.kind
    )


def adapt_components(
    post: LogPosterior, first: Round, log_w: FloatArray, *, defensive: bool
) -> tuple[tuple[Component, ...], FloatArray]:
    """Components refitted to the weighted draws of ``first``, and their shares.

    Each component is refitted to the weighted draws of its kind of bounce
    (:func:`_refit`); flat coordinates keep their bounds. A kind holds its
    weighted mass, split between its components by the mass of the draws
    each produced; a kind with mass but no component gets one at its best
    draw. Every component keeps at least a 5 % share.
    """
    w = _normalised(log_w)
    comps: list[Component] = []
    mass: list[float] = []
    own = [c for c in range(len(first.components)) if not first.components[c].defensive]
    for kind in range(4):
        in_kind = first.kinds == kind
        kind_mass = float(w[in_kind].sum())
        mine = [c for c in own if first.components[c].kind == kind]
        if not mine:
            if kind_mass < _NEW_KIND_MASS:
                continue
            best = int(np.flatnonzero(in_kind)[np.argmax(w[in_kind])])
            x_best = x_from_z(first.z[best][None, :])[0]
            curved, _ = _curved_mask(post, x_best)
            low, high = _path_bounds(post, x_best)
            eye = np.eye(int(curved.sum()))
            comps.append(_refit(Component(first.z[best], curved, eye, _DF_MAIN, low, high, kind),
                                first.z[in_kind], w[in_kind]))  # fmt: skip
            mass.append(kind_mass)
            continue
        made = np.array([float(w[in_kind & (first.origin == c)].sum()) for c in mine])
        split = made / made.sum() if made.sum() > 0 else np.full(len(mine), 1.0 / len(mine))
        for c, part in zip(mine, split, strict=True):
            comps.append(_refit(first.components[c], first.z[in_kind], w[in_kind]))
            mass.append(kind_mass * float(part))
    share = np.maximum(np.asarray(mass), _MIN_KIND_SHARE)
    share = share / share.sum()
    if not defensive:
        return tuple(comps), share
    return with_defensive(post, tuple(comps), share)


def resample(w: FloatArray, size: int, rng: np.random.Generator) -> IntArray:
    """Systematic resampling: ``size`` indices drawn in proportion to ``w`` (sums to 1)."""
    edges = np.cumsum(w)
    edges[-1] = 1.0
    u = (rng.random() + np.arange(size)) / size
    return np.asarray(np.searchsorted(edges, u, side="right"), dtype=np.intp)


def _batch_r_hat(theta: FloatArray, w: FloatArray, rng: np.random.Generator) -> float:
    """Gelman–Rubin over random batches of weighted draws, each a chain of its Kish size."""
    batch = rng.permutation(theta.shape[0]) % _BATCHES
    means, variances, sizes = [], [], []
    for b in range(_BATCHES):
        wb = w[batch == b]
        if wb.sum() <= 0:
            return float("inf")
        wb = wb / wb.sum()
        tb = theta[batch == b]
        mu = np.einsum("n,nk->k", wb, tb)
        means.append(mu)
        variances.append(np.einsum("n,nk->k", wb, (tb - mu) ** 2))
        sizes.append(_kish(wb))
    n = max(float(np.mean(sizes)), 2.0)
    within = np.mean(variances, axis=0)
    between = np.var(np.asarray(means), axis=0, ddof=1)
    with np.errstate(invalid="ignore", divide="ignore"):
        r = np.sqrt((n - 1) / n + between / within)
    r = np.where(within > 0, r, 1.0)
    return float(np.max(r))


@dataclass(frozen=True)
class Weighted:
    """The importance rounds of one model (one damping rate) and their weights.

    Attributes:
        post: the log posterior they target.
        modes: shape (k, 6), the components' centres in x.
        z: shape (m, 6), all rounds' draws in z.
        kinds: shape (m,), their kinds of bounce.
        log_target: shape (m,), the log target at them [nats].
        w: shape (m,), their normalised weights.
        ess: Kish's effective sample size of ``w``.
        log_evidence: log of the mean unnormalised weight, the estimate of
            the model's evidence up to a constant that every damping rate
            shares [nats].
        share: the fit's prior share of its family (:func:`_mixture`): a
            node's width in a quadrature over the damping rate
            (:func:`damping_quadrature`); NaN, an even split of the family
            among its fits.
    """

    post: LogPosterior
    modes: FloatArray
    z: FloatArray
    kinds: IntArray
    log_target: FloatArray
    w: FloatArray
    ess: float
    log_evidence: float
    share: float = float("nan")


def weigh(
    post: LogPosterior,
    modes: FloatArray,
    rng: np.random.Generator,
    config: InferenceConfig,
    *,
    refine: bool,
    defensive: bool,
    adapt: bool,
    max_rounds: int = _MAX_ROUNDS,
) -> Weighted:
    """Stages 3–5 at the modes (shape (k, 6)): components, importance rounds, weights.

    ``max_rounds`` caps the rounds (each adaptive round after the second
    runs only while fewer than 300 draws are effective).
    """
    main = tuple(c for m in modes for c in laplace_component(post, m, newton=8 if refine else 0))
    centres = x_from_z(np.asarray([c.centre for c in main]))
    share = np.array([1.0 if c.curved[2] else _FLAT_F_SHARE for c in main])
    share = share / share.sum()
    comps, shares = with_defensive(post, main, share) if defensive else (main, share)
    n = config.n_particles
    rounds = [importance_round(post, comps, shares, n // 2 if adapt else n, rng)]
    log_w = combined_log_weights(post, rounds)
    w = _normalised(log_w)
    ess = _kish(w)
    # Adapt once, and again (at most twice) while the weights stay uneven.
    while adapt and (len(rounds) == 1 or (ess < _GOOD_ESS and len(rounds) < max_rounds)):
        last = rounds[-1]
        comps, shares = adapt_components(post, last, log_w[-last.z.shape[0] :], defensive=defensive)
        rounds.append(importance_round(post, comps, shares, n, rng))
        log_w = combined_log_weights(post, rounds)
        w = _normalised(log_w)
        ess = _kish(w)
    top = float(np.max(log_w))
    log_z = top + float(np.log(np.mean(np.exp(log_w - top)))) if np.isfinite(top) else -np.inf
    return Weighted(
        post=post,
        modes=centres,
        z=np.vstack([r.z for r in rounds]),
        kinds=np.concatenate([r.kinds for r in rounds]),
        log_target=np.concatenate([r.log_target for r in rounds]),
        w=w,
        ess=ess,
        log_evidence=log_z,
    )


def damping_helps(post: LogPosterior, start: FloatArray, beat: float) -> bool:
    """Whether some rate of :data:`DAMPING_GRID` beats ``beat`` by 5 nats near the undamped fit.

    A cheap probe, no draws and no search: at each rate, a grid of
    friction (0 and 0.02-1.5 times the undamped mode's) by initial velocity
    (0.6-2 times its), at ``start``'s limits (the undamped best mode, shape
    (6,)) and with them freed beyond its path, 288 rows in one call; the
    best row Newton-refined (:func:`refine_mode`). It stops at the first
    rate that gains 5 nats over ``beat`` (the undamped optimum's log
    posterior). Newton from the undamped mode alone does not do: a damped
    door's undamped fit (F at 10 for a truth of 1, v0 2.9 for 4) is too far
    from the damped one. The built scenes' bouncing doors and drawers,
    misfit by restitution at their limits, lose hundreds to hundreds of
    thousands of nats at every rate here, and each paid for six quarter-size
    searches (60-100 ms CPU) to learn it; on the loop's captured series of
    the kitchen fixture, apartment and home the probe passes every series
    those searches pass, and one more (which they then reject).
    """
    free = _park_flat_limits(post, start, np.zeros(6, dtype=np.bool_))
    grid = np.tile(np.vstack([start, free]), (_PROBE_F.size * _PROBE_V.size, 1))
    grid[:, 2] = np.repeat(_PROBE_F * start[2], 2 * _PROBE_V.size)
    grid[:, 4] = np.tile(np.repeat(_PROBE_V * start[4], 2), _PROBE_F.size)
    for c in DAMPING_GRID:
        post_c = replace(post, damping=float(c))
        x = refine_mode(post_c, grid[int(np.argmax(post_c(grid)))])
        if float(post_c(x[None, :])[0]) > beat + _BETTER:
            return True
    return False


def damped_fits(
    post: LogPosterior,
    rng: np.random.Generator,
    config: InferenceConfig,
    *,
    refine: bool,
    defensive: bool,
    adapt: bool,
    min_ess: float,
    beat: float = -np.inf,
    start: FloatArray | None = None,
) -> list[Weighted]:
    """The posterior at a few damping rates around the best one, each with its evidence.

    With ``start`` (the undamped best mode, shape (6,)), nothing runs unless
    :func:`damping_helps` finds a rate that beats ``beat`` near it.
    The best rate on a coarse log grid (:data:`DAMPING_GRID`, 1.5–48 /s, a
    factor of 2 apart) is the one whose searched MAP (a search of a quarter
    of the population, one generation, polishes of 60 evaluations),
    Newton-refined, is most probable. At that rate the full search (:func:`search_modes`) runs (the
    coarse search's modes left a tenth as many draws effective); its modes,
    Newton-refined at two rates either side (a factor of 2^(1/3) apart,
    so 0.63–1.59 times the best), start those rates' importance rounds
    too (three rounds at most each); they run only where the best rate's
    weights leave ``min_ess`` draws effective. None runs unless the coarse
    grid's best beats ``beat`` (the undamped optimum's log posterior) by 5
    nats: a misfit that is not viscous (inelastic bounces) stops there.
    """
    if start is not None and not damping_helps(post, start, beat):
        return []
    coarse = replace(
        config, n_candidates=max(config.n_candidates // 4, 16), n_rounds=1,
        n_polish=max(config.n_polish * 2 // 5, 1),
    )  # fmt: skip
    lp_best, c_best = -np.inf, float(DAMPING_GRID[0])
    for c in DAMPING_GRID:
        post_c = replace(post, damping=float(c))
        modes = find_modes(post_c, rng=rng, config=coarse, polish_full=not refine)
        if refine:
            modes[0] = refine_mode(post_c, modes[0])
        lp = float(post_c(modes[:1])[0])
        if lp > lp_best:
            lp_best, c_best = lp, float(c)
    if not lp_best > beat + _BETTER:
        # No rate explains the series better than the undamped optimum
        # (``beat``): the series' misfit is not viscous.
        return []
    post_best = replace(post, damping=c_best)
    found = search_modes(post_best, rng=rng, config=config, polish_full=not refine, refine=refine)
    stages = {"refine": refine, "defensive": defensive, "adapt": adapt}
    rounds = _DAMPED_ROUNDS
    best = weigh(
        post_best, with_free_mode(post_best, found), rng, config, **stages, max_rounds=rounds
    )
    if best.ess < min_ess:
        # The best rate's weights are too uneven to trust: its neighbours'
        # would be no better, and the caller falls back.
        return [best]
    fits = {0: best}

    def add(k: int, start: FloatArray) -> None:
        post_c = replace(post, damping=float(c_best * _RATE_STEP**k))
        # A neighbour starts from its neighbour's modes, refined at its own
        # rate, and from the ridge's continuation: friction and rate trade
        # off along a narrow ridge that Newton from the neighbour's mode
        # alone does not follow (a door of 45 samples lost 20 nats a step).
        step = 1 if k > 0 else -1
        near, far = fits.get(k - step), fits.get(k - 2 * step)
        if near is not None and far is not None:
            a, b = _best_row(near), _best_row(far)
            ahead = a + (a - b)
            ahead[2], ahead[5] = max(ahead[2], 0.0), max(ahead[5], post.noise_lo)
            start = np.vstack([start, ahead])
        modes = _refined_rows(post_c, start) if refine else start
        fits[k] = weigh(
            post_c, with_free_mode(post_c, modes), rng, config, **stages, max_rounds=rounds
        )

    for k in (-1, -2, 1, 2):
        add(k, found)
    # The coarse grid's best can lie a factor of 2 from the evidence's peak
    # (a damped door of 45 samples, 8 /s: the coarse best 3 /s, its
    # neighbours up to 4.8 /s, F 3.5-4.1 for a truth of 1): while an end
    # rate's evidence is within _RATE_EDGE nats of the best, weigh the next
    # rate beyond it, up to _RATE_EXTRA more.
    for _ in range(_RATE_EXTRA):
        top = max(f.log_evidence for f in fits.values())
        low, high = min(fits), max(fits)
        if fits[high].log_evidence > top - _RATE_EDGE:
            add(high + 1, fits[high].modes)
        elif fits[low].log_evidence > top - _RATE_EDGE:
            add(low - 1, fits[low].modes)
        else:
            break
    return [fits[k] for k in sorted(fits)]


def _laplace_evidence(
    post: LogPosterior, x: FloatArray, *, newton: int
) -> tuple[FloatArray, float]:
    """``x`` Newton-refined under ``post`` and the Laplace log evidence there (up to a constant).

    The log target in z at the mode plus half the log determinant of its
    covariance over the curved coordinates: comparable between posteriors
    that differ only in the model's damping, at modes of the same kind.
    """
    x_new, cov, _, _ = _local_fit(post, x, newton=newton, passes=1)
    lp, _ = _log_target(post, to_z(x_new[None, :]))
    sign, logdet = np.linalg.slogdet(0.5 * (cov + cov.T))
    return x_new, float(lp[0]) + (0.5 * float(logdet) if sign > 0 else -np.inf)


def _ridge_node(
    post: LogPosterior, c: float, near: list[tuple[float, FloatArray]], v_bar: float
) -> tuple[FloatArray, float]:
    """The mode at damping rate ``c`` continued from modes at nearby rates, and its evidence.

    ``near``: ``(rate, mode)`` of one or two evaluated rates, the nearest
    first. Friction and start speed trade off with the rate along a ridge
    too narrow for Newton from a neighbour's mode (a door of 157 samples:
    the mode at half the rate lost 18,000 nats): a grid of both
    (:data:`_RIDGE_F` by :data:`_RIDGE_V`) about the ridge's continuation
    (the line through two modes, or F moved by the change of ``c·v̄``),
    its best row Newton-refined (:func:`_laplace_evidence`).
    """
    post_c = replace(post, damping=float(c))
    c_b, x_b = near[0]
    centre = x_b.copy()
    centre[2] = max(float(x_b[2]) - (c - c_b) * v_bar, 0.05 * float(x_b[2]))
    ridge_f, ridge_v = _RIDGE_F, _RIDGE_V
    if len(near) >= 2:
        c_a, x_a = near[1]
        ahead = x_b + (x_b - x_a) * (c - c_b) / (c_b - c_a)
        ahead[2], ahead[5] = max(ahead[2], 0.05 * float(x_b[2])), max(ahead[5], post.noise_lo)
        if post_c(ahead[None, :])[0] > post_c(centre[None, :])[0]:
            # On the line through two modes: a grid a third as wide.
            centre, ridge_f, ridge_v = ahead, _RIDGE_F[3:-3], _RIDGE_V[2:-2]
    grid = np.tile(centre, (ridge_f.size * ridge_v.size, 1))
    grid[:, 2] = np.repeat(float(centre[2]) * ridge_f, ridge_v.size)
    grid[:, 4] = np.tile(float(centre[4]) * ridge_v, ridge_f.size)
    starts = np.vstack([x_b, centre, grid])
    newton = 2 if ridge_f is not _RIDGE_F else 3
    return _laplace_evidence(post_c, starts[int(np.argmax(post_c(starts)))], newton=newton)


def damping_quadrature(  # noqa: PLR0913  # the stages' switches
    post: LogPosterior,
    fit: Weighted,
    rng: np.random.Generator,
    config: InferenceConfig,
    *,
    defensive: bool,
    adapt: bool,
) -> list[Weighted]:
    """The undamped fit ``fit`` marginalised over a damping rate that the series cannot rule out.

    Over a short free motion, Coulomb friction alone and Coulomb plus
    viscous damping fit alike: friction and rate trade off along a ridge
    (``F + c·v̄`` about fixed, ``v̄`` the mean speed), and the friction
    conditional on no damping is confidently wrong wherever the joint is
    damped (MuJoCo's own doors and drawers, damped at 0.1-5 /s: F 1.5-4
    times the truth, 22-26 of 40 series more than 4 sds off). The rate's
    prior is log-uniform over the span of :data:`DAMPING_NODES` (0.035-18
    /s), the damped family's half of the prior (:func:`_mixture`), each
    node its cell of the log span as its share. The nodes below the rate
    that moves F by one of the undamped fit's sds fit as the undamped model
    does: their cells join it, unweighed. From there the walk goes up the
    nodes (:func:`_ridge_node`) until the Laplace evidence falls
    ``_NODE_DROP`` nats below the best so far; then, where the best node
    beats the undamped fit by ``_NODE_SPLIT`` nats (the series favours a
    damping rate) and while its neighbour on a side lies more than
    ``_NODE_SPLIT`` nats below it, a node halfway (in log rate) between them
    is added, ``_NODE_HALVINGS`` at most (a door whose rate the series
    fixes to a few %: the nodes either side of the truth's 2.39 /s were 30
    and 75 nats below the peak). The nodes whose Laplace weight (with
    their share) against the undamped fit's is at least ``_NODE_KEEP`` of
    the largest, the ``_NODE_WEIGHED`` heaviest at most, get importance
    rounds of their own (``_NODE_PARTICLES``, two rounds at most), which
    the mixture weighs by evidence and share.
    """
    x0 = _best_row(fit)
    f_draws = np.exp(fit.z[:, 2])
    f_mean = float(fit.w @ f_draws)
    f_sd = float(np.sqrt(fit.w @ (f_draws - f_mean) ** 2))
    path = simulate(x0[None, :], post.obs.shape[0], post.dt, substeps=post.substeps)[0]
    speed = np.abs(np.diff(path)) / post.dt
    moving = speed > 1e-9
    if not np.any(moving) or not f_sd > 0.0:
        return []
    v_bar = float(np.mean(speed[moving]))
    _, l_undamped = _laplace_evidence(post, x0, newton=0)
    if not np.isfinite(l_undamped):
        return []
    nodes: dict[float, tuple[FloatArray, float]] = {}
    top = l_undamped
    for c in (c for c in DAMPING_NODES if c >= f_sd / v_bar):
        below = sorted(nodes, reverse=True)[:2]
        near = [(b, nodes[b][0]) for b in below] or [(0.0, x0)]
        nodes[c] = _ridge_node(post, c, near, v_bar)
        if not nodes[c][1] > top - _NODE_DROP:
            break
        top = max(top, nodes[c][1])
    if not nodes:
        return []
    for _ in range(_NODE_HALVINGS):
        rates = sorted(nodes)
        k = int(np.argmax([nodes[c][1] for c in rates]))
        sides = [j for j in (k - 1, k + 1) if 0 <= j < len(rates)]
        gaps = [nodes[rates[k]][1] - nodes[rates[j]][1] for j in sides]
        if not gaps or max(gaps) <= _NODE_SPLIT or nodes[rates[k]][1] < l_undamped + _NODE_SPLIT:
            # Evenly fine enough, or a rate the series does not favour over
            # none: its evidence falls off, it has no peak to resolve.
            break
        j = sides[int(np.argmax(gaps))]
        c = float(np.sqrt(rates[k] * rates[j]))
        near = [(rates[k], nodes[rates[k]][0]), (rates[j], nodes[rates[j]][0])]
        nodes[c] = _ridge_node(post, c, near, v_bar)
    rates = sorted(nodes)
    log_c = np.log(rates)
    step = np.log(DAMPING_NODES[1] / DAMPING_NODES[0])
    edges = np.concatenate(
        [[log_c[0] - step / 2], (log_c[1:] + log_c[:-1]) / 2, [log_c[-1] + step / 2]]
    )
    shares = np.diff(edges) / (step * len(DAMPING_NODES))
    rel = np.log(shares) + np.array([nodes[c][1] for c in rates]) - l_undamped
    floor = np.log(_NODE_KEEP) + max(0.0, float(np.max(rel)))
    heaviest = set(np.argsort(-rel, kind="stable")[:_NODE_WEIGHED].tolist())
    small = replace(config, n_particles=_NODE_PARTICLES)
    out = []
    for i, (c, share, r) in enumerate(zip(rates, shares, rel, strict=True)):
        if not (np.isfinite(r) and r >= floor and i in heaviest):
            continue
        post_c = replace(post, damping=float(c))
        node = weigh(
            post_c, with_free_mode(post_c, nodes[c][0][None, :]), rng, small, refine=False,
            defensive=defensive, adapt=False,
        )  # fmt: skip
        out.append(replace(node, share=float(share)))
    return out


def restitution_estimate(post: LogPosterior, friction: float) -> float:
    """The limits' restitution read off the series' bounces: the median speed ratio across them.

    A bounce is a reversal of the sampled motion with ``_BOUNCE_SIDE``
    samples on either side that each move well beyond the noise (ten noise
    sds over the side): the speed of a straight line through each side,
    corrected by ``friction`` (the Coulomb deceleration, acting for 2.5
    samples between each side's centre and the bounce), the ratio out over
    in. NaN without such a bounce. A start for :func:`restitution_fits`,
    not an estimate to report: Coulomb is only approximately linear there.
    """
    q, dt, m = post.obs, post.dt, _BOUNCE_SIDE
    v = np.diff(q)
    ratios = []
    t_side = np.arange(m) * dt
    lag = 0.5 * (m + 2) * dt
    for b in range(m, q.size - m - 1):
        before, after = q[b - m : b], q[b + 2 : b + 2 + m]
        if not (np.all(np.isfinite(before)) and np.all(np.isfinite(after))):
            continue
        if not v[b - 1] * v[b + 1] < 0:
            continue
        s_in = abs(float(np.polyfit(t_side, before, 1)[0]))
        s_out = abs(float(np.polyfit(t_side, after, 1)[0]))
        moved = (before[-1] - before[0]) * (after[-1] - after[0])
        if moved < 0 and min(s_in, s_out) * dt * (m - 1) > 10.0 * post.sigma_hat:
            s_in, s_out = s_in - friction * lag, s_out + friction * lag
            if s_in > 0:
                ratios.append(s_out / s_in)
    return float(np.median(ratios)) if ratios else float("nan")


def stops_dead(obs: FloatArray, noise_sd: float) -> bool:
    """Whether a series stops at once at its extreme and rests there: a limit that keeps no speed.

    A limit as stiff and damped as MuJoCo's default (``solref`` 0.02, 1)
    holds a joint that hits it, with no bounce for
    :func:`restitution_estimate` to read. The series' last move is one of
    its larger ones (at least half the median move; Coulomb friction alone
    slows the joint to nothing first), it ends within three noise sds of
    the series' extreme, and the joint rests there for three samples or
    more. Moves beyond three noise sds of a difference.
    """
    q = obs[np.isfinite(obs)]
    d = np.diff(q)
    moving = np.flatnonzero(np.abs(d) > 3.0 * np.sqrt(2.0) * noise_sd)
    if moving.size < 3 or q.size - moving[-1] - 2 < 3:
        return False
    end = float(q[moving[-1] + 1])
    at_extreme = min(abs(end - float(q.max())), abs(end - float(q.min()))) < 3.0 * noise_sd
    last = float(np.max(np.abs(d[moving[-2:]])))
    return bool(at_extreme and last > 0.5 * float(np.median(np.abs(d[moving]))))


def _restitution_row(
    post: LogPosterior, e: float, starts: FloatArray, headings: tuple[float, ...]
) -> tuple[float, FloatArray]:
    """The best fit at restitution ``e``: a growing-horizon fit, and ``starts`` refined there."""
    post_e = replace(post, restitution=float(e))
    rows = [refine_mode(post_e, r) for r in starts]
    grown = horizon_fit(post_e, refine_mode, headings=headings)
    if grown is not None:
        rows.append(grown)
    cands = np.array(rows)
    lp = post_e(cands)
    k = int(np.argmax(lp))
    return float(lp[k]), cands[k]


def restitution_profile(
    post: LogPosterior, modes: FloatArray, beat: float
) -> dict[float, tuple[float, FloatArray]]:
    """The best log posterior as a function of the restitution ``e``, around its peak.

    ``e -> (log posterior, row)`` at the points evaluated; empty where the
    series has no bounce to read a speed ratio from
    (:func:`restitution_estimate`) and does not stop dead at a limit
    (:func:`stops_dead`: then the ratio is taken as 0.1, on a grid 0.045
    apart), or where no probe beats ``beat`` (the elastic optimum's log
    posterior) by 5 nats.

    Each point is the best of a growing-horizon fit at ``e``
    (:func:`~dofscout.dynamics.horizon.horizon_fit`: both headings at the
    first point, then the best point's) and of the elastic mode and the
    best point so far, Newton-refined there. A long bouncing series fixes
    ``e`` tightly and every bounce shifts the later ones, so Newton from
    one coefficient's mode to the next's does not follow the ridge (a
    drawer bouncing seven times: 0.005 off lost 7,000 nats); the horizon
    fit reaches each coefficient's mode (on drawers bouncing 5-12 times off
    limits keeping 97 %, the profile peaks at the truth's coefficient).

    The probes: the speed ratio, halfway between it and 1, and 0.02 below
    it (all three: walking from the first that beats ``beat`` left 7 of
    those 80 drawers more than 4 sds off, from the best 3). From the best,
    the walk goes uphill on a grid 0.005 apart (down to
    0.04 below the ratio), then halves the spacing about the peak while its
    neighbours lie more than ``_RESTITUTION_KEEP`` nats below, down to
    0.0003 (a door keeping 85 % loses 10^4 nats in 0.01).
    """
    e_read = restitution_estimate(post, float(modes[0, 2]))
    if not np.isfinite(e_read):
        if not stops_dead(post.obs, post.sigma_hat):
            return {}
        e_read = _DEAD_STOP
    # A few bounces read the ratio above 1 as often as below the truth.
    e_read = min(e_read, 1.0)
    # The grid coarsens as e falls: a dead stop's profile is flat over tenths.
    h = max(_RESTITUTION_STEP, round(0.05 * (1.0 - e_read), 3))
    lo = max(_RESTITUTION_BOUNDS[0], e_read - max(_RESTITUTION_SPAN, 4 * h))
    e0 = 1.0 - h * max(round((1.0 - max(e_read, lo)) / h), 1)
    prof: dict[float, tuple[float, FloatArray]] = {}

    def at(e: float) -> float:
        e = round(e, 6)
        if e not in prof:
            starts = [modes[0]]
            headings: tuple[float, ...] = (1.0, -1.0)
            if prof:
                # The heading the fits so far settled (the elastic mode's
                # can be the other: a start that bounces at once).
                best = max(prof.values(), key=lambda p: p[0])[1]
                starts.append(best)
                headings = (1.0 if best[4] >= 0 else -1.0,)
            prof[e] = _restitution_row(post, e, np.array(starts), headings)
        return prof[e][0]

    # The speed ratio of a few bounces is rough (on drawers keeping 97 %,
    # 0.92-1.06), so the probe also tries halfway to 1 and 0.02 below.
    e1 = 1.0 - h * max(round((1.0 - e0) / (2.0 * h)), 1)
    e2 = max(round(e0 - 4 * h, 6), lo)
    if not max(at(e0), at(e1), at(e2)) > beat + _BETTER:
        return {}
    for _ in range(_RESTITUTION_WALK):
        top = max(prof, key=lambda e: prof[e][0])
        below, above = round(top - h, 6), round(top + h, 6)
        if below >= lo and below not in prof:
            at(below)
        elif above < 1.0 and above not in prof:
            at(above)
        elif max(prof, key=lambda e: prof[e][0]) == top:
            break
    for _ in range(_RESTITUTION_HALVINGS):
        top = max(prof, key=lambda e: prof[e][0])
        lp_top = prof[top][0]
        near = [e for e in prof if 0 < abs(e - top) <= h + 1e-9]
        if near and all(prof[e][0] > lp_top - _RESTITUTION_KEEP for e in near):
            break
        h /= 2.0
        for e in (top - h, top + h):
            if lo <= e < 1.0:
                at(e)
    return prof


def restitution_fits(  # noqa: PLR0913  # the stages' switches and the gate
    post: LogPosterior,
    modes: FloatArray,
    rng: np.random.Generator,
    config: InferenceConfig,
    *,
    refine: bool,
    defensive: bool,
    adapt: bool,
    beat: float,
) -> list[Weighted]:
    """The posterior with limits that lose speed at a bounce, marginal over the restitution.

    The profile over ``e`` (:func:`restitution_profile`) places its peak;
    the importance rounds (three at most, :func:`weigh`) then run at the
    peak and at its evaluated neighbours on the finest spacing within
    ``_RESTITUTION_KEEP`` nats of it (evenly spaced: a quadrature of a
    uniform prior on ``e``, which :func:`_mixture` weighs by evidence), each
    from its profile row and the elastic modes, refined there. Nothing runs
    unless the profile beats ``beat`` (the elastic optimum's log posterior)
    by 5 nats. Conditional on one ``e`` (the stage before, a scalar search
    of quarter-size searches) the friction was confidently wrong wherever
    ``e`` was: on drawers bouncing 5-12 times off limits keeping 97 % of
    the speed, 72 of 80 had some |z| > 4, most with e 0.01 high and F
    10-15 % high.
    """
    prof = restitution_profile(post, modes, beat)
    if not prof:
        return []
    top = max(prof, key=lambda e: prof[e][0])
    gaps = sorted({round(abs(e - top), 6) for e in prof if e != top})
    h = gaps[0] if gaps else 0.0
    keep = [top]
    for side in (-1.0, 1.0):
        e = round(top + side * h, 6)
        while h > 0 and e in prof and prof[e][0] > prof[top][0] - _RESTITUTION_KEEP:
            keep.append(e)
            e = round(e + side * h, 6)
    stages = {"refine": refine, "defensive": defensive, "adapt": adapt}
    out = []
    for e in sorted(keep):
        post_e = replace(post, restitution=float(e))
        starts = np.vstack([prof[e][1][None, :], modes])
        start = _refined_rows(post_e, starts) if refine else starts
        out.append(
            weigh(post_e, with_free_mode(post_e, start), rng, config, **stages,
                  max_rounds=_DAMPED_ROUNDS)
        )  # fmt: skip
    return out


def _best_row(fit: Weighted) -> FloatArray:
    """The most probable of a fit's modes, shape (6,)."""
    return np.array(fit.modes[int(np.argmax(fit.post(fit.modes)))])


def _refined_rows(post: LogPosterior, modes: FloatArray) -> FloatArray:
    """Each row of ``modes`` (shape (k, 6)) Newton-refined under ``post``, best first."""
    rows = np.array([refine_mode(post, m) for m in modes])
    return np.asarray(rows[np.argsort(-post(rows), kind="stable")])


def _seen_range(obs: FloatArray, noise_sd: float) -> tuple[float, float]:
    """The range a noisy series surely covers: its extremes pulled in by three noise sds.

    (A running median would cut the tip of a bounce, one sample long: 3 cm
    at 1 m/s and 30 Hz.) Where the pulled-in extremes cross, the range is
    the series' median.
    """
    q = obs[np.isfinite(obs)]
    low, high = float(q.min()) + 3.0 * noise_sd, float(q.max()) - 3.0 * noise_sd
    if low > high:
        low = high = float(np.median(q))
    return low, high


def turn_bounds(obs: FloatArray, dt: float, noise_sd: float) -> tuple[float, float]:
    """How far beyond the series the limits can lie, from its turns alone: ``(floor, ceiling)``.

    Whatever the friction and however much speed a bounce loses, a joint
    turns back only at a limit, and between the samples around a turn it
    travels up to the limit and back: the limit lies beyond the nearer
    sample by at most half a sample's travel, ``v·dt/2``, with ``v`` the
    larger speed on either side. So the upper limit lies below every turn
    at the top plus its half step (and three noise sds of the sample and of
    the speed's differences); likewise the lower above every turn at the
    bottom less its. A side with fewer than two turns, or whose turns
    disagree with the series (a bound inside its extreme less three noise
    sds: a turn that no limit made), is not bounded (±inf). A turn is a
    change of direction between differences that move by more than three
    noise sds of a difference (:func:`~dofscout.dynamics.horizon.reversals`).
    """
    ok = np.flatnonzero(np.isfinite(obs))
    q, t = obs[ok], ok.astype(np.float64) * dt
    d, gap = np.diff(q), np.diff(t)
    still = 3.0 * np.sqrt(2.0) * noise_sd
    moving = np.flatnonzero(np.abs(d) > still)
    top, bottom = [], []
    for a, b in zip(moving[:-1], moving[1:], strict=True):
        if d[a] * d[b] >= 0:
            continue
        speed = max(abs(d[a]) / gap[a], abs(d[b]) / gap[b])
        reach = 0.5 * (speed * float(gap[a : b + 1].max()) + still) + 3.0 * noise_sd
        turn = q[a + 1 : b + 1]
        if d[a] > 0:
            top.append(float(turn.max()) + reach)
        else:
            bottom.append(float(turn.min()) - reach)
    floor = max(bottom) if len(bottom) >= 2 else -np.inf
    ceiling = min(top) if len(top) >= 2 else np.inf
    if floor > float(q.min()) + 3.0 * noise_sd:
        floor = -np.inf
    if ceiling < float(q.max()) - 3.0 * noise_sd:
        ceiling = np.inf
    return floor, ceiling


def seen_range_posterior(
    post: LogPosterior, rng: np.random.Generator, size: int, *, reason: str
) -> DynamicsPosterior:
    """What a series says when the model cannot be trusted with it: the range it covers.

    θ from the prior's marginals, the lower limit truncated below the range
    the series surely covers, the upper above it, F to ``F >= 0`` (a Gaussian
    prior's correlations dropped): honest, wide, and drawn in microseconds.
    A side the series turns at twice or more is also bounded beyond by the
    turns (:func:`turn_bounds`): a bouncing series, whatever its friction and
    its bounces' losses, places its limits within half a sample's travel of
    its turns (the apartment's drawer, bouncing ten times: U in 0.248-0.265
    instead of above 0.248 by a prior centred on 1.27); ``limit_hit_prob``
    is 1 on such a side, 0 on the others.
    Used for a series whose scatter the noise prior cannot hold, for
    weights too uneven to trust and for a best fit far above the noise
    (``reason`` names which; it becomes the sampler's name). The last was
    once kept: bouncing drawers of the built scenes (limits that lose
    speed, which the model lacks) sit at 5-38 σ̂ with limits within 1-3 cm,
    but with sds of 2-6 mm and a friction 9-14 sds off; the apartment's
    drawer bouncing ten times, its best mode at 11-14 σ̂, read its upper
    limit 0.2225 ± 0.005 or 0.257 ± 0.007 by sampler seed (truth 0.25).
    """
    noise = post.sigma_raw if np.isfinite(post.sigma_raw) else post.sigma_hat
    noise = max(noise, post.sigma_hat)
    low, high = _seen_range(post.obs, noise)
    floor, ceiling = turn_bounds(post.obs, post.dt, noise)
    # A side the series turns at is reached (what a limit hit means).
    turned = np.array([np.isfinite(floor), np.isfinite(ceiling)], dtype=np.float64)
    floor, ceiling = min(floor, low), max(ceiling, high)
    prior = post.prior
    lo = prior.marginal_sample(rng, 0, size, below=low, above=floor if np.isfinite(floor) else None)
    hi = prior.marginal_sample(
        rng, 1, size, above=high, below=ceiling if np.isfinite(ceiling) else None
    )
    f = prior.marginal_sample(rng, 2, size, above=0.0)
    # A prior without mass on the allowed side: the seen extreme is all there
    # is, or the range between it and the turns' bound.
    lo = np.where(np.isfinite(lo), lo, rng.uniform(floor, low, size) if np.isfinite(floor) else low)
    hi = np.where(
        np.isfinite(hi), hi, rng.uniform(high, ceiling, size) if np.isfinite(ceiling) else high
    )
    f = np.where(np.isfinite(f), f, 0.0)
    first = float(post.obs[np.flatnonzero(np.isfinite(post.obs))[0]])
    draws = np.column_stack(
        [lo, hi, f, np.full(size, first), np.full(size, post.v0_mean),
         np.full(size, post.sigma_hat)]
    )  # fmt: skip
    return from_draws(
        draws,
        ess=np.full(3, float(size)),
        r_hat=np.array([1.0]),
        acceptance=1.0,
        limit_hit_prob=turned,
        map_params=draws[0].copy(),
        n_obs=int(np.isfinite(post.obs).sum()),
        dt=post.dt,
        substeps=post.substeps,
        seconds=0.0,
    ).with_sampler(f"{SEEN_RANGE}:{reason}")


def _dead_at_limit(post: LogPosterior, x: FloatArray) -> bool:
    """Whether the series stops dead (:func:`stops_dead`) where the elastic mode ``x`` rests.

    The elastic model fits a joint that a limit stopped dead by raising F
    until the joint arrives there with no speed left: its path ends within
    five noise sds of a limit it reached. (Of the bench's 100 undamped
    series, 8 pass :func:`stops_dead` and 2 this.)
    """
    if not stops_dead(post.obs, post.sigma_hat):
        return False
    kind = int(post.bounce_kinds(x[None, :])[0])
    end = float(simulate(
        x[None, :], post.obs.shape[0], post.dt, substeps=post.substeps
    )[0, -1])  # fmt: skip
    near = 5.0 * post.sigma_hat
    return bool((kind & 1 and abs(end - x[0]) < near) or (kind & 2 and abs(end - x[1]) < near))


def _noise_scale(post: LogPosterior) -> float:
    """The data's noise sd to judge a fit by: the robust estimate, unclipped where known.

    ``sigma_hat`` is clipped to half the noise prior's upper bound (it only
    scales steps); a series noisier than that would read as a misfit.
    """
    raw = post.sigma_raw
    return max(post.sigma_hat, raw) if np.isfinite(raw) else post.sigma_hat


def _family(post: LogPosterior) -> int:
    """0 the paper's model, 1 damped, 2 with restitution at the limits."""
    return 1 if post.damping > 0.0 else (2 if post.restitution < 1.0 else 0)


def _mixture(fits: list[Weighted]) -> tuple[FloatArray, FloatArray]:
    """Each fit's posterior probability and the weights of all draws.

    The prior: 1/2 the paper's model, the other half split evenly between
    the families that were weighed (damped, inelastic limits), and evenly
    over each family's fits, or by their ``share`` where every fit of the
    family has one (the nodes of :func:`damping_quadrature`): then what
    the shares leave of the family's half (the nodes below the first one
    weighed, whose friction the undamped fit's posterior holds) joins the
    paper's model (the first fit).
    """
    family = np.array([_family(f.post) for f in fits])
    others = [k for k in (1, 2) if np.any(family == k)]
    prior = np.zeros(len(fits))
    for k in (0, *others):
        mass = 0.5 if k == 0 else 0.5 / len(others)
        members = np.flatnonzero(family == k)
        shares = np.array([fits[i].share for i in members])
        if k > 0 and np.all(np.isfinite(shares)):
            prior[members] = mass * shares
            prior[0] += mass * max(1.0 - float(shares.sum()), 0.0)
        else:
            prior[members] = mass / members.size
    with np.errstate(divide="ignore"):
        log_p = np.log(prior) + np.array([f.log_evidence for f in fits])
    prob = _normalised(np.where(np.isfinite(log_p), log_p, -np.inf))
    return prob, np.concatenate([p * f.w for p, f in zip(prob, fits, strict=True)])


@dataclass(frozen=True)
class LaplaceImportanceSampler:
    """Mode-wise Laplace proposals and two importance rounds (the module's stages).

    Attributes:
        refine: Newton-refine the search's modes on the full model.
        defensive: add the wide defensive components.
        adapt: refit the proposal to the first round and draw a second.
        damped: weigh viscously damped models (:func:`damped_fits`) against
            the undamped one when the undamped fit misfits.
        restitution: likewise limits that lose speed at a bounce
            (:func:`restitution_fits`) when the elastic fit misfits (σ
            above 1.15 σ̂). Without it, drawers bouncing 5-12 times off
            limits keeping 97 % of the speed read F 10-15 % high, 80 of
            80 more than 4 sds off; with it 3 of 80. On the loop's 35
            captured series 14 take it (F's confident misses 21 -> 15,
            e.g. the apartment's door_right 0.234 ± 0.001 -> 0.207 ±
            0.001 for 0.203, the home's fridge door z 16 -> 0), for
            0.2-0.8 s more CPU on each such series; the bench's 100 series
            none (their RMSE and coverage unchanged).
        fallback_ess: below this many effective draws the weights are not
            trusted and the ``fallback`` runs instead.
        misfit_limit: above this ratio of the leading model's best noise sd
            to the data's (:func:`_noise_scale`) the fit is not trusted
            either and the ``fallback`` runs (``"misfit"``): the model does
            not follow the series, and its posterior is narrow where the
            misfit puts it. Measured (after the horizon fit): the bench's
            200 series at most 1.4 (p99 1.16), 180 drawers bouncing 5-12
            times 1.15, the damped door of ``test_damping`` 0.8-1.5; the
            built scenes' bouncing doors and drawers (limits that lose
            speed, which the model lacks) 1-16: the doors at most 6.6
            (a MuJoCo door with soft limits and damping 6.4, its limits
            within 2 cm, a start the export's refit corrects), the drawers
            that bounce ten times 9.5-16 with the friction 9-14 sds off
            and the limits 1-5; a door bouncing ten times off limits
            keeping 85 % of the speed 16-23, its upper limit 66 sds off.
            Hence 8, between the doors and the drawers.
        fallback: ``"seen_range"`` (:func:`seen_range_posterior`, the
            default) or ``"emcee"`` (the plain reference, seconds a series).
        name: the registry name.
    """

    refine: bool = True
    defensive: bool = True
    adapt: bool = True
    damped: bool = True
    restitution: bool = True
    fallback_ess: float = 50.0
    misfit_limit: float = _UNTRUSTED
    fallback: str = SEEN_RANGE
    name: str = "laplace_is"

    def __post_init__(self) -> None:
        if self.fallback not in (SEEN_RANGE, "emcee"):
            raise ConfigError(
                f"LaplaceImportanceSampler.fallback: {self.fallback!r}; "
                f"allowed: {SEEN_RANGE}, emcee"
            )
        if not self.misfit_limit > 1.0:
            raise ConfigError(
                f"LaplaceImportanceSampler.misfit_limit: a ratio > 1, got {self.misfit_limit!r}"
            )

    def _fallback(
        self, post: LogPosterior, rng: np.random.Generator, config: InferenceConfig, reason: str
    ) -> DynamicsPosterior:
        if self.fallback == "emcee":
            return EmceeReferenceSampler().sample(post, rng=rng, config=config)
        return seen_range_posterior(post, rng, config.n_draws, reason=reason)

    def sample(
        self, post: LogPosterior, *, rng: np.random.Generator, config: InferenceConfig
    ) -> DynamicsPosterior:
        """Posterior draws of one series' log posterior (see the module)."""
        if post.sigma_raw > post.noise_hi:
            # The scatter exceeds what the noise prior allows: the path would
            # be bent to explain noise (narrow and wrong).
            return self._fallback(post, rng, config, "noise")
        stages = {"refine": self.refine, "defensive": self.defensive, "adapt": self.adapt}
        modes = search_modes(
            post, rng=rng, config=config, polish_full=not self.refine, refine=self.refine
        )
        modes = with_free_mode(post, modes)
        fits = [weigh(post, modes, rng, config, **stages)]
        if self.damped and modes[0, 5] / _noise_scale(post) > _DAMPED_MISFIT:
            # From a generator seeded by the undamped result: the sampler's
            # own stream stays the same whichever model wins.
            extra = np.random.default_rng(np.frombuffer(modes.tobytes(), dtype=np.uint32))
            fits += damped_fits(
                post, extra, config, **stages, min_ess=self.fallback_ess,
                beat=float(post(modes[:1])[0]), start=modes[0],
            )  # fmt: skip
        if self.damped and len(fits) == 1 and modes[0, 5] / _noise_scale(post) < _UNFIT:
            # Beyond _UNFIT the model does not follow the series: a damping
            # rate would stand in for what it lacks (a drawer bouncing ten
            # times off limits that lose speed, read with restitution off).
            seed = np.append(np.frombuffer(modes.tobytes(), dtype=np.uint32), 16)
            extra = np.random.default_rng(seed)
            fits += damping_quadrature(
                post, fits[0], extra, config, defensive=self.defensive, adapt=self.adapt
            )
        if self.restitution and (
            modes[0, 5] / _noise_scale(post) > _RESTITUTION_MISFIT or _dead_at_limit(post, modes[0])
        ):
            # A series that stops dead at a limit fits the elastic model well,
            # with F raised to stop the joint just there (a MuJoCo drawer at
            # solref 0.02/1: F 2.07 ± 0.15 for 0.23).
            extra = np.random.default_rng(np.frombuffer(modes.tobytes(), dtype=np.uint32)[::-1])
            fits += restitution_fits(
                post, modes, extra, config, **stages, beat=float(post(modes[:1])[0])
            )
        if len(fits) > 1:
            # A damped model whose weights are too uneven has no evidence to
            # trust either: it does not join the mixture.
            fits = [f for i, f in enumerate(fits) if i == 0 or f.ess >= self.fallback_ess]
        prob, w = _mixture(fits)
        lead = fits[int(np.argmax(prob))]
        if prob[0] >= 1.0 - 1e-12:
            fits, prob, w = fits[:1], prob[:1], fits[0].w
        lp_lead = lead.post(lead.modes)
        if lead.modes[int(np.argmax(lp_lead)), 5] / _noise_scale(post) > self.misfit_limit:
            # Even the best model's best mode leaves residuals many times the
            # noise: its narrow posterior sits wherever the misfit puts it.
            return self._fallback(post, rng, config, "misfit")
        ess = _kish(w)
        if ess < self.fallback_ess:
            # Weights this uneven mean the proposal missed the posterior's
            # shape (a σ pinned at its bound by a series of two samples, say).
            return self._fallback(post, rng, config, "weights")
        z = np.vstack([f.z for f in fits])
        kinds = np.concatenate([f.kinds for f in fits])
        rates = np.concatenate([np.full(f.w.size, f.post.damping) for f in fits])
        coefs = np.concatenate([np.full(f.w.size, f.post.restitution) for f in fits])
        pick = resample(w, config.n_draws, rng)
        draws = x_from_z(z[pick])
        # The MAP in x of the leading model: the target in z carries the
        # Jacobian F^1.5·σ.
        own = np.concatenate([np.full(f.w.size, f is lead) for f in fits])
        lt = np.concatenate([f.log_target for f in fits])
        lp_x = np.where(own, lt - 1.5 * z[:, 2] - z[:, 5], -np.inf)
        lp_modes = lp_lead
        if np.max(lp_modes) >= np.max(lp_x):
            map_params = lead.modes[int(np.argmax(lp_modes))]
        else:
            map_params = x_from_z(z[int(np.argmax(lp_x))][None, :])[0]
        # From the returned draws, so that the shares agree with the samples.
        drawn = kinds[pick]
        hit = np.array([np.mean((drawn >= 0) & (drawn & 1 > 0)), np.mean(drawn & 2 > 0)])
        result = from_draws(
            draws,
            ess=np.full(3, min(ess, float(config.n_draws))),
            r_hat=np.array([_batch_r_hat(x_from_z(z[w > 0])[:, :3], w[w > 0], rng)]),
            acceptance=ess / w.size,
            limit_hit_prob=hit,
            map_params=np.asarray(map_params, dtype=np.float64),
            n_obs=int(np.isfinite(post.obs).sum()),
            dt=post.dt,
            substeps=post.substeps,
            seconds=0.0,
        )
        return replace(
            result, damping=float(np.mean(rates[pick])), damping_sd=float(np.std(rates[pick])),
            restitution=float(np.mean(coefs[pick])), restitution_sd=float(np.std(coefs[pick])),
        ).with_sampler(self.name)  # fmt: skip
