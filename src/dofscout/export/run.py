"""A run directory's twin: read ``model.json``, load the explored scene, write MJCF or URDF."""

from __future__ import annotations

from pathlib import Path
from typing import Any

from dofscout.errors import ConfigError
from dofscout.export.model import LearnedScene, load_learned_model
from dofscout.export.twin import TwinScene, twin_scene

__all__ = ["FORMATS", "load_run", "render_twin", "write_twin"]

#: Twin formats, by name.
FORMATS: tuple[str, ...] = ("mjcf", "urdf")
#: The file of a run directory the twin is made from.
MODEL_FILE = "model.json"


def load_run(run_dir: Path) -> tuple[Any, LearnedScene]:
    """The explored scene (a ``World`` at its initial state) and its learned model.

    Raises:
        ConfigError: ``run_dir`` is not a directory or has no ``model.json``.
        SceneError: the explored scene cannot be loaded.
    """
    from dofscout.worlds import load_world  # noqa: PLC0415

    if not run_dir.is_dir():
        raise ConfigError(f"{run_dir}: no such run directory")
    path = run_dir / MODEL_FILE
    if not path.is_file():
        raise ConfigError(
            f"{run_dir}: missing {MODEL_FILE} (written by dofscout explore; rerun it to get one)"
        )
    learned = load_learned_model(path)
    if not learned.scene:
        raise ConfigError(f"{path}: scene: empty; it names the explored scene")
    return load_world(learned.scene), learned


def render_twin(
    twin: TwinScene, fmt: str, *, mesh_dir: str = "meshes"
) -> tuple[str, dict[str, str]]:
    """The twin's document in ``fmt``, and its mesh files (relative path → text).

    Raises:
        ConfigError: an unknown format; the message lists :data:`FORMATS`.
    """
    if fmt == "mjcf":
        from dofscout.export.mjcf import to_mjcf  # noqa: PLC0415

        return to_mjcf(twin), {}
    if fmt == "urdf":
        from dofscout.export.urdf import to_urdf  # noqa: PLC0415

        return to_urdf(twin, mesh_dir=mesh_dir)
    raise ConfigError(f"--format: unknown format {fmt!r}; allowed: {', '.join(FORMATS)}")


def write_twin(run_dir: Path, fmt: str, out: Path) -> TwinScene:
    """Write the twin of a run as ``fmt`` to ``out`` (meshes beside it, in ``<stem>_meshes/``).

    Args:
        run_dir: a directory written by ``dofscout explore``.
        fmt: one of :data:`FORMATS`.
        out: the file to write.

    Returns:
        The twin written.

    Raises:
        ConfigError: bad format, missing or malformed run files.
        SceneError: the explored scene cannot be loaded or exported.
    """
    if fmt not in FORMATS:
        raise ConfigError(f"--format: unknown format {fmt!r}; allowed: {', '.join(FORMATS)}")
    world, learned = load_run(run_dir)
    twin = twin_scene(world.model, learned, name=f"{world.name}_twin")
    mesh_dir = f"{out.stem}_meshes"
    text, meshes = render_twin(twin, fmt, mesh_dir=mesh_dir)
    out.parent.mkdir(parents=True, exist_ok=True)
    for rel, body in meshes.items():
        (out.parent / rel).parent.mkdir(parents=True, exist_ok=True)
        (out.parent / rel).write_text(body)
    out.write_text(text)
    return twin
