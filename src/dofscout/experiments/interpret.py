"""From what a push showed to what the belief reads: articulation fit, then dynamics.

Every push of one object is interpreted in one shared joint coordinate: the
articulation model is fitted to all of the object's moving trajectories seen
so far (the first pose of the first one is q = 0), and the direction of the
axis is held to the first fit's (``axis_hint``), so that the limits learned
from one push are comparable with the next. The joint-type evidence added to
the belief is the fit's probabilities of revolute, prismatic and free,
renormalised over the three: soft counts, so that an ambiguous fit (a door
pushed by a few degrees looks almost like a line) does not count as a
certain observation; for a clear fit they are one-hot in effect. A one-DOF
fit that leaves a share of the object's poses unexplained (its outliers)
gives that share to free (:func:`unexplained_share`): a joint moves its part
along one path every time. A body read as free (it moves, but no one-DOF
joint explains it) has no joint coordinate and no θ: its observation carries
the type evidence alone.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

from dofscout.dynamics import DynamicsPosterior, GaussianPrior, InferenceConfig, infer
from dofscout.errors import DofscoutError
from dofscout.observation import JOINT_TYPES, MOTION_TYPES, Interaction, Observation
from dofscout.perception import ArticulationFit, FitConfig, fit

__all__ = [
    "Interpretation",
    "ObjectTrack",
    "constrain_limits",
    "interpret",
    "motion_evidence",
    "unexplained_share",
    "seen_range",
    "widen_conflicts",
]

FloatArray = NDArray[np.float64]
#: The last samples of a push, at rest, whose median is where the joint rests.
REST_SAMPLES = 5
#: Fewest free-motion samples worth a dynamics inference.
MIN_FREE_SAMPLES = 5
#: A limit posterior more than this many sds on the wrong side of where the
#: joint was seen is a contradiction, not a measurement (see :func:`constrain_limits`).
CONTRADICTION_SDS = 3.0
#: A limit posterior this many combined sds from its prior contradicts it
#: (see :func:`widen_conflicts`).
CONFLICT_SDS = 6.0


def _noise_sd(q: FloatArray) -> float:
    """The noise sd of a smooth series, from the MAD of its second differences."""
    d2 = np.diff(q[np.isfinite(q)], 2)
    if d2.size < 3:
        return 0.0
    return float(1.4826 * np.median(np.abs(d2 - np.median(d2))) / np.sqrt(6.0))


def constrain_limits(
    mean: FloatArray, cov: FloatArray, q_lo: float, q_hi: float, prior_sd: FloatArray
) -> tuple[FloatArray, FloatArray, bool]:
    """θ's posterior under what the joint did: lower ≤ q_lo and upper ≥ q_hi.

    The joint was seen at every q in [q_lo, q_hi] (the whole action, grip
    and free motion, of every push), so its limits lie outside that range.
    The dynamics inference sees only the free motion after the force, and
    may put a limit inside (measured: a damped kitchen door pulled open from
    its closed stop at 0 had its lower limit inferred at 1.335 ± 0.029 rad
    from the swing near its open stop). Each limit's marginal is truncated
    to its side of the bound (the moments of a truncated Gaussian, its
    correlations scaled with its sd); one that lies more than
    :data:`CONTRADICTION_SDS` sds on the wrong side was not measured at all,
    and becomes the belief's prior spread on the right side of the bound.

    Returns:
        The mean (3,), the covariance (3, 3), and whether a limit was reset.
    """
    from scipy.stats import norm  # noqa: PLC0415

    mean, cov = mean.copy(), cov.copy()
    reset = False
    for k, bound, side in ((0, q_lo, -1.0), (1, q_hi, 1.0)):
        if not np.isfinite(bound):
            continue
        sd = float(np.sqrt(max(cov[k, k], 1e-18)))
        # z: how far the bound lies inside the allowed side, in sds.
        z = side * (float(mean[k]) - bound) / sd
        if z >= CONTRADICTION_SDS:
            continue
        if z <= -CONTRADICTION_SDS:
            s0 = float(prior_sd[k])
            new_mean, new_sd = bound + side * s0 * np.sqrt(2.0 / np.pi), s0 * np.sqrt(1 - 2 / np.pi)
            cov[k, :] = 0.0
            cov[:, k] = 0.0
            reset = True
        else:
            # A Gaussian truncated to side·(x − bound) ≥ 0: a = −z in sds.
            a = -z
            lam = float(norm.pdf(a) / max(norm.sf(a), 1e-300))
            new_mean = float(mean[k]) + side * sd * lam
            new_sd = sd * float(np.sqrt(max(1.0 + a * lam - lam * lam, 1e-6)))
            cov[k, :] *= new_sd / sd
            cov[:, k] *= new_sd / sd
        mean[k] = new_mean
        cov[k, k] = new_sd**2
    return mean, cov, reset


def widen_conflicts(
    mean: FloatArray, cov: FloatArray, prior_mean: FloatArray, prior_cov: FloatArray
) -> tuple[FloatArray, FloatArray, bool]:
    """θ's posterior with each limit that contradicts its prior widened to cover both.

    The posterior of one push is the prior times that push's likelihood; a
    limit more than :data:`CONFLICT_SDS` combined sds from its prior's mean
    says that one of them rests on a series the point-mass model does not
    follow, and neither can be told from the other here. The limit's
    marginal becomes the mixture of the two, half each (its mean halfway, its
    variance the larger one plus the squared half-gap), uncorrelated with the
    rest. Measured on ``home``: a door identified from its first pull (upper
    limit 1.575 ± 0.003 rad, truth 1.55) was pushed again and the inference
    returned 1.710 ± 0.001, 45 sds from the prior it was given.

    Returns:
        The mean (3,), the covariance (3, 3), and whether a limit was widened.
    """
    mean, cov = mean.copy(), cov.copy()
    widened = False
    for j in (0, 1):
        var = float(cov[j, j]) + float(prior_cov[j, j])
        gap = float(mean[j]) - float(prior_mean[j])
        if gap * gap <= CONFLICT_SDS**2 * var:
            continue
        widened = True
        big = max(float(cov[j, j]), float(prior_cov[j, j]))
        mean[j] = float(prior_mean[j]) + 0.5 * gap
        cov[j, :] = 0.0
        cov[:, j] = 0.0
        cov[j, j] = big + 0.25 * gap * gap
    return mean, cov, widened


def motion_evidence(probabilities: dict[str, float], *, free: bool = True) -> FloatArray:
    """The fit's P(revolute), P(prismatic) (and P(free)) renormalised over them.

    Shape (3,) with ``free``, else (2,) (a belief without the free type). A
    fit without a free model gives P(free) = 0; uniform when none has any
    probability.
    """
    types = MOTION_TYPES if free else JOINT_TYPES
    p = np.array([float(probabilities.get(t, 0.0)) for t in types])
    s = float(p.sum())
    out: FloatArray = p / s if s > 0.0 else np.full(len(types), 1.0 / len(types))
    return out


#: The least outlier ratio of a one-DOF fit that counts as poses no joint explains.
UNEXPLAINED_MIN = 0.5


def unexplained_share(art: ArticulationFit) -> float:
    """The share of an object's poses its one-DOF fit leaves unexplained (0 for other fits).

    The chosen model's EM outlier ratio γ. The fit runs over every pose of
    every push of the object, and a one-DOF joint that explains only some of
    them (the rest called outliers) is no joint of the object: a joint moves
    its part along one path every time. The motion's evidence is shared out,
    (1 − γ) to the fit's types and γ to free, where γ is at least
    :data:`UNEXPLAINED_MIN` (fewer outliers are the sensor's and the
    contact's: the kitchen fixture's doors had γ 0.05–0.21 on their first
    19–25 poses, 0 after). Measured on ``home`` (seed 0,
    run 4): the doors', drawers' and lever's fits had γ = 0.00 at every push;
    the kettle's revolute fits (a free body tipped about an edge of its base)
    γ = 0.73–0.96, and each counted whole: the kettle's type went from free
    to revolute and back three times in 60 steps, and the run ended one
    object short of identified.
    """
    if art.joint_type not in JOINT_TYPES:
        return 0.0
    gamma = float(art.outlier_ratio)
    if not gamma >= UNEXPLAINED_MIN:  # NaN too
        return 0.0
    return min(gamma, 1.0)


@dataclass
class ObjectTrack:
    """Everything observed of one object so far (mutable, owned by the loop)."""

    moving: list[Interaction] = field(default_factory=list)
    pushes: int = 0
    axis_hint: FloatArray | None = None
    q_true_ref: float | None = None
    last_fit: ArticulationFit | None = None
    #: Every action's (contact normal (3,), kind index, moved) before the
    #: object was first seen moving: where its joint's geometry is unknown,
    #: these say which contacts and kinds fail.
    tried: list[tuple[FloatArray, int, bool]] = field(default_factory=list)
    #: The (contact normal, kind) of every action that did not move the
    #: object since it last moved: where it rests now, those fail.
    stuck: list[tuple[FloatArray, int]] = field(default_factory=list)
    #: The sides (+1 upper, −1 lower) whose stop a blocked action measured
    #: since the object last moved: a second blocked action there, with the
    #: joint resting where it was, measures the same stop again and is no
    #: new evidence of it.
    stop_sides: set[float] = field(default_factory=set)
    #: The sides (+1 upper, −1 lower) whose limit a joint at rest measured
    #: (a stroke's stall, a blocked action) at least once: no bounce beyond
    #: the stop is in those (:func:`~dofscout.experiments.accuracy.mechanism_limits`).
    rest_sides: set[float] = field(default_factory=set)
    #: The poses (positions (m, 3), orientations (m, 4)) watched at rest
    #: before the object first moved, or ``None``: their mean is the zero of
    #: its joint coordinate (:meth:`coordinates`).
    start: tuple[FloatArray, FloatArray] | None = None
    #: The last :meth:`zero` asked for: (fit, joint type, zero). Every
    #: candidate action's seen range projects each push under the same fit.
    _zero: tuple[ArticulationFit, str, float] | None = field(default=None, repr=False)

    def add_motion(self, interaction: Interaction) -> None:
        """Keep a moving action; the first one's start is the coordinate's zero."""
        if self.q_true_ref is None and interaction.q_true is not None and interaction.q_true.size:
            self.q_true_ref = float(interaction.q_true[0])
        before = (interaction.p_before, interaction.quat_before)
        if not self.moving and before[0] is not None and before[1] is not None:
            self.start = (before[0], before[1])
        self.moving.append(interaction)

    def coordinates(
        self, art: ArticulationFit, p: FloatArray, quat: FloatArray, joint: str
    ) -> FloatArray:
        """Poses' joint coordinate under ``art``'s ``joint`` model, zero where the object started.

        The fit's own zero is the first pose of the first motion, a single
        sample whose noise would shift every learned limit alike (a 1 cm
        burner's by the sensor's 2 mm); the mean of the poses watched before
        that motion (:attr:`start`) takes its place where there are some.
        """
        q = art.project(p, quat, joint_type=joint)
        return q - self.zero(art, joint)

    def zero(self, art: ArticulationFit, joint: str) -> float:
        """Where the object rested before it first moved, in ``art``'s coordinate (0 if unknown)."""
        if self.start is None or not len(self.start[0]):
            return 0.0
        if self._zero is not None and self._zero[0] is art and self._zero[1] == joint:
            return self._zero[2]
        try:
            q0 = art.project(*self.start, joint_type=joint)
        except DofscoutError:
            return 0.0
        q0 = q0[np.isfinite(q0)]
        zero = float(np.mean(q0)) if q0.size else 0.0
        self._zero = (art, joint, zero)
        return zero

    def stop_measured(self, direction: float) -> None:
        """Note that the stop on ``direction``'s side was measured where the joint rests."""
        side = float(np.sign(direction))
        self.stop_sides.add(side)
        self.rest_sides.add(side)


