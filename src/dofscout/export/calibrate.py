"""A learned joint in the twin's own physics: MuJoCo's soft limits and friction loss.

The point-mass model (:mod:`dofscout.dynamics.model`) that θ is learned with
reflects instantly and elastically at its limits. The explored scene's joints
do not: every limit of a built scene is the soft constraint
:data:`~dofscout.worlds.build.LIMIT_SOLREF` / :data:`~dofscout.worlds.build.LIMIT_SOLIMP`,
which holds the joint past the limit for a few milliseconds and gives back
about 97 % of the speed. Fitted to such a bounce, the point-mass model places
its limit where the bounce *appears* to reflect, ``shift = c·|v|`` beyond the
true one (``c`` ≈ 5 ms, half the bounce's duration), and it charges the lost
speed to friction. A twin that puts the learned θ on a joint with the same
soft limit counts both effects twice: its limit reflects a further ``c·|v|``
out, and its friction and restitution both take the energy.

This module measures the limit law the twin's joints have (:func:`limit_law`:
``c`` and the restitution ``e`` from single bounces of a one-joint MuJoCo
model with the scene's limit constants and time step), and offers two ways to
turn the learned θ into the twin joint's range, friction loss and damping:

* :func:`corrected_joint`: θ minus the predicted biases. The learned model
  (θ and the point-mass path) is replayed over the object's own free motions
  (:attr:`~dofscout.export.model.LearnedObject.series`); each limit moves in
  by ``c`` times the mean speed at which the replays hit it, and the friction
  drops by the energy the twin's restitution takes per unit of travel beyond
  what the learned model's own restitution ``e_θ`` took (1 for the elastic
  model), ``(e_θ² − e²)·Σ v_b²/2 / Σ |Δq|`` over the replays' bounces.
* :func:`refit_joint`: the corrected range kept, the friction (and, if
  asked, a viscous damping rate, which the point-mass model lacks) fitted
  again in the twin's physics: least squares of the one-joint MuJoCo model's
  paths, each from its series' first sample and fitted start speed, against
  the same series.

Neither reads the ground truth: only the learned model, the observed motion,
the scene's declared limit constants, its time step and the body's inertia.
"""

from __future__ import annotations

import math
from collections.abc import Iterable
from dataclasses import dataclass
from functools import cache
from typing import Any

import numpy as np
from mujoco import rollout as _rollout
from numpy.typing import NDArray
from scipy.optimize import minimize

from dofscout.dynamics.model import simulate
from dofscout.errors import SceneError
from dofscout.worlds._mj import mujoco
from dofscout.worlds.build import LIMIT_SOLIMP, LIMIT_SOLREF

__all__ = [
    "CORRECTIONS",
    "JointParameters",
    "LimitLaw",
    "corrected_joint",
    "joint_model",
    "limit_law",
    "refit_joint",
    "rollout",
]

FloatArray = NDArray[np.float64]
#: How the learned θ becomes the twin joint's parameters, by name.
CORRECTIONS: tuple[str, ...] = ("none", "bias", "refit-friction", "refit")
#: Model steps per sample of the point-mass replays.
REPLAY_SUBSTEPS = 10
#: Samples of a series that fix its start speed before the refit.
START_SAMPLES = 8
#: Each series' start speed is searched within this fraction of its first fit ...
SPEED_SPREAD = 0.01
#: ... on this many points, in every cost evaluation of the refit.
SPEED_POINTS = 5
#: Most cost evaluations of the damping simplex.
DAMPING_EVALUATIONS = 40
#: Golden-section steps of the friction refit (each shrinks the bracket by 0.618).
GOLDEN_STEPS = 8


@dataclass(frozen=True)
class JointParameters:
    """One twin joint's parameters, in the joint's coordinate.

    Attributes:
        lower: lower limit [rad or m].
        upper: upper limit [rad or m].
        decel: Coulomb deceleration, friction loss over inertia [rad/s² or m/s²].
        damping_rate: viscous damping over inertia [1/s].
        note: how they were found, for the reader.
    """

    lower: float
    upper: float
    decel: float
    damping_rate: float = 0.0
    note: str = "learned θ"


@dataclass(frozen=True)
class LimitLaw:
    """How a joint of the scene bounces off its limit, seen by the point-mass model.

    Attributes:
        shift_per_speed: the apparent reflection lies ``c·|v|`` beyond the limit [s].
        restitution: mean ratio of outgoing to incoming speed.
    """

    shift_per_speed: float
    restitution: float


