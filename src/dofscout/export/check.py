"""The twin against the world: the same pushes on both, and how far apart the objects end up.

For every object, ``pushes`` contact points are drawn on its surface in the
true scene (:func:`dofscout.agents.push.surface_points`, from
``SeedSequence(seed, spawn_key=(i,))`` for object ``i``). Each push starts both
models from the true scene's initial state — the twin's joints set so that
each body's pose matches the true one as closely as its joint allows (a
revolute joint by the twist of the orientation about its axis, a prismatic
one by the displacement along it, clipped to the learned limits) — and applies
the agent's push (:class:`dofscout.agents.push.PushConfig`: force, duration):
the same force at the same body-fixed contact point, fixed in the body's
frame, as an external force (``xfrc_applied``). Both are sampled at the
sensor rate for ``horizon`` seconds from first contact; a model at rest
(every joint speed below ``rest_speed``) keeps its pose for the remaining
samples.

Scores per object, over its pushes: the RMS over all samples of the distance
between the contact point's two trajectories [m]; the share of pushes whose
whole trajectory stays within ``position_tol`` and ``angle_tol_deg`` of the
true one (orientation error: the angle of ``R_true·R_twinᵀ``); and the share
whose end pose does. The ground truth is read here (it is an evaluation), to
name each object's true kind.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray
from scipy.spatial.transform import Rotation

from dofscout.errors import ConfigError
from dofscout.export.model import ONE_DOF, LearnedScene
from dofscout.export.twin import DEFAULT_CORRECTION, TwinBody, TwinScene, twin_scene
from dofscout.worlds._mj import mujoco

__all__ = ["PushTrack", "TwinCheckConfig", "simulate_push", "twin_check", "twin_check_world"]

FloatArray = NDArray[np.float64]


@dataclass(frozen=True)
class TwinCheckConfig:
    """Settings of :func:`twin_check`.

    Attributes:
        pushes: contact points per object, ≥ 1.
        seed: seeds the contact points.
        horizon: observation after first contact [s].
        position_tol: a push is predicted when the point stays this close [m] ...
        angle_tol_deg: ... and the orientation this close [deg].
        rest_speed: a model whose joint speeds all fall below this is at rest
            [rad/s or m/s].
        ray_tries: rays cast per wanted contact point.
    """

    pushes: int = 20
    seed: int = 0
    horizon: float = 4.0
    position_tol: float = 0.02
    angle_tol_deg: float = 5.0
    rest_speed: float = 1e-5
    ray_tries: int = 50

    def __post_init__(self) -> None:
        if self.pushes < 1:
            raise ConfigError(f"--pushes must be ≥ 1, got {self.pushes}")
        for name in ("horizon", "position_tol", "angle_tol_deg", "rest_speed"):
            if not getattr(self, name) > 0:
                raise ConfigError(f"TwinCheckConfig.{name}: must be > 0, got {getattr(self, name)}")
        if self.ray_tries < 1:
            raise ConfigError(f"TwinCheckConfig.ray_tries: must be ≥ 1, got {self.ray_tries}")


@dataclass(frozen=True)
class PushTrack:
    """One body's response to one push.

    Attributes:
        point_world: shape (n, 3), the contact point's trajectory [m].
        rot_world: shape (n, 3, 3), the body's orientation.
    """

    point_world: FloatArray
    rot_world: FloatArray


def simulate_push(  # noqa: PLR0913 - one push is this many numbers
    model: mujoco.MjModel,
    data: mujoco.MjData,
    body: int,
    *,
    point_body: FloatArray,
    force_body: FloatArray,
    push_duration: float,
    sample_period: float,
    samples: int,
    rest_speed: float,
) -> PushTrack:
    """Push one body from ``data``'s state and sample it; ``data`` is left at the end state.

    Args:
        model: the model.
        data: its state at first contact (modified).
        body: the pushed body's id.
        point_body: shape (3,), the contact point in the body frame [m].
        force_body: shape (3,), the force in the body frame [N].
        push_duration: how long the force acts [s], rounded to whole physics steps.
        sample_period: time between samples [s], rounded to whole physics steps.
        samples: samples, the first at first contact.
        rest_speed: below this joint speed everywhere, the model stays put.
    """
    dt = float(model.opt.timestep)
    push_steps = max(1, round(push_duration / dt))
    sample_steps = max(1, round(sample_period / dt))
    pts = np.empty((samples, 3))
    rots = np.empty((samples, 3, 3))
    mujoco.mj_forward(model, data)

    def record(j: int) -> None:
        rot = data.xmat[body].reshape(3, 3)
        pts[j] = data.xpos[body] + rot @ point_body
        rots[j] = rot

    record(0)
    step = 0
    for j in range(1, samples):
        if step >= push_steps:
            mujoco.mj_step(model, data, sample_steps)
            step += sample_steps
        else:
            for _ in range(sample_steps):
                if step < push_steps:
                    rot = data.xmat[body].reshape(3, 3)
                    p = data.xpos[body] + rot @ point_body
                    f = rot @ force_body
                    data.xfrc_applied[body, :3] = f
                    data.xfrc_applied[body, 3:] = np.cross(p - data.xipos[body], f)
                mujoco.mj_step(model, data)
                step += 1
                if step == push_steps:
                    data.xfrc_applied[body] = 0.0
        mujoco.mj_kinematics(model, data)
        record(j)
        if step > push_steps and (model.nv == 0 or np.max(np.abs(data.qvel)) < rest_speed):
            pts[j + 1 :], rots[j + 1 :] = pts[j], rots[j]
            break
    data.xfrc_applied[:] = 0.0
    return PushTrack(pts, rots)


def _twin_start(
    twin: TwinScene, tm: mujoco.MjModel, td: mujoco.MjData, world: Any
) -> dict[str, float]:
    """Set the twin's joints to the true scene's current poses; returns each one-DOF q."""
    mujoco.mj_resetData(tm, td)
    qs: dict[str, float] = {}
    for b in twin.bodies:
        if b.joint == "static":
            continue
        jid = mujoco.mj_name2id(tm, mujoco.mjtObj.mjOBJ_JOINT, b.name)
        adr = int(tm.jnt_qposadr[jid])
        p_true, quat_true = world.pose(b.name)  # xyzw
        if b.joint == "free":
            td.qpos[adr : adr + 3] = p_true
            td.qpos[adr + 3 : adr + 7] = np.roll(quat_true, 1)
            continue
        lo = b.learned
        assert lo.axis_world is not None
        if b.joint == "prismatic":
            q = float((p_true - lo.p_world) @ lo.axis_world)
        else:
            rel = (
                Rotation.from_quat(quat_true) * Rotation.from_quat(lo.quat_world).inv()
            ).as_quat()
            q = 2.0 * math.atan2(float(rel[:3] @ lo.axis_world), float(rel[3]))
            q = (q + math.pi) % (2.0 * math.pi) - math.pi
        q = min(max(q, b.lower), b.upper)
        td.qpos[adr] = q
        qs[b.name] = q
    mujoco.mj_forward(tm, td)
    return qs


def _joint_params(body: TwinBody) -> dict[str, Any] | None:
    """A twin body's joint as the check reports it (one-DOF joints only)."""
    if body.joint not in ONE_DOF:
        return None
    return {
        "lower": body.lower,
        "upper": body.upper,
        "frictionloss": body.frictionloss,
        "damping": body.damping,
        "note": body.joint_note,
    }


