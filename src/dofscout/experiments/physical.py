"""The physical world as an environment of the episode loop (paper Sec. VI–VII-B, and pull).

Each decision's candidate actions are (object, contact, kind): contacts
sampled on every reachable object's geoms (handles first) × the configured
kinds (push, pull). What the world predicts of each — the probability that
it moves the object if movable (:func:`dofscout.belief.motion.motion_probability`,
from the object's fitted joint, its coordinate now and its record), the
weight of a no-motion as evidence of "static", and the agent's time — goes
to the strategy with it. Acting is: the agent travels and acts, the
articulation fit and the dynamics inference interpret the trajectory
(:mod:`dofscout.experiments.interpret`), and the belief reads the
observation. The ground truth is read only by :meth:`SceneEnvironment.score`.

Randomness: the k-th action on object i in run r draws its sensor noise,
fit and sampler streams from ``SeedSequence(seed, (r, i, k))`` and the
contacts of its j-th sampling from ``(r, i, 2**22 + j)``, so every strategy
of a run meets the same world randomness.
"""

from __future__ import annotations

import copy
import time
from dataclasses import replace
from typing import Any

import numpy as np
from numpy.typing import NDArray

from dofscout.belief import SceneBelief
from dofscout.belief.motion import motion_probability
from dofscout.errors import ConfigError, DofscoutError, SceneError
from dofscout.experiments.accuracy import evaluate
from dofscout.experiments.config import ACTIONS, SceneWorldConfig
from dofscout.experiments.environment import Outcome, Score
from dofscout.experiments.interpret import REST_SAMPLES, ObjectTrack, interpret, seen_range
from dofscout.experiments.measurement import ContractionModel
from dofscout.observation import ACTION_KINDS, JOINT_TYPES, Observation
from dofscout.strategies import ActionSet, MeasurementModel
from dofscout.worlds._mj import mujoco

__all__ = [
    "SceneEnvironment",
    "action_force",
    "blocked_at_limit",
    "contact_alignment",
    "contact_direction",
    "limit_measurement",
    "reach_factor",
    "stalled_at_limit",
    "drag_directions",
    "gesture_efficacy",
    "vertical_drag_directions",
    "no_motion_weight",
    "reach_odds",
    "with_handle_pulls",
]

FloatArray = NDArray[np.float64]
#: Failed actions on an object (no route to any contact) before it counts as unreachable.
MAX_FAILURES = 3


def _near_parts(world: Any, objects: list[int], altitude: float, config: Any) -> Any:
    """A test of whether a contact's last legs pass near the geoms of ``objects`` now.

    The legs: the approach (its start to the pre-contact point) and the
    descent to the approach's start from the travel altitude; near: within
    a geom's bounding sphere, grown by the ball's radius and 5 cm.
    """
    m, d = world.model, world.data
    bodies = {
        b
        for o in objects
        for b in world.object(world.names[o]).bodies or (world.object(world.names[o]).body,)
    }
    geoms = np.flatnonzero(np.isin(m.geom_bodyid, list(bodies)) & (m.geom_rbound > 0.0))
    centres = np.array(d.geom_xpos[geoms])
    radii = m.geom_rbound[geoms] + world.ball_radius + 0.05

    def segment_near(a: FloatArray, b: FloatArray) -> bool:
        ab = b - a
        t = np.clip(((centres - a) @ ab) / max(float(ab @ ab), 1e-12), 0.0, 1.0)
        closest = a + t[:, None] * ab
        return bool(np.any(np.linalg.norm(centres - closest, axis=1) < radii))

    def near(contact: Any) -> bool:
        if not len(geoms):
            return False
        n = np.asarray(contact.normal_world, dtype=float)
        goal = (
            np.asarray(contact.point_world, dtype=float) + (world.ball_radius + config.standoff) * n
        )
        entry = goal + contact.approach_length(config) * n
        top = np.array([entry[0], entry[1], max(altitude, float(entry[2]))])
        return segment_near(entry, goal) or segment_near(top, entry)

    return near


def reach_odds(failed: NDArray[np.int64]) -> FloatArray:
    """The odds that an action on an object is carried out, after ``failed`` failures in a row.

    1 / (1 + failed): an action the agent failed to carry out (no route for
    the ball, no arm configuration or path for the robot) informs nothing,
    and the next one on that object likely fails alike. The strategy is
    given the action's odds of moving the object and its no-motion's static
    weight times these (its expected information about scales with them);
    the no-motion it does see still weighs in whole. 1 before any failure
    and after each action carried out. Measured with ``--agent robot`` on
    the robosuite door before it: eig chose the latch the arm had just
    failed to reach three times in a row, until :data:`MAX_FAILURES` marked
    it unreachable.
    """
    return 1.0 / (1.0 + np.asarray(failed, dtype=float))


def _stream(seed: int, run: int, i: int, k: int) -> np.random.Generator:
    return np.random.default_rng(np.random.SeedSequence(seed, spawn_key=(run, i, k)))


def _grippable(world: Any, name: str) -> bool:
    """Whether a pull can grip ``name`` (:func:`dofscout.agents.push.check_action` accepts it)."""
    from dofscout.agents.push import check_action  # noqa: PLC0415

    try:
        check_action(world, name, "pull")
    except DofscoutError:
        return False
    return True


def _theta_record(result: Any, joint: int) -> dict[str, Any]:
    """The step record's θ columns: what the belief reads (the posterior within the seen range)."""
    post = result.posterior
    mean = np.asarray(result.observation.theta_mean, dtype=float)
    sd = np.sqrt(np.diag(np.asarray(result.observation.theta_cov, dtype=float)))
    return {
        "inferred_joint": JOINT_TYPES[joint],
        "lower": float(mean[0]), "lower_sd": float(sd[0]),
        "upper": float(mean[1]), "upper_sd": float(sd[1]),
        "friction": float(mean[2]), "friction_sd": float(sd[2]),
        "mcmc_acceptance": float(post.acceptance), "mcmc_ess_min": float(post.ess_min),
    }  # fmt: skip


class _TimedMover:
    """Wraps a mover to add up the wall time spent planning."""

    def __init__(self, inner: Any) -> None:
        self.inner = inner
        self.seconds = 0.0

    def plan(self, world: Any, start: Any, goal: Any) -> Any:
        t0 = time.perf_counter()
        try:
            return self.inner.plan(world, start, goal)
        finally:
            self.seconds += time.perf_counter() - t0


def contact_alignment(
    fit: Any, joint: str, point: FloatArray, force_dir: FloatArray
) -> float | None:
    """The cosine between a force and the motion a fitted joint allows at ``point``.

    The velocity of the contact point per unit q is the axis (prismatic) or
    axis × (point − centre) (revolute, right-hand rule). ``None`` where no
    fit of that joint type says (no fit, a point on the hinge line).
    """
    if fit is None or joint not in JOINT_TYPES:
        return None
    model = getattr(fit.models.get(joint), "model", None) if hasattr(fit, "models") else None
    if model is None:
        return None
    if joint == "prismatic":
        v = np.asarray(getattr(model, "direction", getattr(model, "axis", np.zeros(3))), float)
    else:
        axis = np.asarray(getattr(model, "axis", np.zeros(3)), float)
        center = np.asarray(getattr(model, "center", np.zeros(3)), float)
        v = np.cross(axis, np.asarray(point, float) - center)
    nv = float(np.linalg.norm(v))
    if nv < 1e-9:
        return None
    return float(np.dot(v, force_dir)) / nv


#: Below this |cosine| between a force and the fitted motion at its contact,
#: the force's sign in the joint coordinate is called unclear.
DIRECTION_MIN_COS = 0.2


def contact_direction(fit: Any, joint: str, point: FloatArray, force_dir: FloatArray) -> float:
    """The sign (+1, −1) of a force's effect on a fitted joint's coordinate; 0 if unclear.

    Unclear: no fit (:func:`contact_alignment`), or a force at an angle of
    more than about 78° to the fitted motion (:data:`DIRECTION_MIN_COS`).
    """
    c = contact_alignment(fit, joint, point, force_dir)
    if c is None:
        return 0.0
    return float(np.sign(c)) if abs(c) > DIRECTION_MIN_COS else 0.0


#: The least share of its odds of moving an object that a force across the
#: fitted motion keeps (:func:`reach_factor`): a margin for a fit's axis.
ACROSS_FLOOR = 0.02


def reach_factor(fit: Any, joint: str, point: FloatArray, force_dir: FloatArray) -> float:
    """The share of an object's odds of moving that a force keeps by its angle to the motion.

    A force with no moment about a fitted hinge (along the door's plane,
    through its axis) or at a right angle to a fitted slide cannot move the
    part, however readily the part moved before: min(1, |c| / 0.2), ``c`` the
    cosine of :func:`contact_alignment`, and at least :data:`ACROSS_FLOOR`;
    1 where no fit says. Measured on the foreign fixtures before it: a
    cabinet's lever, fitted revolute (axis error 0.12°), was pulled along its
    own length six times, predicted to move at 0.66–1.00, and blocked every
    time; the sign of such a force was "unclear", which left the object's
    own odds of moving (near 1 once it had moved).
    """
    c = contact_alignment(fit, joint, point, force_dir)
    if c is None:
        return 1.0
    return max(min(1.0, abs(c) / DIRECTION_MIN_COS), ACROSS_FLOOR)


#: A pull at a handle starts with this extra (moved, did not move) record:
#: handles are where a person opens a door or a drawer.
HANDLE_PULL_RECORD = np.array([1.0, 0.0])
#: A drag along a face starts with this extra record: most parts that move
#: (doors, drawers) do not move along their face, sliding ones do, so a drag
#: is a priori near an even bet (the pull's Beta(2, 0.5) becomes Beta(2,
#: 1.5)), below a pull out of the face; once such a pull failed, the drag
#: across it is the likeliest action (:data:`ACROSS_GAIN`).
DRAG_RECORD = np.array([0.0, 1.0])
#: A drag that turns a knob round its axis (a contact's ``turns``) starts
#: with this record instead, as a pull at a handle does: turning is what a
#: knob is for. Measured on the Franka-style kitchen fixture: the knobs'
#: first actions were pulls out of their faces, which cannot turn a knob, and
#: 3 of 4 knobs were never tried again in 40 eig steps.
TURN_RECORD = np.array([1.0, 0.0])
#: Sharpness of the similarity of two force directions, (f·f')^p for f·f' > 0.
FORCE_SIMILARITY_POWER = 4
#: Weight of a try of the other kind along a similar force (a push and a
#: pull along one line differ only in how the agent holds the part).
OTHER_KIND_WEIGHT = 0.5
#: Weight of a try along the opposite force: a part that did not move under
#: a force may move along the line's other way (it pressed into a stop: a
#: closed sliding door pulled shut opens when pushed open) or not at all (the
#: line is across its slide): an even bet.
OPPOSITE_WEIGHT = 0.5
#: What a failed try says of forces across it: if the part can move, it moves
#: across the line that failed, so a force across it is likelier to move it
#: (explaining away: a sliding door that a pull out of its face did not move
#: is likelier to move under a drag along its face). Moved pseudo-counts per
#: failure, times (1 − (f·f')²)² and (1 − f_z²): the mechanisms of a room
#: mostly move in the horizontal plane (doors on vertical hinges, drawers,
#: sliding panels), so a pull up a door's top edge gains nothing; a lid or a
#: sash window keeps its kind's prior.
ACROSS_GAIN = 1.5


