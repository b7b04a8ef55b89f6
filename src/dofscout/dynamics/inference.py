"""Inference of the joint parameters (lower, upper, friction) from q(t).

Model (paper Sec. VI-B, Eqs. 10–13; units in :mod:`dofscout.dynamics.model`):
``o_t = p_t + ε``, ``ε ~ N(0, σ²)``, with ``p_t`` the point-mass path from
``(p0, v0)`` under Coulomb deceleration ``F`` between elastic limits ``L`` and
``U``. The nuisance parameters ``p0``, ``v0`` and ``σ`` are sampled along with
θ = (L, U, F) and marginalised out.

Priors: θ from a :class:`~dofscout.dynamics.priors.UniformPrior` (the default,
the original code's) or a :class:`~dofscout.dynamics.priors.GaussianPrior`
(the belief's current θ), always restricted to ``F >= 0`` and
``L <= p0 <= U``; ``p0 ~ N(o_0, p0_sd²)``; ``v0 ~ N((o_1 − o_0)/dt, v0_sd² +
2·σ̂²/dt²)`` (the first difference is a noisy centre, so its noise, from the
robust estimate ``σ̂``, widens the prior); ``σ ~ U(noise_sd_range)``.

Why the limits stay honest: the likelihood is flat in a limit the path never
reaches, so such a limit's posterior is its prior truncated at the path's
extreme and keeps all of the prior's mass beyond the observed range.

Sampling is delegated to the sampler ``config.sampler`` names
(:mod:`dofscout.dynamics.samplers`): by default mode-wise Laplace proposals
and importance sampling (:mod:`dofscout.dynamics.importance`), or the plain
reference, emcee from a SciPy MAP (:mod:`dofscout.dynamics.reference`).

Sequential use: :meth:`DynamicsPosterior.as_prior` moment-matches the samples
to a Gaussian, which is what the belief stores (analytic entropy, cheap
conjugate look-ahead). A moment-matched Gaussian re-spreads some mass over a
truncated side, which errs towards too wide, never too narrow.
"""

import time
import warnings
from dataclasses import replace

import numpy as np
from numpy.typing import NDArray

from dofscout.dynamics.config import InferenceConfig
from dofscout.dynamics.logpost import LogPosterior
from dofscout.dynamics.posterior import DynamicsPosterior
from dofscout.dynamics.priors import DEFAULT_UNIFORM_PRIOR, ThetaPrior
from dofscout.dynamics.samplers import get_sampler
from dofscout.errors import DofscoutWarning, InferenceError

__all__ = ["build_log_posterior", "infer"]

FloatArray = NDArray[np.float64]


def _prepare(q: FloatArray, dt: float) -> FloatArray:
    """Validate the series; trim leading and trailing NaNs (interior NaN = missing)."""
    try:
        dt_value = float(dt)
    except (TypeError, ValueError):
        dt_value = float("nan")
    if not (np.isfinite(dt_value) and dt_value > 0):
        raise InferenceError(f"dt: must be a finite number > 0 [s], got {dt!r}")
    try:
        arr = np.asarray(q, dtype=np.float64)
    except (TypeError, ValueError):
        raise InferenceError("q: expected a 1-D array of numbers") from None
    if arr.ndim != 1:
        raise InferenceError(f"q: expected a 1-D series, got shape {arr.shape}")
    if np.any(np.isinf(arr)):
        raise InferenceError("q: contains ±inf; only finite values or NaN (missing) are allowed")
    finite = np.flatnonzero(np.isfinite(arr))
    if finite.size < 2:
        raise InferenceError(f"q: need at least 2 finite samples, got {finite.size}")
    return np.ascontiguousarray(arr[finite[0] : finite[-1] + 1])


def _raw_noise(obs: FloatArray) -> float:
    """Robust noise sd from second differences (var 6σ² for a smooth path); NaN if too short."""
    d2 = np.diff(obs, 2)
    d2 = d2[np.isfinite(d2)]
    if d2.size < 3:
        return float("nan")
    return 1.4826 * float(np.median(np.abs(d2 - np.median(d2)))) / float(np.sqrt(6.0))


