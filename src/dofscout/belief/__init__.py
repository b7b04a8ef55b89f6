"""The hybrid belief over objects, joint types and joint parameters, with nil."""

from dofscout.belief.categorical import categorical_entropy, probabilities_from_counts
from dofscout.belief.entropy import (
    ENTROPY_MEASURES,
    EntropyMeasure,
    entropy_terms,
    hybrid_entropy,
    nil_mixture_entropy,
    quantized_gaussian_entropy,
)
from dofscout.belief.gaussian import conjugate_update, gaussian_entropy, posterior_covariance
from dofscout.belief.scene import BeliefConfig, SceneBelief

__all__ = [
    "ENTROPY_MEASURES",
    "BeliefConfig",
    "EntropyMeasure",
    "SceneBelief",
    "categorical_entropy",
    "conjugate_update",
    "entropy_terms",
    "gaussian_entropy",
    "hybrid_entropy",
    "nil_mixture_entropy",
    "posterior_covariance",
    "probabilities_from_counts",
    "quantized_gaussian_entropy",
]
