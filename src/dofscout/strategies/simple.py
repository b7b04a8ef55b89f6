"""Baselines: uniformly random and round robin."""

import numpy as np

from dofscout.belief.scene import SceneBelief
from dofscout.strategies.base import SelectionContext, Strategy, register

__all__ = ["RandomStrategy", "RoundRobinStrategy"]


@register
class RandomStrategy(Strategy):
    """Each object with equal probability."""

    name = "random"

    def select(self, belief: SceneBelief, rng: np.random.Generator, ctx: SelectionContext) -> int:
        """A uniform draw over objects."""
        return int(rng.integers(len(belief)))


@register
class RoundRobinStrategy(Strategy):
    """Objects in turn, in index order."""

    name = "round-robin"

    def select(self, belief: SceneBelief, rng: np.random.Generator, ctx: SelectionContext) -> int:
        """Object ``step mod n``."""
        return ctx.step % len(belief)
