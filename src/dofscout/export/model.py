"""The learned model of an explored scene: per object its type, joint and θ, in the world frame.

What the exploration loop learned, in a form that outlives it: for every
object, the belief's probabilities of each type and the most probable one, the
axis and anchor (revolute: a point on the hinge) or origin (prismatic) of the
object's last articulation fit of that type, the body's pose at the joint's
zero, and θ = (lower, upper, friction) as means and sds. Nothing here reads the
ground truth.

The joint's zero is the loop's shared coordinate (see
:mod:`dofscout.experiments.interpret`): q = 0 at the first usable pose of the
object's first moving trajectory, i.e. the body's pose at the first contact of
the first push that moved it. The stored zero pose is the fitted model's pose
at q = 0 (revolute: ``center + radius·reference`` with the fit's reference
orientation; prismatic: ``origin`` with the fit's orientation), so a twin that
puts the body there at q = 0 reproduces every learned q, limits included.

An object's type is the loop's decision
(:meth:`dofscout.belief.SceneBelief.most_probable_type`: static while
P(static) ≥ ½, else the most probable J given movable). Without the loop's
own verdict (see :mod:`dofscout.export.run`), an object is *identified* when
that type has probability at least
:attr:`IdentifyConfig.min_probability` and, for a revolute or prismatic
object, a model of that type was fitted and both limits' sds have shrunk below
:attr:`IdentifyConfig.max_limit_sd_ratio` of the prior's.
"""

from __future__ import annotations

import json
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from dofscout.errors import ConfigError, DofscoutError
from dofscout.export.calibrate import limit_names
from dofscout.observation import JOINT_TYPES, MOTION_TYPES

__all__ = [
    "ONE_DOF",
    "IdentifyConfig",
    "LearnedObject",
    "LearnedScene",
    "free_series",
    "learned_model",
    "load_learned_model",
]

FloatArray = NDArray[np.float64]
#: Joint types with one coordinate, an axis and θ.
ONE_DOF: tuple[str, str] = ("revolute", "prismatic")
#: Version of the ``model.json`` schema.
SCHEMA = 1


#: The order of the types in files (JSON sorts keys; the twin's files should not).
TYPE_ORDER: tuple[str, ...] = ("static", *MOTION_TYPES)


def _ordered(probabilities: dict[str, float]) -> dict[str, float]:
    """The same dict with the known types first, in :data:`TYPE_ORDER`."""
    rank = {t: i for i, t in enumerate(TYPE_ORDER)}
    return dict(sorted(probabilities.items(), key=lambda kv: (rank.get(kv[0], len(rank)), kv[0])))


@dataclass(frozen=True)
class IdentifyConfig:
    """When an object counts as identified.

    Attributes:
        min_probability: least belief probability of the most probable type.
        max_limit_sd_ratio: for a one-DOF type, the largest sd of each limit
            as a fraction of the prior's sd (a limit never measured keeps the
            prior's sd, ratio 1).
    """

    min_probability: float = 0.5
    max_limit_sd_ratio: float = 0.25


