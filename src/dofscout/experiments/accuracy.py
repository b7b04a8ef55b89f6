"""Accuracy of a belief against the scene's ground truth (evaluation only, never fed back).

Limits are compared in the loop's shared joint coordinate: q_shared =
s·(q_true − q_ref), with q_ref the true coordinate at the object's first
observed pose and s = ±1 the sign of the fitted axis against the true one.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np
from numpy.typing import NDArray

from dofscout.belief import SceneBelief
from dofscout.experiments.environment import IDENTIFY_FRACTION
from dofscout.experiments.interpret import ObjectTrack
from dofscout.observation import JOINT_TYPES, MOTION_TYPES
from dofscout.worlds.truth import GroundTruth

FloatArray = NDArray[np.float64]

__all__ = ["evaluate", "mechanism_limits", "scored_kind"]

TYPE_NAMES = ("static", *MOTION_TYPES)
#: The belief's type a part of several joints (ground truth ``compound``: a
#: lamp head on a ball joint, a pocket door that slides and swings) is scored
#: as: it moves, and no one-DOF joint explains its motion, which is what
#: ``free`` says. Unscored before, a loop that acted on such parts spent
#: steps that no figure counted (the robosuite door's latch, 6 of 40 eig
#: steps; the sideboard's lamp head and pocket door, 13 of 40 once the
#: coupled doors no longer took them). A compound part whose chain one joint
#: dominates (:attr:`~dofscout.worlds.truth.GroundTruth.dominant`: a dial on
#: a door, carried by the door's swing) is scored as that joint instead:
#: its type, axis and limits, in its coordinate.
COMPOUND_AS = "free"
#: A limit counts as reached when the true path came this close (fraction of range).
REACHED_FRACTION = 0.03


def _angle_between_lines(a: np.ndarray, b: np.ndarray) -> float:
    c = abs(float(np.dot(a, b)) / (np.linalg.norm(a) * np.linalg.norm(b)))
    return float(np.degrees(np.arccos(np.clip(c, 0.0, 1.0))))


def mechanism_limits(theta: FloatArray, track: ObjectTrack, joint: str, law: Any) -> FloatArray:
    """Shape (2,), the learned limits less the simulator's soft-limit shift.

    The point-mass model reflects at its limits at once; a MuJoCo limit is
    a stiff spring that holds the joint a few milliseconds past it, so the
    limits learned lie where the bounces turn, ``c·|v|`` beyond the stop
    (:mod:`dofscout.export.calibrate`, whose :func:`~dofscout.export.calibrate.corrected_joint`
    the twin applies to the same θ). ``law`` is the explored scene's
    :class:`~dofscout.export.calibrate.LimitLaw`, from its declared limit
    constants; no ground truth is read. Measured on ``home``'s tap lever
    (exact joint positions, four pushes): limits learned 0.02-0.03 rad beyond
    both stops of its 0.8 rad range, hit at about 5 rad/s.

    A limit the joint measured at rest (a stroke's stall, a blocked action:
    ``track.rest_sides``) has no bounce in it and is left as learned.
    Measured on a faucet's spout (0.2 kg): both stops stalled within 0.015
    rad of ±0.6, and the shift of its impulses' bounces would have moved
    them 0.1 rad inside.
    """
    from dofscout.export.calibrate import corrected_joint, limit_names  # noqa: PLC0415
    from dofscout.export.model import free_series  # noqa: PLC0415

    out = np.array(theta[:2], dtype=float)
    if law is None or track.last_fit is None or joint not in track.last_fit.models:
        return out
    series, dt = free_series(track.last_fit, joint, track)
    if not series or dt is None:
        return out
    at_rest = limit_names(track.rest_sides)
    fixed = corrected_joint(series, dt, np.asarray(theta, dtype=float), law, at_rest=at_rest)
    return np.array([fixed.lower, fixed.upper])


def scored_kind(gt: GroundTruth) -> str:
    """The type ``gt``'s object is scored as: its own, a compound part's dominant joint's, or free.

    ``free`` is :data:`COMPOUND_AS`.
    """
    if gt.kind != "compound":
        return gt.kind
    return gt.dominant or COMPOUND_AS


def _object_accuracy(
    i: int,
    belief: SceneBelief,
    gt: GroundTruth,
    track: ObjectTrack,
    best: str,
    *,
    law: Any = None,
) -> dict[str, Any]:
    out: dict[str, Any] = {"name": gt.name, "truth": gt.kind, "believed": best}
    kind = scored_kind(gt)
    if kind != gt.kind:
        out["scored_as"] = kind
    out["type_right"] = best == kind
    if gt.coupled_with:
        # Scored as its own joint, with its own limits; an action on either moves both.
        out["coupled_with"] = list(gt.coupled_with)
    # Static (and free) objects are identified by their type alone: the
    # decided one (SceneBelief.most_probable_type), so an untouched object
    # counts as static (the prior's).
    out["identified"] = bool(out["type_right"] and kind not in JOINT_TYPES)
    if kind not in JOINT_TYPES or not out["type_right"] or track.last_fit is None:
        return out
    axis = track.last_fit.models[kind].model
    axis_fit = getattr(axis, "axis", getattr(axis, "direction", None))
    if axis_fit is None or gt.axis_world is None or track.q_true_ref is None:
        return out
    out["axis_error_deg"] = _angle_between_lines(np.asarray(axis_fit), gt.axis_world)
    s = 1.0 if float(np.dot(axis_fit, gt.axis_world)) >= 0 else -1.0
    if not (np.isfinite(gt.lower) and np.isfinite(gt.upper)):
        # An unlimited joint (a URDF "continuous" dial): no limits to learn,
        # so its type and axis are all there is to identify. The belief itself
        # has no "unlimited" value: it keeps learning limits that are not there.
        out.update(limits="none (unlimited joint)", identified=True)
        return out
    lo, hi = sorted((s * (gt.lower - track.q_true_ref), s * (gt.upper - track.q_true_ref)))
    k = JOINT_TYPES.index(kind)
    raw = belief.theta_mean[i, k, :2]
    learned = mechanism_limits(belief.theta_mean[i, k], track, kind, law)
    rng = gt.upper - gt.lower
    q_all = np.concatenate([t.q_true for t in track.moving if t.q_true is not None])
    reached_true = (
        q_all.min() <= gt.lower + REACHED_FRACTION * rng,
        q_all.max() >= gt.upper - REACHED_FRACTION * rng,
    )
    reached = reached_true if s > 0 else reached_true[::-1]
    errors = np.abs(learned - np.array([lo, hi])) / rng
    raw_errors = np.abs(raw - np.array([lo, hi])) / rng
    out.update(
        lower_truth=lo,
        upper_truth=hi,
        lower_learned=float(learned[0]),
        upper_learned=float(learned[1]),
        lower_error=float(errors[0]),
        upper_error=float(errors[1]),
        lower_reached=bool(reached[0]),
        upper_reached=bool(reached[1]),
        friction_truth=gt.friction_decel,
        friction_learned=float(belief.theta_mean[i, k, 2]),
        identified=bool(np.all(errors <= IDENTIFY_FRACTION)),
        lower_learned_raw=float(raw[0]),
        upper_learned_raw=float(raw[1]),
        identified_raw=bool(np.all(raw_errors <= IDENTIFY_FRACTION)),
    )
    return out


def evaluate(
    belief: SceneBelief,
    truth: Mapping[str, GroundTruth],
    tracks: list[ObjectTrack],
    *,
    limit_law: Any = None,
) -> dict[str, Any]:
    """Per-object accuracy and the step's aggregate figures.

    Returns:
        ``type_accuracy`` (objects whose most probable type is right, over
        static / revolute / prismatic objects), ``limit_error`` (mean error,
        as a fraction of the range, of the limits the object was pushed into,
        over movable objects of the right type; None if none), ``axis_error_deg``
        (mean over those objects; None if none), ``dof_identified`` (objects
        whose type is right and, for a joint, both learned limits within
        :data:`IDENTIFY_FRACTION` of the range; a part of several joints is
        right as :data:`COMPOUND_AS`), ``dof_identified_raw`` (the
        same with the limits as the belief holds them, where ``limit_law``
        takes the simulator's soft-limit shift off them: :func:`mechanism_limits`)
        and ``objects`` (the details).
    """
    # Free bodies, and parts of several joints (as free), are scored only
    # where the belief can hold the type.
    scored = ("static", *belief.motion_types)
    decided = belief.most_probable_type()
    rows = [
        _object_accuracy(
            i, belief, truth[name], tracks[i], TYPE_NAMES[int(decided[i])], law=limit_law
        )
        for i, name in enumerate(belief.names)
        if scored_kind(truth[name]) in scored
    ]
    reached_errors = [
        r[f"{side}_error"]
        for r in rows
        if "lower_error" in r
        for side in ("lower", "upper")
        if r[f"{side}_reached"]
    ]
    axis = [r["axis_error_deg"] for r in rows if "axis_error_deg" in r]
    return {
        "type_accuracy": float(np.mean([r["type_right"] for r in rows])) if rows else 0.0,
        "limit_error": float(np.mean(reached_errors)) if reached_errors else None,
        "axis_error_deg": float(np.mean(axis)) if axis else None,
        "dof_identified": int(sum(r["identified"] for r in rows)),
        "dof_identified_raw": int(sum(r.get("identified_raw", r["identified"]) for r in rows)),
        "objects": rows,
    }
