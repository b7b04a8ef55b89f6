"""Argument types shared by the sub-commands."""

import argparse
from typing import Any

__all__ = ["KEEP_ROBOTS_HELP", "add_keep_robots", "csv_list", "seed"]

#: The ``--keep-robots`` flag's help.
KEEP_ROBOTS_HELP = (
    "keep a robot standing in the scene (an arm: actuated joints one below another, or three "
    "hinged links about different axes) among the objects; "
    "by default it is left out with a warning"
)


def add_keep_robots(parser: Any) -> None:
    """Add ``--keep-robots`` (:mod:`dofscout.worlds.robots`) to a sub-command's parser."""
    parser.add_argument("--keep-robots", action="store_true", help=KEEP_ROBOTS_HELP)


def csv_list(text: str) -> tuple[str, ...]:
    """A comma-separated list of names (blanks dropped): ``"a, b,"`` → ``("a", "b")``."""
    return tuple(s.strip() for s in text.split(",") if s.strip())


def seed(text: str) -> int:
    """A random seed: an integer ≥ 0 (NumPy's generators take no negative seed)."""
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"a seed is an integer ≥ 0, got {text!r}") from None
    if value < 0:
        raise argparse.ArgumentTypeError(f"a seed is an integer ≥ 0, got {value}")
    return value
