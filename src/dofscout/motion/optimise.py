"""Path optimisation: smoothness and clearance by nonlinear least squares.

The interior waypoints of a path move to minimise squared second differences
(accelerations of a uniformly timed path), squared first differences (a
tight, evenly spaced path) and a hinge on the clearance below a safe distance,
from MuJoCo's distance queries with their exact gradients. The result is kept
only if it is valid at the checking resolution, keeps the margin and is no
longer than the input; otherwise a blend towards the input is tried, and the
input itself is the last resort. The solver is a damped Gauss-Newton
(Levenberg-Marquardt, as the paper's Newton optimisation) on scipy's sparse
direct solver: the problem is banded.
"""

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray
from scipy import sparse
from scipy.sparse.linalg import spsolve

from dofscout.errors import ConfigError
from dofscout.motion.space import StateChecker, path_length

__all__ = ["OptimiseConfig", "optimise_path", "resample"]

FloatArray = NDArray[np.float64]


@dataclass(frozen=True)
class OptimiseConfig:
    """Settings of the path optimisation.

    Attributes:
        safe_distance: clearance below which the clearance cost acts [m].
        spacing: largest distance between optimised waypoints [config units].
        max_points: most waypoints optimised.
        w_acceleration: weight of the second differences.
        w_velocity: weight of the first differences.
        w_clearance: weight of the clearance hinge [per m].
        max_evaluations: residual evaluations allowed to the solver.
    """

    safe_distance: float = 0.05
    spacing: float = 0.1
    max_points: int = 40
    w_acceleration: float = 1.0
    w_velocity: float = 0.3
    w_clearance: float = 3.0
    max_evaluations: int = 30

    def __post_init__(self) -> None:
        for name in ("safe_distance", "spacing", "w_acceleration", "w_clearance"):
            if not getattr(self, name) > 0:
                raise ConfigError(f"OptimiseConfig.{name}: must be > 0, got {getattr(self, name)}")
        if self.max_points < 3 or self.max_evaluations < 1:
            raise ConfigError("OptimiseConfig: max_points must be >= 3, max_evaluations >= 1")


def resample(path: FloatArray, spacing: float, max_points: int) -> FloatArray:
    """The same polyline with extra points so no segment is longer than ``spacing``.

    Every vertex of ``path`` is kept, so the geometry does not change; when
    that would exceed ``max_points``, the spacing grows.

    Returns:
        Shape (k', n).
    """
    seg = np.linalg.norm(np.diff(path, axis=0), axis=1)
    total = float(seg.sum())
    spacing = max(spacing, total / max(max_points - len(path), 1))
    parts = []
    for a, b, length in zip(path[:-1], path[1:], seg, strict=True):
        k = max(int(np.ceil(length / spacing)), 1)
        s = np.arange(k)[:, None] / k
        parts.append(a + s * (b - a))
    return np.concatenate([*parts, path[-1:]])


def _difference_operator(n_points: int, order: int) -> FloatArray:
    """Rows of first (order 1) or second (order 2) differences over all points."""
    eye = np.eye(n_points)
    diff = np.diff(eye, n=order, axis=0)
    return np.asarray(diff, dtype=float)


def optimise_path(
    checker: StateChecker, path: FloatArray, config: OptimiseConfig | None = None
) -> FloatArray:
    """Smooth ``path`` away from obstacles, never longer and never below the margin.

    Args:
        checker: collision checking in the agent's space.
        path: shape (k, n), a valid path (its endpoints stay fixed).
        config: optimisation settings.

    Returns:
        Shape (k', n): the optimised path, or ``path`` resampled when no
        improvement keeps the guarantees.
    """
    config = config if config is not None else OptimiseConfig()
    base = resample(path, config.spacing, config.max_points)
    k, n = base.shape
    if k < 3:
        return base
    inner = k - 2
    # Differences over all points, split into the part acting on the free
    # interior points and the constant part from the fixed ends.
    blocks = []
    for order, weight in ((2, config.w_acceleration), (1, config.w_velocity)):
        op = weight * _difference_operator(k, order)
        blocks.append(op)
    op_all = np.concatenate(blocks)
    op_free = sparse.csr_array(np.kron(op_all[:, 1:-1], np.eye(n)))
    ends = op_all[:, [0]] @ base[:1] + op_all[:, [-1]] @ base[-1:]
    safe = config.safe_distance
    w_c = config.w_clearance

    def residuals(x: FloatArray) -> FloatArray:
        pts = x.reshape(inner, n)
        smooth = (op_free @ x) + ends.ravel()
        clear = np.array([checker.clearance(p, safe) for p in pts])
        return np.concatenate([smooth, w_c * np.maximum(safe - clear, 0.0)])

    rows = np.repeat(np.arange(inner), n)
    cols = np.arange(inner * n)

    def jacobian(x: FloatArray) -> "sparse.csr_array":
        pts = x.reshape(inner, n)
        vals = np.zeros((inner, n))
        for i, p in enumerate(pts):
            c, g = checker.clearance_gradient(p, safe)
            if c < safe:
                vals[i] = -w_c * g
        jc = sparse.csr_array((vals.ravel(), (rows, cols)), shape=(inner, inner * n))
        return sparse.vstack([op_free, jc], format="csr")

    lo = np.tile(checker.space.lower, inner)
    hi = np.tile(checker.space.upper, inner)
    x = np.clip(base[1:-1].ravel(), lo, hi)
    x = _levenberg_marquardt(residuals, jacobian, x, lo, hi, max_evaluations=config.max_evaluations)
    best = np.concatenate([base[:1], x.reshape(inner, n), base[-1:]])
    limit = path_length(base) * (1.0 + 1e-9)
    for alpha in (1.0, 0.5, 0.25):
        candidate = base + alpha * (best - base)
        if path_length(candidate) <= limit and _keeps_margin(checker, candidate):
            return candidate
    return base


def _levenberg_marquardt(
    residuals: Callable[[FloatArray], FloatArray],
    jacobian: Callable[[FloatArray], sparse.csr_array],
    x: FloatArray,
    lo: FloatArray,
    hi: FloatArray,
    *,
    max_evaluations: int,
) -> FloatArray:
    """Damped Gauss-Newton on sparse normal equations, steps clipped to the bounds.

    The Jacobian is banded (each point couples to its neighbours only), so
    a sparse direct solve per step costs far less than the distance queries;
    a dense solver (SVD in scipy's trust region) would not.
    """
    r = residuals(x)
    cost = float(r @ r)
    damping = 1e-3
    evaluations = 1
    jac = jacobian(x)
    while evaluations < max_evaluations:
        jtj = (jac.T @ jac).tocsc()
        grad = jac.T @ r
        diag = sparse.diags_array(damping * (jtj.diagonal() + 1e-9))
        step = -spsolve((jtj + diag).tocsc(), grad)
        x_new = np.clip(x + step, lo, hi)
        r_new = residuals(x_new)
        evaluations += 1
        cost_new = float(r_new @ r_new)
        if cost_new < cost:
            converged = cost - cost_new < 1e-6 * cost
            x, r, cost = x_new, r_new, cost_new
            damping = max(damping / 3.0, 1e-7)
            if converged:
                break
            jac = jacobian(x)
        else:
            damping *= 5.0
            if damping > 1e6:
                break
    return x


def _keeps_margin(checker: StateChecker, path: FloatArray) -> bool:
    return all(checker.segment_valid(a, b) for a, b in zip(path[:-1], path[1:], strict=True))
