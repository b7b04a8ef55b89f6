"""A run directory's twin: read ``model.json``, load the explored scene, write MJCF or URDF."""

from __future__ import annotations

import json
from dataclasses import replace
from pathlib import Path
from typing import Any

from dofscout.errors import ConfigError
from dofscout.export.model import LearnedScene, load_learned_model
from dofscout.export.twin import DEFAULT_CORRECTION, TwinScene, twin_scene

__all__ = ["FORMATS", "load_run", "render_twin", "with_loop_identification", "write_twin"]

#: Twin formats, by name.
FORMATS: tuple[str, ...] = ("mjcf", "urdf")
#: The file of a run directory the twin is made from.
MODEL_FILE = "model.json"
#: The run's summary; its ``accuracy`` rows are the loop's final score per object.
SUMMARY_FILE = "summary.json"


def with_loop_identification(learned: LearnedScene, summary: Any) -> LearnedScene:
    """``learned`` with each object identified as the exploration loop scored it.

    The loop's score (:class:`dofscout.experiments.environment.Score`, one
    row per object in ``summary.json["accuracy"]``) calls an object
    identified when its most probable type is the true one and, for a joint,
    both learned limits lie within
    :data:`~dofscout.experiments.environment.IDENTIFY_FRACTION` of the true
    range. It needs the ground truth and the loop's tracks, so it is read
    from the run's record rather than applied here. Objects without a row
    (the loop scores only the types its belief holds) keep the belief rule;
    each object's :attr:`~dofscout.export.model.LearnedObject.identified_by`
    says which applied.

    Raises:
        ConfigError: ``accuracy`` is not a list of rows with a name and a
            boolean ``identified``.
    """
    rows = summary.get("accuracy") if isinstance(summary, dict) else None
    if rows is None:
        return learned
    if not isinstance(rows, list) or not all(
        isinstance(r, dict) and isinstance(r.get("identified"), bool) and "name" in r for r in rows
    ):
        raise ConfigError(
            f"{SUMMARY_FILE}: accuracy: must be a list of rows with name and identified"
        )
    verdict = {str(r["name"]): bool(r["identified"]) for r in rows}
    objects = tuple(
        replace(o, identified=verdict[o.name], identified_by="loop") if o.name in verdict else o
        for o in learned.objects
    )
    return replace(learned, objects=objects)


def load_run(run_dir: Path) -> tuple[Any, LearnedScene]:
    """The explored scene (a ``World`` at its initial state) and its learned model.

    Where the run has a ``summary.json``, objects are identified as the loop
    scored them (:func:`with_loop_identification`).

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
    summary_path = run_dir / SUMMARY_FILE
    if summary_path.is_file():
        try:
            summary = json.loads(summary_path.read_text())
        except (OSError, UnicodeDecodeError, json.JSONDecodeError) as exc:
            raise ConfigError(f"{summary_path}: not a JSON file: {exc}") from None
        learned = with_loop_identification(learned, summary)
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


def write_twin(
    run_dir: Path, fmt: str, out: Path, *, correction: str = DEFAULT_CORRECTION
) -> TwinScene:
    """Write the twin of a run as ``fmt`` to ``out`` (meshes beside it, in ``<stem>_meshes/``).

    Args:
        run_dir: a directory written by ``dofscout explore``.
        fmt: one of :data:`FORMATS`.
        out: the file to write.
        correction: how learned θ becomes the joints (:func:`dofscout.export.twin.twin_joint`).

    Returns:
        The twin written.

    Raises:
        ConfigError: bad format, missing or malformed run files.
        SceneError: the explored scene cannot be loaded or exported.
    """
    if fmt not in FORMATS:
        raise ConfigError(f"--format: unknown format {fmt!r}; allowed: {', '.join(FORMATS)}")
    world, learned = load_run(run_dir)
    twin = twin_scene(world.model, learned, name=f"{world.name}_twin", correction=correction)
    mesh_dir = f"{out.stem}_meshes"
    text, meshes = render_twin(twin, fmt, mesh_dir=mesh_dir)
    out.parent.mkdir(parents=True, exist_ok=True)
    for rel, body in meshes.items():
        (out.parent / rel).parent.mkdir(parents=True, exist_ok=True)
        (out.parent / rel).write_text(body)
    out.write_text(text)
    return twin
