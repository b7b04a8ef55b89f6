"""Fuzz tests: whatever is fed in, a result or a one-line ``DofscoutError``, nothing half-written.

Each test bounds its examples and deadline (``settings`` on the test) so
that the fuzz tests together stay under ~90 s; examples are derandomized so
that a failure reproduces.
"""

import os
from collections.abc import Callable
from pathlib import Path
from typing import Any

import pytest

from dofscout.errors import DofscoutError

os.environ.setdefault("MUJOCO_GL", "egl")


def _outcome(call: Callable[[], Any]) -> Any:
    try:
        return call()
    except DofscoutError as exc:
        message = str(exc)
        assert message.strip(), f"{type(exc).__name__} without a message"
        assert "\n" not in message, f"a message of more than one line: {message!r}"
        return exc


@pytest.fixture(scope="session")
def outcome() -> Callable[[Callable[[], Any]], Any]:
    """Call a thunk: its result, or the ``DofscoutError`` it raised (checked to be one line).

    Any other exception propagates and fails the test.
    """
    return _outcome


def _listing(directory: Path) -> list[str]:
    return sorted(str(p.relative_to(directory)) for p in directory.rglob("*"))


@pytest.fixture(scope="session")
def listing() -> Callable[[Path], list[str]]:
    """Every path under a directory, relative to it, sorted (to show nothing was left behind)."""
    return _listing
