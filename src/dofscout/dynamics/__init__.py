"""Joint dynamics: the 1-D point-mass model and inference of its limits and friction.

Arrays in, results out; no MuJoCo, no worlds. Units: ``q`` and the limits in
rad (revolute) or m (prismatic), ``dt`` in s, friction a Coulomb deceleration
in rad/s² or m/s² (see :mod:`dofscout.dynamics.model`).
"""

from dofscout.dynamics.config import PAPER_LIKE_CONFIG, SAMPLER_NAMES, InferenceConfig
from dofscout.dynamics.importance import LaplaceImportanceSampler
from dofscout.dynamics.inference import build_log_posterior, infer
from dofscout.dynamics.logpost import LogPosterior
from dofscout.dynamics.model import log_likelihood, simulate, simulate_one
from dofscout.dynamics.posterior import QUANTILE_LEVELS, DynamicsPosterior
from dofscout.dynamics.priors import DEFAULT_UNIFORM_PRIOR, GaussianPrior, ThetaPrior, UniformPrior
from dofscout.dynamics.reference import EmceeReferenceSampler
from dofscout.dynamics.samplers import SAMPLERS, Sampler, get_sampler
from dofscout.dynamics.search import find_map, find_modes
from dofscout.dynamics.synthetic import synthetic_series

__all__ = [
    "DEFAULT_UNIFORM_PRIOR",
    "PAPER_LIKE_CONFIG",
    "QUANTILE_LEVELS",
    "SAMPLERS",
    "SAMPLER_NAMES",
    "DynamicsPosterior",
    "EmceeReferenceSampler",
    "GaussianPrior",
    "InferenceConfig",
    "LaplaceImportanceSampler",
    "LogPosterior",
    "Sampler",
    "ThetaPrior",
    "UniformPrior",
    "build_log_posterior",
    "find_map",
    "find_modes",
    "get_sampler",
    "infer",
    "log_likelihood",
    "simulate",
    "simulate_one",
    "synthetic_series",
]