#: What failed tries along both horizontal directions say of a vertical
#: force: moved pseudo-counts times f_z² and the least eigenvalue (at most 1)
#: of the failed forces' horizontal scatter Σ h hᵀ. The room's prior keeps
#: vertical forces out of the across gain (:data:`ACROSS_GAIN`); once pulls
#: out of a part and drags along it have failed both ways across the plane,
#: what is left to a part that moves is up or down. Measured on the
#: mjkitchen fixture before it: a toaster's lever (a slide pressed down) was
#: pulled along ±x and ±y four times in 40 steps and never pressed.
VERTICAL_GAIN = 1.5


#: The kind a knob's turn is recorded as (see :func:`record_key`): no action
#: kind, so that its torque is compared with other turns' only.
TURN_KIND = -1
#: Moved pseudo-counts a failed turn of a knob gives a turn the other way,
#: in place of the even bet of :data:`OPPOSITE_WEIGHT`: a knob is made to
#: turn, and one that would not turn one way rests at its stop on that side
#: (a stove's knob at "off"). Measured on the Franka-style kitchen fixture
#: before it: a knob turned once into its stop, at a predicted 0.73, was
#: never tried again in the 26 steps left of 40.
OPPOSITE_TURN_GAIN = 1.0
#: Moved pseudo-counts a failed try the opposite way gives, in place of the
#: even bet of :data:`OPPOSITE_WEIGHT`, times the share of that failed line
#: that other failures put across it (:data:`ACROSS_GAIN`'s weights, at most
#: 1): once failures across a line say that a part that moves at all moves
#: along it, a failure one way along it says the part rests at its stop on
#: that side, as a knob's failed turn does (:data:`OPPOSITE_TURN_GAIN`).
#: Measured on ``home`` (10 runs × 60 steps of ``eig``, main 5d50c63): the
#: closed patio door, pulled out of its face and then dragged shut into its
#: stop, both failed, was dragged open 10-12 steps later in 3 of 10 runs
#: (predicted to move at 0.70, the even bet), after every untouched object;
#: with this gain at 0.79, and the wait stays (runs 0-1: 12 steps in one),
#: for after two failures the door is as likely static as an untouched body.
STOP_SIDE_GAIN = 1.0


def record_key(
    contact: Any, kind: int, knob: tuple[FloatArray, FloatArray] | None
) -> tuple[FloatArray, int]:
    """What an action's record is kept and compared by: its force direction and kind.

    A turn of a knob (a pull along one of the contact's turns, ``knob`` its
    centre and axis) is kept by the sense of its torque instead, the axis
    signed, as :data:`TURN_KIND`: turns at two points of a knob's rim push
    along different lines but turn it the same way. Measured on the
    Franka-style kitchen fixture: a turn into a knob's stop failed, and the
    next two turns, at other points the same way, were predicted to move it
    at 0.99 and 0.98 and failed too.
    """
    if knob is None or not is_knob_turn(contact, ACTION_KINDS[kind], knob):
        return action_force(contact, ACTION_KINDS[kind]), kind
    return turn_sense(contact, knob) * knob[1], TURN_KIND


def is_knob_turn(contact: Any, kind: str, knob: tuple[FloatArray, FloatArray] | None) -> bool:
    """Whether an action of ``kind`` at ``contact`` turns a knob (a pull along one of its turns)."""
    from dofscout.agents.push import is_turn  # noqa: PLC0415

    return contact is not None and knob is not None and kind == "pull" and is_turn(contact)


def turn_sense(contact: Any, knob: tuple[FloatArray, FloatArray]) -> float:
    """The sign (+1, −1) of a pull's torque at ``contact`` about the knob's (centre, axis)."""
    centre, axis = knob
    force = action_force(contact, "pull")
    torque = np.cross(np.asarray(contact.point_world, float) - centre, force)
    return float(np.sign(torque @ axis))


def knob_alignment(
    knob: tuple[FloatArray, FloatArray], point: FloatArray, force: FloatArray
) -> float:
    """The cosine between a force at ``point`` and the way a knob (centre, axis) turns there.

    From the knob's own axis, seen in its shape
    (:func:`~dofscout.agents.push.knob_axis`), not from a fit: a knob's
    first motion is often a give into its stop, whose fitted centre lies off
    the knob's by about its radius. 0 at a point on the axis. Measured on
    the Franka-style kitchen fixture: after such a give, a push towards a
    knob's centre of mass (through its axis: no moment) had a fitted
    alignment of 0.28, was predicted to move it at 0.64 and to measure its
    lower stop; it did not move it, and the stop was "measured" 1.56 rad
    from the truth.
    """
    centre, axis = knob
    r = np.asarray(point, dtype=float) - centre
    r = r - float(r @ axis) * axis
    arm = float(np.linalg.norm(r))
    if arm < 1e-9:
        return 0.0
    return float(np.cross(axis, r) @ np.asarray(force, dtype=float)) / arm


#: A knob's turn whose motion came back to within this share of its largest
#: excursion from where it started (or within two sensor sds) gave into a
#: stop there and sprang back (see :func:`knob_give`).
GIVE_RETURN = 0.25


def knob_give(interaction: Any, axis: FloatArray, noise: float) -> tuple[float, float]:
    """The sense (+1, −1) of a turn that only gave into a stop and sprang back, and its excursion.

    (0, 0) where the turn did not: it moved the knob, or not beyond noise.

    The knob's angle about its own ``axis`` relative to where it started
    (the mean of the orientations watched before contact, else the first
    one): the motion went out (by more than four
    sensor sds ``noise``) and came to rest back where it started, within
    :data:`GIVE_RETURN` of the excursion or two sds. A light knob turned into
    its stop gives by MuJoCo's soft limit and springs back (kitchen fixture:
    to +0.082 rad and back to −0.006); the sensor sees motion, but the knob
    does not turn that way from where it rests: the stop on the excursion's
    side lies where it rests.
    """
    from scipy.spatial.transform import Rotation  # noqa: PLC0415

    quat = np.asarray(interaction.quat_world, dtype=float)
    if quat.shape[0] < REST_SAMPLES + 2 or not np.all(np.isfinite(quat)):
        return 0.0, 0.0
    rot = Rotation.from_quat(quat)
    before = getattr(interaction, "quat_before", None)
    start = rot[0] if before is None or not len(before) else Rotation.from_quat(before).mean()
    angle = (rot * start.inv()).as_rotvec() @ np.asarray(axis, dtype=float)
    out = float(angle[int(np.argmax(np.abs(angle)))])
    rest = float(np.median(angle[-REST_SAMPLES:]))
    if abs(out) < 4.0 * noise or abs(rest) > max(GIVE_RETURN * abs(out), 2.0 * noise):
        return 0.0, 0.0
    return float(np.sign(out)), abs(out)


def action_force(contact: Any, kind: str) -> FloatArray:
    """Shape (3,), the unit direction of the force an action applies at ``contact``."""
    if contact is None:
        return np.zeros(3)
    f = contact.direction_world if kind == "push" else contact.pull_direction_world
    return np.asarray(f, dtype=float)


def _one_dof_motion(obs: Observation) -> bool:
    """Whether a motion was read as a one-DOF joint (its evidence's largest weight is not free)."""
    e = np.asarray(obs.joint_evidence, dtype=float)
    return bool(obs.moved and e.size and np.any(e > 0) and int(np.argmax(e)) < len(JOINT_TYPES))


#: The least height [m] of a ceiling (:func:`room_structure`): doors, at
#: most about 2.1 m tall, stand below it.
CEILING_MIN = 2.2
#: How near the floor and the ceiling a body of the room's structure reaches [m].
STRUCTURE_MARGIN = 0.05


def room_structure(boxes: list[FloatArray]) -> list[bool]:
    """Per bounding box (min, max rows), whether it stands from the floor to the ceiling.

    The floor is the lowest box's bottom, the ceiling the highest box's top,
    and there is a ceiling where that is at least :data:`CEILING_MIN` above
    the floor (a room, not a cabinet on a table): a wall, a pillar, a
    built-in column. On ``apartment`` that is its seven walls, on ``home``
    its walls; no door (2.0–2.12 m) of either, and nothing on the foreign
    fixtures without a room's walls.
    """
    if not boxes:
        return []
    arr = np.asarray(boxes, dtype=float)
    floor, ceiling = float(arr[:, 0, 2].min()), float(arr[:, 1, 2].max())
    if ceiling - floor < CEILING_MIN:
        return [False] * len(boxes)
    low = arr[:, 0, 2] <= floor + STRUCTURE_MARGIN
    high = arr[:, 1, 2] >= ceiling - STRUCTURE_MARGIN
    return [bool(x) for x in low & high]


def _kind_weight(a: int, b: int) -> float:
    """How much a try of kind ``a`` bears on an action of kind ``b`` (:func:`contact_record`).

    Whole for the same kind, :data:`OTHER_KIND_WEIGHT` for the other; none
    between a knob's turn and anything else: its turns are compared by their
    torques, which other tries' forces are not.
    """
    return 1.0 if a == b else (0.0 if TURN_KIND in (a, b) else OTHER_KIND_WEIGHT)


def _across_support(failed: list[tuple[FloatArray, int]], line: FloatArray, kind: int) -> float:
    """How far failures across ``line`` say a part that moves moves along it.

    The sum over the failed tries of :data:`ACROSS_GAIN`'s weights, without
    the gain: (1 − (f·f')²)² (1 − f_z²), times the kinds' weight; the try
    along ``line`` itself adds nothing.
    """
    total = 0.0
    for n_k, k_k in failed:
        c = float(np.dot(n_k, line))
        total += (1.0 - c * c) ** 2 * (1.0 - float(line[2]) ** 2) * _kind_weight(k_k, kind)
    return total