@dataclass(frozen=True)
class LearnedObject:
    """What the loop learned of one object.

    Attributes:
        name: the object's name (its body's name in the explored scene).
        body: the body's id in the explored scene's compiled model.
        probabilities: type → belief probability (``static``, the joint types).
        best_type: the most probable type.
        identified: see the module docstring.
        joint_type: the exported joint: the best type if a model of it was
            fitted (``revolute``, ``prismatic``), ``free`` if the best type is
            free, else ``static``.
        axis_world: shape (3,), unit axis (revolute) or direction (prismatic)
            in the world; ``None`` for other joints.
        anchor_world: shape (3,), a point on the hinge (revolute) or the body
            origin at q = 0 (prismatic) [m]; ``None`` for other joints.
        p_world: shape (3,), the body origin at q = 0 (one-DOF joints) or as
            perceived at load (others) [m].
        quat_world: shape (4,), the body orientation likewise, (x, y, z, w).
        theta_mean: (lower, upper, friction) [rad or m, rad/s² or m/s²] of the
            exported one-DOF joint, else ``None``.
        theta_sd: their sds, else ``None``.
        zero: how the zero pose was found, for the reader.
        series: per moving action, its free motion (from the end of the
            force) as the joint coordinate of the exported joint, each shape
            (n,) [rad or m], NaN where a pose was missing: what θ was learned
            from, for a twin that refits θ in its own physics.
        series_dt: the sample period of ``series`` [s], ``None`` without series.
        rest_limits: the limits (``lower``, ``upper``) measured at rest (a
            stroke's stall, a blocked action), which carry no bounce to take off
            (:func:`~dofscout.export.calibrate.corrected_joint`).
        restitution: the restitution at the limits θ was learned with (the
            belief's ``theta_restitution``; 1 the elastic model): the share
            of the bounce loss that the learned friction does not carry
            (:func:`~dofscout.export.calibrate.corrected_joint`).
        identified_by: which rule set ``identified``: ``belief`` (the
            thresholds of :class:`IdentifyConfig`, no ground truth) or
            ``loop`` (the exploration loop's own score, see
            :func:`dofscout.export.run.with_loop_identification`).
    """

    name: str
    body: int
    probabilities: dict[str, float]
    best_type: str
    identified: bool
    joint_type: str
    axis_world: FloatArray | None
    anchor_world: FloatArray | None
    p_world: FloatArray
    quat_world: FloatArray
    theta_mean: FloatArray | None = None
    theta_sd: FloatArray | None = None
    zero: str = ""
    series: tuple[FloatArray, ...] = ()
    series_dt: float | None = None
    identified_by: str = "belief"
    rest_limits: tuple[str, ...] = ()
    restitution: float = 1.0

    def to_dict(self) -> dict[str, Any]:
        """JSON-able form (lists for arrays, ``None`` where absent)."""

        def vec(a: FloatArray | None) -> list[float] | None:
            return None if a is None else [float(x) for x in a]

        out: dict[str, Any] = {
            "name": self.name,
            "body": self.body,
            "probabilities": dict(self.probabilities),
            "best_type": self.best_type,
            "identified": self.identified,
            "identified_by": self.identified_by,
            "joint_type": self.joint_type,
            "axis_world": vec(self.axis_world),
            "anchor_world": vec(self.anchor_world),
            "p_world": vec(self.p_world),
            "quat_world": vec(self.quat_world),
            "zero": self.zero,
            "rest_limits": list(self.rest_limits),
            "restitution": self.restitution,
            "series": None
            if not self.series
            else {
                "dt": self.series_dt,
                "q": [[None if not np.isfinite(x) else float(x) for x in q] for q in self.series],
            },
        }
        names = ("lower", "upper", "friction")
        for key, arr in (("mean", self.theta_mean), ("sd", self.theta_sd)):
            out[f"theta_{key}"] = (
                None if arr is None else {n: float(v) for n, v in zip(names, arr, strict=True)}
            )
        return out

    @classmethod
    def from_dict(cls, d: Mapping[str, Any], *, source: str = "model.json") -> LearnedObject:
        """Read one object back from :meth:`to_dict`'s form.

        Raises:
            ConfigError: a missing or malformed field, named with ``source``.
        """
        name = d.get("name", "?")

        def vec(key: str, n: int, *, optional: bool) -> FloatArray | None:
            v = d.get(key)
            if v is None and optional:
                return None
            arr = np.asarray(v, dtype=float) if v is not None else np.zeros(0)
            if arr.shape != (n,) or not np.all(np.isfinite(arr)):
                raise ConfigError(f"{source}: object {name!r}: {key} must be {n} finite numbers")
            return arr

        def theta(key: str) -> FloatArray | None:
            v = d.get(key)
            if v is None:
                return None
            try:
                return np.array([float(v[k]) for k in ("lower", "upper", "friction")])
            except (KeyError, TypeError, ValueError):
                raise ConfigError(
                    f"{source}: object {name!r}: {key} needs lower, upper and friction"
                ) from None

        def series() -> tuple[tuple[FloatArray, ...], float | None]:
            v = d.get("series")
            if v is None:
                return (), None
            try:
                dt = float(v["dt"])
                qs = tuple(np.array([np.nan if x is None else float(x) for x in q]) for q in v["q"])
            except (KeyError, TypeError, ValueError):
                raise ConfigError(
                    f"{source}: object {name!r}: series needs dt and q, lists of numbers"
                ) from None
            if not (np.isfinite(dt) and dt > 0) or any(q.ndim != 1 for q in qs):
                raise ConfigError(f"{source}: object {name!r}: series: dt > 0, q lists")
            return qs, dt

        try:
            joint = str(d["joint_type"])
            qs, dt = series()
            obj = cls(
                name=str(d["name"]),
                body=int(d["body"]),
                probabilities=_ordered({str(k): float(v) for k, v in d["probabilities"].items()}),
                best_type=str(d["best_type"]),
                identified=bool(d["identified"]),
                joint_type=joint,
                axis_world=vec("axis_world", 3, optional=joint not in ONE_DOF),
                anchor_world=vec("anchor_world", 3, optional=joint not in ONE_DOF),
                p_world=vec("p_world", 3, optional=False),  # type: ignore[arg-type]
                quat_world=vec("quat_world", 4, optional=False),  # type: ignore[arg-type]
                theta_mean=theta("theta_mean"),
                theta_sd=theta("theta_sd"),
                zero=str(d.get("zero", "")),
                series=qs,
                series_dt=dt,
                identified_by=str(d.get("identified_by", "belief")),
                rest_limits=tuple(str(x) for x in d.get("rest_limits") or ()),
                restitution=float(d.get("restitution", 1.0)),
            )
        except (KeyError, TypeError, ValueError, AttributeError) as exc:
            if isinstance(exc, ConfigError):
                raise
            raise ConfigError(f"{source}: object {name!r}: missing or bad field {exc}") from None
        if not 0.0 < obj.restitution <= 1.0:
            raise ConfigError(
                f"{source}: object {name!r}: restitution {obj.restitution!r}; allowed: (0, 1]"
            )
        if not set(obj.rest_limits) <= {"lower", "upper"}:
            raise ConfigError(
                f"{source}: object {name!r}: rest_limits {list(obj.rest_limits)}; allowed: "
                "lower, upper"
            )
        if joint not in (*ONE_DOF, "static", "free"):
            raise ConfigError(
                f"{source}: object {name!r}: joint_type {joint!r}; allowed: "
                "static, revolute, prismatic, free"
            )
        if joint in ONE_DOF and obj.theta_mean is None:
            raise ConfigError(f"{source}: object {name!r}: a {joint} joint needs theta_mean")
        return obj


