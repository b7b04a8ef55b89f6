"""The belief file that rendering reads, and the transparency it implies.

Schema (JSON)::

    {
      "objects": [
        {"name": "door_left", "entropy": 3.2,
         "p_static": 0.1, "p_revolute": 0.8, "p_prismatic": 0.1,
         "lower": -0.4, "upper": 1.4, "friction": 0.3}
      ],
      "entropy_scale": 4.0
    }

Only ``name`` and ``entropy`` are required per object; the probabilities
(each in [0, 1]), the most probable ``joint`` (``revolute`` or
``prismatic``) and the parameter means and sds of that joint (``lower``,
``upper``, ``friction``, ``lower_sd``, ``upper_sd``, ``friction_sd``: any
numbers) are optional and shown nowhere yet; any other field is an error
(it is most likely a typo). A top-level ``measure`` names the entropy
measure. ``entropy_scale`` is optional and defaults to the largest entropy
among the objects. An object's opacity is
``clip(1 - entropy / entropy_scale, min_alpha, 1)``: solid is known,
transparent unknown. Objects missing from the file render solid.
"""

import json
import math
from collections.abc import Iterable, Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from dofscout.errors import ConfigError

__all__ = ["BeliefView", "belief_alphas", "load_belief", "parse_belief"]

_OPTIONAL_PROBS = ("p_static", "p_revolute", "p_prismatic", "p_free")
_OPTIONAL_NUMBERS = ("lower", "upper", "friction", "lower_sd", "upper_sd", "friction_sd")
_JOINTS = ("revolute", "prismatic")


@dataclass(frozen=True)
class BeliefView:
    """What rendering needs of a belief: an entropy per object.

    Attributes:
        entropy: entropy per object name [nats].
        entropy_scale: the entropy that renders fully transparent, or ``None``
            for the largest entropy among the objects.
    """

    entropy: Mapping[str, float]
    entropy_scale: float | None = None


def _number(value: Any, where: str) -> float:
    if isinstance(value, bool) or not isinstance(value, int | float):
        raise ConfigError(f"{where}: must be a finite number, got {value!r}")
    try:
        number = float(value)
    except OverflowError:  # an integer beyond float's range
        number = math.inf
    if not math.isfinite(number):
        raise ConfigError(f"{where}: must be a finite number, got {number!r}")
    return number


def parse_belief(doc: Mapping[str, Any], source: str = "<belief>") -> BeliefView:
    """Validate a belief document (the JSON schema of this module).

    Raises:
        ConfigError: one line naming the source, object and field.
    """
    if not isinstance(doc, Mapping) or not isinstance(doc.get("objects"), list):
        raise ConfigError(f"{source}: field 'objects': required, a list of objects")
    entropy: dict[str, float] = {}
    for i, obj in enumerate(doc["objects"]):
        if not isinstance(obj, Mapping) or not isinstance(obj.get("name"), str):
            raise ConfigError(f"{source}: object #{i + 1}: field 'name': required, a string")
        where = f"{source}: object '{obj['name']}'"
        if "entropy" not in obj:
            raise ConfigError(f"{where}: field 'entropy': required, a number [nats]")
        entropy[obj["name"]] = _number(obj["entropy"], f"{where}: field 'entropy'")
        for key in _OPTIONAL_PROBS:
            if key in obj and not 0.0 <= _number(obj[key], f"{where}: field '{key}'") <= 1.0:
                raise ConfigError(
                    f"{where}: field '{key}': a probability in [0, 1], got {obj[key]}"
                )
        for key in _OPTIONAL_NUMBERS:
            if key in obj and obj[key] is not None:
                _number(obj[key], f"{where}: field '{key}'")
        if "joint" in obj and obj["joint"] not in _JOINTS:
            raise ConfigError(f"{where}: field 'joint': one of {_JOINTS}, got {obj['joint']!r}")
        unknown = set(obj) - {"name", "entropy", "joint", *_OPTIONAL_PROBS, *_OPTIONAL_NUMBERS}
        if unknown:
            raise ConfigError(f"{where}: unknown field {sorted(unknown)[0]!r}")
    scale = doc.get("entropy_scale")
    if scale is not None and not _number(scale, f"{source}: field 'entropy_scale'") > 0:
        raise ConfigError(f"{source}: field 'entropy_scale': must be > 0, got {scale}")
    return BeliefView(entropy, None if scale is None else float(scale))


def load_belief(path: str | Path) -> BeliefView:
    """Read a belief JSON file.

    Raises:
        ConfigError: unreadable, not JSON, or not the schema.
    """
    path = Path(path)
    try:
        doc = json.loads(path.read_text(encoding="utf-8"))
    except OSError as exc:
        raise ConfigError(f"{path}: cannot read belief file ({exc.strerror})") from None
    except UnicodeDecodeError:
        raise ConfigError(f"{path}: not a belief file (not UTF-8 text)") from None
    except json.JSONDecodeError as exc:
        raise ConfigError(f"{path}: not valid JSON ({exc.msg}, line {exc.lineno})") from None
    except RecursionError:
        raise ConfigError(f"{path}: not a belief file (JSON nested too deeply)") from None
    return parse_belief(doc, str(path))


def belief_alphas(
    belief: BeliefView, names: Iterable[str], *, min_alpha: float = 0.15
) -> dict[str, float]:
    """Opacity per object: ``clip(1 - entropy / scale, min_alpha, 1)``.

    Args:
        belief: entropies per object.
        names: every object of the scene; those missing from the belief get 1.
        min_alpha: the opacity of the least known object, so it stays visible.

    Returns:
        Opacity in [min_alpha, 1] per name.

    Raises:
        ConfigError: the belief names an object the scene does not have.
    """
    names = list(names)
    unknown = sorted(set(belief.entropy) - set(names))
    if unknown:
        raise ConfigError(
            f"belief: object {unknown[0]!r} is not in the scene; objects: {', '.join(names)}"
        )
    scale = belief.entropy_scale
    if scale is None:
        scale = max(belief.entropy.values(), default=0.0)
    alphas = {}
    for name in names:
        h = belief.entropy.get(name)
        if h is None or scale <= 0:
            alphas[name] = 1.0
        else:
            alphas[name] = min(1.0, max(min_alpha, 1.0 - h / scale))
    return alphas