def _noise_estimate(obs: FloatArray, low: float, high: float) -> float:
    """Robust noise sd from second differences (var 6σ² for a smooth path).

    Warns when the estimate lies above the noise prior's upper bound: σ
    cannot reach the data's scatter, so the path is bent to explain the
    noise and the posterior is narrow and wrong (a door seen with 0.3 rad of
    noise under the default U(1e-4, 0.1) read F as 9 ± 1 for a truth of 1.2).
    """
    raw = _raw_noise(obs)
    if not np.isfinite(raw):
        return float(np.clip(0.01, low, high))
    if raw > high:
        warnings.warn(
            DofscoutWarning(
                f"q: the series' noise sd is about {raw:.3g} (from its second differences), "
                f"above the noise prior's upper bound {high:g}; the posterior will be too "
                "narrow; widen InferenceConfig.noise_sd_range (CLI: --noise-max)"
            ),
            stacklevel=4,
        )
    return float(np.clip(raw, 2 * low, 0.5 * high))


def build_log_posterior(
    q: FloatArray,
    dt: float,
    *,
    prior: ThetaPrior | None = None,
    config: InferenceConfig | None = None,
) -> LogPosterior:
    """The log posterior of one series, as :func:`infer` samples it.

    Args:
        q: shape (n,), the series [rad or m] (NaN = missing, see :func:`infer`).
        dt: sample interval [s].
        prior: prior over θ; ``None`` for the default uniform priors.
        config: settings (priors on the nuisances, substeps).

    Returns:
        A callable on rows (L, U, F, p0, v0, σ), shape (W, 6) -> (W,).
    """
    config = InferenceConfig() if config is None else config
    obs = _prepare(q, dt)
    prior = DEFAULT_UNIFORM_PRIOR if prior is None else prior
    noise_lo, noise_hi = config.noise_sd_range
    sigma_hat = _noise_estimate(obs, noise_lo, noise_hi)
    finite = np.flatnonzero(np.isfinite(obs))
    gap = float(finite[1] * dt)
    return LogPosterior(
        obs=obs,
        dt=float(dt),
        substeps=config.substeps,
        prior=prior,
        p0_mean=float(obs[0]),
        p0_sd=config.p0_sd,
        v0_mean=float((obs[finite[1]] - obs[0]) / gap),
        v0_sd=float(np.hypot(config.v0_sd, np.sqrt(2.0) * sigma_hat / gap)),
        noise_lo=noise_lo,
        noise_hi=noise_hi,
        sigma_hat=sigma_hat,
        sigma_raw=_raw_noise(obs),
    )


def infer(
    q: FloatArray,
    dt: float,
    *,
    prior: ThetaPrior | None = None,
    rng: np.random.Generator,
    config: InferenceConfig | None = None,
) -> DynamicsPosterior:
    """Posterior over (lower, upper, friction) from one free-motion series.

    Args:
        q: shape (n,), observed joint coordinate [rad or m], sampled every
            ``dt`` from the moment the push ends; NaN marks a missing sample
            (leading and trailing NaNs are dropped), ±inf is an error.
        dt: sample interval [s].
        prior: prior over θ = (lower, upper, friction); ``None`` gives the
            default uniform priors (``L ~ U(−1.5, 1.5)``, ``U ~ U(−1, 2)``,
            ``F ~ U(0, 10)``). A Gaussian is typically the belief's θ, i.e.
            the previous interaction's :meth:`DynamicsPosterior.as_prior`.
        rng: random generator of the sampler.
        config: which sampler and its settings; ``None`` gives
            :class:`InferenceConfig()` (the fast default).

    Returns:
        The posterior: samples shape (m, 3) in the order of
        :data:`dofscout.observation.THETA_NAMES`, mean, covariance, quantiles
        and diagnostics.

    Raises:
        InferenceError: a series that is not 1-D, has fewer than 2 finite
            samples or ±inf, a bad ``dt``, or data outside the prior's support.
    """
    start = time.perf_counter()
    cfg = InferenceConfig() if config is None else config
    post = build_log_posterior(q, dt, prior=prior, config=cfg)
    result = get_sampler(cfg.sampler).sample(post, rng=rng, config=cfg)
    return replace(result, dt=float(dt), seconds=time.perf_counter() - start)