@dataclass(frozen=True)
class Interpretation:
    """One push, interpreted.

    Attributes:
        observation: what the belief reads.
        fit: the articulation fit over all moving trajectories, or ``None``.
        posterior: the dynamics posterior, or ``None``.
        fit_seconds: wall time of the articulation fit [s].
        infer_seconds: wall time of the dynamics inference [s].
        note: why parameters were not measured, if they were not.
        direction: which stop the motion went towards in the joint
            coordinate (+1 upper, −1 lower, 0 unknown): the farther end of
            the push's path from where it started.
        stall: for a stroke that moved the joint and stalled under the force
            (at a stop), the joint type's index, the joint coordinate where
            it stalled (the mean over the stall's hold) and that mean's
            sensor-noise sd; ``None`` otherwise.
    """

    observation: Observation
    fit: ArticulationFit | None = None
    posterior: DynamicsPosterior | None = None
    fit_seconds: float = 0.0
    infer_seconds: float = 0.0
    note: str = ""
    direction: float = 0.0
    stall: tuple[int, float, float] | None = None


def interpret(  # noqa: PLR0911 — one exit per reason θ was not measured
    index: int,
    interaction: Interaction,
    track: ObjectTrack,
    *,
    theta_prior: tuple[FloatArray, FloatArray],
    dt: float,
    sigma_pos: float,
    sigma_ori: float,
    rng: np.random.Generator,
    fit_config: FitConfig | None = None,
    inference_config: InferenceConfig | None = None,
    free: bool = True,
) -> Interpretation:
    """Interpret one push of object ``index``; updates ``track``.

    Args:
        index: the object's index in the belief.
        interaction: the push's observed trajectory.
        track: the object's history (appended to).
        theta_prior: the belief's (mean (2, 3), cov (2, 3, 3)) of θ per joint
            type: the prior of the dynamics inference.
        dt: the sensor period [s].
        sigma_pos: position noise of the sensor [m].
        sigma_ori: orientation noise of the sensor [rad].
        rng: randomness of the fit and of the sampler.
        fit_config: articulation estimator settings.
        inference_config: sampler settings.
        free: whether the belief holds the free type (its evidence then has
            three weights, else two).
    """
    import time  # noqa: PLC0415

    track.pushes += 1
    if not interaction.moved:
        if track.moving:  # it moved before: held at a limit, not static
            return Interpretation(
                Observation(object=index, moved=False, blocked=True),
                note="blocked: no motion, but the object moved before",
            )
        return Interpretation(Observation(object=index, moved=False))
    track.add_motion(interaction)
    p = np.concatenate([i.p_world for i in track.moving])
    quat = np.concatenate([i.quat_world for i in track.moving])
    start = time.perf_counter()
    art = fit(
        p, quat, sigma_pos=sigma_pos, sigma_ori=sigma_ori, rng=rng, config=fit_config,
        reference=0, axis_hint=track.axis_hint,
    )  # fmt: skip
    fit_seconds = time.perf_counter() - start
    track.last_fit = art
    if track.axis_hint is None and art.axis is not None:
        track.axis_hint = np.array(art.axis)
    evidence = motion_evidence(art.probabilities, free=free)
    unexplained = unexplained_share(art) if free else 0.0
    if unexplained > 0.0:
        evidence = (1.0 - unexplained) * evidence + unexplained * np.eye(len(MOTION_TYPES))[-1]
    k = int(np.argmax(evidence))
    if free and MOTION_TYPES[k] == "free":
        note = "free: no one-DOF joint explains the motion"
        if art.joint_type in JOINT_TYPES:
            note = f"free: the {art.joint_type} fit explains {1.0 - unexplained:.0%} of the poses"
        # The fit is of the whole track: no one-DOF joint explains the earlier
        # motions either, whatever their own fits said.
        recount = len(track.moving) > 1
        return Interpretation(
            Observation(object=index, moved=True, joint_evidence=evidence, recount_joint=recount),
            fit=art, fit_seconds=fit_seconds, note=note,
        )  # fmt: skip
    after = interaction.t >= interaction.push_duration - 1e-9  # the free motion
    try:
        q_all = track.coordinates(art, interaction.p_world, interaction.quat_world, JOINT_TYPES[k])
    except DofscoutError as exc:
        return Interpretation(
            Observation(object=index, moved=True, joint_evidence=evidence),
            fit=art, fit_seconds=fit_seconds, note=f"no projection: {exc}",
        )  # fmt: skip
    q = q_all[after]
    direction = _motion_direction(q_all)
    finite = q[np.isfinite(q)]
    # Where the joint came to rest: the median of the last samples, at rest
    # (one sample alone carries the sensor's whole noise into the limit a
    # blocked action then measures there).
    q_rest = _rest_q(q)
    if interaction.passive:
        # It moved with another object (a coupled door, a latch's door): its
        # motion after the force is the coupled system's, not the point-mass
        # model's of this part alone (the partner's inertia, friction and
        # spring in it); what it shows is its type and the range it was seen in.
        return Interpretation(
            Observation(object=index, moved=True, joint_evidence=evidence, joint_q=q_rest),
            fit=art, fit_seconds=fit_seconds, direction=direction,
            note="moved with another object: no dynamics of its own",
        )  # fmt: skip
    if interaction.stroke:
        # A stroke drives the joint at a capped speed until it stalls: no
        # free slide of the point-mass model to infer friction from, but a
        # stall under the force is a stop (see PushConfig.stroke).
        stall = _stop_stall(interaction, q_all, direction, _rest_range(art, track, JOINT_TYPES[k]))
        return Interpretation(
            Observation(object=index, moved=True, joint_evidence=evidence, joint_q=q_rest),
            fit=art, fit_seconds=fit_seconds, direction=direction,
            stall=None if stall is None else (k, *stall),
            note=f"stroke: {'stalled' if stall is not None else 'did not stall'} at a stop",
        )  # fmt: skip
    if finite.size < MIN_FREE_SAMPLES:
        return Interpretation(
            Observation(object=index, moved=True, joint_evidence=evidence, joint_q=q_rest),
            fit=art, fit_seconds=fit_seconds, note="too few free-motion samples",
        )  # fmt: skip
    mean, cov = theta_prior
    start = time.perf_counter()
    try:
        post = infer(
            q, dt, prior=GaussianPrior(mean=mean[k].copy(), cov=cov[k].copy()), rng=rng,
            config=inference_config,
        )  # fmt: skip
    except DofscoutError as exc:
        return Interpretation(
            Observation(object=index, moved=True, joint_evidence=evidence, joint_q=q_rest),
            fit=art, fit_seconds=fit_seconds, note=f"no inference: {exc}",
            infer_seconds=time.perf_counter() - start,
        )  # fmt: skip
    infer_seconds = time.perf_counter() - start
    theta_mean, theta_cov, note = _within_seen_range(
        art, track, JOINT_TYPES[k], post.mean, post.as_prior().cov,
        prior_sd=np.sqrt(np.diag(cov[k])),
    )  # fmt: skip
    theta_mean, theta_cov, conflict = widen_conflicts(theta_mean, theta_cov, mean[k], cov[k])
    if conflict:
        widened = "a limit far from its prior was widened to cover both"
        note = "; ".join(n for n in (note, widened) if n)
    obs = Observation(
        object=index,
        moved=True,
        joint_evidence=evidence,
        theta_joint=k,
        theta_mean=theta_mean,
        theta_cov=theta_cov,
        theta_is_posterior=True,
        joint_q=q_rest,
        theta_restitution=float(post.restitution),
    )
    return Interpretation(
        obs, art, post, fit_seconds, infer_seconds, note=note, direction=direction
    )


