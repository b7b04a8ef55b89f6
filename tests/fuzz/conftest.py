"""Fuzz tests: whatever is fed in, a result or a one-line ``DofscoutError``, nothing half-written.

Each test bounds its examples (``settings`` on the test) so that the fuzz
tests together stay under ~90 s; examples are derandomized so that a failure
reproduces. Deadlines are generous (a loaded machine) or off where the first
example compiles the numba kernels.
"""

import contextlib
import io
import os
import warnings
from collections.abc import Callable
from pathlib import Path
from typing import Any

import pytest

from dofscout.cli import main
from dofscout.errors import DofscoutError, DofscoutWarning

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


def _run_cli(argv: list[str]) -> tuple[int, str, str]:
    out, err = io.StringIO(), io.StringIO()
    with (
        contextlib.redirect_stdout(out),
        contextlib.redirect_stderr(err),
        warnings.catch_warnings(),
    ):
        warnings.simplefilter("ignore", DofscoutWarning)  # a repaired input is a result
        try:
            code = main(argv)
        except SystemExit as exc:  # argparse: a malformed value, its usage line and exit 2
            code = int(exc.code or 0)
    stderr = err.getvalue()
    assert code in (0, 2), (argv, code, stderr)
    errors = [line for line in stderr.splitlines() if line.startswith("dofscout: error:")]
    usage = [line for line in stderr.splitlines() if ": error: " in line]
    if code == 2:
        last = stderr.strip().splitlines()[-1]
        assert len(usage) == 1 and last == usage[0].strip(), (argv, stderr)
    else:
        assert not errors, (argv, stderr)
    return code, out.getvalue(), stderr


@pytest.fixture(scope="session")
def cli() -> Callable[[list[str]], tuple[int, str, str]]:
    """Run the CLI in-process and check its outcome: exit 0, or exit 2 with one error line last.

    Returns ``(exit code, stdout, stderr)``; the library's warnings are ignored.
    """
    return _run_cli
