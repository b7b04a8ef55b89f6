"""The compiled log posterior over (L, U, F, p0, v0, σ), vectorised over rows.

One numba call per batch of rows: the prior, the physical constraints and the
likelihood of every row (NumPy glue per call cost more than the simulation).
See :mod:`dofscout.dynamics.inference` for the model and priors.
"""

from dataclasses import dataclass

import numba as nb
import numpy as np
from numpy.typing import NDArray

from dofscout.dynamics.model import (
    LANES,
    at_rest,
    bounce_kinds,
    lane_width,
    load_lanes,
    step_lanes,
    stop_order,
)
from dofscout.dynamics.priors import GaussianPrior, ThetaPrior
from dofscout.errors import ConfigError

__all__ = ["LogPosterior", "log_posterior_from_sse", "log_posterior_kernel", "row_log_prior"]

FloatArray = NDArray[np.float64]

_UNIFORM = 0
_GAUSSIAN = 1


@nb.njit(cache=True, inline="always")
def row_log_prior(  # noqa: PLR0917  # a compiled kernel: flat arguments
    x: FloatArray, i: int, kind: int, vec: FloatArray, mat: FloatArray, hyper: FloatArray
) -> float:
    """Log prior of row ``i`` of ``x`` (L, U, F, p0, v0, σ), −inf outside the support [nats]."""
    p0_mean, p0_sd, v0_mean, v0_sd, noise_lo, noise_hi = (
        hyper[0], hyper[1], hyper[2], hyper[3], hyper[4], hyper[5]
    )  # fmt: skip
    lo, hi, f, p, v, sigma = x[i, 0], x[i, 1], x[i, 2], x[i, 3], x[i, 4], x[i, 5]
    # hyper[8]: 1 where the start must lie within the limits (the support), 0 where not.
    inside = lo <= p <= hi or hyper[8] == 0.0
    if not (f >= 0.0 and lo < hi and inside and noise_lo <= sigma <= noise_hi):
        return -np.inf
    if kind == _UNIFORM:
        for j in range(3):
            if not vec[j] <= x[i, j] <= mat[0, j]:
                return -np.inf
        lp = 0.0
    else:
        quad = 0.0
        for j in range(3):
            for k in range(3):
                quad += (x[i, j] - vec[j]) * mat[j, k] * (x[i, k] - vec[k])
        lp = -0.5 * quad
    lp -= 0.5 * ((p - p0_mean) / p0_sd) ** 2 + 0.5 * ((v - v0_mean) / v0_sd) ** 2
    return float(lp)


@nb.njit(cache=True)
def log_posterior_from_sse(  # noqa: PLR0913, PLR0917  # a compiled kernel: flat arguments
    x: FloatArray,
    sse: FloatArray,
    path_kinds: NDArray[np.intp],
    obs: FloatArray,
    kind: int,
    vec: FloatArray,
    mat: FloatArray,
    hyper: FloatArray,
    bounce_kind: int,
) -> FloatArray:
    """:func:`log_posterior_kernel` of rows ``x`` whose paths' SSE and kinds are known.

    Returns:
        shape (m,) [nats], −inf outside the support or the kind ``bounce_kind``.
    """
    count = 0
    for t in range(obs.shape[0]):
        if not np.isnan(obs[t]):
            count += 1
    half_log_2pi = 0.5 * np.log(2.0 * np.pi)
    out = np.empty(x.shape[0])
    for i in range(x.shape[0]):
        lp = row_log_prior(x, i, kind, vec, mat, hyper)
        if lp == -np.inf or (bounce_kind >= 0 and path_kinds[i] != bounce_kind):
            out[i] = -np.inf
            continue
        sigma = x[i, 5]
        out[i] = lp - 0.5 * sse[i] / (sigma * sigma) - count * (np.log(sigma) + half_log_2pi)
    return out


@nb.njit(cache=True)
def log_posterior_kernel(  # noqa: PLR0917  # a compiled kernel: flat arguments
    x: FloatArray,
    obs: FloatArray,
    dt: float,
    substeps: int,
    kind: int,
    vec: FloatArray,
    mat: FloatArray,
    hyper: FloatArray,
    bounce_kind: int,
) -> FloatArray:
    """Shape (m,), the log posterior of m parameter rows ``x`` (the compiled kernel)."""
    out = np.empty(x.shape[0])
    kinds = np.empty(x.shape[0], dtype=np.intp)
    _fill(x, obs, dt, substeps, kind, vec, mat, hyper, bounce_kind, out, kinds)
    return out


