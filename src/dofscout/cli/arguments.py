"""Argument types shared by the sub-commands."""

__all__ = ["csv_list"]


def csv_list(text: str) -> tuple[str, ...]:
    """A comma-separated list of names (blanks dropped): ``"a, b,"`` → ``("a", "b")``."""
    return tuple(s.strip() for s in text.split(",") if s.strip())