@dataclass(frozen=True)
class LearnedScene:
    """The learned model of every object of one explored scene.

    Attributes:
        scene: the explored scene (shipped name or path) as the run was given it.
        objects: per object, in the belief's order.
        identify: the identification thresholds used.
    """

    scene: str
    objects: tuple[LearnedObject, ...]
    identify: IdentifyConfig = field(default_factory=IdentifyConfig)

    def to_dict(self) -> dict[str, Any]:
        """The ``model.json`` form."""
        return {
            "schema": SCHEMA,
            "scene": self.scene,
            "identify": {
                "min_probability": self.identify.min_probability,
                "max_limit_sd_ratio": self.identify.max_limit_sd_ratio,
            },
            "objects": [o.to_dict() for o in self.objects],
        }

    def object(self, name: str) -> LearnedObject:
        """The learned object called ``name``.

        Raises:
            ConfigError: no such object; the message lists the known names.
        """
        for o in self.objects:
            if o.name == name:
                return o
        known = ", ".join(o.name for o in self.objects)
        raise ConfigError(f"no learned object {name!r}; objects: {known}")


def _pose_at_zero(model: Any) -> tuple[FloatArray, FloatArray | None, FloatArray, FloatArray]:
    """(p_world, quat_world or None, axis_world, anchor_world) of a fitted one-DOF model."""
    if hasattr(model, "direction"):  # prismatic
        origin = np.asarray(model.origin, dtype=float)
        return origin, model.orientation, np.asarray(model.direction, dtype=float), origin
    center = np.asarray(model.center, dtype=float)
    p0 = center + float(model.radius) * np.asarray(model.reference, dtype=float)
    return p0, model.orientation, np.asarray(model.axis, dtype=float), center


