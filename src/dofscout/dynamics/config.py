"""Settings of the dynamics inference: the fast default and the paper-like one."""

from dataclasses import dataclass

from dofscout.errors import ConfigError

__all__ = ["PAPER_LIKE_CONFIG", "InferenceConfig"]


@dataclass(frozen=True)
class InferenceConfig:
    """Settings of :func:`infer`; the defaults take about 0.3–0.7 s per series.

    Attributes:
        n_walkers: ensemble size (even, >= 12).
        n_burn: ensemble steps discarded as burn-in.
        n_steps: ensemble steps kept (before thinning).
        thin: keep every ``thin``-th step.
        p0_sd: sd of the initial-position prior around the first sample [rad or m].
        v0_sd: sd of the initial-velocity prior around the first difference
            [rad/s or m/s].
        noise_sd_range: (low, high) of the uniform prior on the noise sd
            [rad or m]; low > 0 keeps σ → 0 out of reach for tiny series.
        substeps: model steps per sample (``τ = dt / substeps``); 1 is the
            paper's model, more removes the Euler bias of ``F`` for a joint
            that stops within a few samples.
        n_candidates: population of the vectorised MAP search.
        n_rounds: generations of that search.
        n_polish: evaluations of the final Nelder–Mead polish.
        limit_move_weight: share of the steps, for each of L, U and F, that redraw it
            from its prior (see :mod:`dofscout.dynamics.moves`); the rest are
            differential-evolution moves.
        independence_weight: share of the steps proposing every parameter
            from a Student-t fitted to the ensemble after burn-in.
        r_hat_target: the kept run is extended by ``n_steps`` at a time while
            the split R-hat of θ exceeds this (> 1; ``inf`` never extends) ...
        max_rounds: ... and fewer than this many rounds of ``n_steps`` have run
            (a count, not a time budget: the same seed gives the same numbers
            on any machine; 10 rounds is ~2 s here).
    """

    n_walkers: int = 48
    n_burn: int = 150
    n_steps: int = 200
    thin: int = 1
    p0_sd: float = 0.32
    v0_sd: float = 0.32
    noise_sd_range: tuple[float, float] = (1e-4, 0.1)
    substeps: int = 8
    n_candidates: int = 800
    n_rounds: int = 4
    n_polish: int = 300
    limit_move_weight: float = 0.1
    independence_weight: float = 0.5
    r_hat_target: float = 1.05
    max_rounds: int = 10

    def __post_init__(self) -> None:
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
        if not (
            self.limit_move_weight >= 0
            and self.independence_weight >= 0
            and 3 * self.limit_move_weight + self.independence_weight < 1
        ):
            raise ConfigError(
                "InferenceConfig.limit_move_weight, independence_weight: need non-negative "
                "weights with 3·limit_move_weight + independence_weight < 1"
            )
        if not (self.r_hat_target > 1 and self.max_rounds >= 1):
            raise ConfigError(
                "InferenceConfig.r_hat_target, max_rounds: need r_hat_target > 1 and "
                f"max_rounds >= 1, got {self.r_hat_target} and {self.max_rounds}"
            )
        if self.n_candidates < 16:
            raise ConfigError("InferenceConfig.n_candidates: must be >= 16")


#: Heavier settings in the spirit of the paper's 20,000 draws (5,000 burn-in,
#: thin 2): ~14× the default's sampling work and a larger MAP search, about
#: 4 s per series of 100–200 samples on the 2-core development machine.
PAPER_LIKE_CONFIG = InferenceConfig(
    n_walkers=48, n_burn=1000, n_steps=4000, thin=2, n_candidates=2000, n_rounds=8
)