def _angles_deg(a: FloatArray, b: FloatArray) -> FloatArray:
    """Shape (n,), angle of a_i·b_iᵀ [deg] for rotations a, b of shape (n, 3, 3)."""
    tr = np.einsum("nij,nij->n", a, b)
    out: FloatArray = np.degrees(np.arccos(np.clip(0.5 * (tr - 1.0), -1.0, 1.0)))
    return out


def twin_check_world(
    world: Any,
    learned: LearnedScene,
    config: TwinCheckConfig | None = None,
    *,
    twin: TwinScene | None = None,
    correction: str = DEFAULT_CORRECTION,
) -> dict[str, Any]:
    """Score the twin of ``learned`` against ``world`` (see the module docstring).

    Args:
        world: the true scene (a :class:`dofscout.worlds.World`); reset to its
            initial state before and after.
        learned: its learned model.
        config: the check's settings.
        twin: the twin to check; default :func:`twin_scene`'s of ``learned``.
        correction: how the default twin turns learned θ into its joints
            (:func:`dofscout.export.twin.twin_joint`); ignored with ``twin``.

    Returns:
        ``objects`` (per object: name, truth, twin joint, identified, pushes,
        ``rms_m``, ``max_error_m``, ``within_share``, ``end_within_share``),
        ``median_rms_m`` and ``median_within_share`` over the identified
        objects the twin has as revolute or prismatic, and
        ``pooled_within_share`` over all their pushes (each ``None`` if none),
        their names (``identified_one_dof``), the true doors and drawers left
        out of that median (``one_dof_not_scored``: unidentified, or believed
        static), every ``unidentified`` object with its scores, and the
        settings. Each object's row says which rule identified it
        (``identified_by``) and the twin joint's parameters (``twin_params``).
    """
    from dofscout.agents.push import PushConfig, surface_points  # noqa: PLC0415
    from dofscout.export.mjcf import to_mjcf  # noqa: PLC0415

    cfg = config if config is not None else TwinCheckConfig()
    push = PushConfig()
    if twin is None:
        twin = twin_scene(world.model, learned, name=f"{world.name}_twin", correction=correction)
    tbodies = {b.name: b for b in twin.bodies}
    tm = mujoco.MjModel.from_xml_string(to_mjcf(twin))
    td = mujoco.MjData(tm)
    period = 1.0 / push.sensor_rate
    samples = int(math.ceil(cfg.horizon / period)) + 1
    world.reset()
    rows: list[dict[str, Any]] = []
    for i, lo in enumerate(learned.objects):
        body = world.object(lo.name).body
        tbody = mujoco.mj_name2id(tm, mujoco.mjtObj.mjOBJ_BODY, lo.name)
        rng = np.random.default_rng(np.random.SeedSequence(cfg.seed, spawn_key=(i,)))
        world.reset()
        contacts = []
        for point, _, direction in surface_points(world, lo.name, rng, cfg.pushes * cfg.ray_tries):
            contacts.append((point, direction))
            if len(contacts) == cfg.pushes:
                break
        sq, n_sq, within, end_within, worst = 0.0, 0, 0, 0, 0.0
        for point, direction in contacts:
            world.reset()
            rot0 = world.data.xmat[body].reshape(3, 3).copy()
            point_body = rot0.T @ (point - world.data.xpos[body])
            force_body = rot0.T @ (push.force * direction)
            kw = {
                "point_body": point_body, "force_body": force_body,
                "push_duration": push.duration, "sample_period": period, "samples": samples,
                "rest_speed": cfg.rest_speed,
            }  # fmt: skip
            true = simulate_push(world.model, world.data, body, **kw)
            world.reset()
            _twin_start(twin, tm, td, world)
            pred = simulate_push(tm, td, tbody, **kw)
            e_p = np.linalg.norm(true.point_world - pred.point_world, axis=1)
            e_a = _angles_deg(true.rot_world, pred.rot_world)
            sq += float(e_p @ e_p)
            n_sq += e_p.size
            worst = max(worst, float(e_p.max()))
            within += bool(e_p.max() <= cfg.position_tol and e_a.max() <= cfg.angle_tol_deg)
            end_within += bool(e_p[-1] <= cfg.position_tol and e_a[-1] <= cfg.angle_tol_deg)
        k = len(contacts)
        rows.append(
            {
                "name": lo.name,
                "truth": world.truth[lo.name].kind,
                "twin_joint": lo.joint_type,
                "best_type": lo.best_type,
                "identified": lo.identified,
                "identified_by": lo.identified_by,
                "pushes": k,
                "rms_m": math.sqrt(sq / n_sq) if n_sq else None,
                "max_error_m": worst if k else None,
                "within_share": within / k if k else None,
                "end_within_share": end_within / k if k else None,
                "twin_params": _joint_params(tbodies[lo.name]),
            }
        )
    world.reset()
    # The twin's doors and drawers, whatever they truly are: what a user of the twin trusts.
    scored = [r for r in rows if r["identified"] and r["twin_joint"] in ONE_DOF and r["pushes"]]
    not_scored = [r for r in rows if r["truth"] in ONE_DOF and r not in scored]
    return {
        "scene": world.name,
        "config": {
            "pushes": cfg.pushes,
            "seed": cfg.seed,
            "horizon_s": cfg.horizon,
            "position_tol_m": cfg.position_tol,
            "angle_tol_deg": cfg.angle_tol_deg,
            "force_n": push.force,
            "duration_s": push.duration,
            "sample_rate_hz": push.sensor_rate,
            "correction": twin.correction,
        },  # fmt: skip
        "median_rms_m": float(np.median([r["rms_m"] for r in scored])) if scored else None,
        "median_within_share": (
            float(np.median([r["within_share"] for r in scored])) if scored else None
        ),
        "pooled_within_share": (
            sum(r["within_share"] * r["pushes"] for r in scored) / sum(r["pushes"] for r in scored)
            if scored
            else None
        ),
        "identified_one_dof": [r["name"] for r in scored],
        "one_dof_not_scored": [r["name"] for r in not_scored],
        "unidentified": [r for r in rows if not r["identified"]],
        "objects": rows,
    }


def twin_check(
    run_dir: Path, config: TwinCheckConfig | None = None, *, correction: str = DEFAULT_CORRECTION
) -> dict[str, Any]:
    """:func:`twin_check_world` on a run directory's scene and ``model.json``.

    Objects are identified as :func:`dofscout.export.run.load_run` says: by
    the loop's own score where the run has one.

    Raises:
        ConfigError: missing or malformed run files, bad settings.
        SceneError: the explored scene cannot be loaded.
    """
    from dofscout.export.run import load_run  # noqa: PLC0415

    world, learned = load_run(run_dir)
    return twin_check_world(world, learned, config, correction=correction)
