"""Agents that act in a physical world: the flying ball now, a robot later.

Motion goes through :meth:`Agent.move_to`, behind a replaceable
:class:`Mover`. An action is (object, contact, kind): :func:`candidate_contacts`
samples the contacts, :func:`act` pushes or pulls at one
(:data:`ACTION_KINDS`), :func:`estimate_action_seconds` prices it without
planning; :func:`push` is the paper's action.
"""

from dofscout.agents.ball import FlyingBall
from dofscout.agents.base import Agent
from dofscout.agents.motion import Mover, Path, StraightMover, sphere_clearance
from dofscout.agents.push import (
    ACTION_KINDS,
    Contact,
    PushConfig,
    act,
    candidate_contacts,
    check_action,
    estimate_action_seconds,
    push,
    sample_contact,
)
from dofscout.agents.sensor import moved_beyond_noise, observe_poses

__all__ = [
    "ACTION_KINDS",
    "Agent",
    "Contact",
    "FlyingBall",
    "Mover",
    "Path",
    "PushConfig",
    "StraightMover",
    "act",
    "candidate_contacts",
    "check_action",
    "estimate_action_seconds",
    "moved_beyond_noise",
    "observe_poses",
    "push",
    "sample_contact",
    "sphere_clearance",
]