def contact_record(
    tried: list[tuple[FloatArray, int, bool]], force: FloatArray, kind: int
) -> FloatArray:
    """Shape (2,): the (moved, did not move) record of earlier tries that bears on an action.

    Each earlier try counts by the similarity of its force direction to this
    one's, |f·f'|^p, halved for the other kind and halved again for a force
    the opposite way (:data:`OPPOSITE_WEIGHT`): a sliding door pulled out of
    its face does not move, and is less likely to move when pulled out of its
    other face, while a drag along its slide, across the failed line,
    becomes likelier to move it (:data:`ACROSS_GAIN`).
    """
    out = np.zeros(2)
    # The failed tries' horizontal directions: once they span the plane, a
    # part that moves at all moves up or down (see VERTICAL_GAIN).
    plane = np.zeros((2, 2))
    # The gain across other failed lines, and the failures along this one,
    # which take that bet back: a toaster's lever, pulled out of its face
    # (+x) and dragged sideways (±y), was predicted likeliest to move under
    # the pull out of its face that had failed twice (each sideways failure
    # made +x an "across" way), and was never pressed down.
    across, along = 0.0, 0.0
    failed: list[tuple[FloatArray, int]] | None = None  # the failed tries, once a try is opposite
    # An action without a contact (the robot picks its own grasp) has no
    # force to compare: each earlier try of the kind counts whole, and none
    # is across it. Before, such a try counted only as "across": every
    # failure made the next try likelier to move (Fetch pulled a safe's
    # static base six times at a predicted 0.80).
    for n_j, k_j, moved in tried:
        blind = not (np.any(force) and np.any(n_j))
        c = 1.0 if blind else float(np.dot(n_j, force))
        kind_w = _kind_weight(k_j, kind)
        w = abs(c) ** FORCE_SIMILARITY_POWER * kind_w
        if c < 0.0 and not moved and k_j == kind == TURN_KIND:
            out[0] += OPPOSITE_TURN_GAIN * w  # blocked one way: at its stop, it turns the other
            continue
        if c < 0.0 and not moved and not blind:
            # The opposite way failed: at its stop on that side, as far as
            # failures across that line say the part moves along it.
            if failed is None:
                failed = [(np.asarray(f, float), k) for f, k, m in tried if not m and np.any(f)]
            s = min(1.0, _across_support(failed, np.asarray(n_j, dtype=float), k_j))
            out[1] += OPPOSITE_WEIGHT * w * (1.0 - s)
            across += STOP_SIDE_GAIN * w * s
        else:
            out[0 if moved else 1] += w if c > 0.0 else OPPOSITE_WEIGHT * w
        if not moved and not blind:
            across += ACROSS_GAIN * (1.0 - c * c) ** 2 * (1.0 - force[2] ** 2) * kind_w
            along += w if c > 0.0 else 0.0
            h = np.asarray(n_j[:2], dtype=float)
            plane += kind_w * np.outer(h, h)
    out[0] += across / (1.0 + along)
    if force.size == 3 and np.any(force):
        spanned = min(1.0, float(np.linalg.eigvalsh(plane)[0]))
        out[0] += VERTICAL_GAIN * float(force[2]) ** 2 * spanned
    return out


#: A pull or push out of a thin part's edge (a closed laptop lid pulled
#: sideways out of its rim, a door's free edge pushed along its plane) starts
#: with this extra record: the mechanisms made of panels (doors, lids, sashes,
#: drawer fronts) open by their faces, and a force out of an edge runs along
#: the panel, with no moment about a hinge along it. A pull becomes an even
#: bet, Beta(2, 2), a push Beta(1, 2.5). A drag at an edge across the panel
#: (up the front rim of a lid lying flat, sideways at a door's free edge)
#: swings it as a pull out of its face would, and keeps the pull's prior.
#: Measured on the composed room before it: the laptop's lid, closed under the
#: microwave, offers only its rim, was pulled out of it in both seeds, did
#: not move, and was never tried again in 40 steps.
EDGE_RECORD = np.array([0.0, 1.5])
#: A geom is a panel where its smallest half-extent is at most this share of the next.
PANEL_RATIO = 1.0 / 3.0


def panel_contact(model: Any, data: Any, contact: Any, *, drag: bool) -> str:
    """Where ``contact`` lies on its geom: ``face``, a panel's ``edge``, or a ``swing`` drag.

    From the contact's geom's own bounding box (MuJoCo's ``geom_aabb``, in
    the geom's frame): a geom whose smallest half-extent is at most
    :data:`PANEL_RATIO` of the next is a panel, and a normal more than 60°
    off its thin axis points out of an edge. A drag (``drag``) there along the
    thin axis (within 25°) swings the panel: ``swing``; any other drag and
    every contact off a panel's edge is ``face``.
    """
    g = -1 if contact is None else int(getattr(contact, "geom", -1))
    if g < 0:
        return "face"
    half = np.asarray(model.geom_aabb[g, 3:], dtype=float)
    order = np.argsort(half)
    if not half[order[0]] <= PANEL_RATIO * half[order[1]]:
        return "face"
    axis = data.geom_xmat[g].reshape(3, 3)[:, order[0]]  # the thin axis, in the world
    if abs(float(axis @ np.asarray(contact.normal_world, dtype=float))) >= 0.5:
        return "face"
    if not drag:
        return "edge"
    way = np.asarray(contact.pull_direction_world, dtype=float)
    return "swing" if abs(float(axis @ way)) > np.cos(np.radians(25.0)) else "face"


def prior_record(
    tried: list[tuple[FloatArray, int, bool]], contact: Any, force: FloatArray, kind: int,
    *, drag: bool, place: str = "face",
) -> FloatArray:  # fmt: skip
    """Shape (2,): an action's (moved, did not move) record before the object's joint is known.

    The earlier tries along similar forces (:func:`contact_record`), a
    drag's record (a knob's turn's :data:`TURN_RECORD`, else
    :data:`DRAG_RECORD`; none for a drag that swings a panel), a pull's
    :data:`HANDLE_PULL_RECORD` at a handle, and elsewhere :data:`EDGE_RECORD`
    out of a panel's edge (``place``, :func:`panel_contact`).
    """
    handle = contact is not None and contact.handle
    handle_pull = handle and kind == ACTION_KINDS.index("pull")
    return (
        contact_record(tried, force, kind)
        + (_drag_record(contact) if drag and place != "swing" else 0.0)
        + (HANDLE_PULL_RECORD if handle_pull and not drag else 0.0)
        + (EDGE_RECORD if place == "edge" and not handle else 0.0)
    )


#: The sd of a limit measured by a blocked action, as a fraction of the
#: range the joint was seen in (the learned range where nothing was seen): a
#: stop met within a small step of where the joint rests. A blocked action
#: measures a stop only where the joint rests at the end of its seen range
#: (:func:`blocked_at_limit`), where friction can hardly have held it short:
#: at 0.08 of the learned range, which spans 2.9 rad while a door's upper
#: limit is unknown, a blocked push of ``home``'s sideboard door at its
#: stop (1.6 rad) moved the belief's upper limit from 2.9 ± 0.5 only to 1.8.
LIMIT_SD_FRACTION = 0.04


#: The sd of a limit measured by a stroke's stall beyond the sensor's noise, as a
#: fraction of the range the joint was seen in (of the learned range where it
#: was seen in none): what a soft stop gives under the hold's eased force and
#: what the stall's end lies short of the stop. Measured on the kitchen
#: fixture: doors and the microwave door held within 0.001-0.011 rad of their
#: stops (0.1-0.5 % of 1.57-2.09 rad), a 1 cm burner within 0.2 mm (2 %).
STALL_SD_FRACTION = 0.01


#: How far inside the end of its seen range a joint may rest for a blocked
#: action to measure the stop there, as a fraction of that range.
AT_END_FRACTION = 0.02


def blocked_at_limit(
    obs: Observation,
    belief: SceneBelief,
    joint: int,
    direction: float,
    sd_fraction: float,
    *,
    seen: tuple[float, float] = (np.inf, -np.inf),
    rest: tuple[float, float] | None = None,
) -> Observation:
    """A blocked action as a measurement of the limit on its side, where it is known.

    The joint moved before and did not move now under an action whose
    direction in the joint coordinate is known: the limit that way lies
    where the joint rests, q, to within ``sd_fraction`` of the range it was
    seen in (of the learned range where it was seen nowhere). The other
    components are left unmeasured (a variance far above the prior).

    A stop lies beyond every pose seen (``seen``, from
    :func:`~dofscout.experiments.interpret.seen_range`): a joint resting
    short of the end of its seen range on that side (by more than
    :data:`AT_END_FRACTION` of the range) was not held by the stop
    there, but by friction, or the action's direction was misjudged; it
    measures nothing. Measured on ``home``: a tap lever resting at its upper
    stop, pulled in vain, had its lower limit "measured" there, and the
    lower limit fused to 0.53 rad (truth 0, where it had been seen).

    ``rest`` is where the joint rested during the blocked action and that
    mean's noise sd (:meth:`SceneEnvironment._resting`): every sample of it,
    and those watched before contact, saw the joint at its stop; the limit
    then lies there to within that noise and ``sd_fraction`` of the range.
    Without it, the joint's last resting coordinate (the median of a motion's
    last :data:`~dofscout.experiments.interpret.REST_SAMPLES`, whose noise
    the sd leaves out). Measured on the kitchen fixture: a 1 cm burner's
    lower stop was measured 1.3 mm off, at an sd of 0.4 mm.
    """
    span = stop_span(belief, obs.object, joint, direction, seen)
    if span is None:
        return obs
    q, noise = (float(belief.joint_q[obs.object]), 0.0) if rest is None else rest
    out = limit_measurement(
        obs, belief, joint, direction, q=q, sd=float(np.hypot(sd_fraction * span, noise))
    )
    return out if rest is None else replace(out, joint_q=q)


def limit_measurement(
    obs: Observation, belief: SceneBelief, joint: int, direction: float, *, q: float, sd: float
) -> Observation:
    """``obs`` measuring the limit on ``direction``'s side at ``q`` with ``sd``, nothing else.

    The other components get a variance far above the prior: unmeasured.
    """
    mean = belief.theta_mean[obs.object, joint].copy()
    side = 1 if direction > 0 else 0
    mean[side] = q
    var = np.full(3, 1e6)
    var[side] = sd**2
    return replace(obs, theta_joint=joint, theta_mean=mean, theta_cov=np.diag(var))


def stalled_at_limit(
    obs: Observation,
    belief: SceneBelief,
    stall: tuple[int, float, float],
    direction: float,
    sd_fraction: float,
    *,
    seen: tuple[float, float],
) -> Observation:
    """A stroke that stalled under its force as a measurement of the stop it met.

    ``stall`` is the joint type's index, the coordinate where the joint
    stalled and that coordinate's noise sd
    (:attr:`~dofscout.experiments.interpret.Interpretation.stall`). The
    limit on the motion's side (``direction``) lies there, to within that
    noise and ``sd_fraction`` of the range the joint was seen in (a soft stop
    gives, a stall's force eases off only so far).
    """
    joint, q, noise_sd = stall
    if direction == 0.0:
        return obs
    span = max(seen[1] - seen[0], 0.0)
    sd = float(np.hypot(sd_fraction * span, noise_sd))
    return limit_measurement(obs, belief, joint, direction, q=q, sd=max(sd, 1e-6))


def stop_span(
    belief: SceneBelief, i: int, joint: int, direction: float, seen: tuple[float, float]
) -> float | None:
    """The range a blocked action's stop is measured against, or ``None`` if it measures none.

    ``None`` unless object ``i`` rests at the end of its seen range on the
    side of ``direction`` (within :data:`AT_END_FRACTION` of the range; see
    :func:`blocked_at_limit`). The range is the seen one (the learned range
    of ``joint`` where nothing was seen).
    """
    q = float(belief.joint_q[i])
    if direction == 0.0 or not np.isfinite(q):
        return None
    mean = belief.theta_mean[i, joint]
    learned = abs(float(mean[1] - mean[0]))
    span = max(seen[1] - seen[0] if seen[1] > seen[0] else learned, 1e-3)
    tol = AT_END_FRACTION * span
    if (direction < 0 and q > seen[0] + tol) or (direction > 0 and q < seen[1] - tol):
        return None
    return span


