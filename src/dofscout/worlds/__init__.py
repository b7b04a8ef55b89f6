"""Worlds the agent explores: the toy world and MuJoCo scenes with their ground truth.

Importing this package is cheap: MuJoCo loads only when a name from the
physical world (``load_world``, ``World``, ...) is first used, so that
``dofscout.worlds.toy`` stays free of it.
"""

from importlib import import_module
from typing import Any

__all__ = [
    "SHIPPED_SCENES",
    "GroundTruth",
    "PerceivedObject",
    "SceneSpec",
    "World",
    "load_scene_spec",
    "load_world",
    "scene_path",
]

_LAZY = {
    "SHIPPED_SCENES": "dofscout.worlds.world",
    "PerceivedObject": "dofscout.worlds.world",
    "World": "dofscout.worlds.world",
    "load_world": "dofscout.worlds.world",
    "scene_path": "dofscout.worlds.world",
    "GroundTruth": "dofscout.worlds.truth",
    "SceneSpec": "dofscout.worlds.spec",
    "load_scene_spec": "dofscout.worlds.spec",
}


def __getattr__(name: str) -> Any:
    if name in _LAZY:
        return getattr(import_module(_LAZY[name]), name)
    raise AttributeError(f"module 'dofscout.worlds' has no attribute {name!r}")
