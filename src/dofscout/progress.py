"""Progress bars on stderr, shown only on a terminal and never with --quiet."""

import sys
from collections.abc import Iterable, Iterator
from typing import TypeVar

from tqdm import tqdm

__all__ = ["progress"]

T = TypeVar("T")


def progress(
    items: Iterable[T], *, total: int | None = None, desc: str = "", quiet: bool = False
) -> Iterator[T]:
    """Iterate over ``items`` with a bar on stderr when it is a terminal."""
    show = not quiet and sys.stderr.isatty()
    yield from tqdm(items, total=total, desc=desc, disable=not show, file=sys.stderr)