def _stall_q(interaction: Interaction, q: FloatArray) -> tuple[float, float] | None:
    """Where a stroke's joint stalled and that mean's noise sd, or ``None`` if it did not.

    The mean of the coordinate over the stall's hold (the part rests on the
    stop at an eased force), its sd the track's noise over the root of the
    samples averaged.
    """
    if interaction.stalled_from is None:
        return None
    t = interaction.t
    hold = (t >= interaction.stalled_from - 1e-9) & (t <= interaction.push_duration + 1e-9)
    held = q[hold & np.isfinite(q)]
    if held.size == 0:  # the hold fell between two samples: the one just after it
        after = np.flatnonzero((t >= interaction.stalled_from - 1e-9) & np.isfinite(q))
        if after.size == 0:
            return None
        held = q[after[:1]]
    return float(np.mean(held)), _noise_sd(q) / np.sqrt(held.size)


#: How far inside the range of places the part rested at before a stroke's
#: stall may lie, as a share of that range, and still be read as a stop.
STALL_INSIDE_FRACTION = 0.02


def _rest_range(art: ArticulationFit, track: ObjectTrack, joint: str) -> tuple[float, float, float]:
    """Where the object rested before its last motion: (lo, hi) of those places, and their sd.

    Its start (the zero of the coordinate, watched at rest) and where each
    earlier motion left it (the median of its last :data:`REST_SAMPLES`), in
    the coordinate of ``joint``: places it rested at under no force, so that
    no stop lies between them (the poses of a push do not count: a part
    pressed into MuJoCo's soft stop goes beyond it).
    """
    rests, noise = [0.0], 0.0
    for q in _track_coordinates(art, track, joint)[:-1]:
        rest = _rest_q(q)
        if rest is not None:
            rests.append(rest)
            noise = max(noise, _noise_sd(q))
    return min(rests), max(rests), noise / np.sqrt(REST_SAMPLES)


