"""The flying ball: a kinematic sphere (a mocap body) that travels, touches and withdraws."""

import numpy as np
from numpy.typing import NDArray

from dofscout.agents.base import Agent
from dofscout.agents.motion import Mover
from dofscout.worlds._mj import mujoco
from dofscout.worlds.world import World

__all__ = ["FlyingBall"]

FloatArray = NDArray[np.float64]


class FlyingBall(Agent):
    """The paper's abstract end effector: a ball that flies freely through the scene.

    The ball is the world's mocap body; it collides with nothing, so it never
    exerts a contact force (the push is an external force on the object) and
    cannot stay stuck to an object. Its position lives in the world's data, so
    a new ``FlyingBall`` on the same world starts where the last one stopped.

    Args:
        world: the world whose ball this drives.
        mover: plans each straight motion (default: :class:`StraightMover`).
        speed: travel speed [m/s].
        altitude: travel height for routes between objects [m]; default the
            world's ball home height (above every object).
    """

    def __init__(
        self,
        world: World,
        *,
        mover: Mover | None = None,
        speed: float = 1.0,
        altitude: float | None = None,
    ) -> None:
        super().__init__(world, mover=mover, speed=speed)
        self.altitude = float(world.ball_home[2]) if altitude is None else altitude

    @property
    def position(self) -> FloatArray:
        """Current ball centre, shape (3,) [m]."""
        return np.array(self.world.data.mocap_pos[self.world.effector_mocap], dtype=float)

    def place(self, position: FloatArray) -> None:
        """Put the ball at ``position``, shape (3,) [m], at once."""
        w = self.world
        w.data.mocap_pos[w.effector_mocap] = position
        mujoco.mj_kinematics(w.model, w.data)

    def route(self, goal: FloatArray, normal: FloatArray, approach: float) -> FloatArray | None:
        """Waypoints to ``goal`` arriving along ``normal``: up, over, down, in.

        Args:
            goal: shape (3,), the pre-contact point [m].
            normal: shape (3,), unit outward surface normal at the contact.
            approach: length of the final straight approach along the normal [m].

        Returns:
            Shape (k, 3) waypoints, or ``None`` when some leg is blocked.
        """
        here = self.position
        entry = goal + approach * normal
        legs = [
            np.array([here[0], here[1], max(self.altitude, here[2])]),
            np.array([entry[0], entry[1], max(self.altitude, entry[2])]),
            entry,
            goal,
        ]
        start = here
        for leg in legs:
            if not self.plan(leg, start=start).reached:
                return None
            start = leg
        return np.stack(legs)
