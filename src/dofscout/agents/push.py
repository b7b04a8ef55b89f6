"""The paper's action: push an object with a fixed force, observe its noisy pose trajectory.

A push draws a random surface point, flies the ball there, applies a fixed
force at that point directed at the object's centre of mass for a fixed
duration, withdraws the ball, and records the object's pose at the sensor rate
from first contact until it rests or a timeout.

The force is an external force on the object (``xfrc_applied``) at the
contact point, fixed in the object's frame (it turns with a door as a finger
would). After ``push_duration`` the object is free: the ball collides with
nothing, so the rest of the trajectory is pure free sliding under joint
friction, damping and limits.
"""

from collections.abc import Callable, Iterator
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from dofscout.agents.ball import FlyingBall
from dofscout.agents.sensor import moved_beyond_noise, observe_poses
from dofscout.errors import ConfigError, SceneError
from dofscout.observation import Interaction
from dofscout.worlds._mj import mujoco
from dofscout.worlds.world import World

__all__ = [
    "Contact",
    "PushConfig",
    "observe_interaction",
    "push",
    "sample_contact",
    "surface_points",
]

FloatArray = NDArray[np.float64]
_ONE_DOF = ("revolute", "prismatic")


@dataclass(frozen=True)
class PushConfig:
    """Settings of one push and of the pose sensor.

    The default force and duration (150 N for 0.1 s, an impulse of 15 N s)
    move every door and drawer of the shipped scenes visibly from almost every
    contact point, including near-grazing ones where a tenth of the force
    turns a door (tests: ``test_every_door_and_drawer_moves``, 20 of 20 seeds
    each), and beat static friction from most: the force towards the centre
    of mass has only its normal component to turn a door.

    Attributes:
        force: magnitude of the applied force [N].
        duration: how long it is applied [s].
        sensor_rate: pose samples per second [Hz]; the period is rounded to a
            whole number of physics steps.
        position_noise: standard deviation of each position component [m].
        orientation_noise: standard deviation of each component of a random
            rotation vector applied to each orientation [rad].
        timeout: longest observation after first contact [s].
        rest_speed: the object rests below this speed of its body origin [m/s] ...
        rest_angular_speed: ... and this angular speed [rad/s] ...
        rest_window: ... for this long after the force stops [s].
        moved_alpha: false-alarm probability of the ``moved`` test for an
            object that does not move.
        approach: length of the ball's final approach along the surface normal [m].
        standoff: gap between ball and surface at the pre-contact point [m].
        max_tries: contact points drawn before giving up on an object.
    """

    force: float = 150.0
    duration: float = 0.1
    sensor_rate: float = 30.0
    position_noise: float = 0.002
    orientation_noise: float = 0.01
    timeout: float = 8.0
    rest_speed: float = 0.002
    rest_angular_speed: float = 0.005
    rest_window: float = 0.3
    moved_alpha: float = 0.001
    approach: float = 0.25
    standoff: float = 0.02
    max_tries: int = 200

    def __post_init__(self) -> None:
        positive = ("force", "duration", "sensor_rate", "timeout", "rest_window", "approach")
        for name in positive:
            if not getattr(self, name) > 0:
                raise ConfigError(f"PushConfig.{name}: must be > 0, got {getattr(self, name)}")
        for name in ("position_noise", "orientation_noise", "rest_speed", "rest_angular_speed"):
            if not getattr(self, name) >= 0:
                raise ConfigError(f"PushConfig.{name}: must be >= 0, got {getattr(self, name)}")
        if not 0 < self.moved_alpha < 1:
            raise ConfigError(f"PushConfig.moved_alpha: must lie in (0, 1), got {self.moved_alpha}")
        if self.max_tries < 1:
            raise ConfigError(f"PushConfig.max_tries: must be >= 1, got {self.max_tries}")


@dataclass(frozen=True)
class Contact:
    """A reachable point on an object's surface.

    Attributes:
        point_world: shape (3,), the contact point [m].
        normal_world: shape (3,), unit outward surface normal there.
        direction_world: shape (3,), unit force direction, towards the centre of mass.
        route: shape (k, 3), the ball's waypoints to the pre-contact point [m].
    """

    point_world: FloatArray
    normal_world: FloatArray
    direction_world: FloatArray
    route: FloatArray