def _rest_q(q: FloatArray) -> float | None:
    """Where a path came to rest: the median of its last :data:`REST_SAMPLES` finite samples."""
    finite = q[np.isfinite(q)]
    return float(np.median(finite[-REST_SAMPLES:])) if finite.size else None


def _stop_stall(
    interaction: Interaction, q: FloatArray, direction: float, rested: tuple[float, float, float]
) -> tuple[float, float] | None:
    """:func:`_stall_q`, unless the part rested beyond it before, the way the stroke went.

    Such a stall was no stop: the force turned across the part's path as it
    swung (a fixed pull on a lever's arc), or friction held it (``rested``:
    :func:`_rest_range` before this motion). On ``home`` a tap lever
    (0–0.8 rad) that started at 0 was stroked down, stalled at 0.144, and
    that was learned as its lower stop.
    """
    stall = _stall_q(interaction, q)
    lo, hi, rest_sd = rested
    if stall is None or direction == 0.0 or not hi > lo:
        return stall
    tol = STALL_INSIDE_FRACTION * (hi - lo) + SEEN_RANGE_NOISE_SDS * float(
        np.hypot(stall[1], rest_sd)
    )
    beyond = stall[0] > lo + tol if direction < 0 else stall[0] < hi - tol
    return None if beyond else stall