def _unit_quat(q: Any) -> FloatArray:
    arr = np.asarray(q, dtype=float)
    arr = arr / np.linalg.norm(arr)
    out: FloatArray = arr if arr[3] >= 0 else -arr
    return out


def _learned_object(
    i: int, belief: Any, world: Any, track: Any, identify: IdentifyConfig
) -> LearnedObject:
    name = belief.names[i]
    perceived = world.object(name)
    pj = belief.p_joint()[i]
    types = ("static", *MOTION_TYPES[: pj.size - 1])  # free only where the belief has it
    probabilities = {t: float(p) for t, p in zip(types, pj, strict=True)}
    # The loop's decision (static while P(static) ≥ ½, else the most probable
    # J given movable): a body seen moving once as free is exported free.
    best = types[int(belief.most_probable_type()[i])]
    sure = probabilities[best] >= identify.min_probability
    base: dict[str, Any] = {
        "name": name,
        "body": int(perceived.body),
        "probabilities": probabilities,
        "best_type": best,
        "p_world": np.asarray(perceived.p_world, dtype=float),
        "quat_world": _unit_quat(perceived.quat_world),
    }
    if best == "static":
        return LearnedObject(
            **base, identified=sure, joint_type="static", axis_world=None, anchor_world=None,
            zero="perceived at load",
        )  # fmt: skip
    if best not in ONE_DOF:  # free (or any other joint without θ)
        return LearnedObject(
            **base, identified=sure, joint_type=best, axis_world=None, anchor_world=None,
            zero="perceived at load",
        )  # fmt: skip
    fit = track.last_fit
    model = None if fit is None or best not in fit.models else fit.models[best].model
    if model is None:
        return LearnedObject(
            **base, identified=False, joint_type="static", axis_world=None, anchor_world=None,
            zero=f"perceived at load: no {best} model was fitted",
        )  # fmt: skip
    k = JOINT_TYPES.index(best)
    mean = np.array(belief.theta_mean[i, k], dtype=float)
    sd = np.array(belief.theta_sd()[i, k], dtype=float)
    prior_sd = np.asarray(belief.config.theta_sd, dtype=float)
    measured = bool(np.all(sd[:2] <= identify.max_limit_sd_ratio * prior_sd[:2]))
    p0, quat0, axis, anchor = _pose_at_zero(model)
    zero = "the fitted pose at q = 0 (first pose of the first moving push)"
    if quat0 is None:  # fitted without orientations: the first observed one
        quat0 = track.moving[0].quat_world[0]
        zero += "; orientation as first observed"
    rest = set(getattr(track, "rest_sides", ()))
    if mean[0] > mean[1]:  # sorted below: the sides swap
        rest = {-side for side in rest}
    lower, upper = sorted((float(mean[0]), float(mean[1])))
    mean[0], mean[1] = lower, upper
    series, dt = free_series(fit, best, track)
    return LearnedObject(
        **{**base, "p_world": np.asarray(p0, dtype=float), "quat_world": _unit_quat(quat0)},
        identified=sure and measured,
        joint_type=best,
        axis_world=axis / np.linalg.norm(axis),
        anchor_world=np.asarray(anchor, dtype=float),
        theta_mean=mean,
        theta_sd=sd,
        zero=zero,
        series=series,
        series_dt=dt,
        rest_limits=tuple(sorted(limit_names(rest))),
        restitution=float(belief.theta_restitution[i, k]),
    )


