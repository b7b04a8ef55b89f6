"""The learned model as a simulatable twin (MJCF/URDF), and its check against the world.

:func:`learned_model` turns a finished episode into the ``model.json``
record; :func:`write_twin` writes the explored scene with every object's
learned joint; :func:`twin_check` replays the same pushes on the true scene
and on the twin and scores the twin's prediction.
"""

from importlib import import_module
from typing import Any

__all__ = [
    "FORMATS",
    "IdentifyConfig",
    "LearnedObject",
    "LearnedScene",
    "TwinCheckConfig",
    "learned_model",
    "load_learned_model",
    "twin_check",
    "write_twin",
]

# MuJoCo loads only when a name that needs it is first used, so that the
# exploration loop can import learned_model without paying for the writers.
_LAZY = {
    "IdentifyConfig": "dofscout.export.model",
    "LearnedObject": "dofscout.export.model",
    "LearnedScene": "dofscout.export.model",
    "learned_model": "dofscout.export.model",
    "load_learned_model": "dofscout.export.model",
    "FORMATS": "dofscout.export.run",
    "write_twin": "dofscout.export.run",
    "TwinCheckConfig": "dofscout.export.check",
    "twin_check": "dofscout.export.check",
}


def __getattr__(name: str) -> Any:
    if name in _LAZY:
        return getattr(import_module(_LAZY[name]), name)
    raise AttributeError(f"module 'dofscout.export' has no attribute {name!r}")