def joint_model(  # noqa: PLR0913 - a joint is this many numbers
    kind: str,
    *,
    lower: float,
    upper: float,
    decel: float,
    damping_rate: float,
    timestep: float,
    solref: tuple[float, float] = LIMIT_SOLREF,
    solimp: tuple[float, float, float, float, float] = LIMIT_SOLIMP,
) -> mujoco.MjModel:
    """A unit-inertia body on one joint, without gravity: the twin joint's own dynamics.

    MuJoCo's joint dynamics depend on the body only through the joint-space
    inertia (the limit law in the direct ``solref`` form is an acceleration,
    friction loss and damping scale with the inertia), so with unit inertia
    ``frictionloss`` is the deceleration and ``damping`` the damping rate.
    """
    joint = "hinge" if kind == "revolute" else "slide"
    lower, upper, decel, damping_rate = (float(x) for x in (lower, upper, decel, damping_rate))
    solref = (float(solref[0]), float(solref[1]))
    solimp = tuple(float(x) for x in solimp)  # type: ignore[assignment]
    xml = f"""<mujoco><compiler angle="radian"/><option timestep="{timestep!r}" gravity="0 0 0"/>
<worldbody><body><inertial pos="0 0 0" mass="1" diaginertia="1 1 1"/>
<joint name="j" type="{joint}" axis="0 0 1" limited="true" range="{lower!r} {upper!r}"
 frictionloss="{max(decel, 0.0)!r}" damping="{max(damping_rate, 0.0)!r}" armature="0"
 solreflimit="{solref[0]!r} {solref[1]!r}" solimplimit="{" ".join(repr(x) for x in solimp)}"/>
</body></worldbody></mujoco>"""
    return mujoco.MjModel.from_xml_string(xml)


def rollout(
    model: mujoco.MjModel, q0: FloatArray, v0: FloatArray, *, samples: int, sample_steps: int
) -> FloatArray:
    """Joint paths of a one-joint model from many starts, sampled every ``sample_steps`` steps.

    Args:
        model: from :func:`joint_model`.
        q0: shape (k,), start positions [rad or m].
        v0: shape (k,), start speeds [rad/s or m/s].
        samples: samples per path, the first at the start.
        sample_steps: physics steps between samples.

    Returns:
        shape (k, samples).
    """
    q0 = np.atleast_1d(np.asarray(q0, dtype=float))
    v0 = np.atleast_1d(np.asarray(v0, dtype=float))
    out = np.empty((q0.size, samples))
    out[:, 0] = q0
    if samples < 2:
        return out
    data = mujoco.MjData(model)
    spec = mujoco.mjtState.mjSTATE_FULLPHYSICS
    states = np.empty((q0.size, mujoco.mj_stateSize(model, spec)))
    for i in range(q0.size):
        mujoco.mj_resetData(model, data)
        data.qpos[0], data.qvel[0] = q0[i], v0[i]
        mujoco.mj_getState(model, data, states[i], spec)
    path, _ = _rollout.rollout(model, data, states, nstep=(samples - 1) * sample_steps)
    out[:, 1:] = path[:, sample_steps - 1 :: sample_steps, 1]  # the state is time, qpos, ...
    return out


