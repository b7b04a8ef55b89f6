"""Checks a command makes before its work: output paths and network addresses.

Each check raises :class:`~dofscout.errors.ConfigError` with one line naming
the option, the value and what is allowed, and writes nothing: a command that
would run for minutes and then fail on its write fails at once instead.
"""

from __future__ import annotations

import os
import socket
from collections.abc import Sequence
from pathlib import Path

from dofscout.errors import ConfigError

__all__ = [
    "IMAGE_SUFFIXES",
    "PLOT_SUFFIXES",
    "VIDEO_SUFFIXES",
    "check_output_dir",
    "check_output_file",
    "check_ray_address",
]

#: Image formats the renderer writes (imageio, by suffix).
IMAGE_SUFFIXES: tuple[str, ...] = (".png", ".jpg", ".jpeg", ".bmp", ".tif", ".tiff")
#: Figure formats matplotlib writes, by suffix.
PLOT_SUFFIXES: tuple[str, ...] = (".png", ".pdf", ".svg", ".jpg", ".jpeg")
#: Video formats the video writers accept.
VIDEO_SUFFIXES: tuple[str, ...] = (".mp4", ".gif")


def _writable_dir(directory: Path, option: str, path: Path) -> None:
    if not os.access(directory, os.W_OK | os.X_OK):
        raise ConfigError(f"{option} {path}: directory {directory} is not writable")


def check_output_file(path: Path, option: str, *, suffixes: Sequence[str] | None = None) -> Path:
    """Check that ``path`` can be written as a file, without writing it.

    The file may exist (it is replaced) but must not be a directory; its
    directory must exist and be writable (no directory is created for a file).

    Args:
        path: the output file.
        option: the option that named it, for the message (e.g. ``--out``).
        suffixes: allowed lower-case suffixes (e.g. ``(".png",)``), or ``None``.

    Returns:
        ``path``.

    Raises:
        ConfigError: wrong suffix, a directory, a missing or unwritable directory.
    """
    if suffixes is not None and path.suffix.lower() not in suffixes:
        raise ConfigError(
            f"{option} {path}: unsupported format {path.suffix or '(none)'!r}; "
            f"allowed: {', '.join(suffixes)}"
        )
    if path.is_dir():
        raise ConfigError(f"{option} {path}: is a directory; give a file name")
    if path.exists() and not os.access(path, os.W_OK):
        raise ConfigError(f"{option} {path}: the file exists and is not writable")
    parent = path.parent
    if not parent.exists():
        raise ConfigError(f"{option} {path}: directory {parent} does not exist; create it first")
    if not parent.is_dir():
        raise ConfigError(f"{option} {path}: {parent} is a file, not a directory")
    _writable_dir(parent, option, path)
    return path


def check_output_dir(path: Path, option: str) -> Path:
    """Check that ``path`` is, or can be created as, a writable directory, without creating it.

    A missing directory is fine (the command creates it, with its parents)
    when its nearest existing ancestor is a writable directory.

    Args:
        path: the output directory.
        option: the option that named it, for the message (e.g. ``--out``).

    Returns:
        ``path``.

    Raises:
        ConfigError: ``path`` or an ancestor is a file, or cannot be written.
    """
    if path.exists():
        if not path.is_dir():
            raise ConfigError(f"{option} {path}: is a file, not a directory; give a directory")
        _writable_dir(path, option, path)
        return path
    ancestor = path.absolute().parent
    while not ancestor.exists():
        ancestor = ancestor.parent
    if not ancestor.is_dir():
        raise ConfigError(f"{option} {path}: {ancestor} is a file, not a directory")
    _writable_dir(ancestor, option, path)
    return path


def _host_port(address: str, option: str) -> tuple[str, int]:
    """Host and port of ``host:port`` or ``ray://host:port`` (client port 10001 by default)."""
    text = address.strip()
    default_port = None
    if text.startswith("ray://"):
        text, default_port = text.removeprefix("ray://"), 10001
    host, sep, port_text = text.rpartition(":")
    if not sep:
        host, port_text = text, ""
    host = host.removeprefix("[").removesuffix("]")  # IPv6: [::1]:6379
    if not host or (not port_text and default_port is None):
        raise ConfigError(
            f"{option} {address!r}: expected HOST:PORT (e.g. 127.0.0.1:6379), "
            "ray://HOST:PORT or auto"
        )
    try:
        port = int(port_text) if port_text else int(default_port or 0)
    except ValueError:
        raise ConfigError(f"{option} {address!r}: port {port_text!r} is not a number") from None
    if not 0 < port < 65536:
        raise ConfigError(f"{option} {address!r}: port must lie in 1..65535, got {port}")
    return host, port


def check_ray_address(address: str, option: str = "--ray-address", *, timeout: float = 3.0) -> None:
    """Check that a Ray head answers at ``address``: one TCP connect of at most ``timeout`` s.

    ``auto`` and ``local`` (Ray's own discovery) are not checked here.

    Args:
        address: ``HOST:PORT``, ``ray://HOST:PORT``, ``auto`` or ``local``.
        option: the option that named it, for the message.
        timeout: the longest wait for the connection [s].

    Raises:
        ConfigError: malformed address, or nothing accepts a connection there in time.
    """
    if address.strip() in ("auto", "local"):
        return
    host, port = _host_port(address, option)
    try:
        with socket.create_connection((host, port), timeout=timeout):
            pass
    except TimeoutError:
        raise ConfigError(
            f"{option} {address}: no answer within {timeout:g} s; "
            "is a Ray head running there (`ray start --head`)?"
        ) from None
    except OSError as exc:
        reason = exc.strerror or exc.__class__.__name__
        raise ConfigError(
            f"{option} {address}: cannot connect ({reason}); "
            "is a Ray head running there (`ray start --head`)?"
        ) from None
