"""The few value types shared across layers.

An :class:`Interaction` is what a push in the physical world returns (raw,
noisy poses); an :class:`Observation` is the one thing the belief consumes,
whether it came from the toy world or from the whole physical pipeline.
"""

from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

__all__ = [
    "ACTION_KINDS",
    "JOINT_TYPES",
    "OBJECT_TYPES",
    "THETA_NAMES",
    "Interaction",
    "Observation",
]

#: Object types, in the order used by every array in the belief.
OBJECT_TYPES: tuple[str, str] = ("static", "movable")
#: Joint types given "movable" that have parameters θ, in the order used by
#: every θ array in the belief.
JOINT_TYPES: tuple[str, str] = ("revolute", "prismatic")
#: Every type of motion given "movable": the joint types, then ``free`` (a
#: body that moves but that no one-DOF joint explains, e.g. a kettle slid
#: across a counter), which has no θ: its parameters are nil.
MOTION_TYPES: tuple[str, str, str] = ("revolute", "prismatic", "free")
#: Kinds of action: ``touch`` (the toy world's abstract interaction), ``push``
#: (a force into the surface) and ``pull`` (a grip at the surface, pulled away).
ACTION_KINDS: tuple[str, str, str] = ("touch", "push", "pull")
#: Joint parameters of each joint type: lower limit, upper limit [rad or m],
#: friction (deceleration per unit speed, see ``dofscout.dynamics``).
THETA_NAMES: tuple[str, str, str] = ("lower", "upper", "friction")

FloatArray = NDArray[np.float64]


@dataclass(frozen=True)
class Observation:
    """The outcome of one interaction with one object, as the belief reads it.

    Attributes:
        object: index of the object in the scene belief.
        moved: whether the object was seen to move.
        joint_evidence: shape (2,) or (3,), non-negative weights over
            :data:`MOTION_TYPES` (a missing ``free`` weight is 0) added to the
            joint-type pseudo-counts; a one-hot vector counts one observation
            of that type. Ignored when ``moved`` is false.
        theta_joint: index into :data:`JOINT_TYPES` of the joint whose
            parameters were measured, or ``None`` when nothing was measured.
        theta_mean: shape (3,), the measurement (or posterior mean) of
            (lower, upper, friction).
        theta_cov: shape (3, 3), its covariance.
        theta_is_posterior: if true, ``theta_mean``/``theta_cov`` are a full
            posterior computed with the belief's current θ as prior and replace
            it; otherwise they are a measurement fused by a conjugate update.
        blocked: the object did not move although it was seen moving before:
            in a rigid-body world whose properties do not change, that is a
            joint held at its limit (or by friction), not evidence of a
            static object, so the belief leaves every distribution as it is.
        static_weight: the static pseudo-count a no-motion adds: one in the
            paper; in the physical loop the probability that the no-motion
            was a reading of "static" rather than an action that could not
            move the object (a push into a closed door says little, a pull
            on it much).
        action_kind: index into :data:`ACTION_KINDS` of the action taken, or
            ``None``: the belief counts each kind's motions and no-motions.
        joint_q: the object's joint coordinate where the action left it (in
            the belief's θ coordinate), or ``None`` when unknown.
        retract_no_motion: with ``moved``: take back the static counts the
            object's earlier weighted no-motions added — in a rigid-body
            world a motion proves the object movable, so those were actions
            that could not move it, not readings of "static".
        theta_restitution: with ``theta_joint``, the restitution at the
            limits that the dynamics posterior learned θ with (in (0, 1]; 1
            the elastic model): a friction learned with e < 1 carries no
            bounce loss, which the export's correction reads
            (:func:`~dofscout.export.calibrate.corrected_joint`).
        recount_joint: with ``moved``: ``joint_evidence`` is a fit of the
            object's whole track that no one-DOF joint explains (a free
            body), which refutes the one-DOF readings of its earlier motions
            (a spoon lifted by one end first turns about that end, as a hinge
            would). Every motion of the object then counts with this
            evidence, in place of what each added.
    """

    object: int
    moved: bool
    joint_evidence: FloatArray = field(default_factory=lambda: np.zeros(2))
    theta_joint: int | None = None
    theta_mean: FloatArray | None = None
    theta_cov: FloatArray | None = None
    theta_is_posterior: bool = False
    blocked: bool = False
    static_weight: float = 1.0
    action_kind: int | None = None
    joint_q: float | None = None
    retract_no_motion: bool = False
    theta_restitution: float = 1.0
    recount_joint: bool = False


@dataclass(frozen=True)
class Interaction:
    """What the agent observed of one action (push or pull) on one object.

    Attributes:
        object: the pushed object's name.
        t: shape (n,), sample times [s] from first contact.
        p_world: shape (n, 3), observed (noisy) positions of the object's
            body frame in the world [m].
        quat_world: shape (n, 4), observed orientations, scalar last
            (x, y, z, w).
        moved: whether the observed trajectory shows motion beyond noise.
        contact_world: shape (3,), the contact point [m].
        force_world: shape (3,), the applied force [N].
        push_duration: how long the force was applied [s].
        sim_seconds: simulated time of the whole action (travel and push) [s].
        q_true: shape (n,), the true joint coordinate at the sample times, for
            evaluation only; ``None`` for a static or compound object.
        kind: the action, ``"push"`` or ``"pull"``.
        agent_seconds: the agent's simulated time of the action: travel,
            action and observation [s]; NaN when not known.
        contact_geom: id of the MuJoCo geom acted on; -1 when not known.
        stroke: whether the action was held until the part stalled
            (:attr:`~dofscout.agents.push.PushConfig.stroke`), not an impulse.
        stalled_from: for a stroke that moved the part and then stalled under
            the force (at a stop), when the stall began [s]; the stroke ended
            at ``push_duration``. ``None`` otherwise.
        p_before: shape (m, 3), observed positions of the object at rest
            before first contact (the sensor watched it while the agent
            approached), or ``None``: their mean is where it started.
        quat_before: shape (m, 4), the orientations of those samples, scalar
            last, or ``None``.
        others: what the sensor saw of the other objects that moved during
            the action (a door coupled to the acted one by a tendon or a
            URDF mimic joint, a cup knocked over), one interaction each, at
            the same sample times; empty when none did.
        passive: whether this is such an other object's interaction: it was
            not acted on (no contact, no force), it moved with the one that was.
    """

    object: str
    t: FloatArray
    p_world: FloatArray
    quat_world: FloatArray
    moved: bool
    contact_world: FloatArray
    force_world: FloatArray
    push_duration: float
    sim_seconds: float
    q_true: FloatArray | None = None
    kind: str = "push"
    agent_seconds: float = float("nan")
    contact_geom: int = -1
    stroke: bool = False
    stalled_from: float | None = None
    p_before: FloatArray | None = None
    quat_before: FloatArray | None = None
    others: tuple["Interaction", ...] = ()
    passive: bool = False