def surface_points(
    world: World,
    name: str,
    rng: np.random.Generator,
    tries: int,
    groups: NDArray[np.uint8] | None = None,
) -> Iterator[tuple[FloatArray, FloatArray, FloatArray]]:
    """Random visible surface points of an object, the paper's push points.

    Each try draws a direction uniformly on the sphere and casts a ray from far
    out along it towards the centre of mass; a hit on the object itself (not on
    a body in front of it) yields the point. Agents filter the points further
    (can the ball's route or the robot's arm reach it).

    Args:
        world: the world, at its current state.
        name: the object.
        rng: randomness of the directions.
        tries: rays to cast.
        groups: geom groups the ray sees (MuJoCo's ``geomgroup``); all if ``None``.

    Yields:
        ``(point_world, normal_world, direction_world)``: the hit [m], the unit
        outward normal there, and the unit push direction (towards the COM).
    """
    m, d = world.model, world.data
    obj = world.object(name)
    com = np.array(d.xipos[obj.body])
    reach = float(np.max(m.geom_rbound[list(obj.geoms)])) * 2.0 + 0.5
    geomid = np.zeros(1, dtype=np.int32)
    normal = np.zeros(3)
    for _ in range(tries):
        u = rng.normal(size=3)
        u /= np.linalg.norm(u)
        origin = com + reach * u
        dist = mujoco.mj_ray(m, d, origin, -u, groups, 1, world.effector_body, geomid, normal)
        if dist < 0 or int(m.geom_bodyid[geomid[0]]) != obj.body:
            continue
        n = normal / max(float(np.linalg.norm(normal)), 1e-12)
        yield origin - dist * u, n, -u


def sample_contact(
    world: World, name: str, rng: np.random.Generator, ball: FlyingBall, config: PushConfig
) -> Contact:
    """Draw a random reachable surface point of an object.

    A direction is drawn uniformly on the sphere; a ray from far out along it
    towards the centre of mass gives the surface point. Points hidden behind
    another body, and points the ball cannot reach along its route, are drawn
    again.

    Raises:
        SceneError: no reachable point in ``config.max_tries`` draws.
    """
    for point, n, direction in surface_points(world, name, rng, config.max_tries):
        route = ball.route(point + (world.ball_radius + config.standoff) * n, n, config.approach)
        if route is not None:
            return Contact(point, n, direction, route)
    raise SceneError(f"object {name!r}: no reachable surface point in {config.max_tries} tries")


def _q(d: "mujoco.MjData", qadr: int) -> float:
    return float(d.qpos[qadr]) if qadr >= 0 else 0.0


def _apply(
    world: World, body: int, point_body: FloatArray, force_body: FloatArray, normal_body: FloatArray
) -> None:
    """Set the push force at the body-fixed contact point, and keep the ball on it."""
    d = world.data
    rot = d.xmat[body].reshape(3, 3)
    p_world = d.xpos[body] + rot @ point_body
    f = rot @ force_body
    r = p_world - d.xipos[body]
    d.xfrc_applied[body, :3] = f
    # Torque about the centre of mass, r x f, written out: np.cross is slow for 3-vectors.
    d.xfrc_applied[body, 3] = r[1] * f[2] - r[2] * f[1]
    d.xfrc_applied[body, 4] = r[2] * f[0] - r[0] * f[2]
    d.xfrc_applied[body, 5] = r[0] * f[1] - r[1] * f[0]
    d.mocap_pos[world.effector_mocap] = p_world + world.ball_radius * (rot @ normal_body)


@dataclass(frozen=True)
class _Track:
    """The true track of one push: samples from first contact, and its timing."""

    t: FloatArray
    p_world: FloatArray
    quat_xyzw: FloatArray
    q: FloatArray
    steps: int
    push_steps: int
    rest_n: int


def _simulate(
    world: World,
    *,
    body: int,
    contact: Contact,
    qadr: int,
    config: PushConfig,
    on_sample: Callable[[World, float], None] | None,
) -> _Track:
    """Apply the force, then let the object slide free until it rests or the timeout."""
    m, d = world.model, world.data
    rot0 = d.xmat[body].reshape(3, 3).copy()
    point_body = rot0.T @ (contact.point_world - d.xpos[body])
    force_body = rot0.T @ (config.force * contact.direction_world)
    normal_body = rot0.T @ contact.normal_world
    dt = float(m.opt.timestep)
    k = max(1, round(1.0 / (config.sensor_rate * dt)))
    push_steps = max(1, round(config.duration / dt))
    n_max = int(np.ceil(config.timeout / (k * dt))) + 1
    rest_n = max(1, int(np.ceil(config.rest_window / (k * dt))))
    withdraw_to = contact.point_world + (world.ball_radius + config.approach) * contact.normal_world
    ts, ps, qs, js = [0.0], [d.xpos[body].copy()], [d.xquat[body].copy()], [_q(d, qadr)]
    if on_sample is not None:
        on_sample(world, 0.0)
    # Rest: sample-to-sample motion below these, in the body origin's metres
    # and in the quaternion dot product (cos of half the turned angle).
    max_step = config.rest_speed * k * dt
    min_dot = np.cos(0.5 * config.rest_angular_speed * k * dt)
    step, still = 0, 0
    for _ in range(1, n_max):
        if step >= push_steps:
            mujoco.mj_step(m, d, k)
            step += k
        else:
            for _ in range(k):
                if step < push_steps:
                    _apply(world, body, point_body, force_body, normal_body)
                mujoco.mj_step(m, d)
                step += 1
                if step == push_steps:
                    # The force stops and the ball leaves at once: the object slides free.
                    d.xfrc_applied[body] = 0.0
                    d.mocap_pos[world.effector_mocap] = withdraw_to
        # mj_step leaves poses at the previous step's state; bring them up to date.
        mujoco.mj_kinematics(m, d)
        ts.append(step * dt)
        ps.append(d.xpos[body].copy())
        qs.append(d.xquat[body].copy())
        js.append(_q(d, qadr))
        if on_sample is not None:
            on_sample(world, step * dt)
        dp = ps[-1] - ps[-2]
        resting = float(dp @ dp) < max_step**2 and abs(float(qs[-1] @ qs[-2])) > min_dot
        still = still + 1 if resting and step > push_steps else 0
        if still >= rest_n:
            break
    d.xfrc_applied[body] = 0.0
    mujoco.mj_forward(m, d)
    return _Track(
        t=np.asarray(ts),
        p_world=np.asarray(ps),
        quat_xyzw=np.roll(np.asarray(qs), -1, axis=1),
        q=np.asarray(js, dtype=float),
        steps=step,
        push_steps=push_steps,
        rest_n=rest_n,
    )