def free_series(fit: Any, joint: str, track: Any) -> tuple[tuple[FloatArray, ...], float | None]:
    """Each moving action's free motion in the final fit's coordinate, and the sample period.

    The same projection as the loop's (:func:`dofscout.experiments.interpret.interpret`)
    but under the last fit, so that every series is in the exported joint's coordinate.
    A motion seen while another object was acted on (``passive``: a coupled
    door, a door moved by its latch) is the coupled system's, no free motion
    of this part, and is left out, as the loop leaves it out of the dynamics.
    """
    out: list[FloatArray] = []
    periods: list[float] = []
    for inter in track.moving:
        if getattr(inter, "passive", False):
            continue
        after = np.asarray(inter.t) >= float(inter.push_duration) - 1e-9
        if int(after.sum()) < 2:
            continue
        try:
            q = track.coordinates(fit, inter.p_world[after], inter.quat_world[after], joint)
        except DofscoutError:
            continue
        out.append(np.asarray(q, dtype=float))
        periods.append(float(np.median(np.diff(np.asarray(inter.t)[after]))))
    return tuple(out), (float(np.median(periods)) if periods else None)


def learned_model(
    episode: Any, *, scene: str | None = None, identify: IdentifyConfig | None = None
) -> dict[str, Any]:
    """The learned model of an episode's scene, JSON-able (the ``model.json`` schema).

    Args:
        episode: a finished :class:`dofscout.experiments.explore.Episode`
            (its belief, tracks and world are read; the ground truth is not).
        scene: the scene as the run was given it; default the world's source file.
        identify: identification thresholds; default :class:`IdentifyConfig`.

    Returns:
        ``{"schema", "scene", "identify", "objects": [...]}``, one entry per
        object as :meth:`LearnedObject.to_dict`.
    """
    cfg = identify if identify is not None else IdentifyConfig()
    belief, world = episode.belief, episode.world
    objects = tuple(
        _learned_object(i, belief, world, episode.tracks[i], cfg) for i in range(len(belief.names))
    )
    source = scene if scene is not None else str(world.source)
    if Path(source).exists():  # a scene file: found again from any working directory
        source = str(Path(source).resolve())
    return LearnedScene(scene=source, objects=objects, identify=cfg).to_dict()


def load_learned_model(path: Path) -> LearnedScene:
    """Read a ``model.json``.

    Raises:
        ConfigError: the file is missing, not JSON, or a field is malformed.
    """
    if not path.is_file():
        raise ConfigError(f"{path}: no such file (a run directory of dofscout explore has one)")
    try:
        data = json.loads(path.read_text())
    except (OSError, json.JSONDecodeError) as exc:
        raise ConfigError(f"{path}: not a JSON file: {exc}") from None
    if not isinstance(data, dict) or not isinstance(data.get("objects"), list):
        raise ConfigError(f"{path}: objects: must be a list of learned objects")
    if data.get("schema") != SCHEMA:
        raise ConfigError(f"{path}: schema: {data.get('schema')!r}; this dofscout reads {SCHEMA}")
    ident = data.get("identify") or {}
    cfg = IdentifyConfig(
        min_probability=float(ident.get("min_probability", IdentifyConfig.min_probability)),
        max_limit_sd_ratio=float(
            ident.get("max_limit_sd_ratio", IdentifyConfig.max_limit_sd_ratio)
        ),
    )
    objects = tuple(LearnedObject.from_dict(o, source=str(path)) for o in data["objects"])
    return LearnedScene(scene=str(data.get("scene", "")), objects=objects, identify=cfg)
