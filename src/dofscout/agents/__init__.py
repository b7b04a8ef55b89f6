"""Agents that act in a physical world: the flying ball now, a robot later.

Motion goes through :meth:`Agent.move_to`, behind a replaceable
:class:`Mover`; :func:`push` is the paper's action.
"""

from dofscout.agents.ball import FlyingBall
from dofscout.agents.base import Agent
from dofscout.agents.motion import Mover, Path, StraightMover, sphere_clearance
from dofscout.agents.push import Contact, PushConfig, push, sample_contact
from dofscout.agents.sensor import moved_beyond_noise, observe_poses

__all__ = [
    "Agent",
    "Contact",
    "FlyingBall",
    "Mover",
    "Path",
    "PushConfig",
    "StraightMover",
    "moved_beyond_noise",
    "observe_poses",
    "push",
    "sample_contact",
    "sphere_clearance",
]