@nb.njit(cache=True)
def _fill(  # noqa: PLR0912, PLR0913, PLR0915, PLR0917  # a compiled kernel: flat arguments
    x: FloatArray,
    obs: FloatArray,
    dt: float,
    substeps: int,
    kind: int,
    vec: FloatArray,
    mat: FloatArray,
    hyper: FloatArray,
    bounce_kind: int,
    out: FloatArray,
    kinds: NDArray[np.intp],
) -> None:
    """Log posterior of every row into ``out``, its kind of bounce into ``kinds`` (−1 outside)."""
    m = x.shape[0]
    tau = dt / substeps
    # hyper[6]: the viscous damping rate [1/s]; a factor of exactly 1 undamped.
    # hyper[7]: the limits' restitution coefficient; 1 elastic.
    decay = np.exp(-hyper[6] * tau)
    rest = hyper[7]
    half_log_2pi = 0.5 * np.log(2.0 * np.pi)
    valid = np.empty(m, dtype=np.intp)
    n_valid = 0
    for i in range(m):
        kinds[i] = -1
        out[i] = row_log_prior(x, i, kind, vec, mat, hyper)
        if out[i] != -np.inf:
            valid[n_valid] = i
            n_valid += 1
    # The paths of LANES rows advance together (model.step_lanes), in the
    # order they come to rest (model.stop_order: a block at rest takes no
    # more steps); a block short of LANES repeats its first row up to a
    # multiple of 4 lanes (model.lane_width).
    order = stop_order(x, valid[:n_valid])
    n = obs.shape[0]
    buf = np.empty((8, LANES))
    kind_all = np.empty(LANES, dtype=np.intp)
    rows_all = np.empty(LANES, dtype=np.intp)
    count = 0
    for t in range(n):
        if not np.isnan(obs[t]):
            count += 1
    for start in range(0, n_valid, LANES):
        lanes = min(LANES, n_valid - start)
        w = lane_width(lanes)
        p_l, v_l, f_l, lo_l, hi_l = buf[0, :w], buf[1, :w], buf[2, :w], buf[3, :w], buf[4, :w]
        p_old, v_old, sse_l = buf[5, :w], buf[6, :w], buf[7, :w]
        kind_l, rows = kind_all[:w], rows_all[:w]
        for b in range(w):
            rows[b] = order[start + b] if b < lanes else order[start]
        load_lanes(x, rows, p_l, v_l, f_l, lo_l, hi_l, kind_l)
        sse_l[:] = 0.0
        moving = True
        for t in range(n):
            o = obs[t]
            # NaN marks a missing sample; the path is still simulated through it.
            if not np.isnan(o):
                for b in range(w):
                    r = o - p_l[b]
                    sse_l[b] += r * r
            if t < n - 1 and moving:
                for _ in range(substeps):
                    step_lanes(p_l, v_l, f_l, lo_l, hi_l, kind_l, p_old, v_old, tau, decay, rest)
                moving = not at_rest(v_l)
        for b in range(lanes):
            i = rows[b]
            kinds[i] = kind_l[b]
            if bounce_kind >= 0 and kind_l[b] != bounce_kind:
                out[i] = -np.inf
                continue
            sigma = x[i, 5]
            out[i] = (
                out[i] - 0.5 * sse_l[b] / (sigma * sigma) - count * (np.log(sigma) + half_log_2pi)
            )