def _motion_direction(q: FloatArray) -> float:
    """+1 where the path went farther up than down from its first pose, −1 the reverse, else 0."""
    finite = q[np.isfinite(q)]
    if finite.size < 2:
        return 0.0
    up, down = float(finite.max() - finite[0]), float(finite[0] - finite.min())
    return float(np.sign(up - down))


def _track_coordinates(art: ArticulationFit, track: ObjectTrack, joint: str) -> list[FloatArray]:
    """Each moving push's coordinate under ``joint``: the fit's own q where it is that type."""
    sizes = [it.p_world.shape[0] for it in track.moving]
    if joint == art.joint_type and art.q.shape[0] == sum(sizes):
        # The fit ran on these poses, in order.
        return np.split(art.q - track.zero(art, joint), np.cumsum(sizes)[:-1])
    out = []
    for it in track.moving:
        try:
            out.append(track.coordinates(art, it.p_world, it.quat_world, joint))
        except DofscoutError:
            continue
    return out


#: How many noise sds of the projected coordinate a seen range is narrowed by.
SEEN_RANGE_NOISE_SDS = 3.0


def seen_range(art: ArticulationFit | None, track: ObjectTrack, joint: str) -> tuple[float, float]:
    """The range of ``joint``'s coordinate the object was surely seen in: (lo, hi).

    Every pose of every push that moved it, projected under ``joint``, with
    both ends moved inwards by :data:`SEEN_RANGE_NOISE_SDS` noise sds, so that
    noise at a limit does not count as a pose beyond it. (inf, −inf) when
    nothing was seen.
    """
    lo, hi, noise = np.inf, -np.inf, 0.0
    if art is None:
        return lo, hi
    for q in _track_coordinates(art, track, joint):
        finite = q[np.isfinite(q)]
        if finite.size:
            lo, hi = min(lo, float(finite.min())), max(hi, float(finite.max()))
            noise = max(noise, _noise_sd(q))
    if not np.isfinite(lo):
        return lo, hi
    return lo + SEEN_RANGE_NOISE_SDS * noise, hi - SEEN_RANGE_NOISE_SDS * noise


def _within_seen_range(
    art: ArticulationFit,
    track: ObjectTrack,
    joint: str,
    mean: FloatArray,
    cov: FloatArray,
    *,
    prior_sd: FloatArray,
) -> tuple[FloatArray, FloatArray, str]:
    """:func:`constrain_limits` with the range of every pose of the object's pushes.

    The range is narrowed by three noise sds of the projected coordinate
    (:func:`seen_range`), so that noise at a limit does not push the limit out.
    """
    lo, hi = seen_range(art, track, joint)
    if not np.isfinite(lo):
        return mean, cov, ""
    m, c, reset = constrain_limits(mean, cov, lo, hi, prior_sd)
    note = "a limit inferred inside the range the joint was seen in was reset" if reset else ""
    return m, c, note
