"""Strategies that pick the next object to explore, behind one interface."""

from dofscout.strategies.base import (
    STRATEGIES,
    MeasurementModel,
    SelectionContext,
    Strategy,
    argmax_random_ties,
    make_strategy,
)
from dofscout.strategies.information import (
    ExpectedChangeStrategy,
    MaxEntropyStrategy,
    expected_change_of_entropy,
    outcome_probabilities,
)
from dofscout.strategies.oracle import OracleStrategy
from dofscout.strategies.simple import RandomStrategy, RoundRobinStrategy

__all__ = [
    "STRATEGIES",
    "ExpectedChangeStrategy",
    "MaxEntropyStrategy",
    "MeasurementModel",
    "OracleStrategy",
    "RandomStrategy",
    "RoundRobinStrategy",
    "SelectionContext",
    "Strategy",
    "argmax_random_ties",
    "expected_change_of_entropy",
    "make_strategy",
    "outcome_probabilities",
]