@dataclass(frozen=True)
class LogPosterior:
    """Log posterior density, up to a constant, of rows (L, U, F, p0, v0, σ).

    Attributes:
        obs: shape (n,), the series [rad or m]; NaN = missing.
        dt: sample interval [s].
        substeps: model steps per sample.
        prior: prior over θ = (L, U, F).
        p0_mean: centre of the p0 prior [rad or m].
        p0_sd: its sd.
        v0_mean: centre of the v0 prior [rad/s or m/s].
        v0_sd: its sd.
        noise_lo: lower end of the uniform noise-sd prior [rad or m].
        noise_hi: upper end.
        sigma_hat: robust estimate of the noise sd from the data [rad or m],
            used only to scale the search and the samplers' proposals.
        bounce_kind: ``-1`` for the whole posterior, or a code of
            :data:`~dofscout.dynamics.model.BOUNCE_KINDS` (0 none, 1 lower,
            2 upper, 3 both) for the posterior times the indicator that the
            path reflects off just those limits (−inf elsewhere).
        damping: the model's viscous damping rate [1/s] (see
            :mod:`~dofscout.dynamics.model`), fixed for this posterior; 0
            is the paper's undamped model.
        restitution: the model's restitution coefficient at the limits, in
            (0, 1], fixed for this posterior; 1 is the paper's elastic
            limits.
        start_within: the support holds the start within the limits
            (``L <= p0 <= U``), as it should; off only for the finite
            differences of a mode on that edge
            (:func:`~dofscout.dynamics.importance.laplace_component`), where
            the likelihood goes on smoothly past it.
        sigma_raw: the robust noise estimate before it is clipped into the
            noise prior [rad or m] (NaN: not known); above ``noise_hi`` the
            prior cannot hold the series' scatter.
    """

    obs: FloatArray
    dt: float
    substeps: int
    prior: ThetaPrior
    p0_mean: float
    p0_sd: float
    v0_mean: float
    v0_sd: float
    noise_lo: float
    noise_hi: float
    sigma_hat: float
    bounce_kind: int = -1
    damping: float = 0.0
    sigma_raw: float = float("nan")
    restitution: float = 1.0
    start_within: bool = True

    def __post_init__(self) -> None:
        if self.bounce_kind not in (-1, 0, 1, 2, 3):
            raise ConfigError(
                f"LogPosterior.bounce_kind: {self.bounce_kind!r}; allowed -1 (any), 0, 1, 2, 3"
            )
        if isinstance(self.prior, GaussianPrior):
            kind, vec = _GAUSSIAN, self.prior.mean
            mat = np.linalg.inv(self.prior.cov)
        else:
            kind, vec = _UNIFORM, self.prior.low
            mat = np.zeros((3, 3))
            mat[0] = self.prior.high
        if not (np.isfinite(self.damping) and self.damping >= 0.0):
            raise ConfigError(f"LogPosterior.damping: a finite rate >= 0 [1/s], got {self.damping}")
        if not (np.isfinite(self.restitution) and 0.0 < self.restitution <= 1.0):
            raise ConfigError(
                f"LogPosterior.restitution: a coefficient in (0, 1], got {self.restitution}"
            )
        hyper = np.array(
            [
                self.p0_mean, self.p0_sd, self.v0_mean, self.v0_sd, self.noise_lo,
                self.noise_hi, float(self.damping), float(self.restitution),
                float(self.start_within),
            ]
        )  # fmt: skip
        object.__setattr__(
            self,
            "_args",
            (
                np.ascontiguousarray(self.obs, dtype=np.float64),
                float(self.dt),
                int(self.substeps),
                kind,
                np.ascontiguousarray(vec, dtype=np.float64),
                np.ascontiguousarray(mat, dtype=np.float64),
                hyper,
                int(self.bounce_kind),
            ),
        )

    def __call__(self, x: FloatArray) -> FloatArray:
        """Shape (W, 6) -> (W,) [nats]; −inf outside the support."""
        args = getattr(self, "_args")  # noqa: B009  # set in __post_init__ of a frozen class
        return np.asarray(log_posterior_kernel(np.ascontiguousarray(x, dtype=np.float64), *args))

    def from_sse(self, x: FloatArray, sse: FloatArray, kinds: NDArray[np.intp]) -> FloatArray:
        """The log posterior of rows ``x`` (shape (W, 6)) whose paths' SSE and kinds are known.

        The same numbers as calling the posterior on ``x`` (which simulates
        the paths), for rows whose paths were simulated already (their σ
        does not change the path).
        """
        args = getattr(self, "_args")  # noqa: B009  # set in __post_init__ of a frozen class
        return np.asarray(
            log_posterior_from_sse(
                np.ascontiguousarray(x, dtype=np.float64), np.ascontiguousarray(sse),
                np.ascontiguousarray(kinds, dtype=np.intp), args[0], args[3], args[4], args[5],
                args[6], args[7],
            )
        )  # fmt: skip

    def bounce_kinds(self, x: FloatArray) -> NDArray[np.intp]:
        """Each row's (shape (W, 6)) kind of bounce over this series under this model.

        :func:`~dofscout.dynamics.model.bounce_kinds` with the series' length,
        period, substeps, damping and restitution; every row is simulated,
        inside the support or not (unlike :meth:`with_kinds`).
        """
        return bounce_kinds(
            x, self.obs.shape[0], self.dt, substeps=self.substeps, damping=self.damping,
            restitution=self.restitution,
        )  # fmt: skip

    def with_kinds(self, x: FloatArray) -> tuple[FloatArray, NDArray[np.intp]]:
        """The log posterior of rows shape (W, 6) and each row's kind of bounce, in one pass.

        Returns:
            ``(log_post, kinds)``, each shape (W,): [nats] (−inf outside the
            support) and codes of :data:`~dofscout.dynamics.model.BOUNCE_KINDS`
            (−1 for a row outside the support's constraints).
        """
        args = getattr(self, "_args")  # noqa: B009  # set in __post_init__ of a frozen class
        arr = np.ascontiguousarray(x, dtype=np.float64)
        out = np.empty(arr.shape[0])
        kinds = np.empty(arr.shape[0], dtype=np.intp)
        _fill(*(arr, *args, out, kinds))
        return out, kinds
