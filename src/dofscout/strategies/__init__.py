"""Strategies that pick the next object to explore, behind one interface."""

from dofscout.strategies.base import (
    ACTION_KINDS,
    STRATEGIES,
    ActionSet,
    MeasurementModel,
    SelectionContext,
    Strategy,
    argmax_random_ties,
    make_strategy,
)
from dofscout.strategies.information import (
    ExpectedChangeStrategy,
    InformationPerSecondStrategy,
    MaxEntropyStrategy,
    action_information,
    expected_change_of_entropy,
    outcome_probabilities,
)
from dofscout.strategies.oracle import IdentifyingOracleStrategy, OracleStrategy
from dofscout.strategies.simple import RandomStrategy, RoundRobinStrategy

__all__ = [
    "ACTION_KINDS",
    "STRATEGIES",
    "ActionSet",
    "ExpectedChangeStrategy",
    "InformationPerSecondStrategy",
    "MaxEntropyStrategy",
    "MeasurementModel",
    "IdentifyingOracleStrategy",
    "OracleStrategy",
    "RandomStrategy",
    "RoundRobinStrategy",
    "SelectionContext",
    "Strategy",
    "action_information",
    "argmax_random_ties",
    "expected_change_of_entropy",
    "make_strategy",
    "outcome_probabilities",
]
