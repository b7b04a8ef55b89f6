"""Settings of the dynamics inference: the fast default and the paper-like reference."""

from dataclasses import dataclass

from dofscout.errors import ConfigError

__all__ = ["PAPER_LIKE_CONFIG", "SAMPLER_NAMES", "InferenceConfig"]

#: Names of the samplers :func:`~dofscout.dynamics.infer` dispatches to (see
#: :data:`dofscout.dynamics.samplers.SAMPLERS`).
SAMPLER_NAMES: tuple[str, ...] = ("laplace_is", "emcee")


@dataclass(frozen=True)
class InferenceConfig:
    """Settings of :func:`~dofscout.dynamics.infer`.

    Attributes:
        sampler: which sampler, one of :data:`SAMPLER_NAMES`: ``"laplace_is"``
            (the default, :mod:`~dofscout.dynamics.importance`) or ``"emcee"``
            (the plain reference, :mod:`~dofscout.dynamics.reference`).
        n_particles: draws of the importance sampler's second round (the
            first takes half as many).
        n_draws: equally weighted draws the importance sampler returns.
        n_walkers: ensemble size of the reference (even, >= 12).
        n_burn: its ensemble steps discarded as burn-in.
        n_steps: its ensemble steps kept (before thinning).
        thin: keep every ``thin``-th step.
        p0_sd: sd of the initial-position prior around the first sample [rad or m].
        v0_sd: sd of the initial-velocity prior around the first difference
            [rad/s or m/s].
        noise_sd_range: (low, high) of the uniform prior on the noise sd
            [rad or m]; low > 0 keeps σ → 0 out of reach for tiny series.
        substeps: model steps per sample (``τ = dt / substeps``); 1 is the
            paper's model, more removes the Euler bias of ``F`` for a joint
            that stops within a few samples.
        n_candidates: population of the default's vectorised MAP search.
        n_rounds: generations of that search.
        n_polish: evaluations of each Nelder–Mead polish of that search.
    """

    sampler: str = "laplace_is"
    n_particles: int = 1500
    n_draws: int = 2000
    n_walkers: int = 48
    n_burn: int = 1000
    n_steps: int = 1000
    thin: int = 1
    p0_sd: float = 0.32
    v0_sd: float = 0.32
    noise_sd_range: tuple[float, float] = (1e-4, 0.1)
    substeps: int = 8
    n_candidates: int = 400
    n_rounds: int = 2
    n_polish: int = 150

    def __post_init__(self) -> None:
        if self.sampler not in SAMPLER_NAMES:
            raise ConfigError(
                f"InferenceConfig.sampler: unknown {self.sampler!r}; allowed: "
                + ", ".join(SAMPLER_NAMES)
            )
        if self.n_walkers < 12 or self.n_walkers % 2:
            raise ConfigError(
                f"InferenceConfig.n_walkers: need an even number >= 12, got {self.n_walkers}"
            )
        for name in ("thin", "substeps", "n_polish"):
            if getattr(self, name) < 1:
                raise ConfigError(f"InferenceConfig.{name}: must be >= 1")
        for name in ("n_burn", "n_rounds"):
            if getattr(self, name) < 0:
                raise ConfigError(f"InferenceConfig.{name}: must be >= 0")
        for name in ("n_particles", "n_draws"):
            if getattr(self, name) < 100:
                raise ConfigError(f"InferenceConfig.{name}: must be >= 100")
        if self.n_steps < 2 * self.thin:
            raise ConfigError(
                f"InferenceConfig.n_steps: need >= 2·thin = {2 * self.thin}, got {self.n_steps}"
            )
        if not (self.p0_sd > 0 and self.v0_sd > 0):
            raise ConfigError("InferenceConfig.p0_sd, v0_sd: must be > 0")
        lo, hi = self.noise_sd_range
        if not 0 < lo < hi:
            raise ConfigError(
                f"InferenceConfig.noise_sd_range: need 0 < low < high, got {self.noise_sd_range}"
            )
        if self.n_candidates < 16:
            raise ConfigError("InferenceConfig.n_candidates: must be >= 16")


#: The plain reference in the spirit of the paper's 20,000 draws (5,000
#: burn-in, thin 2): emcee's stretch move from a SciPy MAP.
PAPER_LIKE_CONFIG = InferenceConfig(
    sampler="emcee", n_walkers=48, n_burn=1000, n_steps=4000, thin=2
)
