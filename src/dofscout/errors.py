"""The library's exceptions: one base, one subclass per kind of bad input.

Messages are one line and name what is wrong and what is allowed; the CLI
prints them without a traceback and exits with code 2.
"""

__all__ = [
    "ConfigError",
    "DofscoutError",
    "InferenceError",
    "PlanningError",
    "SceneError",
    "TrajectoryError",
]


class DofscoutError(Exception):
    """Base of every error dofscout raises on purpose."""


class ConfigError(DofscoutError, ValueError):
    """A configuration value out of range or an unknown name."""


class SceneError(DofscoutError, ValueError):
    """A malformed scene file or an unknown object."""


class TrajectoryError(DofscoutError, ValueError):
    """A trajectory file or array that cannot be read as poses."""


class InferenceError(DofscoutError, ValueError):
    """A series that the dynamics inference cannot read."""


class PlanningError(DofscoutError):
    """A motion that cannot be planned; ``reason`` says why.

    Attributes:
        reason: one of ``start_in_collision``, ``goal_in_collision``,
            ``out_of_bounds``, ``timeout``, ``unreachable``.
    """

    def __init__(self, reason: str, message: str) -> None:
        super().__init__(message)
        self.reason = reason
