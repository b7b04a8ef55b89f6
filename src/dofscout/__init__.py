"""dofscout: entropy-based exploration of a scene's degrees of freedom."""

from dofscout.errors import DofscoutError
from dofscout.observation import JOINT_TYPES, Interaction, Observation

__all__ = ["JOINT_TYPES", "DofscoutError", "Interaction", "Observation", "__version__"]
__version__ = "0.1.0"