#: Largest angle between a knob's fitted and geometric axes at which the
#: fit's coordinate tells which way a turn goes [deg].
KNOB_AXIS_DEG = 30.0
#: The agent time a stroke adds to an impulse's, for eig-per-second [s]: a
#: kitchen door driven open through 90° at the stroke's 0.3 m/s took 1.8–2.0 s,
#: shut 2.5–3.0 s, a burner or a switch 0.4–0.6 s (the kitchen fixture),
#: with a stall eased over 0.15 s; the ease is now 0.5 s (``PushConfig.stall_ease``).
STROKE_SECONDS = 1.85
#: The share of the range a stalled stroke's mean should pin its stop to:
#: the hold lasts until the sensor's noise over its samples falls this low
#: (see :func:`stall_hold_seconds`), which is 1.5 % of a door's radians
#: within the default hold, but takes a 1 cm burner's 2 mm of noise 60
#: samples to reach 0.26 mm (the default's 8 leave 0.7 mm, beyond the 5 %
#: = 0.5 mm that a limit is identified within).
STALL_NOISE_SHARE = 0.015
#: The longest a stalled stroke holds its stop to measure it [s].
MAX_STALL_HOLD = 3.0


def stall_hold_seconds(span: float, sigma: float, rate: float, least: float) -> float:
    """How long a stroke holds a stall [s] to pin a stop of a ``span`` range to its share.

    The hold's last two thirds are averaged (``PushConfig.stall_hold``): its
    samples at ``rate`` Hz must bring the sensor's ``sigma`` down to
    :data:`STALL_NOISE_SHARE` of ``span`` (the joint coordinate's units; a
    hinge's radians read as metres, a lever of about 1 m), within
    ``least`` (the configured hold) and :data:`MAX_STALL_HOLD`.
    """
    if not (np.isfinite(span) and span > 0.0):
        return least
    samples = (sigma / (STALL_NOISE_SHARE * span)) ** 2
    return float(np.clip(1.5 * samples / rate, least, max(least, MAX_STALL_HOLD)))


#: A handle's own surface normal counts as another pull direction when it
#: differs from the handle's "out of the part" pull by more than this [deg].
HANDLE_SIDE_PULL_DEG = 30.0


def with_handle_pulls(
    contacts: list[Any], *, inward_push: bool = True
) -> tuple[list[Any], list[tuple[str, ...]], list[bool]]:
    """The contacts, plus a push into the surface, a pull along a handle's side normal, drags.

    ``inward_push=False`` keeps the paper's push alone (towards the centre of
    mass), as ``--actions push`` does to reproduce the paper.

    A pull at a handle goes out of the part (the way a drawer opens); a
    person also pulls a handle sideways (a sliding door along its slide,
    from the side of its grab bar). At a contact on a handle's side face,
    that is a pull along the face's normal: it is added as a pull-only
    candidate. With pull enabled, every contact on an upright face is also
    dragged both ways along the face (:func:`drag_directions`), pull-only;
    on a knob, the drags turn it round its axis instead (``turns``).

    Returns:
        The contacts and, per contact, the kinds of action it offers and
        whether it is a drag.
    """
    out: list[Any] = []
    kinds: list[tuple[str, ...]] = []
    drags: list[bool] = []
    cos_max = float(np.cos(np.radians(HANDLE_SIDE_PULL_DEG)))
    for ct in contacts:
        out.append(ct)
        kinds.append(ACTIONS)
        drags.append(False)
        if ct is None:
            continue
        # The paper's push runs towards the centre of mass; from a point on a
        # thin door's face that is nearly along the face and turns nothing,
        # so a push into the surface (its inward normal) is a candidate too.
        inward = -np.asarray(ct.normal_world, dtype=float)
        if inward_push and float(np.dot(inward, ct.direction_world)) < cos_max:
            out.append(replace(ct, direction_world=inward))
            kinds.append(("push",))
            drags.append(False)
        if (
            ct.handle
            and ct.pull_world is not None
            and (float(np.dot(ct.normal_world, ct.pull_direction_world)) < cos_max)
        ):
            out.append(replace(ct, pull_world=None))
            kinds.append(("pull",))
            drags.append(False)
        if inward_push:
            turns = tuple(getattr(ct, "turns", ()))
            normal = np.asarray(ct.normal_world, dtype=float)
            for t in turns or [*drag_directions(normal), *vertical_drag_directions(normal)]:
                out.append(replace(ct, pull_world=t))
                kinds.append(("pull",))
                drags.append(True)
    return out, kinds, drags


#: A face whose normal is closer than this to the vertical is not dragged
#: (its tangent plane has no one horizontal direction).
DRAG_MAX_NORMAL_Z = 0.7


def drag_directions(normal: FloatArray) -> list[FloatArray]:
    """The two horizontal directions along a face: where a gripped face is dragged.

    A sliding door or panel moves along its face, so neither a push into it
    nor a pull out of it moves it; a hand (or a suction cup) drags it
    sideways. Measured on ``apartment``'s sliding door: pulls along the
    normal moved it 0 of 5 times, drags along the face 10 of 10. None for a
    face that looks up or down (``|n_z| > DRAG_MAX_NORMAL_Z``).
    """
    if abs(float(normal[2])) > DRAG_MAX_NORMAL_Z:
        return []
    t = np.cross(np.array([0.0, 0.0, 1.0]), normal)
    t /= max(float(np.linalg.norm(t)), 1e-12)
    return [t, -t]


#: The ways of acting whose efficiency the measurement model learns apart
#: (:class:`~dofscout.experiments.measurement.ContractionModel`).
GESTURES = ("push", "pull", "drag")


def gesture_of(kinds: NDArray[np.intp], families: NDArray[np.intp]) -> NDArray[np.intp]:
    """Shape (m,), each action's index into :data:`GESTURES` (a pull of family 1 is a drag)."""
    pull = kinds == ACTION_KINDS.index("pull")
    out: NDArray[np.intp] = np.where(pull, np.where(families == 1, 2, 1), 0).astype(np.intp)
    return out


def vertical_drag_directions(normal: FloatArray) -> list[FloatArray]:
    """Up and down along an upright face: where a vertical slide is dragged.

    A sash window, a toaster's lever or a lift-up flap moves up or down its
    own face, and nothing else moves it: a push or a pull through the face,
    or a drag across it, does not. Measured on a foreign kitchen (before
    these drags): a toaster's lever resting at its top, whose only face
    with room for the ball looks sideways, was pulled sideways five times in
    two runs and then believed static. None for a face that looks up or down
    (``|n_z| > DRAG_MAX_NORMAL_Z``).
    """
    if abs(float(normal[2])) > DRAG_MAX_NORMAL_Z:
        return []
    t = np.array([0.0, 0.0, 1.0]) - float(normal[2]) * normal
    t /= max(float(np.linalg.norm(t)), 1e-12)
    return [t, -t]


#: A vertical drag (up or down a face) starts with this extra record, more
#: doubtful than a horizontal one's (:data:`DRAG_RECORD`): a room's mechanisms
#: mostly move in the horizontal plane, so the pull's Beta(2, 0.5) becomes
#: Beta(2, 2.5), a little below an even bet.
VERTICAL_DRAG_RECORD = np.array([0.0, 2.0])
#: The |z| of a drag's direction above which it counts as vertical.
VERTICAL_DRAG_MIN_Z = 0.7


def _drag_record(contact: Any) -> FloatArray:
    """A drag's extra record at ``contact``: a knob's turn's, a vertical drag's, a drag's."""
    if getattr(contact, "turns", ()):
        return TURN_RECORD
    way = getattr(contact, "pull_world", None)
    if way is not None and abs(float(np.asarray(way, dtype=float)[2])) > VERTICAL_DRAG_MIN_Z:
        return VERTICAL_DRAG_RECORD
    return DRAG_RECORD


#: Beta prior (moved, did not move) of a gesture moving an object seen moving
#: where its geometry says it will (:func:`gesture_efficacy`).
EFFICACY_PRIOR = np.array([3.0, 0.5])


def gesture_efficacy(record: FloatArray) -> FloatArray:
    """Shape (m,), the chance a gesture moves a part where the part's geometry lets it.

    ``record`` (m, 2) is each action's object's (moved, did not move) record
    of that gesture since the object was first seen moving, each failure
    weighed by the odds it was predicted to move at (a push into a stop it
    rests at is no failure of pushing), under :data:`EFFICACY_PRIOR`. Once a
    joint is fitted its geometry predicts a motion; whether this way of
    acting delivers it is the part's own: measured on the foreign fixtures, a
    1.5 g faucet lever that pushes swung was pulled 16 times in a run without
    moving, each predicted to move at 0.86–1.00 (the geometry's odds; the
    kind's record counted only before the first motion).
    """
    counts = np.asarray(record, dtype=float) + EFFICACY_PRIOR
    out: FloatArray = counts[..., 0] / counts.sum(axis=-1)
    return out


def no_motion_weight(
    belief: SceneBelief, objects: NDArray[np.intp], p_move: FloatArray
) -> FloatArray:
    """The static pseudo-count a no-motion adds: P(the action read the type | no motion).

    An action on a movable object moves it with probability π (``p_move``);
    read it as an effective reading of the type with probability π (a static
    object then stays put, a movable one moves) and as no reading otherwise.
    A no-motion is then an effective reading of "static" with probability
    π·P(static) / (π·P(static) + 1 − π): the paper's one count at π = 1, and
    little from an action that could not have moved the object anyway. It
    keeps the belief's expected P(movable) (nearly) unchanged by an action,
    as a Bayesian update would, so that no kind of action looks informative
    merely by being unlikely to move anything.
    """
    ps = belief.p_static()[objects]
    out: FloatArray = p_move * ps / np.maximum(p_move * ps + 1.0 - p_move, 1e-12)
    return out


def scene_limit_law(model: Any) -> Any:
    """The limit law of a compiled scene (:func:`dofscout.export.calibrate.limit_law`).

    From the scene's declared constants, not any one joint's: its time step
    and the median limit reference and impedance over its limited joints
    (a built scene's are all :data:`~dofscout.worlds.build.LIMIT_SOLREF` and
    :data:`~dofscout.worlds.build.LIMIT_SOLIMP`). None where the scene has
    no limited joint or its limits do not bounce back (MuJoCo's default
    constants hold a joint, critically damped): no shift is taken off.
    """
    from dofscout.export.calibrate import limit_law  # noqa: PLC0415

    limited = np.flatnonzero(np.asarray(model.jnt_limited, dtype=bool))
    if limited.size == 0:
        return None
    solref = np.median(np.asarray(model.jnt_solref)[limited], axis=0)
    solimp = np.median(np.asarray(model.jnt_solimp)[limited], axis=0)
    try:
        return limit_law(
            float(model.opt.timestep), tuple(float(x) for x in solref),
            tuple(float(x) for x in solimp),
        )  # fmt: skip
    except SceneError:  # a limit that holds the joint: nothing to take off
        return None


