"""Command-line entry point: parse, call the library, turn errors into exit 2.

Each sub-command lives in its own module of this package and exposes
``register(subparsers)``, which adds its parser and sets ``func`` to a handler
taking the parsed namespace and returning an exit code.
"""

import argparse
import importlib
import sys
import warnings
from collections.abc import Sequence

from dofscout.errors import DofscoutError, DofscoutWarning

__all__ = ["main"]

# One module per command group; handlers import heavy libraries lazily so
# that `dofscout --help` stays fast.
_COMMAND_MODULES: tuple[str, ...] = (
    "toy",
    "sweep",
    "explore",
    "scene",
    "push",
    "render",
    "plan",
    "infer_dynamics",
    "fit_joint",
    "export",
)


def build_parser() -> argparse.ArgumentParser:
    """The full argument parser with every sub-command registered."""
    parser = argparse.ArgumentParser(
        prog="dofscout",
        description="Entropy-based exploration of the degrees of freedom of a scene.",
    )
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
    for name in _COMMAND_MODULES:
        importlib.import_module(f"dofscout.cli.{name}").register(sub)
    return parser


def _show_warning(  # noqa: PLR0913, PLR0917 - the signature of warnings.showwarning
    message: Warning | str,
    category: type[Warning],  # noqa: ARG001
    filename: str,  # noqa: ARG001
    lineno: int,  # noqa: ARG001
    file: object = None,  # noqa: ARG001
    line: str | None = None,  # noqa: ARG001
) -> None:
    """One line per warning for a terminal user, without the source line that raised it."""
    print(f"dofscout: warning: {message}", file=sys.stderr)


def main(argv: Sequence[str] | None = None) -> int:
    """Run the CLI; returns the process exit code."""
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        with warnings.catch_warnings():
            # Each of the library's warnings once, as one line, whatever
            # the interpreter's filters say (-W error would make it a traceback).
            warnings.simplefilter("default", DofscoutWarning)
            warnings.showwarning = _show_warning
            code: int = args.func(args)
    except DofscoutError as exc:
        print(f"dofscout: error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("dofscout: interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:  # e.g. `dofscout … | head`: the reader left, nothing to report
        sys.stderr.close()
        return 0
    except OSError as exc:
        # A file system that refuses what the preflight allowed (as root, /proc
        # passes os.access; a disk fills up): one line, not a traceback.
        print(f"dofscout: error: {exc}", file=sys.stderr)
        return 2
    return code


if __name__ == "__main__":
    sys.exit(main())
