"""Articulation models, one per file, behind one protocol (:class:`JointModel`).

Each model maps a pose to its joint coordinate q and back. The batched
``*_errors`` functions take H hypotheses at once (leading dimension H)
against n poses and return (H, n) arrays; the model classes wrap one
hypothesis.

Joint coordinates are signed: a distance along the unit ``direction`` for a
prismatic joint [m], an angle about the unit ``axis`` by the right-hand rule
for a revolute one [rad], wrapped to (−π, π], zero at the model's reference
pose.
"""

from dofscout.perception.models.base import (
    Channels,
    Errors,
    JointModel,
    Reading,
    Score,
    wrap_angle,
)
from dofscout.perception.models.free import FreeModel
from dofscout.perception.models.prismatic import PrismaticModel, prismatic_errors
from dofscout.perception.models.revolute import RevoluteModel, revolute_errors
from dofscout.perception.models.rigid import RigidModel, rigid_errors

__all__ = [
    "JOINT_MODELS",
    "Channels",
    "Errors",
    "FreeModel",
    "JointModel",
    "PrismaticModel",
    "Reading",
    "RevoluteModel",
    "RigidModel",
    "Score",
    "prismatic_errors",
    "revolute_errors",
    "rigid_errors",
    "wrap_angle",
]

#: The models sample consensus, EM and selection run over, simplest first
#: (the order of ties in selection): the one-DOF joints, the fixed part and
#: the free body.
JOINT_MODELS: tuple[type[JointModel], ...] = (RigidModel, PrismaticModel, RevoluteModel, FreeModel)