def _action_record(actions: ActionSet, a: int, contact: Any) -> dict[str, Any]:
    """The step record's fields of action ``a`` known before it is taken."""
    kind = ACTION_KINDS[int(actions.kind[a])]
    base: dict[str, Any] = {
        "action": kind,
        "predicted_p_move": float(actions.p_move[a]),
        "predicted_seconds": float(actions.seconds[a]),
    }
    if contact is not None:
        base["force_world"] = [float(x) for x in action_force(contact, kind)]
        base["handle"] = bool(contact.handle)
    return base


class SceneEnvironment:
    """A MuJoCo scene explored by the flying ball or the robot."""

    timed = True

    def __init__(
        self,
        config: SceneWorldConfig,
        *,
        seed: int,
        run: int,
        loaded: Any = None,
        on_sample: Any = None,
    ) -> None:
        from dofscout.worlds import load_world  # noqa: PLC0415

        self.config, self.seed, self.run = config, seed, run
        world = (
            loaded if loaded is not None
            else load_world(config.scene, exclude=config.exclude, keep_robots=config.keep_robots)
        )  # fmt: skip
        if not world.names:
            raise ConfigError(f"scene {config.scene!r}: no objects to explore")
        self.world = world
        self.on_sample = on_sample
        self._make_agent(_stream(seed, run, 2**21, 0))
        self.dt = 1.0 / self.push_config.sensor_rate
        self.sigma_pos = max(self.push_config.position_noise, 1e-4)
        self.sigma_ori = max(self.push_config.orientation_noise, 1e-3)
        n = len(world.names)
        self.tracks = [ObjectTrack() for _ in world.names]
        self.unreachable = np.zeros(n, dtype=bool)
        self._hold_now = self.push_config.stall_hold  # the next stroke's stall hold [s]
        self.reasons: dict[str, str] = {}
        self._contacts: dict[int, list[Any]] = {}
        self._contact_kinds: dict[int, list[tuple[str, ...]]] = {}
        self._contact_drags: dict[int, list[bool]] = {}
        self._contact_places: dict[int, list[str]] = {}
        self._samplings = np.zeros(n, dtype=np.int64)
        self._failures = np.zeros(n, dtype=np.int64)
        #: Per object, its failed actions since its last one that was carried out.
        self._failed_in_a_row = np.zeros(n, dtype=np.int64)
        #: Per candidate action of the last :meth:`candidate_actions`, the
        #: static weight its no-motion would add (before the odds of reaching it).
        self._static_weight: FloatArray = np.zeros(0)
        self.contraction: ContractionModel | None = None
        #: Per object, whether a pull can grip it (a purely visual body cannot).
        self._grippable: NDArray[np.bool_] | None = None
        # The scene's soft-limit law (None: nothing to take off), found once:
        # limit_law caches its laws, not the scenes whose limits hold a joint.
        self._limit_law: Any = scene_limit_law(world.model)
        self._bodies = np.array([world.object(name).body for name in world.names], dtype=np.intp)
        #: Per candidate action of the last :meth:`candidate_actions`, whether it is a stroke.
        self._stroke: NDArray[np.bool_] = np.zeros(0, dtype=bool)
        self._knobs: dict[int, tuple[FloatArray, FloatArray] | None] = {}
        #: Per object, its strokes that moved it and stalled, and those that ran out of time.
        self._stalls = np.zeros((n, 2))
        #: Per object and gesture, once it was seen moving: its actions that moved it, and
        #: those that did not, each weighed by the odds it was predicted to move at.
        self._efficacy = np.zeros((n, len(GESTURES), 2))
        #: Per candidate action of the last :meth:`candidate_actions`, its odds of
        #: moving the object before its gesture's efficacy (:func:`gesture_efficacy`).
        self._p_unweighed: FloatArray = np.zeros(0)

    # -- the agent ---------------------------------------------------------
    def _make_agent(self, plan_rng: np.random.Generator) -> None:
        from dofscout.agents import FlyingBall, PushConfig, StraightMover  # noqa: PLC0415

        self.push_config = PushConfig()
        self.ball: Any = None
        self.robot: Any = None
        self.timer: Any = None
        if self.config.agent == "robot":
            try:
                from dofscout.agents.robot import make_robot_pusher  # noqa: PLC0415
            except ImportError:
                raise ConfigError("--agent robot is not available in this build") from None
            self.robot, self.timer = make_robot_pusher(
                self.world, rng=plan_rng, on_sample=self.on_sample
            )
            self.push_config = self.robot.config
            return
        if self.config.planner == "ompl":
            from dofscout.motion import OmplMover  # noqa: PLC0415

            inner: Any = OmplMover(rng=plan_rng)
        else:
            inner = StraightMover()
        timer = _TimedMover(inner)
        self.timer = timer
        self.ball = FlyingBall(self.world, mover=timer)  # type: ignore[arg-type]

    @property
    def names(self) -> tuple[str, ...]:
        """The perceived objects, in index order."""
        names: tuple[str, ...] = self.world.names
        return names

    @property
    def truth(self) -> Any:
        """The scene's ground truth (evaluation only)."""
        return self.world.truth

    def stream(self, i: int) -> np.random.Generator:
        """The randomness of object i's next action (noise, fit, sampler)."""
        return _stream(self.seed, self.run, i, self.tracks[i].pushes)

    # -- actions -----------------------------------------------------------
    def _action_direction(self, i: int, contact: Any, kind: str, joint: int) -> float:
        """The sign of an action's effect on object i's joint coordinate; 0 if unknown.

        From the fitted joint (:func:`contact_direction`); a knob's turn from
        its torque about the knob's own axis, which orients the fitted one
        (see :meth:`_interpret`), and unknown where the fitted axis is off
        the knob's (:data:`KNOB_AXIS_DEG`): the first turn of a knob may be a
        mere give into its stop (0.006 rad on the kitchen fixture), whose
        fitted axis says nothing of which way a turn goes, and the loop then
        turned it into its stop three times, predicted to move it at
        0.96–0.99.
        """
        fit = self.tracks[i].last_fit
        if contact is None or fit is None:
            return 0.0
        knob = self._knob(i)
        if knob is not None and JOINT_TYPES[joint] == "revolute":
            axis = knob[1]
            model = getattr(fit.models.get("revolute"), "model", None)
            fitted = np.asarray(getattr(model, "axis", np.zeros(3)), float)
            agree = float(fitted @ axis) / max(float(np.linalg.norm(fitted)), 1e-12)
            # A fitted axis off the knob's by more than KNOB_AXIS_DEG orients no turn.
            if abs(agree) < np.cos(np.radians(KNOB_AXIS_DEG)):
                return 0.0
            if is_knob_turn(contact, kind, knob):
                return turn_sense(contact, knob) * float(np.sign(agree))
            # Any other action turns the knob by its moment about the knob's own axis.
            c = knob_alignment(knob, contact.point_world, action_force(contact, kind))
            return float(np.sign(c * agree)) if abs(c) > DIRECTION_MIN_COS else 0.0
        return contact_direction(
            fit, JOINT_TYPES[joint], contact.point_world, action_force(contact, kind)
        )

    def _action_reach(self, belief: SceneBelief, i: int, contact: Any, kind: str) -> float:
        """The share of object i's odds of moving an action keeps by its angle to the motion.

        :func:`reach_factor` under each joint type the belief holds, weighed
        by the type's probability (a free object moves under any force). A
        knob's turn keeps its odds: it is aimed round the knob's own axis.
        """
        fit, knob = self.tracks[i].last_fit, self._knob(i)
        if contact is None or is_knob_turn(contact, kind, knob):
            return 1.0
        if knob is not None:  # a knob's own axis says, before any fit
            c = knob_alignment(knob, contact.point_world, action_force(contact, kind))
            return max(min(1.0, abs(c) / DIRECTION_MIN_COS), ACROSS_FLOOR)
        if fit is None:
            return 1.0
        counts = belief.joint_counts[i]
        p = counts / max(float(counts.sum()), 1e-12)
        force = action_force(contact, kind)
        out = float(p[len(JOINT_TYPES) :].sum())  # the free type's share, if the belief has it
        for k, name in enumerate(JOINT_TYPES):
            out += float(p[k]) * reach_factor(fit, name, contact.point_world, force)
        return out

    def _knob(self, i: int) -> tuple[FloatArray, FloatArray] | None:
        """Object i's knob centre and axis, or ``None`` if it is no knob (cached)."""
        from dofscout.agents.push import knob_axis  # noqa: PLC0415

        if i not in self._knobs:
            self._knobs[i] = knob_axis(self.world, self.names[i])
        return self._knobs[i]

    def _remember_try(
        self, i: int, tried: tuple[FloatArray, int], interaction: Any, *, gave: bool = False
    ) -> None:
        """Object i's record of (force, kind): before it first moved, or since it last did.

        A knob's turn that only ``gave`` into a stop (:func:`knob_give`) moved
        it and left it where it rested: it is no try that moved the knob (the
        loop then counts it among the failures since the last motion).
        """
        track = self.tracks[i]
        if not track.moving:
            track.tried.append((*tried, bool(interaction.moved) and not gave))
        elif interaction.moved:
            track.stuck.clear()
            track.stop_sides.clear()
        else:
            track.stuck.append(tried)

    def _object_poses(self) -> FloatArray:
        """Shape (n, 7), every object's body position and orientation (w, x, y, z) now."""
        d = self.world.data
        return np.concatenate([d.xpos[self._bodies], d.xquat[self._bodies]], axis=1)

    def _moved_since(self, poses: FloatArray) -> list[int]:
        """The objects whose pose differs from ``poses`` by 1 mm or about 5 mrad."""
        now = self._object_poses()
        shift = np.linalg.norm(now[:, :3] - poses[:, :3], axis=1)
        turn = 1.0 - np.abs(np.sum(now[:, 3:] * poses[:, 3:], axis=1))  # ≈ angle²/8
        return [int(j) for j in np.flatnonzero((shift > 1e-3) | (turn > 5e-3**2 / 8))]

    def _object_contacts(self, i: int) -> list[Any]:
        """Candidate contacts of object i (cached until it is acted on)."""
        if i in self._contacts:
            return self._contacts[i]
        if self.ball is None:  # the robot: the ball's contacts its arm reaches (agents/robot.py)
            rng = _stream(self.seed, self.run, i, 2**22 + int(self._samplings[i]))
            self._samplings[i] += 1
            found = self.robot.agent.candidate_contacts(
                self.names[i], rng, self.config.contacts, self.push_config
            )
            if found:
                return self._keep_contacts(i, found)
            # It reaches none of them: it picks its own point per action.
            self._contacts[i] = [None]
            self._contact_kinds[i] = [ACTIONS]
            self._contact_drags[i] = [False]
            return self._contacts[i]

        # Contact sampling is random: an object counts as unreachable only
        # after MAX_FAILURES samplings in a row found nothing, as for actions
        # (one unlucky draw of a few surface points made a drawer unreachable).
        contacts = []
        for _ in range(MAX_FAILURES):
            rng = _stream(self.seed, self.run, i, 2**22 + int(self._samplings[i]))
            self._samplings[i] += 1
            try:
                contacts = self._candidate_contacts_from_anywhere(i, rng)
                break
            except DofscoutError as exc:
                self.reasons[self.names[i]] = str(exc)
        else:
            self.unreachable[i] = True
        if contacts:
            self.reasons.pop(self.names[i], None)
        return self._keep_contacts(i, contacts)

    def _keep_contacts(self, i: int, contacts: list[Any]) -> list[Any]:
        """Object i's contacts cached with their kinds, drags and places (handle pulls added)."""
        contacts, kinds, drags = with_handle_pulls(
            contacts, inward_push=tuple(self.config.actions) != ("push",)
        )
        self._contacts[i] = contacts
        self._contact_kinds[i] = kinds
        self._contact_drags[i] = drags
        self._contact_places[i] = [
            panel_contact(self.world.model, self.world.data, ct, drag=drag)
            for ct, drag in zip(contacts, drags, strict=True)
        ]
        return contacts

    def _candidate_contacts_from_anywhere(self, i: int, rng: np.random.Generator) -> list[Any]:
        """Object i's contacts; if the ball is boxed in where it is, from its home."""
        from dofscout.agents.push import candidate_contacts  # noqa: PLC0415

        def sample() -> list[Any]:
            contacts: list[Any] = candidate_contacts(
                self.world, self.names[i], rng, self.config.contacts, ball=self.ball,
                config=self.push_config,
            )  # fmt: skip
            return contacts

        try:
            return sample()
        except DofscoutError:
            home = np.asarray(self.world.ball_home, dtype=float)
            if np.allclose(self.ball.position, home):
                raise
            # Sampling from home plans nothing; the ball flies home only if acted on.
            here = self.ball.position.copy()
            self.ball.place(home)
            try:
                return sample()
            finally:
                self.ball.place(here)

    def perceive(self, belief: SceneBelief) -> None:
        """Objects with a handle start likelier movable (``handle_prior`` movable counts).

        A handle is made for moving the part it is on, and it can be seen
        before any action. Measured on ``home`` (10 runs × 60 steps of
        ``eig``): without it the sliding patio door, whose first pulls press
        it into its stop or across its slide, looked static after two
        failures and was not tried a third time in 7 of 10 runs. Hand-sized
        objects were given a movable count too (most boxes, cups and knobs
        move): on ``home`` (2 runs × 60 steps) the static faucet, no longer
        believed static from the start, then took 3-5 failed tries, and the
        free cereal box was not touched sooner; it was taken out.

        The room's structure starts likelier static (``structure_prior``
        static counts, :func:`room_structure`): a body that stands from the
        floor to the ceiling is a wall or a built-in, as a robot's map has it.
        """
        objects = [self.world.object(n) for n in self.names]
        walls = room_structure([o.aabb_world for o in objects])
        for i, (obj, structure) in enumerate(zip(objects, walls, strict=True)):
            if obj.handle_geoms:
                belief.object_counts[i, 1] += self.config.handle_prior
            if structure:
                belief.object_counts[i, 0] += self.config.structure_prior

    def candidate_actions(self, belief: SceneBelief) -> ActionSet:
        """Every reachable object's contacts × the configured kinds, with predictions."""
        from dofscout.agents.push import estimate_action_seconds  # noqa: PLC0415

        self._ensure_contraction(belief)
        if self._grippable is None:
            self._grippable = np.array([_grippable(self.world, n) for n in self.names])
        rows: list[tuple[int, int, int, int, int]] = []  # object, kind, family, contact, joint
        seconds: list[float] = []
        # Per row: its record, similar failures, way, reach and stop sds (see _predicted).
        preds: list[tuple[FloatArray, float, float, float, list[float]]] = []
        best_joint = np.argmax(belief.joint_counts[:, :2], axis=1)
        for i in range(len(self.names)):
            if self.unreachable[i]:
                continue
            seen = self._seen(i, int(best_joint[i]))
            stuck_tries = [(n_j, k_j, False) for n_j, k_j in self.tracks[i].stuck]
            contacts = self._object_contacts(i)
            allowed = self._contact_kinds.get(i, [ACTIONS] * len(contacts))
            drags, places = self._contact_flags(i, len(contacts))
            j = int(best_joint[i])
            # Per type, the sd of the limit a stall measures (the object's, not the action's).
            stall_sd = self._stroke_sd(belief, i, seen) if any(self._stroke_modes) else []
            held_s = self._stroke_seconds(belief, i, seen)
            for c, ct in enumerate(contacts):
                est = (
                    1.0
                    if ct is None or self.ball is None  # the robot's: not estimated
                    else estimate_action_seconds(self.world, self.ball, ct, self.push_config)
                )
                for name in self.config.actions:
                    if name not in allowed[c] or (name == "pull" and not self._grippable[i]):
                        continue
                    # What the action predicts, once for its impulse and its stroke.
                    k = ACTION_KINDS.index(name)
                    rec, stk, d, r, blocked_sd = self._predicted(
                        belief, i, ct, name, joint=j, drag=drags[c], place=places[c], seen=seen,
                        stuck_tries=stuck_tries,
                    )  # fmt: skip
                    for held in self._stroke_modes:
                        rows.append((i, k, int(drags[c]), c, j))
                        seconds.append(est + (held_s if held else 0.0))
                        preds.append(
                            (rec, stk, d, r, blocked_sd + (stall_sd if held else [np.inf] * 2))
                        )
        if not rows:
            empty = np.zeros(0)
            none = np.zeros(0, dtype=np.intp)
            return ActionSet(none, none, empty, empty, empty)
        table = np.asarray(rows, dtype=np.intp)
        objects, kinds, families, contact, joint = (table[:, c].copy() for c in range(5))
        record, stuck, direction, reach, stop_sd = (list(col) for col in zip(*preds, strict=True))
        p_move = motion_probability(
            belief, objects, kinds, np.asarray(direction), joint,
            outcomes=np.asarray(record).reshape(-1, 2),
        )  # fmt: skip
        # Where the object rests now, actions like those that just failed fail:
        # each similar failure since its last motion divides the odds.
        p_move = p_move / (1.0 + np.asarray(stuck))
        # A force across the fitted motion keeps little of the odds (:func:`reach_factor`).
        p_move = p_move * np.asarray(reach)
        self._gesture = gesture_of(kinds, families)
        self._p_unweighed = p_move
        p_move = p_move * gesture_efficacy(self._efficacy[objects, self._gesture])
        seen_moving = np.array([bool(self.tracks[i].moving) for i in objects])
        if self.config.no_motion == "count":
            p_move = np.ones_like(p_move)
            weight = np.where(seen_moving, 0.0, 1.0)
        else:
            weight = np.where(seen_moving, 0.0, no_motion_weight(belief, objects, p_move))
        self._contact_index = contact
        self._direction = np.asarray(direction, dtype=float)
        self._joint = joint
        sds = np.asarray(stop_sd, dtype=float).reshape(-1, 4)
        self._stroke = np.isfinite(sds[:, 2:]).any(axis=1)
        return ActionSet(
            objects, kinds, *self._as_carried_out(objects, p_move, weight),
            np.asarray(seconds, dtype=float),
            direction=np.asarray(direction, dtype=float), family=families,
            model_row=objects * len(GESTURES) + self._gesture,
            stop_sd=sds[:, :2], stroke_sd=sds[:, 2:], stall_p=self._stall_p(objects),
            movable=None if self.config.no_motion == "count" else seen_moving,
        )  # fmt: skip

    def _as_carried_out(
        self, objects: NDArray[np.intp], p_move: FloatArray, weight: FloatArray
    ) -> tuple[FloatArray, FloatArray]:
        """The odds of moving and the static weights the strategy weighs (:func:`reach_odds`).

        Both times the odds that the action is carried out; the static
        weight a no-motion adds is kept unscaled for :meth:`_observation`.
        """
        self._static_weight = weight
        done = reach_odds(self._failed_in_a_row[objects])
        return p_move * done, weight * done

    def _learn_contraction(  # noqa: PLR0913 - the action's parts
        self, contraction: ContractionModel, obs: Observation, result: Any, a: int, *, i: int,
        prior_cov: FloatArray, moved: bool, first_motion: bool,
    ) -> None:  # fmt: skip
        """What impulse ``a`` on object ``i`` delivered, for the contraction model.

        A stroke's measurement is predicted on its own (``stroke_sd``); an
        impulse teaches the model what its inference narrowed. A later motion
        read as a one-DOF joint that measured nothing (too few free-motion
        samples, no inference) is a gain of nothing, so that an impulse that
        cannot inform the part stops being predicted to.
        """
        predicted = float(self._direction[a])
        gesture = int(self._gesture[a])
        if obs.theta_joint is not None and obs.theta_cov is not None:
            contraction.observe(
                obs.theta_joint, prior_cov[obs.theta_joint], obs.theta_cov, obj=i,
                direction=result.direction or predicted, gesture=gesture, predicted=predicted,
            )  # fmt: skip
        elif moved and not first_motion and _one_dof_motion(obs):
            j = int(self._joint[a])
            contraction.observe(
                j, prior_cov[j], prior_cov[j], obj=i, direction=result.direction,
                gesture=gesture, predicted=predicted,
            )  # fmt: skip

    def _contact_flags(self, i: int, n: int) -> tuple[list[bool], list[str]]:
        """Per contact of object i's ``n``: whether it is a drag, and its :func:`panel_contact`."""
        return (
            self._contact_drags.get(i, [False] * n),
            self._contact_places.get(i, ["face"] * n),
        )

    def _predicted(
        self, belief: SceneBelief, i: int, contact: Any, name: str, *, joint: int, drag: bool,
        place: str, seen: tuple[float, float], stuck_tries: list[tuple[FloatArray, int, bool]],
    ) -> tuple[FloatArray, float, float, float, list[float]]:  # fmt: skip
        """An action's record, similar failures where it rests, way, reach and blocked stop sd.

        Under the believed joint type ``joint``: the (moved, did not move)
        record before the object's joint is known (:func:`prior_record`), the
        similar failures since its object last
        moved, its sign in the joint coordinate (:meth:`_action_direction`),
        the share of the odds its angle keeps (:meth:`_action_reach`), and per
        type the sd of the limit its no-motion measures (:meth:`_stop_sd`).
        """
        key = record_key(contact, ACTION_KINDS.index(name), self._knob(i))
        record = prior_record(self.tracks[i].tried, contact, *key, drag=drag, place=place)
        stuck = float(contact_record(stuck_tries, *key)[1])
        direction = self._action_direction(i, contact, name, joint)
        reach = self._action_reach(belief, i, contact, name)
        return record, stuck, direction, reach, self._stop_sd(belief, i, joint, direction, seen)

    @property
    def _stroke_modes(self) -> tuple[bool, ...]:
        """Impulse, and stroke where actions may be strokes (:attr:`SceneWorldConfig.strokes`)."""
        on = self.config.strokes and self.ball is not None and self.config.actions != ("push",)
        return (False, True) if on else (False,)

    def _stroke_sd(self, belief: SceneBelief, i: int, seen: tuple[float, float]) -> list[float]:
        """Per joint type, the sd with which a stroke's stall measures the stop it meets.

        As :func:`stalled_at_limit` measures it: a share of the range the
        object was seen in (of the type's learned range where it was seen in
        none), with the sensor's noise over the hold's samples (its metres
        read as radians for a hinge: a lever of about 1 m).
        """
        noise = self.sigma_pos / self._stall_samples(belief, i, seen) ** 0.5
        spans = [max(self._stall_span(belief, i, seen, k), 0.0) for k in range(len(JOINT_TYPES))]
        return [float(np.hypot(STALL_SD_FRACTION * span, noise)) for span in spans]

    def _stall_p(self, objects: NDArray[np.intp]) -> FloatArray:
        """Per object, the chance that a stroke that moves it stalls at a stop: ``stall_p``.

        Laplace's rule over the object's strokes that moved it, starting at
        1: a joint without limits (a PartNet dial) never stalls, and a light
        lever held by friction inside MuJoCo's soft stop rarely does; their
        strokes then promise less and less.
        """
        stalled, ran_out = self._stalls[objects].T
        p: FloatArray = (stalled + 1.0) / (stalled + ran_out + 1.0)
        return p

    def _seen(self, i: int, joint: int) -> tuple[float, float]:
        """The range object i was seen in under joint type ``joint`` ((inf, -inf): never moved)."""
        track = self.tracks[i]
        if not track.moving:
            return (np.inf, -np.inf)
        return seen_range(track.last_fit, track, JOINT_TYPES[joint])

    def _stall_span(self, belief: SceneBelief, i: int, seen: tuple[float, float], k: int) -> float:
        """The range a stroke's stall on object i is measured against: seen, else type k's."""
        if self.tracks[i].moving:
            return float(seen[1] - seen[0])
        return abs(float(belief.theta_mean[i, k, 1] - belief.theta_mean[i, k, 0]))

    def _stall_hold(self, belief: SceneBelief, i: int, seen: tuple[float, float]) -> float:
        """How long a stroke on object i holds its stall [s] (:func:`stall_hold_seconds`)."""
        c = self.push_config
        span = self._stall_span(belief, i, seen, int(np.argmax(belief.joint_counts[i, :2])))
        return stall_hold_seconds(span, self.sigma_pos, c.sensor_rate, c.stall_hold)

    def _stall_samples(self, belief: SceneBelief, i: int, seen: tuple[float, float]) -> float:
        """The samples a stroke's stall on object i averages: its hold's last two thirds."""
        rate = self.push_config.sensor_rate
        return max(1.0, 2.0 / 3.0 * self._stall_hold(belief, i, seen) * rate)

    def _stroke_seconds(self, belief: SceneBelief, i: int, seen: tuple[float, float]) -> float:
        """The agent time a stroke on object i adds to an impulse's, its longer hold included."""
        if not any(self._stroke_modes):
            return STROKE_SECONDS
        return STROKE_SECONDS + self._stall_hold(belief, i, seen) - self.push_config.stall_hold

    def _stop_sd(
        self, belief: SceneBelief, i: int, joint: int, direction: float,
        seen: tuple[float, float],
    ) -> list[float]:  # fmt: skip
        """Per joint type, the sd a no-motion of this action gives its limit (inf: none).

        Only for an object seen moving (a no-motion of one never seen moving
        reads as static, not as a stop), as :meth:`_blocked` measures it.
        """
        out = [np.inf, np.inf]
        if not self.tracks[i].moving or np.sign(direction) in self.tracks[i].stop_sides:
            return out
        span = stop_span(belief, i, joint, direction, seen)
        if span is not None:
            out[joint] = LIMIT_SD_FRACTION * span
        return out

    def _do(self, actions: ActionSet, a: int, rng: np.random.Generator) -> Any:
        i = int(actions.object[a])
        kind = ACTION_KINDS[int(actions.kind[a])]
        contact = self._object_contacts(i)[int(self._contact_index[a])]
        if self.ball is None:  # at the chosen contact, else where it can (robot.fallback says why)
            return self.robot(self.names[i], rng, kind=kind, contact=contact, fallback=True)
        from dofscout.agents.push import act  # noqa: PLC0415

        config = self.push_config
        if self._stroke[a]:
            config = replace(config, stroke=True, stall_hold=self._hold_now)
        return act(
            self.world, self.names[i], rng, config, ball=self.ball, kind=kind,
            contact=contact, on_sample=self.on_sample,
        )  # fmt: skip

    def _do_or_return_home(
        self, actions: ActionSet, a: int, i: int, record: dict[str, Any]
    ) -> tuple[Any, np.random.Generator]:
        """Act; if the ball finds no route from where it is, fly it home and try once more.

        A ball can end up boxed in (under a door it opened, behind a drawer);
        a robot would back out the way it came. Home is above every object,
        so the retry plans from free space. The step's ``note`` says so.

        Returns:
            The interaction and the stream it drew from (the interpretation
            draws on from it).
        """
        rng = self.stream(i)
        try:
            interaction = self._do(actions, a, rng)
            if self.ball is None and self.robot.agent.fallback:
                record["note"] = f"{self.robot.agent.fallback}; it acted at a point of its own"
            return interaction, rng
        except DofscoutError as exc:
            home = np.asarray(self.world.ball_home, dtype=float)
            if self.ball is None or np.allclose(self.ball.position, home):
                raise
            self.ball.place(home)
            mujoco.mj_forward(self.world.model, self.world.data)
            record["note"] = f"the ball flew home and tried again after: {exc}"
            rng = self.stream(i)
            return self._do(actions, a, rng), rng

    def random_push(self, name: str, rng: np.random.Generator) -> Any:
        """The paper's push at a random reachable point of ``name`` (no record, no belief)."""
        if self.ball is None:
            return self.robot(name, rng)
        from dofscout.agents.push import act  # noqa: PLC0415

        return act(self.world, name, rng, self.push_config, ball=self.ball, kind="push")

    def _interpret(self, i: int, interaction: Any, track: ObjectTrack, belief: SceneBelief,
                   rng: np.random.Generator) -> Any:  # fmt: skip
        prior = (belief.theta_mean[i].copy(), belief.theta_cov[i].copy())
        knob = self._knob(i)
        if track.axis_hint is None and knob is not None:
            track.axis_hint = knob[1].copy()  # a turn's sense about it is its direction
        return interpret(
            i, interaction, track, theta_prior=prior, dt=self.dt, sigma_pos=self.sigma_pos,
            sigma_ori=self.sigma_ori, rng=rng, inference_config=self.config.inference,
            free=self.config.free_objects,
        )  # fmt: skip

    def _observation(
        self, obs: Observation, actions: ActionSet, a: int, first_motion: bool = False
    ) -> Observation:
        """The interpretation's observation with the action's evidence weight and kind.

        An object's first motion takes back its earlier no-motions' static
        counts (they were actions that could not move it), except under the
        paper's ``count`` evidence.
        """
        weight = (
            self._static_weight[a] if a < len(self._static_weight) else actions.static_weight[a]
        )
        return replace(
            obs, static_weight=float(weight), action_kind=int(actions.kind[a]),
            retract_no_motion=first_motion and obs.moved and self.config.no_motion == "weighted",
        )  # fmt: skip

    def peek(self, actions: ActionSet, a: int, belief: SceneBelief) -> Observation:
        """The observation action ``a`` would give, simulated from a saved state then restored.

        It draws from the very stream the real action would, so the peeked
        observation is the actual one. Costly (an action and an inference per
        candidate): a reference, not a strategy a robot could run.
        """
        d = self.world.data
        saved = (d.qpos.copy(), d.qvel.copy(), d.mocap_pos.copy(), d.time, d.eq_active.copy())
        ball_state = None if self.ball is None else self.ball.position.copy()
        i = int(actions.object[a])
        rng = self.stream(i)
        try:
            interaction = self._do(actions, a, rng)
            track = copy.deepcopy(self.tracks[i])
            first_motion = not track.moving
            obs = self._interpret(i, interaction, track, belief, rng).observation
            return self._observation(obs, actions, a, first_motion)
        except DofscoutError:
            return Observation(object=i, moved=False, static_weight=0.0)
        finally:
            d.qpos[:], d.qvel[:], d.mocap_pos[:] = saved[0], saved[1], saved[2]
            d.time = saved[3]
            d.eq_active[:] = saved[4]
            if ball_state is not None:
                self.ball.place(ball_state)
            mujoco.mj_forward(self.world.model, d)

    def act(self, actions: ActionSet, a: int, belief: SceneBelief) -> Outcome:
        """Take action ``a``, interpret it, and return the observation and the record."""
        contraction = self._ensure_contraction(belief)
        i = int(actions.object[a])
        kind = ACTION_KINDS[int(actions.kind[a])]
        rng = self.stream(i)
        self.timer.seconds = 0.0
        t0 = time.perf_counter()
        contact = self._object_contacts(i)[int(self._contact_index[a])]
        base = _action_record(actions, a, contact)
        poses = self._object_poses()
        self._hold_now = (  # only a stroke holds a stall; an impulse's is never computed
            self._stall_hold(belief, i, self._seen(i, int(self._joint[a])))
            if self._stroke[a]
            else self.push_config.stall_hold
        )
        try:
            interaction, rng = self._do_or_return_home(actions, a, i, base)
        except DofscoutError as exc:
            self._failed(i, exc)
            return Outcome(Observation(object=i, moved=False, static_weight=0.0), {
                **base, "error": str(exc)})  # fmt: skip
        self._failed_in_a_row[i] = 0
        # The object (maybe) moved, and others with it (a door swung by its
        # knob, a kettle knocked over): their contacts are stale.
        moved = self._moved_since(poses)
        for j in {i, *moved}:
            self._contacts.pop(j, None)
        if moved:
            self._drop_blocked_contacts(moved)
        # A robot's action at a point of its own carries no contact: kept by
        # its kind alone (contact_record counts each as like the next).
        key = record_key(contact, int(actions.kind[a]), self._knob(i))
        give = self._give(i, contact, kind, interaction)
        self._remember_try(i, key, interaction, gave=bool(give[0]))
        push_wall = time.perf_counter() - t0
        prior_cov = belief.theta_cov[i].copy()
        first_motion = not self.tracks[i].moving
        result = self._interpret(i, interaction, self.tracks[i], belief, rng)
        obs = self._observation(result.observation, actions, a, first_motion)
        stroke = bool(self._stroke[a])
        if not first_motion:  # seen moving before: the gesture's efficacy on it
            row = self._efficacy[i, int(self._gesture[a])]
            row[0 if interaction.moved else 1] += 1.0 if interaction.moved else self._p_unweighed[a]
        if stroke and obs.moved:
            self._stalls[i, 0 if result.stall is not None else 1] += 1
        obs = self._stop_observation(
            obs, result, a, belief, give=(give, key), interaction=interaction
        )
        if not stroke:
            self._learn_contraction(
                contraction, obs, result, a, i=i, prior_cov=prior_cov,
                moved=bool(interaction.moved), first_motion=first_motion,
            )  # fmt: skip
        agent_s = float(getattr(interaction, "agent_seconds", np.nan))
        if not np.isfinite(agent_s):
            agent_s = float(interaction.sim_seconds)
        record: dict[str, Any] = {
            **base,
            "moved": bool(interaction.moved),
            "sim_seconds": float(interaction.sim_seconds),
            "agent_seconds": agent_s,
            "wall_plan": self.timer.seconds,
            "wall_push": push_wall - self.timer.seconds,
            "wall_fit": result.fit_seconds,
            "wall_infer": result.infer_seconds,
            "note": "; ".join(n for n in (base.pop("note", ""), result.note) if n),
            "stroke": stroke,
            "stalled": result.stall is not None if stroke else None,
        }
        if result.fit is not None:
            f = result.fit
            record.update(
                fit_type=f.joint_type,
                p_rigid=f.probabilities["rigid"],
                p_prismatic=f.probabilities["prismatic"],
                p_revolute=f.probabilities["revolute"],
                p_free=f.probabilities.get("free"),
                fit_axis=None if f.axis is None else [float(x) for x in f.axis],
            )
        if result.posterior is not None and obs.theta_joint is not None:
            record.update(_theta_record(result, obs.theta_joint))
        return self._outcome(obs, record, interaction, belief)

    def _outcome(
        self, obs: Observation, record: dict[str, Any], interaction: Any, belief: SceneBelief
    ) -> Outcome:
        """The action's outcome, with what it showed of the other objects that moved during it.

        A part coupled to the acted one (two doors on one tendon, a URDF
        mimic joint) or knocked by it moved as the sensor watched: its track
        gains that motion and its belief reads it as any motion (its first
        takes back its earlier no-motions), but as no action on it: no kind
        counted, no contact or force remembered, nothing for the
        contraction model. The record's ``also_moved`` names them. Measured
        on the mjcabinet fixture before it: pulling ``door_b`` opened
        ``door_a`` with it, and only ``door_b`` was credited; ``door_a``
        stayed at its prior until acted on itself.
        """
        others = self._passive_observations(interaction, belief)
        if others:
            record["also_moved"] = [self.names[o.object] for o in others]
        return Outcome(obs, record, others=tuple(others))

    def _passive_observations(self, interaction: Any, belief: SceneBelief) -> list[Observation]:
        """One observation per other object that moved during an action (see :meth:`_outcome`).

        An object that moved by itself (a sprung flap swinging shut, a cup
        settling) during the action is observed alike: the sensor cannot
        tell who moved it, and it did move.
        """
        out = []
        index = {n: k for k, n in enumerate(self.names)}
        for other in getattr(interaction, "others", ()):
            j = index.get(other.object)
            if j is None or not other.moved:
                continue
            track = self.tracks[j]
            first_motion = not track.moving
            track.stuck.clear()  # it rests elsewhere now
            track.stop_sides.clear()
            result = self._interpret(j, other, track, belief, self.stream(j))
            out.append(
                replace(
                    result.observation,
                    static_weight=0.0,
                    action_kind=None,
                    retract_no_motion=first_motion and self.config.no_motion == "weighted",
                )  # fmt: skip
            )
        return out

    def _drop_blocked_contacts(self, moved: list[int]) -> None:
        """Drop the cached contacts whose route the parts that moved (``moved``) now block.

        A contact is drawn once, with a clear route, and kept until its
        object is acted on; a door that swung open since may stand in its
        way. Measured on ``wall-and-door`` (eig, seed 0): the door opened to
        −0.59 rad and the wall's point behind it, drawn at the start, was
        chosen at step 7; the ball found no route from where it was nor from
        home. Only contacts whose approach or descent passes near a moved
        part's geoms are checked again (:func:`~dofscout.agents.push.still_reachable`).
        An object whose every contact is blocked draws new ones when next asked.
        """
        from dofscout.agents.push import still_reachable  # noqa: PLC0415

        if self.ball is None:
            return
        near = _near_parts(self.world, moved, self.ball.altitude, self.push_config)
        for j in list(self._contacts):
            contacts = self._contacts[j]
            clear: dict[tuple[float, ...], bool] = {}
            keep = []
            for k, ct in enumerate(contacts):
                if ct is None or not near(ct):
                    keep.append(k)
                    continue
                key = (*ct.point_world, *ct.normal_world, ct.approach_length(self.push_config))
                if key not in clear:
                    clear[key] = still_reachable(self.world, self.ball, ct, self.push_config)
                if clear[key]:
                    keep.append(k)
            if len(keep) == len(contacts):
                continue
            if not keep:
                self._contacts.pop(j)
                continue
            self._contacts[j] = [contacts[k] for k in keep]
            if j in self._contact_kinds:
                self._contact_kinds[j] = [self._contact_kinds[j][k] for k in keep]
            if j in self._contact_drags:
                self._contact_drags[j] = [self._contact_drags[j][k] for k in keep]
            if j in self._contact_places:
                self._contact_places[j] = [self._contact_places[j][k] for k in keep]

    def _failed(self, i: int, exc: DofscoutError) -> None:
        """Object i's action could not be carried out: new contacts, and unreachable at last.

        Its next actions are predicted less likely to be carried out
        (:func:`reach_odds`) until one is; after :data:`MAX_FAILURES`
        failures in all it counts as unreachable, with the last reason.
        """
        self._contacts.pop(i, None)  # draw new contacts next time
        self.tracks[i].pushes += 1
        self._failures[i] += 1
        self._failed_in_a_row[i] += 1
        if self._failures[i] >= MAX_FAILURES:
            self.unreachable[i] = True
            self.reasons[self.names[i]] = str(exc)

    def _stop_observation(
        self, obs: Observation, result: Any, a: int, belief: SceneBelief, *,
        give: tuple[tuple[float, float], tuple[FloatArray, int]], interaction: Any,
    ) -> Observation:  # fmt: skip
        """A blocked action's, a knob's give's or a stalled stroke's observation as its stop.

        ``give`` is :meth:`_give`'s answer for the action and its record key;
        ``interaction`` what the sensor saw of the action.
        """
        if obs.blocked:
            return self._blocked(obs, a, belief, interaction)
        if give[0][0]:
            return self._gave(obs, *give, belief)
        if result.stall is None:
            return obs
        track = self.tracks[obs.object]
        obs = stalled_at_limit(
            obs, belief, result.stall, result.direction, STALL_SD_FRACTION,
            seen=seen_range(track.last_fit, track, JOINT_TYPES[result.stall[0]]),
        )  # fmt: skip
        if obs.theta_joint is not None:
            track.stop_measured(result.direction)
        return obs

    def _give(self, i: int, contact: Any, kind: str, interaction: Any) -> tuple[float, float]:
        """:func:`knob_give` of a turn of object i's knob that moved it, else (0, 0)."""
        knob = self._knob(i)
        if not interaction.moved or knob is None or not is_knob_turn(contact, kind, knob):
            return 0.0, 0.0
        return knob_give(interaction, knob[1], self.sigma_ori)

    def _gave(
        self, obs: Observation, give: tuple[float, float], key: tuple[FloatArray, int],
        belief: SceneBelief,
    ) -> Observation:  # fmt: skip
        """A knob's turn that gave into a stop (:func:`knob_give`) as a measurement of that stop.

        The stop on the turn's side lies where the knob came to rest, within
        the sensor's noise over the rest samples and a tenth of the give (the
        soft limit springs the knob back about as far as it pressed in); the
        free motion after the give (a spring-back) informs no friction. The
        axis hint orients the fitted revolute coordinate with the knob's own
        axis, so the turn's sense is its sign.
        """
        revolute = JOINT_TYPES.index("revolute")
        track = self.tracks[obs.object]
        track.stuck.append(key)  # where it rests, that turn fails
        if track.last_fit is None or not track.moving or not obs.moved:
            return obs
        # Where it rests in the revolute coordinate, whatever type the small
        # give was fitted as (a knob turns: a give of 0.08 rad may fit rigid).
        last = track.moving[-1]
        try:
            rest = track.coordinates(
                track.last_fit, last.p_world[-REST_SAMPLES:], last.quat_world[-REST_SAMPLES:],
                "revolute",
            )  # fmt: skip
        except DofscoutError:
            return obs
        rest = rest[np.isfinite(rest)]
        if not rest.size:
            return obs
        sense, excursion = give
        sd = float(np.hypot(self.sigma_ori / np.sqrt(REST_SAMPLES), 0.1 * excursion))
        out = limit_measurement(
            replace(obs, theta_is_posterior=False), belief, revolute, sense,
            q=float(np.median(rest)), sd=max(sd, 1e-6),
        )  # fmt: skip
        track.stop_measured(sense)
        return out

    def _resting(self, i: int, interaction: Any, joint: int) -> tuple[float, float] | None:
        """Where object i's joint rested through a blocked action, and that mean's noise sd.

        The mean coordinate, under the object's last fit, of every sample of
        the action and of those watched before it (none of which moved
        beyond the sensor's noise), its sd their spread over the root of
        their number; ``None`` without a fit or with fewer than three samples.
        """
        track = self.tracks[i]
        if track.last_fit is None:
            return None
        p, quat = interaction.p_world, interaction.quat_world
        if interaction.p_before is not None and interaction.quat_before is not None:
            p = np.concatenate([interaction.p_before, p])
            quat = np.concatenate([interaction.quat_before, quat])
        try:
            q = track.coordinates(track.last_fit, p, quat, JOINT_TYPES[joint])
        except DofscoutError:
            return None
        q = q[np.isfinite(q)]
        if q.size < 3:
            return None
        return float(np.mean(q)), float(np.std(q, ddof=1) / np.sqrt(q.size))

    def _blocked(
        self, obs: Observation, a: int, belief: SceneBelief, interaction: Any
    ) -> Observation:
        """A blocked action ``a`` as a measurement of the stop it pressed into, if any."""
        joint = int(self._joint[a])
        track = self.tracks[obs.object]
        direction = float(self._direction[a])
        if np.sign(direction) in track.stop_sides:
            return obs  # that stop is measured where the joint rests (ObjectTrack.stop_sides)
        out = blocked_at_limit(
            obs, belief, joint, direction, LIMIT_SD_FRACTION,
            seen=seen_range(track.last_fit, track, JOINT_TYPES[joint]),
            rest=self._resting(obs.object, interaction, joint),
        )  # fmt: skip
        if out.theta_joint is not None:
            track.stop_measured(direction)
        return out

    def _ensure_contraction(self, belief: SceneBelief) -> ContractionModel:
        if self.contraction is None:
            self.contraction = ContractionModel(
                np.diag(np.asarray(belief.config.theta_sd) ** 2), n_objects=len(self.names),
                gestures=len(GESTURES),
            )  # fmt: skip
        return self.contraction

    def measurement_model(self) -> MeasurementModel:
        """The parameter contraction the dynamics inference delivered so far."""
        if self.contraction is None:
            return MeasurementModel()
        return self.contraction.model()

    def score(self, belief: SceneBelief) -> Score:
        """The belief against the scene's ground truth, its limits less the soft-limit shift."""
        acc = evaluate(belief, self.world.truth, self.tracks, limit_law=self._limit_law)
        return Score(
            type_accuracy=acc["type_accuracy"],
            dof_identified=int(acc["dof_identified"]),
            dof_total=len(acc["objects"]),
            limit_error=acc["limit_error"],
            axis_error_deg=acc["axis_error_deg"],
            objects=tuple(acc["objects"]),
            dof_identified_raw=int(acc["dof_identified_raw"]),
        )

    def close(self) -> None:
        """Nothing to release (the world is garbage-collected)."""
