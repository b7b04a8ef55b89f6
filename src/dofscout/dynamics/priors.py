"""Priors over the joint parameters θ = (lower, upper, friction).

Two kinds, both over θ in the order of :data:`dofscout.observation.THETA_NAMES`
(units: limits in rad or m, friction as a Coulomb deceleration in rad/s² or
m/s², see :mod:`dofscout.dynamics.model`):

- :class:`UniformPrior`, independent uniforms; the default is the original
  code's ``L ~ U(−1.5, 1.5)``, ``U ~ U(−1, 2)``, ``F ~ U(0, 10)``;
- :class:`GaussianPrior`, the belief's current Gaussian over θ, which is how
  the posterior of one interaction becomes the prior of the next.

The physical constraints ``F >= 0`` and ``L < U`` are not part of either
prior: the posterior applies them on top, so a Gaussian prior is in effect
truncated to the physical region.
"""

from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray
from scipy.stats import truncnorm

from dofscout.errors import ConfigError

__all__ = ["DEFAULT_UNIFORM_PRIOR", "GaussianPrior", "ThetaPrior", "UniformPrior"]

FloatArray = NDArray[np.float64]


def _vector3(value: object, name: str) -> FloatArray:
    arr = np.asarray(value, dtype=np.float64)
    if arr.shape != (3,) or not np.all(np.isfinite(arr)):
        raise ConfigError(
            f"{name}: expected 3 finite numbers (lower, upper, friction), got {value!r}"
        )
    return arr


@dataclass(frozen=True)
class UniformPrior:
    """Independent uniform priors on (lower, upper, friction).

    Attributes:
        low: shape (3,), lower ends [rad or m, rad or m, rad/s² or m/s²].
        high: shape (3,), upper ends, each > the matching ``low``.
    """

    low: FloatArray = field(default_factory=lambda: np.array([-1.5, -1.0, 0.0]))
    high: FloatArray = field(default_factory=lambda: np.array([1.5, 2.0, 10.0]))

    def __post_init__(self) -> None:
        low = _vector3(self.low, "UniformPrior.low")
        high = _vector3(self.high, "UniformPrior.high")
        if not np.all(high > low):
            raise ConfigError(f"UniformPrior: high must exceed low everywhere, got {low} / {high}")
        object.__setattr__(self, "low", low)
        object.__setattr__(self, "high", high)

    @property
    def mean(self) -> FloatArray:
        """Shape (3,), the prior mean."""
        return np.asarray(0.5 * (self.low + self.high))

    @property
    def sd(self) -> FloatArray:
        """Shape (3,), the prior standard deviations."""
        return np.asarray((self.high - self.low) / np.sqrt(12.0))

    def logpdf(self, theta: FloatArray) -> FloatArray:
        """Log density, up to a constant, of θ; shape (m, 3) -> (m,), −inf outside."""
        inside = np.all((theta >= self.low) & (theta <= self.high), axis=1)
        return np.where(inside, 0.0, -np.inf)

    def sample(self, rng: np.random.Generator, size: int) -> FloatArray:
        """Draw ``size`` θ from the prior; shape (size, 3)."""
        return np.asarray(rng.uniform(self.low, self.high, size=(size, 3)))

    def marginal_sample(
        self,
        rng: np.random.Generator,
        index: int,
        size: int,
        *,
        above: float | None = None,
        below: float | None = None,
    ) -> FloatArray:
        """Draw one coordinate of θ from its marginal truncated to (above, below).

        Args:
            rng: random generator.
            index: 0, 1 or 2 (lower, upper, friction).
            size: number of draws.
            above: keep draws > this value, if given.
            below: keep draws < this value, if given.

        Returns:
            shape (size,); NaN where the truncated marginal has no mass.
        """
        lo = self.low[index] if above is None else max(self.low[index], above)
        hi = self.high[index] if below is None else min(self.high[index], below)
        if hi <= lo:
            return np.full(size, np.nan)
        return np.asarray(rng.uniform(lo, hi, size=size))


