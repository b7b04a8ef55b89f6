"""The foreign safe fixture (a door on a hinge, a dial), for the agents' tests."""

import warnings
from pathlib import Path

from dofscout.errors import DofscoutWarning
from dofscout.worlds import load_world
from dofscout.worlds._mj import mujoco

SAFE = Path(__file__).parents[1] / "worlds/fixtures/foreign/safe_description/urdf/safe.urdf"


def load_safe():
    """The safe, its loader's warnings (a foreign URDF's) silenced."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", DofscoutWarning)
        return load_world(SAFE)


def swing_door(world, q):
    """Put the safe's door at hinge angle ``q`` [rad]."""
    m = world.model
    j = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, "door_hinge")
    world.data.qpos[m.jnt_qposadr[j]] = q
    mujoco.mj_forward(m, world.data)
