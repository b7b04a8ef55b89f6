"""Clairvoyant references: they see each action's actual next observation."""

import numpy as np

from dofscout.belief.scene import SceneBelief
from dofscout.errors import ConfigError
from dofscout.strategies.base import SelectionContext, Strategy, argmax_random_ties, register

__all__ = ["IdentifyingOracleStrategy", "OracleStrategy"]


def _peeked_beliefs(belief: SceneBelief, ctx: SelectionContext, name: str) -> list[SceneBelief]:
    """One hypothetical belief per candidate action, updated with its actual outcome.

    A Python loop is fine here: a reference over a handful of actions, whose
    cost is the peeked interaction itself, not this loop.
    """
    if ctx.peek is None:
        raise ConfigError(f"strategy {name!r} needs a world that can peek at observations")
    actions = ctx.action_set(len(belief))
    trials = []
    for a in range(len(actions)):
        trial = belief.copy()
        trial.update(ctx.peek(a))
        trials.append(trial)
    return trials


@register
class OracleStrategy(Strategy):
    """The action whose actual next observation lowers total entropy most.

    Not a strategy a robot could run: it needs ``ctx.peek``, which only a
    world that can replay its own randomness provides. It is greedy on
    entropy, which it can game (a wall's entropy falls as surely as a
    door's); :class:`IdentifyingOracleStrategy` is the reference for
    identification.
    """

    name = "oracle"

    def select(self, belief: SceneBelief, rng: np.random.Generator, ctx: SelectionContext) -> int:
        """The object of the best action."""
        actions = ctx.action_set(len(belief))
        return int(actions.object[self.select_action(belief, rng, ctx)])

    def select_action(
        self, belief: SceneBelief, rng: np.random.Generator, ctx: SelectionContext
    ) -> int:
        """argmax_a of H(b_i) − H(b_i | actual next observation of a)."""
        actions = ctx.action_set(len(belief))
        if ctx.peek is None:
            raise ConfigError(f"strategy {self.name!r} needs a world that can peek at observations")
        # An observation changes only its own object's belief: one row per
        # action holds every hypothetical update, and one kernel call scores them.
        trial = belief.rows(actions.object)
        trial.update_rows([ctx.peek(a) for a in range(len(actions))])
        gain = belief.entropies()[actions.object] - trial.entropies()
        allowed = None if ctx.available is None else ctx.available[actions.object]
        return argmax_random_ties(gain, rng, allowed)


@register
class IdentifyingOracleStrategy(Strategy):
    """The action whose actual outcome identifies the most objects (ties: most entropy lost).

    It knows the ground truth (``ctx.identified``) and the outcome of every
    action (``ctx.peek``): a lower bound on the pushes any strategy needs to
    the true model, for the identification figures.
    """

    name = "oracle-identify"

    def select(self, belief: SceneBelief, rng: np.random.Generator, ctx: SelectionContext) -> int:
        """The object of the best action."""
        actions = ctx.action_set(len(belief))
        return int(actions.object[self.select_action(belief, rng, ctx)])

    def select_action(
        self, belief: SceneBelief, rng: np.random.Generator, ctx: SelectionContext
    ) -> int:
        """argmax_a of (objects identified after a, entropy lost by a), lexicographically."""
        if ctx.identified is None:
            raise ConfigError(f"strategy {self.name!r} needs a world with ground truth")
        actions = ctx.action_set(len(belief))
        before = belief.total_entropy()
        trials = _peeked_beliefs(belief, ctx, self.name)
        ident = np.array([ctx.identified(t) for t in trials], dtype=float)
        lost = np.array([before - t.total_entropy() for t in trials])
        # Lexicographic: identification first; the entropy term only breaks
        # ties (it is scaled below one identified object).
        span = max(float(np.ptp(lost)), 1e-12)
        score = ident + 0.5 * (lost - lost.min()) / span
        allowed = None if ctx.available is None else ctx.available[actions.object]
        return argmax_random_ties(score, rng, allowed)