def _show_travel(
    world: World,
    ball: FlyingBall,
    route: FloatArray,
    rate: float,
    on_sample: Callable[[World, float], None],
) -> None:
    """Call ``on_sample`` along the route at ``rate``, with times before contact (< 0)."""
    legs = np.diff(route, axis=0)
    lengths = np.linalg.norm(legs, axis=1)
    total = float(lengths.sum())
    n = int(total / ball.speed * rate)
    ends = np.concatenate([[0.0], np.cumsum(lengths)])
    for i in range(n):
        s = i * ball.speed / rate
        j = min(int(np.searchsorted(ends, s, side="right")) - 1, len(legs) - 1)
        frac = (s - ends[j]) / max(float(lengths[j]), 1e-12)
        ball.place(route[j] + frac * legs[j])
        on_sample(world, s / ball.speed - total / ball.speed)
    ball.place(route[0])


def observe_interaction(
    name: str,
    track: "_Track",
    contact: Contact,
    rng: np.random.Generator,
    config: PushConfig,
    *,
    qadr: int,
    dt: float,
    sim_seconds: float,
) -> Interaction:
    """What the sensor reports of a simulated push: noisy poses, ``moved``, timing.

    Shared by every agent's push (the flying ball here, the robot in
    :mod:`dofscout.agents.robot`), so that all of them observe alike.
    """
    p_obs, quat_obs = observe_poses(
        track.p_world, track.quat_xyzw, rng, config.position_noise, config.orientation_noise
    )
    return Interaction(
        object=name,
        t=track.t,
        p_world=p_obs,
        quat_world=quat_obs,
        moved=moved_beyond_noise(
            p_obs,
            quat_obs,
            rest_n=track.rest_n,
            position_noise=config.position_noise,
            orientation_noise=config.orientation_noise,
            alpha=config.moved_alpha,
        ),
        contact_world=contact.point_world,
        force_world=config.force * contact.direction_world,
        push_duration=track.push_steps * dt,
        sim_seconds=sim_seconds,
        q_true=track.q if qadr >= 0 else None,
    )


def push(
    world: World,
    object_name: str,
    rng: np.random.Generator,
    config: PushConfig | None = None,
    *,
    ball: FlyingBall | None = None,
    on_sample: Callable[[World, float], None] | None = None,
) -> Interaction:
    """Push one object once and observe it; the world keeps the state it ends in.

    Args:
        world: the world, modified in place.
        object_name: the object to push.
        rng: randomness of the contact point and the sensor noise.
        config: push and sensor settings; :class:`PushConfig` defaults if ``None``.
        ball: the flying ball to use; if ``None``, a new one on ``world`` whose
            every move is planned (RRT-Connect, optimisation, timing).
        on_sample: called after every pose sample with the world and the time
            since first contact [s] (e.g. to render a video frame).

    Returns:
        The interaction, with ``t`` from first contact and ``q_true`` the true
        joint coordinate for revolute and prismatic objects.

    Raises:
        SceneError: unknown object, or no reachable surface point.
    """
    config = config if config is not None else PushConfig()
    if ball is None:
        from dofscout.motion import OmplMover  # noqa: PLC0415 — motion builds on agents

        ball = FlyingBall(world, mover=OmplMover(rng))
    m, d = world.model, world.data
    obj = world.object(object_name)
    contact = sample_contact(world, obj.name, rng, ball, config)
    if on_sample is not None:
        _show_travel(world, ball, contact.route, config.sensor_rate, on_sample)
    travel = ball.follow(contact.route[1:])
    mujoco.mj_forward(m, d)
    gt = world.truth[obj.name]
    qadr = int(m.jnt_qposadr[gt.joint]) if gt.joint is not None and gt.kind in _ONE_DOF else -1
    track = _simulate(
        world, body=obj.body, contact=contact, qadr=qadr, config=config, on_sample=on_sample
    )
    dt = float(m.opt.timestep)
    return observe_interaction(
        obj.name, track, contact, rng, config, qadr=qadr, dt=dt,
        sim_seconds=travel + track.steps * dt,
    )  # fmt: skip
