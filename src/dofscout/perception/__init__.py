"""Perception: pose trajectories in, articulation models out.

Arrays in, results out — no MuJoCo, no worlds. The entry point is
:func:`fit`; :func:`load_trajectory` reads the files ``dofscout push`` writes.
"""

from dofscout.perception.articulation import (
    MODEL_TYPES,
    ArticulationFit,
    FitConfig,
    default_config,
    fit,
)
from dofscout.perception.fitting import ModelFit
from dofscout.perception.models import FreeModel, PrismaticModel, RevoluteModel, RigidModel
from dofscout.perception.trajectory import (
    Trajectory,
    TrajectoryWarning,
    clean_poses,
    load_trajectory,
)

__all__ = [
    "MODEL_TYPES",
    "ArticulationFit",
    "FitConfig",
    "FreeModel",
    "ModelFit",
    "PrismaticModel",
    "RevoluteModel",
    "RigidModel",
    "Trajectory",
    "TrajectoryWarning",
    "clean_poses",
    "default_config",
    "fit",
    "load_trajectory",
]