@cache
def limit_law(
    timestep: float,
    solref: tuple[float, float] = LIMIT_SOLREF,
    solimp: tuple[float, float, float, float, float] = LIMIT_SOLIMP,
) -> LimitLaw:
    """The apparent shift and the restitution of a limit with these constants.

    Single frictionless bounces off an upper limit at 0 of a unit-inertia
    slide, at 0.1–3 units/s and five phases of the time step; the straight
    paths before and after each bounce give the point-mass model's
    reflection point and restitution.
    """
    model = joint_model(
        "prismatic", lower=-10.0, upper=0.0, decel=0.0, damping_rate=0.0, timestep=timestep,
        solref=solref, solimp=solimp,
    )  # fmt: skip
    data = mujoco.MjData(model)
    shifts, rest = [], []
    steps = max(int(round(0.3 / timestep)), 20)
    for v in (0.1, 0.3, 1.0, 3.0):
        for phase in np.linspace(0.0, 1.0, 5, endpoint=False):
            mujoco.mj_resetData(model, data)
            q0 = -v * (0.05 + phase * timestep)
            data.qpos[0], data.qvel[0] = q0, v
            q = np.empty(steps)
            for k in range(steps):
                mujoco.mj_step(model, data)
                q[k] = data.qpos[0]
            t = timestep * np.arange(1, steps + 1)
            out = (t > t[int(np.argmax(q))]) & (q < q0 / 2)
            if int(out.sum()) < 2:  # it did not come back (a soft, damped limit)
                continue
            slope, icept = np.polyfit(t[out], q[out], 1)
            e = -slope / v
            # in at q0 + v·t, out at icept + slope·t: they meet a reflection with e at
            # U' where U'·(1 + e) = icept + e·q0
            shifts.append((icept + e * q0) / (1.0 + e) / v)
            rest.append(e)
    if not shifts:
        raise SceneError(
            f"limit solref {tuple(solref)}: no bounce comes back within {steps * timestep:.2f} s, "
            "so no reflection law (a limit this soft and damped holds the joint)"
        )
    return LimitLaw(shift_per_speed=float(np.mean(shifts)), restitution=float(np.mean(rest)))


def _finite_series(series: tuple[FloatArray, ...]) -> list[FloatArray]:
    """The series with leading NaNs dropped and at least three samples."""
    out = []
    for raw in series:
        q = np.asarray(raw, dtype=float)
        idx = np.flatnonzero(np.isfinite(q))
        if idx.size >= 3:
            out.append(q[idx[0] :])
    return out


def _start(q: FloatArray, dt: float) -> tuple[float, float]:
    """A series' start position and speed from its first finite samples."""
    idx = np.flatnonzero(np.isfinite(q))[:3]
    p0 = float(q[idx[0]])
    v0 = float((q[idx[1]] - q[idx[0]]) / (dt * (idx[1] - idx[0])))
    return p0, v0


def _replay_starts(  # noqa: PLR0913  # θ, the learned restitution and the series
    q: FloatArray, dt: float, lower: float, upper: float, decel: float, *, restitution: float = 1.0
) -> tuple[float, float]:
    """(p0, v0) of the point-mass path with θ that best matches a series (grid over v0)."""
    p0, v_fd = _start(q, dt)
    p0 = min(max(p0, lower), upper)
    span = max(abs(v_fd), 1e-3)
    v0 = v_fd + span * np.linspace(-0.5, 0.5, 101)
    params = np.column_stack(
        [np.full(v0.size, lower), np.full(v0.size, upper), np.full(v0.size, decel),
         np.full(v0.size, p0), v0]
    )  # fmt: skip
    paths = simulate(params, q.size, dt, substeps=REPLAY_SUBSTEPS, restitution=restitution)
    ok = np.isfinite(q)
    sse = np.sum((paths[:, ok] - q[ok]) ** 2, axis=1)
    return p0, float(v0[int(np.argmin(sse))])


def limit_names(sides: Iterable[float]) -> frozenset[str]:
    """The limits (``lower``, ``upper``) of the sides (−1, +1) of a joint coordinate."""
    return frozenset("upper" if side > 0 else "lower" for side in sides if side != 0)


