"""Joint dynamics: the 1-D point-mass model and MCMC inference of its limits and friction.

Arrays in, results out; no MuJoCo, no worlds. Units: ``q`` and the limits in
rad (revolute) or m (prismatic), ``dt`` in s, friction a Coulomb deceleration
in rad/s² or m/s² (see :mod:`dofscout.dynamics.model`).
"""

from dofscout.dynamics.inference import (
    PAPER_LIKE_CONFIG,
    InferenceConfig,
    build_log_posterior,
    find_map,
    infer,
)
from dofscout.dynamics.logpost import LogPosterior
from dofscout.dynamics.model import log_likelihood, simulate, simulate_one
from dofscout.dynamics.posterior import QUANTILE_LEVELS, DynamicsPosterior
from dofscout.dynamics.priors import DEFAULT_UNIFORM_PRIOR, GaussianPrior, ThetaPrior, UniformPrior
from dofscout.dynamics.synthetic import synthetic_series

__all__ = [
    "DEFAULT_UNIFORM_PRIOR",
    "PAPER_LIKE_CONFIG",
    "QUANTILE_LEVELS",
    "DynamicsPosterior",
    "GaussianPrior",
    "InferenceConfig",
    "LogPosterior",
    "ThetaPrior",
    "UniformPrior",
    "build_log_posterior",
    "find_map",
    "infer",
    "log_likelihood",
    "simulate",
    "simulate_one",
    "synthetic_series",
]
