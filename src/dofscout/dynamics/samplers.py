"""The samplers behind :func:`~dofscout.dynamics.infer`: one protocol, a registry by name.

A sampler turns one series' :class:`~dofscout.dynamics.logpost.LogPosterior`
into a :class:`~dofscout.dynamics.posterior.DynamicsPosterior`; the model,
the priors and the log posterior beneath it are the same for all.
"""

from collections.abc import Callable
from typing import Protocol

import numpy as np

from dofscout.dynamics.config import SAMPLER_NAMES, InferenceConfig
from dofscout.dynamics.importance import LaplaceImportanceSampler
from dofscout.dynamics.logpost import LogPosterior
from dofscout.dynamics.posterior import DynamicsPosterior
from dofscout.dynamics.reference import EmceeReferenceSampler
from dofscout.errors import ConfigError

__all__ = ["SAMPLERS", "Sampler", "get_sampler"]


class Sampler(Protocol):
    """Draws from one series' posterior over (L, U, F, p0, v0, σ)."""

    @property
    def name(self) -> str:
        """The registry name."""
        ...

    def sample(
        self, post: LogPosterior, *, rng: np.random.Generator, config: InferenceConfig
    ) -> DynamicsPosterior:
        """The posterior of ``post`` (``seconds`` left at 0 for the caller to set)."""
        ...


#: Registry name -> factory of the sampler with its default stages.
SAMPLERS: dict[str, Callable[[], Sampler]] = {
    "laplace_is": LaplaceImportanceSampler,
    "emcee": EmceeReferenceSampler,
}
assert tuple(SAMPLERS) == SAMPLER_NAMES  # noqa: S101  # the config validates against these


def get_sampler(name: str) -> Sampler:
    """The sampler registered as ``name``.

    Raises:
        ConfigError: an unknown name (the message lists the allowed ones).
    """
    try:
        return SAMPLERS[name]()
    except KeyError:
        raise ConfigError(f"sampler: unknown {name!r}; allowed: {', '.join(SAMPLERS)}") from None