def corrected_joint(
    series: tuple[FloatArray, ...],
    dt: float,
    theta: FloatArray,
    law: LimitLaw,
    *,
    at_rest: frozenset[str] = frozenset(),
    restitution: float = 1.0,
) -> JointParameters:
    """The learned θ minus the biases a soft, lossy limit gives it (see the module docstring).

    Args:
        series: the object's free motions in the joint coordinate [rad or m].
        dt: their sample period [s].
        theta: (lower, upper, friction) learned [rad or m, rad/s² or m/s²].
        law: the twin joint's limit law.
        restitution: the learned model's own restitution at its limits
            (the dynamics posterior's ``restitution``; 1 elastic). Its
            bounces already lose ``1 − e²`` of their energy, which the
            learned friction then does not carry: only the rest of the
            twin's loss, ``(e² − e_twin²)`` of it, comes off (added where the
            learned limits lose more than the twin's). The replays bounce
            with it.
        at_rest: the limits (``lower``, ``upper``) the joint measured at rest
            (a stroke's stall, a blocked action): no bounce is in them, and
            they keep their learned value. A faucet spout's stalled stops lay
            within 0.015 rad of ±0.6; its impulses' bounce shift would have
            moved them 0.1 rad inside.

    Returns:
        The corrected joint; θ unchanged where no series reaches a limit.

    Raises:
        SceneError: a restitution outside (0, 1].
    """
    if not 0.0 < restitution <= 1.0:
        raise SceneError(f"restitution: a coefficient in (0, 1], got {restitution!r}")
    lower, upper, decel = (float(x) for x in theta)
    tau = dt / REPLAY_SUBSTEPS
    hits: dict[str, list[float]] = {"lower": [], "upper": []}
    travel = 0.0
    for q in _finite_series(series):
        p0, v0 = _replay_starts(q, dt, lower, upper, decel, restitution=restitution)
        row = np.array([[lower, upper, decel, p0, v0]])
        path = simulate(
            row, (q.size - 1) * REPLAY_SUBSTEPS + 1, tau, substeps=1, restitution=restitution
        )[0]
        vel = np.diff(path) / tau
        travel += float(np.sum(np.abs(np.diff(path))))
        # a reflection: the velocity changes sign; its speed is the step's before
        flips = np.flatnonzero(np.sign(vel[1:]) * np.sign(vel[:-1]) < 0)
        for k in flips:
            speed = abs(float(vel[k]))
            side = "upper" if vel[k] > 0 else "lower"
            edge = upper if side == "upper" else lower
            if abs(path[k + 1] - edge) <= speed * tau + 1e-12:  # at a limit, not a stop
                hits[side].append(speed)
    mean_speed = {s: float(np.mean(v)) if v else 0.0 for s, v in hits.items()}
    bounce_energy = sum(0.5 * v * v for v in (*hits["lower"], *hits["upper"]))
    # The learned model's bounces keep e² of the energy, the twin's e_twin²:
    # the friction carries only the difference.
    kept = restitution**2 - law.restitution**2
    loss = kept * bounce_energy / travel if travel > 0 else 0.0
    lo = lower + (0.0 if "lower" in at_rest else law.shift_per_speed * mean_speed["lower"])
    hi = upper - (0.0 if "upper" in at_rest else law.shift_per_speed * mean_speed["upper"])
    if hi <= lo:  # a range narrower than two shifts: keep the learned one
        lo, hi = lower, upper
    n = len(hits["lower"]) + len(hits["upper"])
    return JointParameters(
        lower=lo,
        upper=hi,
        decel=max(decel - loss, 0.0),
        note=f"learned θ less the soft limit's shift and restitution ({n} replayed bounces)",
    )


def _series_sse(
    model: mujoco.MjModel, qs: list[FloatArray], v0: list[FloatArray], sample_steps: int
) -> FloatArray:
    """Per series, the squared misfit of each candidate start speed; shapes (k_i,)."""
    out = []
    for q, v in zip(qs, v0, strict=True):
        paths = rollout(model, np.full(v.size, q[0]), v, samples=q.size, sample_steps=sample_steps)
        ok = np.isfinite(q)
        out.append(np.sum((paths[:, ok] - q[ok]) ** 2, axis=1))
    return np.array([float(x.min()) for x in out]) if out else np.zeros(0)


def _start_speeds(
    model: mujoco.MjModel, qs: list[FloatArray], dt: float, sample_steps: int
) -> list[float]:
    """Each series' start speed: the best of a grid, then of a finer one, over its first samples."""
    speeds = []
    for q in qs:
        head = q[: min(q.size, START_SAMPLES)]
        _, v = _start(q, dt)
        width = 0.3 * max(abs(v), 1e-3)
        for _ in range(3):
            grid = v + width * np.linspace(-1.0, 1.0, 21)
            paths = rollout(model, np.full(grid.size, q[0]), grid, samples=head.size,
                            sample_steps=sample_steps)  # fmt: skip
            ok = np.isfinite(head)
            v = float(grid[int(np.argmin(np.sum((paths[:, ok] - head[ok]) ** 2, axis=1)))])
            width /= 10.0
        speeds.append(v)
    return speeds


