"""The library's exceptions and warnings: one base each, one subclass per kind.

Messages are one line and name what is wrong and what is allowed; the CLI
prints an error without a traceback and exits with code 2, and a warning as
one ``dofscout: warning: …`` line.
"""

__all__ = [
    "ConfigError",
    "DofscoutError",
    "DofscoutWarning",
    "InferenceError",
    "PlanningError",
    "SceneError",
    "TrajectoryError",
]


class DofscoutError(Exception):
    """Base of every error dofscout raises on purpose."""


class DofscoutWarning(UserWarning):
    """Base of every warning dofscout issues (input repaired or dropped, for example)."""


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
