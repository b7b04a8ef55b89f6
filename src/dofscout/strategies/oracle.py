"""A clairvoyant greedy reference: it sees each object's actual next observation."""

import numpy as np

from dofscout.belief.scene import SceneBelief
from dofscout.errors import ConfigError
from dofscout.strategies.base import SelectionContext, Strategy, argmax_random_ties, register

__all__ = ["OracleStrategy"]


@register
class OracleStrategy(Strategy):
    """Picks the object whose actual next observation lowers total entropy most.

    Not a strategy a robot could run: it needs ``ctx.peek``, which only a
    world that can replay its own randomness provides. It is a reference line
    for plots.
    """

    name = "oracle"

    def select(self, belief: SceneBelief, rng: np.random.Generator, ctx: SelectionContext) -> int:
        """argmax_i of H(b_i) − H(b_i | actual next observation of i)."""
        if ctx.peek is None:
            raise ConfigError("strategy 'oracle' needs a world that can peek at observations")
        before = belief.entropies()
        gain = np.empty(len(belief))
        # One hypothetical update per object: a Python loop is fine for a
        # reference strategy over a handful of objects.
        for i in range(len(belief)):
            trial = belief.copy()
            trial.update(ctx.peek(i))
            gain[i] = before[i] - trial.entropies()[i]
        return argmax_random_ties(gain, rng, ctx.available)
