"""The observed trajectory of an action (push or pull) as text: ``t x y z qx qy qz qw`` per line.

Lines starting with ``#`` are headers (``# key: value``); the last header
names the columns. Times [s] from first contact, positions [m] in the world,
quaternions scalar last.
"""

from collections.abc import Mapping

import numpy as np

from dofscout.observation import Interaction

__all__ = ["COLUMNS", "interaction_to_text"]

#: The column header of the text format.
COLUMNS = "t x y z qx qy qz qw"


def _fmt(value: object) -> str:
    if isinstance(value, np.ndarray):
        return " ".join(f"{v:.6g}" for v in value.ravel())
    if isinstance(value, bool):
        return str(value).lower()
    if isinstance(value, float):
        return f"{value:.6g}"
    return str(value)


def interaction_to_text(
    interaction: Interaction, header: Mapping[str, object] | None = None
) -> str:
    """The text form of an interaction's observed trajectory.

    Args:
        interaction: the action's outcome.
        header: extra ``# key: value`` lines (scene, seed, ...), written first.

    Returns:
        The whole file's text, newline-terminated.
    """
    meta: dict[str, object] = {"format": "dofscout trajectory v1"}
    meta.update(header or {})
    meta.update(
        {
            "object": interaction.object,
            "kind": interaction.kind,
            "moved": interaction.moved,
            "contact_world_m": interaction.contact_world,
            "force_world_N": interaction.force_world,
            "push_duration_s": interaction.push_duration,
            "sim_seconds": interaction.sim_seconds,
            "samples": len(interaction.t),
        }
    )
    lines = [f"# {k}: {_fmt(v)}" for k, v in meta.items()]
    lines.append(f"# columns: {COLUMNS}")
    table = np.column_stack([interaction.t, interaction.p_world, interaction.quat_world])
    lines.extend(
        " ".join(f"{v:.6f}" if i == 0 else f"{v:.7f}" for i, v in enumerate(row)) for row in table
    )
    return "\n".join(lines) + "\n"