def _grid_then_golden(cost: Any, grid: FloatArray) -> tuple[float, float]:
    """The least ``cost`` on ``grid``, then by golden section between its neighbours."""
    costs = [cost(float(x)) for x in grid]
    k = int(np.argmin(costs))
    lo, hi = float(grid[max(k - 1, 0)]), float(grid[min(k + 1, grid.size - 1)])
    golden = (math.sqrt(5.0) - 1.0) / 2.0
    a, b = hi - golden * (hi - lo), lo + golden * (hi - lo)
    ca, cb = cost(a), cost(b)
    for _ in range(GOLDEN_STEPS):
        if ca < cb:
            hi, b, cb = b, a, ca
            a = hi - golden * (hi - lo)
            ca = cost(a)
        else:
            lo, a, ca = a, b, cb
            b = lo + golden * (hi - lo)
            cb = cost(b)
    x, c = (a, ca) if ca < cb else (b, cb)
    if costs[k] <= c:
        x, c = float(grid[k]), costs[k]
    return float(x), float(c)


def refit_joint(  # noqa: PLR0913 - the joint and its data
    kind: str,
    series: tuple[FloatArray, ...],
    dt: float,
    start: JointParameters,
    *,
    timestep: float,
    damping: bool = True,
    solref: tuple[float, float] = LIMIT_SOLREF,
    solimp: tuple[float, float, float, float, float] = LIMIT_SOLIMP,
) -> JointParameters:
    """The friction fitted again in the twin's physics (one-joint MuJoCo) to the free motions.

    The range is ``start``'s (the bounces place it well, see
    :func:`corrected_joint`); the deceleration is the one whose one-joint
    paths, each from its series' first sample and best start speed, match
    the series best in least squares: a grid over ±30 % of ``start``'s, then
    a golden-section search in the best cell. Each series' start speed is
    fitted on its first :data:`START_SAMPLES` samples.

    Args:
        kind: ``revolute`` or ``prismatic``.
        series: the free motions [rad or m].
        dt: their sample period [s], a whole number of ``timestep``.
        start: the range, and the deceleration the search centres on.
        timestep: the twin's physics step [s].
        damping: also fit a viscous damping rate, by a simplex over
            (deceleration, rate) from the undamped answer.
        solref: the limit's reference.
        solimp: the limit's impedance.

    Returns:
        The refitted joint, or ``start`` if no series has three samples.
    """
    qs = _finite_series(series)
    if not qs:
        return start
    sample_steps = max(1, round(dt / timestep))

    def model_of(decel: float, rate: float = 0.0) -> mujoco.MjModel:
        return joint_model(
            kind, lower=start.lower, upper=start.upper, decel=decel, damping_rate=rate,
            timestep=timestep, solref=solref, solimp=solimp,
        )  # fmt: skip

    speeds = _start_speeds(model_of(start.decel), qs, dt, sample_steps)
    # A little spread of each start speed, so that the misfit is a minimum over it.
    v0 = [
        v + SPEED_SPREAD * max(abs(v), 1e-3) * np.linspace(-1.0, 1.0, SPEED_POINTS) for v in speeds
    ]

    def cost(decel: float) -> float:
        return float(_series_sse(model_of(decel), qs, v0, sample_steps).sum())

    decel, best = _grid_then_golden(cost, max(start.decel, 1e-6) * np.linspace(0.7, 1.3, 13))
    rate = 0.0
    if damping:
        # Damping besides friction: a simplex over (deceleration, rate) from the
        # undamped answer; a rate that takes all of the deceleration at the
        # mean start speed is the simplex's first step.
        speed = max(float(np.mean(np.abs(speeds))), 1e-3)

        def cost2(x: FloatArray) -> float:
            if x[0] < 0.0 or x[1] < 0.0:
                return math.inf
            return float(_series_sse(model_of(x[0], x[1]), qs, v0, sample_steps).sum())

        x0 = np.array([decel, 0.0])
        simplex = np.array([x0, [0.8 * decel, 0.3 * decel / speed], [0.9 * decel, 0.0]])
        res = minimize(
            cost2, x0, method="Nelder-Mead",
            options={"initial_simplex": simplex, "maxfev": DAMPING_EVALUATIONS, "xatol": 1e-4,
                     "fatol": 1e-9},
        )  # fmt: skip
        if float(res.fun) < best:
            decel, rate, best = float(res.x[0]), float(res.x[1]), float(res.fun)
    n = sum(int(np.isfinite(q).sum()) for q in qs)
    what = "friction and damping" if damping else "friction"
    return JointParameters(
        lower=start.lower,
        upper=start.upper,
        decel=float(decel),
        damping_rate=rate,
        note=(
            f"range less the soft limit's shift; {what} refitted in the twin's physics to "
            f"{len(qs)} series (RMS {math.sqrt(best / n):.3g})"
        ),
    )