@dataclass(frozen=True)
class GaussianPrior:
    """A Gaussian prior on (lower, upper, friction), e.g. the belief's θ.

    Attributes:
        mean: shape (3,) [rad or m, rad or m, rad/s² or m/s²].
        cov: shape (3, 3), symmetric positive definite.
    """

    mean: FloatArray
    cov: FloatArray

    def __post_init__(self) -> None:
        mean = _vector3(self.mean, "GaussianPrior.mean")
        cov = np.asarray(self.cov, dtype=np.float64)
        if cov.shape != (3, 3) or not np.all(np.isfinite(cov)):
            raise ConfigError(
                f"GaussianPrior.cov: expected a finite 3x3 matrix, got shape {cov.shape}"
            )
        cov = 0.5 * (cov + cov.T)
        try:
            chol = np.linalg.cholesky(cov)
        except np.linalg.LinAlgError:
            raise ConfigError("GaussianPrior.cov: must be positive definite") from None
        object.__setattr__(self, "mean", mean)
        object.__setattr__(self, "cov", cov)
        object.__setattr__(self, "_chol", chol)
        object.__setattr__(self, "_prec", np.linalg.inv(cov))

    @classmethod
    def from_sd(cls, mean: FloatArray, sd: FloatArray) -> "GaussianPrior":
        """Independent Gaussians with the given means and sds, shape (3,) each."""
        sd_arr = _vector3(sd, "GaussianPrior sd")
        if not np.all(sd_arr > 0):
            raise ConfigError(f"GaussianPrior sd: must be > 0, got {sd_arr}")
        return cls(mean=np.asarray(mean, dtype=np.float64), cov=np.diag(sd_arr**2))

    @property
    def sd(self) -> FloatArray:
        """Shape (3,), the marginal standard deviations."""
        return np.asarray(np.sqrt(np.diag(self.cov)))

    def logpdf(self, theta: FloatArray) -> FloatArray:
        """Log density, up to a constant, of θ; shape (m, 3) -> (m,)."""
        d = theta - self.mean
        prec: FloatArray = getattr(self, "_prec")  # noqa: B009  # set in __post_init__ of a frozen class
        return np.asarray(-0.5 * np.einsum("mi,ij,mj->m", d, prec, d))

    def sample(self, rng: np.random.Generator, size: int) -> FloatArray:
        """Draw ``size`` θ from the prior; shape (size, 3)."""
        chol: FloatArray = getattr(self, "_chol")  # noqa: B009  # set in __post_init__
        z = rng.standard_normal((size, 3))
        return np.asarray(self.mean + z @ chol.T)

    def marginal_sample(
        self,
        rng: np.random.Generator,
        index: int,
        size: int,
        *,
        above: float | None = None,
        below: float | None = None,
    ) -> FloatArray:
        """Draw one coordinate of θ from its marginal truncated to (above, below).

        Uses the inverse CDF so that it works far in a tail.

        Args:
            rng: random generator.
            index: 0, 1 or 2 (lower, upper, friction).
            size: number of draws.
            above: keep draws > this value, if given.
            below: keep draws < this value, if given.

        Returns:
            shape (size,).
        """
        mu = float(self.mean[index])
        s = float(self.sd[index])
        a = -np.inf if above is None else (above - mu) / s
        b = np.inf if below is None else (below - mu) / s
        if b <= a:
            return np.full(size, np.nan)
        draws = truncnorm.rvs(a, b, loc=mu, scale=s, size=size, random_state=rng)
        return np.asarray(draws, dtype=np.float64)


#: A prior over θ = (lower, upper, friction).
ThetaPrior = UniformPrior | GaussianPrior

#: The original code's priors: L ~ U(−1.5, 1.5), U ~ U(−1, 2), F ~ U(0, 10).
DEFAULT_UNIFORM_PRIOR = UniformPrior()
