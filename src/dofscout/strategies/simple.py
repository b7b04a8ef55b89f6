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
        """A uniform draw over the available objects."""
        idx = ctx.candidates(len(belief))
        return int(idx[rng.integers(idx.size)])


@register
class RoundRobinStrategy(Strategy):
    """Objects in turn, in index order."""

    name = "round-robin"

    def select(self, belief: SceneBelief, rng: np.random.Generator, ctx: SelectionContext) -> int:
        """Object ``step mod n``, or the next available one after it."""
        n = len(belief)
        idx = ctx.candidates(n)
        after = idx[idx >= ctx.step % n]
        return int(after[0] if after.size else idx[0])
