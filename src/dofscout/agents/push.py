"""The agent's actions on an object: push and pull at a contact, observed as noisy poses.

An action is (object, contact, kind). The contact is a reachable point on one
of the object's geoms (:func:`candidate_contacts` samples them, handles first;
:func:`sample_contact` draws the paper's uniformly random one). The ball
flies there, acts for ``duration``, lets go, and the object's pose is recorded
at the sensor rate from first contact until it rests or a timeout.

* ``push``, the paper's action: a fixed force at the contact directed at the
  centre of mass, an external force on the object (``xfrc_applied``) fixed in
  the object's frame (it turns with a door as a finger would).
* ``pull``: the ball grips the surface by suction: the model's connect
  equality :data:`~dofscout.worlds.build.EFFECTOR_GRIP` is switched on between
  the ball and the object at the contact, and the ball is driven out along the
  surface's outward normal (fixed in the object's frame, so it stays normal to
  a turning door), keeping the grip's force at ``force``; the object follows
  only through that constraint. After ``duration`` the grip is switched off.

Either way the rest of the trajectory is pure free sliding under joint
friction, damping and limits: the ball collides with nothing.
"""

from collections import deque
from collections.abc import Callable, Iterator
from dataclasses import dataclass, replace

import numpy as np
from numpy.typing import NDArray

from dofscout.agents.ball import FlyingBall
from dofscout.agents.motion import StraightMover, sphere_clearance
from dofscout.agents.sensor import moved_beyond_noise, observe_poses
from dofscout.errors import ConfigError, SceneError
from dofscout.observation import Interaction
from dofscout.worlds._mj import mujoco
from dofscout.worlds.build import EFFECTOR_GRIP
from dofscout.worlds.world import PerceivedObject, World, is_handle_geom

__all__ = [
    "ACTION_KINDS",
    "ActionTrack",
    "Contact",
    "PushConfig",
    "act",
    "candidate_contacts",
    "check_action",
    "estimate_action_seconds",
    "geom_surface_points",
    "is_handle",
    "is_turn",
    "knob_axis",
    "pull_direction",
    "observe_interaction",
    "push",
    "sample_contact",
    "simulate_action",
    "still_reachable",
    "watched_objects",
    "surface_points",
    "turn_directions",
]

FloatArray = NDArray[np.float64]
#: The kinds of action, in the order strategies and records list them.
ACTION_KINDS: tuple[str, str] = ("push", "pull")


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
        max_stretch: longest the pull's grip stretches to reach ``force`` [m];
            a light part whose inertia needs more is pulled with less.
        grip_stiffness: the grip's stiffness in MuJoCo's direct ``solref``
            form, an acceleration per metre of stretch [1/s^2], undamped: the
            ball is kinematic, so a damper would brake the part it pulls.
        contact_views: directions from which :func:`candidate_contacts` looks
            at each geom.
        contact_rays: rays cast per direction, aimed at random points of the
            geom's bounding box.
        short_approach: the approach tried where the full ``approach`` has no
            room (a burner under a hood, a knob in a recess) [m].
        planned_contacts: most contacts whose route :func:`candidate_contacts`
            plans with the ball's mover when no straight route reaches any
            point of the object.
        max_contact_speed: fastest the effector follows the contact point
            [m/s]: when the point moves faster (a light knob, a kettle spun
            by a force fixed in its frame), the effector lets go there and
            the action ends early (:attr:`ActionTrack.push_steps`); ``inf``
            follows at any speed. A hand lets go at a few m/s: at 10 m/s a
            pull threw ``home``'s kettle off the counter at 5–7 m/s, 1.2–1.5 m
            (seeds 0, 1), and once onto the living-room floor in the swing of
            the sideboard door, which then stopped against it at 0.45 rad
            of its 1.6; at 3 m/s it slides 0.3–0.4 m. Doors, drawers and
            levers in ``home`` move as before (their contacts stay below
            3 m/s), but for the drawers' last few millimetres.
        turn_torque: the torque of a turn of a knob (a pull along one of the
            contact's :attr:`Contact.turns`) [N m]: a finger's, the force
            being this over the contact's distance from the knob's axis (at
            most ``force``). ``force`` itself (3 N m at 2 cm) threw the
            kitchen fixture's stove knobs through their soft stops by up to
            1.5 rad; at 0.3 N m a turn takes a knob about 1.2 rad of its
            1.57, and one pressed into its stop gives by 0.08 rad (MuJoCo's
            soft limit on a light knob), which the sensor sees as a motion
            there and back (at 0.2 N m: 0.72 rad, and 0.05 rad, unseen; 40
            eig steps on the fixture, seeds 0-3: 16 of 16 knobs moved at 0.3,
            13 at 0.2, the others turned first into their stop and then
            believed static). A stiffer knob than the fixture's (0.02 N m of
            friction) keeps a margin.
        stroke: hold the action until the part stalls instead of for
            ``duration``: the force ramps up (:data:`STROKE_RAMP_SECONDS`),
            the contact point is driven at up to ``stroke_speed`` (the force
            eases off linearly above half of it) for up to ``stroke_timeout``,
            once the part runs the force is capped at
            :data:`STALL_FORCE_MARGIN` times the share that started it, and
            the action ends once the point has stayed below ``stall_speed``
            for ``stall_window`` under that cap. A part that
            moved and then stalls under the force has met a stop (friction
            alone cannot hold it: it was overcome to start the motion), so
            the pose where it stalled measures that limit; a part that never
            moves ends as a blocked action. A hand opens a closed kitchen
            door this way; the impulse of ``duration`` slides the part free,
            which is what informs friction.
        stroke_speed: the stroke's top speed of the contact point [m/s].
        stroke_timeout: longest a stroke is held [s].
        stall_speed: the contact point's speed below which a stroke stalls [m/s].
        stall_window: how long the point must stay below ``stall_speed`` [s].
        stall_ease: how long a stalled stroke takes to ease its force down
            to the hold's [s]. Let go in the stall window's 0.15 s, a drawer
            of ``apartment`` pressed at 60 N into its stop (a stop of
            MuJoCo's undamped kind) sprang 2 cm back off it and the stall
            measured nothing; eased over 0.5 s it rests at the stop (0.2493
            of 0.25 m).
        stall_hold: how long a stalled stroke holds its eased force while
            the stall is measured [s]: the samples of its last two thirds are
            averaged (8 at 30 Hz take the sensor's 2 mm to 0.7 mm, against a
            stove burner's 1 cm range). The exploration loop holds longer on a
            small part (``experiments.physical.stall_hold_seconds``).
        watch_before: how long the sensor watches the object at rest before
            first contact, while the agent approaches [s]: the mean of those
            samples is where the object started, the zero of its joint
            coordinate. Without it the zero is the first sample alone, whose
            noise shifts every learned limit alike: on the kitchen fixture a
            1 cm burner's two limits came out 1.7 mm (and 5 mm) too high
            together, under the sensor's 2 mm. Two seconds (60 samples, the
            zero's noise 0.26 mm): a burner's upper stop, measured by a
            stroke's stall, came within 0.5 mm in 11 of 12 runs, against 8 of
            12 after one second.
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
    max_stretch: float = 0.05
    grip_stiffness: float = 3000.0
    contact_views: int = 16
    contact_rays: int = 6
    short_approach: float = 0.08
    planned_contacts: int = 4
    max_contact_speed: float = 3.0
    turn_torque: float = 0.3
    stroke: bool = False
    stroke_speed: float = 0.3
    stroke_timeout: float = 3.0
    stall_speed: float = 0.01
    stall_window: float = 0.15
    stall_ease: float = 0.5
    stall_hold: float = 0.4
    watch_before: float = 2.0

    def __post_init__(self) -> None:
        positive = (
            "force", "duration", "sensor_rate", "timeout", "rest_window", "approach",
            "max_stretch", "grip_stiffness", "short_approach", "turn_torque", "stroke_speed",
            "stroke_timeout", "stall_speed", "stall_window", "stall_ease", "stall_hold",
        )  # fmt: skip
        for name in positive:
            if not 0 < getattr(self, name) < np.inf:
                raise ConfigError(
                    f"PushConfig.{name}: must be finite and > 0, got {getattr(self, name)}"
                )
        if not self.max_contact_speed > 0:
            raise ConfigError(
                f"PushConfig.max_contact_speed: must be > 0, got {self.max_contact_speed}"
            )
        for name in (
            "position_noise", "orientation_noise", "rest_speed", "rest_angular_speed",
            "watch_before",
        ):  # fmt: skip
            if not getattr(self, name) >= 0:
                raise ConfigError(f"PushConfig.{name}: must be >= 0, got {getattr(self, name)}")
        if not 0 < self.moved_alpha < 1:
            raise ConfigError(f"PushConfig.moved_alpha: must lie in (0, 1), got {self.moved_alpha}")
        for name in ("max_tries", "contact_views", "contact_rays", "planned_contacts"):
            if getattr(self, name) < 1:
                raise ConfigError(f"PushConfig.{name}: must be >= 1, got {getattr(self, name)}")


@dataclass(frozen=True)
class Contact:
    """A point on an object's surface where the agent can act.

    Attributes:
        point_world: shape (3,), the contact point [m].
        normal_world: shape (3,), unit outward surface normal there.
        direction_world: shape (3,), unit push direction, towards the centre
            of mass (a pull goes along ``normal_world``).
        route: shape (k, 3), the ball's waypoints from where it was to the
            pre-contact point [m]; ``None`` when not planned yet (:func:`act`
            plans it, and replans a route that starts elsewhere).
        geom: id of the MuJoCo geom hit; -1 when unknown.
        handle: whether that geom is a handle (:func:`is_handle`).
        pull_world: shape (3,), unit direction of a pull here; ``None``: along
            ``normal_world``. On a handle it is the direction the handle sticks
            out of its part (:func:`pull_direction`), the way a hand pulls a
            handle whatever side of the bar it holds.
        approach: length of the ball's straight approach along the normal [m];
            ``None``: :attr:`PushConfig.approach`. The ball withdraws as far.
        body_pose: ``(p_world, quat_world)`` of the body :attr:`geom` belongs
            to when the contact was drawn, shape (3,) [m] and (4,) (x, y, z,
            w); :func:`act` moves the contact with the body where it moved
            since (a door swung by a push on its dial). ``None``: not known.
        turns: on a knob (:func:`knob_axis`), the two unit directions, shape
            (3,) each, that turn it about its axis at this point (tangent to
            the circle about the axis through the point, both senses): where
            a finger drags a knob round; empty elsewhere, and at a point on
            the axis itself.
    """

    point_world: FloatArray
    normal_world: FloatArray
    direction_world: FloatArray
    route: FloatArray | None
    geom: int = -1
    handle: bool = False
    pull_world: FloatArray | None = None
    approach: float | None = None
    body_pose: tuple[FloatArray, FloatArray] | None = None
    turns: tuple[FloatArray, ...] = ()

    def on_body_now(self, world: World) -> "Contact":
        """This contact where its body is now: moved with it, its route to plan again.

        Returns:
            ``self`` where the body has not moved since the contact was drawn
            (or that is not known), else the contact carried along by the
            body's motion.
        """
        if self.body_pose is None or self.geom < 0:
            return self
        d = world.data
        body = int(world.model.geom_bodyid[self.geom])
        p_now = np.array(d.xpos[body], dtype=float)
        q_now = np.roll(np.array(d.xquat[body], dtype=float), -1)
        p_then, q_then = self.body_pose
        turned = 2.0 * np.arccos(min(1.0, abs(float(q_now @ q_then))))
        if np.linalg.norm(p_now - p_then) < _SAME_POSITION and turned < _SAME_ANGLE:
            return self
        from scipy.spatial.transform import Rotation  # noqa: PLC0415

        turn = Rotation.from_quat(q_now) * Rotation.from_quat(q_then).inv()
        return replace(
            self,
            point_world=p_now + turn.apply(self.point_world - p_then),
            normal_world=turn.apply(self.normal_world),
            direction_world=turn.apply(self.direction_world),
            pull_world=None if self.pull_world is None else turn.apply(self.pull_world),
            turns=tuple(turn.apply(t) for t in self.turns),
            route=None,
            body_pose=(p_now, q_now),
        )

    def approach_length(self, config: "PushConfig") -> float:
        """The approach of this contact [m]: its own, else ``config.approach``."""
        return config.approach if self.approach is None else self.approach

    @property
    def pull_direction_world(self) -> FloatArray:
        """Shape (3,), unit direction a pull at this contact goes."""
        return self.normal_world if self.pull_world is None else self.pull_world


def pull_direction(world: World, geom: int, normal_world: FloatArray) -> FloatArray:
    """The direction to pull at a point of ``geom`` with outward normal ``normal_world``.

    Off a handle, the outward normal. On a handle, the direction it sticks out
    of its part: of the face of the body's largest non-handle geom's bounding
    box through which the handle's centre lies farthest out (in units of that
    box's half sizes); the normal when the body has no other geom or the
    handle's centre lies within that box (a lever's tip).

    Returns:
        Shape (3,), a unit vector in the world frame.
    """
    if not is_handle(world, geom):
        return np.asarray(normal_world, dtype=float)
    m, d = world.model, world.data
    body = int(m.geom_bodyid[geom])
    group = next((o for o in world.objects if body in o.bodies), None)
    if group is not None:
        mates: tuple[int, ...] = group.contact_geoms
    else:
        start, count = int(m.body_geomadr[body]), int(m.body_geomnum[body])
        mates = tuple(range(start, start + count))
    others = [g for g in mates if g != geom and not is_handle(world, g)]
    if not others:
        return np.asarray(normal_world, dtype=float)
    main = max(others, key=lambda g: float(np.prod(m.geom_aabb[g, 3:])))
    rot = d.geom_xmat[main].reshape(3, 3)
    centre = d.geom_xpos[main] + rot @ m.geom_aabb[main, :3]
    handle_centre = d.geom_xpos[geom] + d.geom_xmat[geom].reshape(3, 3) @ m.geom_aabb[geom, :3]
    offset = (rot.T @ (handle_centre - centre)) / np.maximum(m.geom_aabb[main, 3:], 1e-9)
    axis = int(np.argmax(np.abs(offset)))
    if abs(offset[axis]) <= 1.0:
        # The handle's centre lies within the part's box (a lever's tip): it
        # sticks out of no face, and the surface normal is the pull.
        return np.asarray(normal_world, dtype=float)
    return np.asarray(np.sign(offset[axis]) * rot[:, axis], dtype=float)


#: Largest radius of a knob's turning cylinder [m]: knobs and dials a hand
#: turns (a stove's, a safe's); a burner plate or a kettle is wider.
KNOB_MAX_RADIUS = 0.05
#: Names that call a part a knob whatever its shape (any case).
KNOB_NAMES = ("knob", "dial")
#: Nearer than this to a knob's axis a point has no arm to turn it [m].
KNOB_MIN_ARM = 0.002


def knob_axis(world: World, name: str) -> tuple[FloatArray, FloatArray] | None:
    """The turning axis of a knob, as a point on it and a unit direction; ``None`` if no knob.

    A knob is seen before any action, as a handle is: the object's largest
    colliding geom is a cylinder of radius at most :data:`KNOB_MAX_RADIUS`
    no longer than it is wide (a disc a finger turns, not a rod or a bar),
    or a body or geom of it is named like one (:data:`KNOB_NAMES`). The
    axis is the cylinder's, else the thinnest axis of the largest geom's
    bounding box (a dial's face normal), through its centre.
    """
    m, d = world.model, world.data
    obj = world.object(name)
    geoms = list(obj.contact_geoms or obj.geoms)
    if not geoms:
        return None
    main = max(geoms, key=lambda g: float(np.prod(m.geom_aabb[g, 3:])))
    cylinder = int(m.geom_type[main]) == int(mujoco.mjtGeom.mjGEOM_CYLINDER)
    radius, half = float(m.geom_size[main, 0]), float(m.geom_size[main, 1])
    disc = cylinder and radius <= KNOB_MAX_RADIUS and half <= radius
    if not disc and not _named_knob(world, obj):
        return None
    rot = d.geom_xmat[main].reshape(3, 3)
    centre = d.geom_xpos[main] + rot @ m.geom_aabb[main, :3]
    axis = rot[:, 2] if cylinder else rot[:, int(np.argmin(m.geom_aabb[main, 3:]))]
    return np.asarray(centre, dtype=float), np.asarray(axis, dtype=float)


def _named_knob(world: World, obj: PerceivedObject) -> bool:
    """Whether a body or geom of ``obj`` is named like a knob (:data:`KNOB_NAMES`)."""
    m = world.model
    names = [mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_BODY, b) for b in obj.bodies or (obj.body,)]
    names += [mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_GEOM, g) for g in obj.geoms]
    return any(k in (n or "").lower() for n in names for k in KNOB_NAMES)


def turn_directions(
    knob: tuple[FloatArray, FloatArray] | None, point: FloatArray
) -> tuple[FloatArray, ...]:
    """The two unit directions that turn a knob about its axis at ``point`` (:attr:`Contact.turns`).

    Empty for no knob or a point within :data:`KNOB_MIN_ARM` of the axis.
    """
    if knob is None:
        return ()
    centre, axis = knob
    r = np.asarray(point, dtype=float) - centre
    r -= float(r @ axis) * axis
    arm = float(np.linalg.norm(r))
    if arm < KNOB_MIN_ARM:
        return ()
    t = np.cross(axis, r) / arm
    t /= float(np.linalg.norm(t))
    return (t, -t)


def is_handle(world: World, geom: int) -> bool:
    """Whether a geom is a handle (:func:`~dofscout.worlds.world.is_handle_geom`).

    It is when its name contains ``handle`` (any case), or it has no name and
    its body's name does.
    """
    return is_handle_geom(world.model, geom)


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
    com = world.centre_of_mass(name)
    geoms = list(obj.contact_geoms or obj.geoms)
    reach = float(np.max(m.geom_rbound[geoms])) * 2.0 + 0.5
    if len(obj.bodies) > 1:
        # Far enough out to start outside the whole group, wherever its bodies are.
        offsets = np.linalg.norm(d.geom_xpos[geoms] - com, axis=1)
        reach += float(np.max(offsets))
    mine = set(obj.bodies or (obj.body,))
    geomid = np.zeros(1, dtype=np.int32)
    normal = np.zeros(3)
    for _ in range(tries):
        u = rng.normal(size=3)
        u /= np.linalg.norm(u)
        origin = com + reach * u
        with world.physical_rays(also=obj.contact_geoms):
            dist = mujoco.mj_ray(m, d, origin, -u, groups, 1, world.effector_body, geomid, normal)
        if dist < 0 or int(m.geom_bodyid[geomid[0]]) not in mine:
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
        route = ball.route(_precontact(world, point, n, config), n, config.approach)
        if route is not None:
            return Contact(point, n, direction, route)
    raise SceneError(f"object {name!r}: no reachable surface point in {config.max_tries} tries")


def _precontact(
    world: World, point: FloatArray, normal: FloatArray, config: PushConfig
) -> FloatArray:
    """Where the ball's centre waits before touching: ``standoff`` off the surface."""
    return point + (world.ball_radius + config.standoff) * normal


def _geom_hits(
    world: World,
    obj: PerceivedObject,
    rng: np.random.Generator,
    config: PushConfig,
    groups: NDArray[np.uint8] | None,
) -> tuple[FloatArray, FloatArray, NDArray[np.int32]]:
    """Visible points of every geom of ``obj``, by rays from many directions at each geom.

    For each geom, ``contact_views`` origins are drawn uniformly on a sphere
    about the geom's bounding-box centre, far enough out for the ball's
    approach; from each, ``contact_rays`` rays (one ``mj_multiRay`` call) aim
    at uniform points of the geom's bounding box, so that small parts (knobs,
    switches, handles) are hit as often as large ones.

    Returns:
        ``(points, normals, geoms)``: shape (k, 3) hits [m], their unit
        outward normals, and the geom hit; only rays whose first hit is on
        the object's body.
    """
    points: list[FloatArray] = []
    normals: list[FloatArray] = []
    hit_geoms: list[NDArray[np.int32]] = []
    mine = np.array(sorted(obj.bodies or (obj.body,)))
    with world.physical_rays(also=obj.contact_geoms):
        for g in obj.contact_geoms:
            _hits_on_geom(
                world, g, mine=mine, rng=rng, config=config, groups=groups, points=points,
                normals=normals, hit_geoms=hit_geoms,
            )  # fmt: skip
    if not points:
        return np.zeros((0, 3)), np.zeros((0, 3)), np.zeros(0, np.int32)
    n = np.concatenate(normals)
    n /= np.maximum(np.linalg.norm(n, axis=1, keepdims=True), 1e-12)
    return np.concatenate(points), n, np.concatenate(hit_geoms)


def geom_surface_points(
    world: World,
    name: str,
    rng: np.random.Generator,
    config: PushConfig | None = None,
    groups: NDArray[np.uint8] | None = None,
) -> tuple[FloatArray, FloatArray, NDArray[np.int32]]:
    """Visible points on an object's own colliding geoms, each geom as often as the others.

    What :func:`candidate_contacts` samples from (before the ball's checks),
    for agents that filter the points their own way (the robot's reach):
    ``contact_views`` directions per geom, ``contact_rays`` rays each, aimed
    at the geom's bounding box, so a 2 cm knob is hit as often as a door.

    Returns:
        ``(points, normals, geoms)``: shape (k, 3) hits [m], shape (k, 3)
        unit outward normals, shape (k,) the geom hit, ordered round robin
        over the geoms (handles first) in a random order within each.
    """
    config = config if config is not None else PushConfig()
    points, normals, geoms = _geom_hits(world, world.object(name), rng, config, groups)
    order = rng.permutation(len(points))
    keys = sorted({int(g) for g in geoms}, key=lambda g: (not is_handle(world, g), g))
    index = np.asarray(_round_robin([_by_geom(geoms, order, g) for g in keys]), dtype=np.intp)
    return points[index], normals[index], geoms[index]


def _hits_on_geom(
    world: World,
    g: int,
    *,
    mine: NDArray[np.int_],
    rng: np.random.Generator,
    config: PushConfig,
    groups: NDArray[np.uint8] | None,
    points: list[FloatArray],
    normals: list[FloatArray],
    hit_geoms: list[NDArray[np.int32]],
) -> None:
    """Append the unoccluded hits on the object's bodies (``mine``) of rays aimed at geom ``g``.

    A view whose origin lies inside a solid (a counter under a knob, a
    carcass's wall beside a drawer, the object's own body) sees nothing from
    outside: its rays hit what lies inside that solid (a knob's back face
    set into a cabinet's front) or the solid's far face from within. Such a
    view is drawn again in another direction, up to :data:`INSIDE_REDRAWS`
    times; a ray whose hit faces away from it (it left a geom) is dropped.
    Measured before on ``home``: 87 of 1216 views (7 %) started inside a
    solid; on a cabinet block with a knob set into its front, 96 of 753
    points lay inside the block (the knob's back face, seen from within).
    """
    m, d = world.model, world.data
    views, rays = config.contact_views, config.contact_rays
    if m.geom_rbound[g] <= 0.0:  # a plane: no centre to aim at
        return
    rot = d.geom_xmat[g].reshape(3, 3)
    centre_local, half = m.geom_aabb[g, :3], m.geom_aabb[g, 3:]
    centre = d.geom_xpos[g] + rot @ centre_local
    far = float(np.linalg.norm(half)) + 2.0 * world.ball_radius + config.standoff + config.approach
    todo = views
    for _ in range(1 + INSIDE_REDRAWS):
        u = rng.normal(size=(todo, 3))
        u /= np.linalg.norm(u, axis=1, keepdims=True)
        targets_local = centre_local + half * rng.uniform(-1.0, 1.0, size=(todo, rays, 3))
        targets = d.geom_xpos[g] + targets_local @ rot.T
        inside = 0
        for k in range(todo):
            origin = centre + far * u[k]
            if _inside_solid(world, origin):
                inside += 1
                continue
            point, normal, geom = _view_hits(world, origin, targets[k], groups, 2.0 * far)
            ok = np.isin(m.geom_bodyid[geom], mine)
            if ok.any():
                points.append(point[ok])
                normals.append(normal[ok])
                hit_geoms.append(geom[ok])
        if not inside:
            return
        todo = inside


#: Times a view whose origin lies inside a solid is drawn again (see :func:`_hits_on_geom`).
INSIDE_REDRAWS = 3


def _inside_solid(world: World, point: FloatArray) -> bool:
    """Whether ``point`` lies inside a colliding geom (the ball centred there is buried)."""
    return sphere_clearance(world, point, cap=0.0) < -world.ball_radius


def _view_hits(
    world: World,
    origin: FloatArray,
    targets: FloatArray,
    groups: NDArray[np.uint8] | None,
    cutoff: float,
) -> tuple[FloatArray, FloatArray, NDArray[np.int32]]:
    """The first hits of rays from ``origin`` at ``targets``: points, normals, geoms.

    Rays that hit nothing are left out, and so are those whose hit's normal
    points along the ray (it left a geom: it started inside one).
    """
    m, d = world.model, world.data
    rays = len(targets)
    out_geom = np.zeros(rays, dtype=np.int32)
    out_dist = np.zeros(rays)
    out_normal = np.zeros(3 * rays)
    vec = targets - origin
    vec /= np.linalg.norm(vec, axis=1, keepdims=True)
    mujoco.mj_multiRay(
        m, d, origin, vec.ravel(), groups, 1, world.effector_body,
        out_geom, out_dist, out_normal, rays, cutoff,
    )  # fmt: skip
    normal = out_normal.reshape(rays, 3)
    ok = (out_geom >= 0) & (out_dist >= 0)
    ok[ok] = np.sum(normal[ok] * vec[ok], axis=1) <= 0.0
    return origin + out_dist[ok, None] * vec[ok], normal[ok], out_geom[ok].copy()


def candidate_contacts(
    world: World,
    name: str,
    rng: np.random.Generator,
    n: int,
    *,
    ball: FlyingBall,
    config: PushConfig | None = None,
    routes: bool = False,
    groups: NDArray[np.uint8] | None = None,
) -> list[Contact]:
    """Up to ``n`` contacts on an object where the ball can act, handles first.

    Points are sampled on the object's geoms themselves (rays from many
    directions at each geom's own centre, see ``contact_views`` and
    ``contact_rays`` in :class:`PushConfig`) and visited round robin over the
    geoms, handle geoms first in each round, so that every geom with a
    reachable point contributes one before any contributes two: every
    reachable handle is included when ``n`` is at least the number of handle
    geoms. The list holds the handle contacts first.

    Every contact returned is on the object's body and seen unoccluded from
    some direction, the ball fits at its pre-contact point (``standoff`` off
    the surface) and at the start of its approach (``approach`` out along the
    normal), and the ball's straight route there from where it is (up to the
    travel altitude, over, down, in; :meth:`FlyingBall.route`) is clear for a
    bundle of rays along each leg (its axis and a ring at the ball's radius),
    all without planning. With ``routes``, the route is also planned with the
    ball's mover (which may be costly) and stored; otherwise :func:`act` plans
    it, and raises in the rare case that a contact passing the ray check has
    no route.

    Args:
        world: the world, at its current state.
        name: the object.
        rng: randomness of the rays.
        n: most contacts wanted (>= 1).
        ball: the flying ball (its size, position and mover).
        config: action settings; :class:`PushConfig` defaults if ``None``.
        routes: plan and check the ball's whole route to each contact.
        groups: geom groups the rays see (MuJoCo's ``geomgroup``); all if ``None``.

    Returns:
        Between 1 and ``n`` contacts.

    Raises:
        ConfigError: ``n`` < 1.
        SceneError: unknown object, or no reachable point on it (the message
            says whether no ray reached the object or the ball had no room).
    """
    config = config if config is not None else PushConfig()
    if n < 1:
        raise ConfigError(f"candidate_contacts: n must be >= 1, got {n}")
    obj = world.object(name)
    com = world.centre_of_mass(name)
    knob = knob_axis(world, name)
    points, normals, geoms = _geom_hits(world, obj, rng, config, groups)
    if len(points) == 0:
        raise SceneError(
            f"object {name!r}: no ray from {config.contact_views} directions per geom "
            "reaches its surface unoccluded"
        )
    handle = {int(g): is_handle(world, int(g)) for g in np.unique(geoms)}
    order = rng.permutation(len(points))
    # Round robin over the geoms hit, handle geoms first: a ray aimed at a
    # handle that hits the part it is mounted on counts for the part.
    queues: dict[int, list[int]] = {}
    for i in order:
        queues.setdefault(int(geoms[i]), []).append(int(i))
    keys = sorted(queues, key=lambda g: (not is_handle(world, g), g))
    # The route's first leg, the lift to the travel altitude, is every contact's.
    here = ball.position
    up = np.array([here[0], here[1], max(ball.altitude, float(here[2]))])
    if not _leg_clear(world, here, up):
        raise SceneError(
            f"object {name!r}: the ball cannot rise from {np.round(here, 3).tolist()} "
            "to its travel altitude"
        )
    chosen: list[Contact] = []
    seen: set[int] = set()
    while len(chosen) < n and any(queues[g] for g in keys):
        for g in keys:
            if len(chosen) >= n:
                break
            while queues[g]:
                i = queues[g].pop()
                if i in seen:
                    continue
                seen.add(i)
                g_hit = int(geoms[i])
                contact = _reachable(
                    world, ball, config, point=points[i], normal=normals[i], com=com,
                    geom=g_hit, handle=handle[g_hit], routes=routes, up=up, knob=knob,
                )  # fmt: skip
                if contact is not None:
                    chosen.append(contact)
                    break
    if not chosen:
        chosen = _planned_contacts(
            world, ball, config, points=points, normals=normals, geoms=geoms, com=com,
            handle=handle, order=_round_robin([_by_geom(geoms, order, g) for g in keys]),
            knob=knob,
        )  # fmt: skip
    if not chosen:
        raise SceneError(
            f"object {name!r}: none of {len(points)} visible surface points has room "
            f"for the ball (radius {world.ball_radius} m) and its approach "
            f"({config.approach} or {config.short_approach} m along the normal), "
            "or a route there"
        )
    return sorted(chosen, key=lambda c: not c.handle)


def _round_robin(queues: list[list[int]]) -> list[int]:
    """The queues' items taken one from each in turn: every queue's first, then seconds, ..."""
    longest = max((len(q) for q in queues), default=0)
    return [q[k] for k in range(longest) for q in queues if k < len(q)]


def _by_geom(geoms: NDArray[np.int32], order: NDArray[np.int_], g: int) -> list[int]:
    """The indices of ``order`` whose point lies on geom ``g``, in that order."""
    return [int(i) for i in order if int(geoms[i]) == g]


def _planned_contacts(
    world: World,
    ball: FlyingBall,
    config: PushConfig,
    *,
    points: FloatArray,
    normals: FloatArray,
    geoms: NDArray[np.int32],
    com: FloatArray,
    handle: dict[int, bool],
    order: list[int],
    knob: tuple[FloatArray, FloatArray] | None = None,
) -> list[Contact]:
    """Contacts that only a planned route reaches: the fallback of :func:`candidate_contacts`.

    A point whose straight route is blocked (a burner under a hood, a knob
    behind a lip) is kept when the ball fits at its pre-contact point and at
    the start of an approach (``approach``, else ``short_approach``) whose
    straight leg is clear, and the ball's mover plans a route there; at most
    ``planned_contacts`` plans, one point per geom first.
    """
    chosen: list[Contact] = []
    plans = 0
    for i in order:
        if plans >= config.planned_contacts:
            break
        point, normal, g = points[i], normals[i], int(geoms[i])
        goal = _precontact(world, point, normal, config)
        if sphere_clearance(world, goal, cap=0.05) < _APPROACH_MARGIN:
            continue
        for approach in (config.approach, min(config.short_approach, config.approach)):
            entry = goal + approach * normal
            if sphere_clearance(world, entry, cap=0.05) < _APPROACH_MARGIN:
                continue
            if not _leg_clear(world, entry, goal):
                continue
            plans += 1
            route = ball.route(goal, normal, approach)
            if route is None:
                break
            to_com = com - point
            length = float(np.linalg.norm(to_com))
            chosen.append(
                Contact(
                    np.array(point), np.array(normal),
                    to_com / length if length > 1e-12 else -normal, route, geom=g,
                    handle=handle[g], pull_world=pull_direction(world, g, normal)
                    if handle[g] else None,
                    approach=None if approach == config.approach else approach,
                    body_pose=_body_pose(world, g), turns=turn_directions(knob, point),
                )
            )  # fmt: skip
            break
    return chosen


#: Clearance the ball keeps at the ends of its approach [m] (the straight mover's margin).
_APPROACH_MARGIN = 0.005
#: Rays of the route check: the axis and a ring at the ball's radius.
_RING = np.array(
    [[0.0, 0.0]]
    + [[np.cos(a), np.sin(a)] for a in np.linspace(0.0, 2.0 * np.pi, 6, endpoint=False)]
)


def _leg_clear(world: World, start: FloatArray, end: FloatArray) -> bool:
    """Whether rays from ``start`` to ``end`` and to a ring at the ball's radius about it are free.

    One ``mj_multiRay``: a cheap stand-in for sweeping the ball along the leg.
    """
    m, d = world.model, world.data
    axis = end - start
    length = float(np.linalg.norm(axis))
    if length < 1e-9:
        return True
    u = axis / length
    # Two unit vectors across u, written out (np.cross is slow for 3-vectors).
    # u x (1, 0, 0), or u x (0, 1, 0) when u is near the x axis.
    a = np.array([0.0, u[2], -u[1]]) if abs(u[0]) < 0.9 else np.array([-u[2], 0.0, u[0]])
    a /= np.sqrt(a @ a)
    b = np.array([u[1] * a[2] - u[2] * a[1], u[2] * a[0] - u[0] * a[2], u[0] * a[1] - u[1] * a[0]])
    targets = end + world.ball_radius * (_RING[:, :1] * a + _RING[:, 1:] * b)
    vec = targets - start
    reach = np.linalg.norm(vec, axis=1)
    vec /= reach[:, None]
    n = len(targets)
    geom = np.zeros(n, dtype=np.int32)
    dist = np.zeros(n)
    with world.physical_rays():
        mujoco.mj_multiRay(
            m, d, start, vec.ravel(), None, 1, world.effector_body, geom, dist, None, n,
            float(reach.max()),
        )  # fmt: skip
    return not bool(np.any((geom >= 0) & (dist >= 0) & (dist < reach)))


def _route_clear(world: World, up: FloatArray, goal: FloatArray, entry: FloatArray) -> bool:
    """Whether the ball's straight route to ``goal`` looks free, without planning.

    The route is :meth:`FlyingBall.route`'s after its first leg (from ``up``,
    the ball lifted to its travel altitude, over, down to ``entry``, in to
    ``goal``); the ball must fit at ``entry`` and ``goal`` (sphere distances)
    and every leg must pass :func:`_leg_clear`. The approach, the leg that
    ends beside the object, is swept by the ball itself too (the straight
    mover's sphere tracing): the ray bundle's ring can pass a corner that
    the ball does not (a handle beside a door's frame: the ball stopped 5 cm
    short of its pre-contact point, 6 mm from the frame's post).
    """
    if sphere_clearance(world, goal, cap=0.05) < _APPROACH_MARGIN:
        return False
    if sphere_clearance(world, entry, cap=0.05) < _APPROACH_MARGIN:
        return False
    over = np.array([entry[0], entry[1], max(float(up[2]), float(entry[2]))])
    legs = ((entry, goal), (over, entry), (up, over))
    if not all(_leg_clear(world, a, b) for a, b in legs):
        return False
    return StraightMover(margin=_APPROACH_MARGIN).plan(world, entry, goal).reached


def still_reachable(world: World, ball: FlyingBall, contact: Contact, config: PushConfig) -> bool:
    """Whether the ball's straight route to a contact drawn earlier is still clear.

    From where the ball is, or else from its home (where :class:`SceneEnvironment`
    flies it when no route is found): another part may have moved into the
    way since the contact was drawn (a door swung open across a wall's point).
    """
    goal = _precontact(world, contact.point_world, contact.normal_world, config)
    entry = goal + contact.approach_length(config) * contact.normal_world
    for start in (ball.position, np.asarray(world.ball_home, dtype=float)):
        up = np.array([start[0], start[1], max(ball.altitude, float(start[2]))])
        if _leg_clear(world, start, up) and _route_clear(world, up, goal, entry):
            return True
    return False


def _reachable(
    world: World,
    ball: FlyingBall,
    config: PushConfig,
    *,
    point: FloatArray,
    normal: FloatArray,
    com: FloatArray,
    geom: int,
    handle: bool,
    routes: bool,
    up: FloatArray,
    knob: tuple[FloatArray, FloatArray] | None = None,
) -> Contact | None:
    """The contact at ``point`` if the ball fits there and can approach along the normal."""
    goal = _precontact(world, point, normal, config)
    entry = goal + config.approach * normal
    if not _route_clear(world, up, goal, entry):
        return None
    route = None
    if routes:
        route = ball.route(goal, normal, config.approach)
        if route is None:
            return None
    to_com = com - point
    length = float(np.linalg.norm(to_com))
    direction = to_com / length if length > 1e-12 else -normal
    pull = pull_direction(world, geom, normal) if handle else None
    return Contact(
        np.array(point), np.array(normal), direction, route, geom=geom, handle=handle,
        pull_world=pull, body_pose=_body_pose(world, geom), turns=turn_directions(knob, point),
    )  # fmt: skip


#: Below these a body has not moved since its contact was drawn [m], [rad]:
#: a part at rest settles less (a kettle on its counter 0.1 mm), and a contact
#: this close to where it was still lies within the ball's 5 mm margins.
_SAME_POSITION, _SAME_ANGLE = 1e-3, 5e-3


def _body_pose(world: World, geom: int) -> tuple[FloatArray, FloatArray]:
    """``(p_world, quat_world)`` (x, y, z, w) of the body a geom belongs to, now."""
    body = int(world.model.geom_bodyid[geom])
    d = world.data
    return np.array(d.xpos[body], dtype=float), np.roll(np.array(d.xquat[body], dtype=float), -1)


def _q(d: "mujoco.MjData", qadr: int) -> float:
    return float(d.qpos[qadr]) if qadr >= 0 else 0.0


class _PushForce:
    """The push: a fixed force at the body-fixed contact point, the ball kept on it."""

    def __init__(
        self,
        world: World,
        body: int,
        point_body: FloatArray,
        force_body: FloatArray,
        normal_body: FloatArray,
    ) -> None:
        self.world, self.body = world, body
        self.point_body, self.force_body, self.normal_body = point_body, force_body, normal_body
        #: The share of the force applied (a stroke eases off near its top speed).
        self.scale = 1.0

    def start(self) -> None:
        """Nothing to switch on: the force is set before every step."""

    def hold(self) -> None:
        """Set the force at the contact point's current place, and the ball on it."""
        w, body = self.world, self.body
        d = w.data
        rot = d.xmat[body].reshape(3, 3)
        p_world = d.xpos[body] + rot @ self.point_body
        f = self.scale * (rot @ self.force_body)
        r = p_world - d.xipos[body]
        d.xfrc_applied[body, :3] = f
        # Torque about the centre of mass, r x f, written out: np.cross is slow for 3-vectors.
        d.xfrc_applied[body, 3] = r[1] * f[2] - r[2] * f[1]
        d.xfrc_applied[body, 4] = r[2] * f[0] - r[0] * f[2]
        d.xfrc_applied[body, 5] = r[0] * f[1] - r[1] * f[0]
        d.mocap_pos[w.effector_mocap] = p_world + w.ball_radius * (rot @ self.normal_body)

    def after_step(self) -> None:
        """Nothing to measure: the force is exact."""

    def stop(self) -> None:
        """Remove the force."""
        self.world.data.xfrc_applied[self.body] = 0.0


@dataclass(frozen=True)
class ActionTrack:
    """The true track of one action: samples from first contact, and its timing.

    Attributes:
        t: shape (n,), sample times from first contact [s].
        p_world: shape (n, 3), true body-frame positions [m].
        quat_xyzw: shape (n, 4), true orientations, scalar last.
        q: shape (n,), true joint coordinate (0 where the object has none).
        steps: physics steps simulated.
        push_steps: physics steps of the action itself.
        rest_n: samples at rest that ended the observation.
        stalled_from: for a stroke (:attr:`PushConfig.stroke`) that moved the
            part and then stalled under the force, the time the stall began
            [s] (the stroke ended :attr:`PushConfig.stall_window` later);
            ``None`` otherwise.
        others: the watched objects (``watch`` of :func:`simulate_action`)
            that moved during the action (by :data:`_SAME_POSITION` or
            :data:`_SAME_ANGLE` from where they started, at some sample):
            ``(name, p_world, quat_xyzw, q)`` each, at the same sample times.
    """

    t: FloatArray
    p_world: FloatArray
    quat_xyzw: FloatArray
    q: FloatArray
    steps: int
    push_steps: int
    rest_n: int
    stalled_from: float | None = None
    others: tuple[tuple[str, FloatArray, FloatArray, FloatArray], ...] = ()


#: One object the sensor watches during an action besides the acted one:
#: its name, its representative body and the ``qpos`` address of its one-DOF
#: joint (-1 if none).
Watched = tuple[str, int, int]


def watched_objects(world: World, name: str) -> tuple[Watched, ...]:
    """Every object of ``world`` but ``name``, as :func:`simulate_action` watches them.

    A part coupled to the acted one (doors on one tendon, a URDF mimic joint)
    or knocked by it moves during the action too; the sensor sees the whole
    scene, so what it saw of those is the action's observation of them.
    """
    m = world.model
    out = []
    for other in world.names:
        if other == name:
            continue
        gt = world.truth[other]
        joint = gt.scored_joint  # the true coordinate recorded, for the evaluation
        qadr = int(m.jnt_qposadr[joint]) if joint is not None else -1
        out.append((other, int(world.object(other).body), qadr))
    return tuple(out)


class _Watching:
    """The poses of the watched objects (:func:`watched_objects`), sampled with the acted one's."""

    def __init__(self, d: "mujoco.MjData", watch: tuple[Watched, ...]) -> None:
        self.d, self.watch = d, watch
        self.bodies = np.array([w[1] for w in watch], dtype=np.intp)
        self.qadr = np.array([w[2] for w in watch], dtype=np.intp)
        self.samples: list[tuple[FloatArray, FloatArray, FloatArray]] = []
        self.sample()

    def sample(self) -> None:
        """Keep every watched object's body pose and joint coordinate now."""
        if not self.watch:
            return
        d, has_q = self.d, self.qadr >= 0
        q = np.zeros(len(self.qadr))
        q[has_q] = d.qpos[self.qadr[has_q]]
        self.samples.append((d.xpos[self.bodies], d.xquat[self.bodies], q))

    def moved(self) -> tuple[tuple[str, FloatArray, FloatArray, FloatArray], ...]:
        """The tracks (see :attr:`ActionTrack.others`) of the watched objects that moved."""
        if not self.watch:
            return ()
        p, quat, q = (np.asarray(x) for x in zip(*self.samples, strict=True))  # (n, k, ...)
        shift = np.linalg.norm(p - p[:1], axis=2).max(axis=0)
        turn = (1.0 - np.abs(np.sum(quat * quat[:1], axis=2))).max(axis=0)  # ≈ angle²/8
        moved = (shift > _SAME_POSITION) | (turn > _SAME_ANGLE**2 / 8.0)
        return tuple(
            (self.watch[j][0], p[:, j].copy(), np.roll(quat[:, j], -1, axis=1), q[:, j].copy())
            for j in np.flatnonzero(moved)
        )


#: Impedance (MuJoCo ``solimp``) of the grip: low, a soft constraint.
_GRIP_IMPEDANCE = 0.01


class _Grip:
    """The ball's suction grip on a body, through the model's connect equality.

    While on, the ball is kept ``stretch`` out from the gripped point along the
    pull direction (both fixed in the body's frame); after every physics step
    the stretch is rescaled so that the grip's constraint force along the pull
    approaches ``force`` (the constraint is an undamped spring: its force grows
    with the stretch), within ``(0, max_stretch]``.
    """

    def __init__(
        self,
        world: World,
        body: int,
        point_body: FloatArray,
        direction_body: FloatArray,
        config: PushConfig,
        *,
        calibrate: bool = False,
    ) -> None:
        m = world.model
        self.world, self.body, self.config = world, body, config
        self.calibrate = calibrate
        self.eq = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_EQUALITY, EFFECTOR_GRIP)
        if self.eq < 0:
            raise SceneError(
                f"world {world.name!r}: no grip equality {EFFECTOR_GRIP!r}; "
                "build the model with dofscout.worlds.build.add_effector"
            )
        self.point_body, self.direction_body = point_body, direction_body
        self.stretch = 0.1 * config.max_stretch
        self.forces: list[float] = []
        #: The share of ``force`` aimed at (a stroke eases off near its top speed).
        self.scale = 1.0

    def start(self) -> None:
        """Grip: the ball's surface point at the contact joins the body's point."""
        m, d = self.world.model, self.world.data
        m.eq_obj2id[self.eq] = self.body
        m.eq_solref[self.eq] = (-self.config.grip_stiffness, 0.0)
        # A low impedance makes the grip compliant in every direction (a
        # spring whose force is set by the stretch, not by the part's
        # inertia): a stiff grip would hold the point against its own arc,
        # across the pull, where a hinge allows no motion, and jam the door.
        m.eq_solimp[self.eq] = (_GRIP_IMPEDANCE, _GRIP_IMPEDANCE, 0.001, 0.5, 2.0)
        m.eq_data[self.eq, 3:6] = self.point_body
        self.hold()
        d.eq_active[self.eq] = 1
        if self.calibrate:
            self._calibrate()

    def _calibrate(self) -> None:
        """Size the first stretch to the part: one trial step, undone (turns of a knob).

        The first stretch (a tenth of ``max_stretch``) pulled a stove knob of
        the kitchen fixture, 2 cm from its axis, with 7 kN in one step, which
        the stretch's halving per step could not catch up with: the knob was
        thrown at 140 rad/s and through its stop by 1.5 rad. Where the trial
        step's force exceeds twice ``force`` (more than one step's rescaling
        can mend), the stretch is scaled to ``force`` and the grip starts over
        from the state before the trial. Only turns are calibrated: the first
        step of other pulls is as it was (on ``home`` 95 of 169 pulls start
        at 4-8 times ``force`` for that one step).
        """
        m, d = self.world.model, self.world.data
        what = mujoco.mjtState.mjSTATE_INTEGRATION
        state = np.zeros(mujoco.mj_stateSize(m, what))
        mujoco.mj_getState(m, d, state, what)
        mujoco.mj_step(m, d)
        f = self._force()
        mujoco.mj_setState(m, d, state, what)
        mujoco.mj_forward(m, d)
        target = self.scale * self.config.force  # a stroke's first share (its ramp)
        if f > 2.0 * target:
            self.stretch *= target / f
            self.hold()

    def hold(self) -> None:
        """Put the ball ``stretch`` out from the gripped point, along the pull.

        The grip's anchor on the ball is the ball's surface point facing the
        object (the mocap ball does not turn, so the anchor turns with the pull).
        """
        w = self.world
        m, d = w.model, w.data
        # mj_step leaves the poses one step behind: the grip must hold the point where it is.
        mujoco.mj_kinematics(m, d)
        rot = d.xmat[self.body].reshape(3, 3)
        p_world = d.xpos[self.body] + rot @ self.point_body
        pull = rot @ self.direction_body
        m.eq_data[self.eq, :3] = -w.ball_radius * pull
        d.mocap_pos[w.effector_mocap] = p_world + (self.stretch + w.ball_radius) * pull

    def after_step(self) -> None:
        """Rescale the stretch towards ``force`` from the last step's grip force."""
        f = self._force()
        self.forces.append(f)
        target = self.scale * self.config.force
        # A stroke at its top speed (no force wanted) eases the grip, however slack it is.
        slack = 0.5 if target <= 0.0 else 2.0
        gain = slack if f <= 1e-9 or target <= 0.0 else float(np.clip(target / f, 0.5, 2.0))
        self.stretch = min(self.stretch * gain, self.config.max_stretch)

    def _force(self) -> float:
        """The grip's force along the pull in the last step [N]."""
        d = self.world.data
        nefc = int(d.nefc)
        rows = (d.efc_type[:nefc] == mujoco.mjtConstraint.mjCNSTR_EQUALITY) & (
            d.efc_id[:nefc] == self.eq
        )
        # The connect's rows are the world axes; its force on the ball is minus
        # the pull. Only the pull's component counts: across it a hinge or
        # slide carries any force without motion.
        rot = d.xmat[self.body].reshape(3, 3)
        # A grip on a body fixed to the world (a wall) joins two bodies that
        # cannot move, and MuJoCo then emits no rows for it: no force.
        force_rows = d.efc_force[:nefc][rows]
        return (
            max(-float(force_rows @ (rot @ self.direction_body)), 0.0)
            if force_rows.size == 3
            else 0.0
        )

    def stop(self) -> None:
        """Let go: the equality off, and the body back to the world in the model."""
        m, d = self.world.model, self.world.data
        d.eq_active[self.eq] = 0
        m.eq_obj2id[self.eq] = 0


def _withdraw(
    world: World, body: int, point_body: FloatArray, normal_body: FloatArray, approach: float
) -> None:
    """Put the ball ``approach`` out along the contact's normal, where it now is [m]."""
    d = world.data
    rot = d.xmat[body].reshape(3, 3)
    here = d.xpos[body] + rot @ point_body
    d.mocap_pos[world.effector_mocap] = here + (world.ball_radius + approach) * (rot @ normal_body)


def simulate_action(
    world: World,
    *,
    body: int,
    contact: Contact,
    qadr: int,
    config: PushConfig,
    on_sample: Callable[[World, float], None] | None,
    kind: str = "push",
    watch: tuple[Watched, ...] = (),
) -> ActionTrack:
    """Act for ``duration`` (a stroke: until the part stalls), then observe it until it rests.

    Shared by every agent: the ball's :func:`act` and the robot's push, which
    place their effector at the contact first. ``qadr`` is the ``qpos``
    address of the object's one-DOF joint, -1 if none. The objects of
    ``watch`` (:func:`watched_objects`) are sampled alongside, and those that
    moved are kept in :attr:`ActionTrack.others`.
    """
    m, d = world.model, world.data
    rot0 = d.xmat[body].reshape(3, 3).copy()
    point_body = rot0.T @ (contact.point_world - d.xpos[body])
    normal_body = rot0.T @ contact.normal_world
    effector = _effector(
        world, body=body, point_body=point_body, normal_body=normal_body, contact=contact,
        config=config, kind=kind,
    )  # fmt: skip
    dt = float(m.opt.timestep)
    k = max(1, round(1.0 / (config.sensor_rate * dt)))
    stroke = _Stroke(m, d, body, point_body, config) if config.stroke else None
    # A stroke's timeout bounds its drive; its ease and hold come after (_Stroke.stalled).
    held = config.stroke_timeout + config.stall_ease + config.stall_hold
    push_steps = max(1, round((held if stroke else config.duration) / dt))
    n_max = int(np.ceil(config.timeout / (k * dt))) + 1
    rest_n = max(1, int(np.ceil(config.rest_window / (k * dt))))
    ts, ps, qs, js = [0.0], [d.xpos[body].copy()], [d.xquat[body].copy()], [_q(d, qadr)]
    watching = _Watching(d, watch)
    if on_sample is not None:
        on_sample(world, 0.0)
    saved = _Snapshot(m, d)
    if stroke is not None:
        effector.scale = stroke.ramp  # the ramp's first step, which a grip is sized to
    effector.start()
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
            step, push_steps = _acting_period(
                world, effector, stroke, body=body, point_body=point_body,
                normal_body=normal_body, approach=contact.approach_length(config),
                config=config, steps=(step, push_steps, k),
            )  # fmt: skip
        # mj_step leaves poses at the previous step's state; bring them up to date.
        mujoco.mj_kinematics(m, d)
        ts.append(step * dt)
        ps.append(d.xpos[body].copy())
        qs.append(d.xquat[body].copy())
        js.append(_q(d, qadr))
        watching.sample()
        if on_sample is not None:
            on_sample(world, step * dt)
        dp = ps[-1] - ps[-2]
        resting = float(dp @ dp) < max_step**2 and abs(float(qs[-1] @ qs[-2])) > min_dot
        still = still + 1 if resting and step > push_steps else 0
        if still >= rest_n:
            break
    effector.stop()
    saved.check(world, f"a {kind} on body {body}")
    mujoco.mj_forward(m, d)
    return ActionTrack(
        t=np.asarray(ts),
        p_world=np.asarray(ps),
        quat_xyzw=np.roll(np.asarray(qs), -1, axis=1),
        q=np.asarray(js, dtype=float),
        steps=step,
        push_steps=push_steps,
        rest_n=rest_n,
        stalled_from=stroke.stalled_from(dt) if stroke is not None else None,
        others=watching.moved(),
    )


def _held_samples(track: ActionTrack, dt: float) -> slice | None:
    """The samples of a stroke's stall hold (its measurement), or ``None`` if it did not stall."""
    if track.stalled_from is None:
        return None
    t = np.asarray(track.t)
    start = int(np.searchsorted(t, track.stalled_from - 1e-9))
    stop = int(np.searchsorted(t, track.push_steps * dt + 1e-9, side="right"))
    return slice(start, max(start, stop))


def _effector(
    world: World,
    *,
    body: int,
    point_body: FloatArray,
    normal_body: FloatArray,
    contact: "Contact",
    config: PushConfig,
    kind: str,
) -> "_PushForce | _Grip":
    """What applies an action's force: the ball's push, or its grip for a pull.

    A grip is sized to the part by a trial step for a knob's turn and for a
    stroke (:meth:`_Grip._calibrate`).
    """
    rot = world.data.xmat[body].reshape(3, 3)
    turn = kind == "pull" and is_turn(contact)
    if kind == "pull" and not (turn and config.stroke):
        pull_body = rot.T @ contact.pull_direction_world
        return _Grip(world, body, point_body, pull_body, config, calibrate=turn or config.stroke)
    # A stroke turns a knob as a fingertip does, with a force along the
    # contact's turn, fixed in the knob: held for seconds, the grip's
    # spring (sized for a light knob's tenth of a second) drove the
    # kitchen fixture's knobs through their soft stops at 2-4 kN.
    way = contact.pull_direction_world if turn else contact.direction_world
    return _PushForce(world, body, point_body, rot.T @ (config.force * way), normal_body)


def _acting_period(
    world: World,
    effector: "_PushForce | _Grip",
    stroke: "_Stroke | None",
    *,
    body: int,
    point_body: FloatArray,
    normal_body: FloatArray,
    approach: float,
    config: PushConfig,
    steps: tuple[int, int, int],
) -> tuple[int, int]:
    """One sensor period of physics steps while the action may be on.

    ``steps`` is (steps so far, the action's length in steps, steps per
    period); returns the first two after the period: the action ends early
    where the point runs away or a stroke has stalled.
    """
    m, d = world.model, world.data
    step, push_steps, k = steps
    for _ in range(k):
        if step < push_steps:
            effector.scale = stroke.scale() if stroke is not None else 1.0
            effector.hold()
        mujoco.mj_step(m, d)
        step += 1
        # A point that runs away faster than a hand follows is let go there.
        push_steps = _ends_early(
            m, d, body=body, point_body=point_body, config=config, step=step,
            push_steps=push_steps,
        )  # fmt: skip
        if stroke is not None and step < push_steps and stroke.stalled():
            push_steps = step
        if step < push_steps:
            effector.after_step()
        elif step == push_steps:
            # The action stops and the ball leaves at once: the object slides free.
            effector.stop()
            _withdraw(world, body, point_body, normal_body, approach)
    return step, push_steps


class _Stroke:
    """A stroke's speed control and stall test (:attr:`PushConfig.stroke`), step by step.

    Three phases: drive (the force ramping up, capped once the part runs,
    up to ``stroke_speed``) until the point, under the cap, has moved
    less than ``stall_speed`` × ``stall_window`` over the last
    ``stall_window`` (a displacement, not a speed: a drawer held against its
    stop by the grip chatters above 1 cm/s and never stalled); then ease the force
    down to :data:`STALL_HOLD_SHARE` of it over ``stall_ease``; then hold it
    there for ``stall_hold``, the end of which is the stall's measurement; the
    ease starts from the share the part stalled under. A part pressed
    with the whole force sinks into a soft stop by force over the stop's
    stiffness, and MuJoCo scales that stiffness with the part's inertia: a
    stove burner of the kitchen fixture (a 1 cm slide) stalled 8 mm beyond
    its stop at 150 N, and 0.5 mm beyond at 7.5 N; at 3 N, 0.2 mm.
    """

    def __init__(
        self,
        m: "mujoco.MjModel",
        d: "mujoco.MjData",
        body: int,
        point_body: FloatArray,
        config: PushConfig,
    ) -> None:
        self.m, self.d, self.body, self.point_body, self.config = m, d, body, point_body, config
        dt = float(m.opt.timestep)
        self.window = max(2, round(config.stall_window / dt))
        self.ease = max(1, round(config.stall_ease / dt))
        self.hold = max(1, round(config.stall_hold / dt))
        self.stall_move = config.stall_speed * self.window * dt  # what a window's stall may move
        self.steps = 0  # steps taken
        self.slow = 0  # window steps once the point moved less than a stall over a window
        self.trail: deque[FloatArray] = deque(maxlen=self.window)  # its last places
        self.ran = False  # whether the point ever ran clearly faster than a stall
        self.eased = -1  # steps since the ease began (-1: driving)
        self.anchor = np.zeros(3)  # where the point stalled
        self.lost = False  # whether the eased force let the part leave its stall
        self.drive_steps = round(config.stroke_timeout / dt)  # the drive's timeout
        self.level = 0.0  # the drive's last share of the force
        self.cap = 1.0  # the share the drive may reach (STALL_FORCE_MARGIN once it ran)
        self.dt = dt
        self.ramp = dt / STROKE_RAMP_SECONDS  # the most the share may grow a step
        self.start: FloatArray | None = None  # where the point was at the first step
        self.met = False  # whether the part came back against the stroke (met a stop)
        self.frontier = 0.0  # the farthest the point went from its start [m]

    def scale(self) -> float:
        """The share of the force for the next step; advances the phases."""
        self.steps += 1
        here = self.d.xpos[self.body] + self.d.xmat[self.body].reshape(3, 3) @ self.point_body
        if self.eased >= 0:
            self.eased += 1
            self.lost = self.lost or float(np.linalg.norm(here - self.anchor)) > STALL_DRIFT
            top = self.level  # the share it stalled under
            return float(
                max(STALL_HOLD_SHARE, top - (top - STALL_HOLD_SHARE) * self.eased / self.ease)
            )
        self.trail.append(here)
        # The point's speed over the last few steps (SPEED_STEPS): a light
        # part's point rattles at a stop (a faucet spout's above the top
        # speed, step to step), which is no motion to ease off for.
        n = min(len(self.trail) - 1, SPEED_STEPS)
        if self.start is None:
            self.start = here.copy()
        v = (
            float(np.linalg.norm(here - self.trail[-1 - n])) / (n * self.dt)
            if n > 0
            else _point_speed(self.m, self.d, self.body, self.point_body)
        )
        # A part that comes back against the stroke, along the way it went,
        # met a stop (or a spring): from then on the stroke presses at its
        # cap, as a hand does, and no longer eases for speed. Eased by its
        # speed there, the force fell to nothing each time the part ran back
        # onto a stop that bounces, and it bounced again: apartment's drawer
        # (a stop of MuJoCo's undamped kind) rebounded 5 cm at every press,
        # home's patio door 2 cm, for the stroke's 3 s, and neither stalled
        # (30 of the 65 strokes of movable parts on apartment in 10 runs × 30
        # steps each of eig and of round robin, main 5d50c63, ended so).
        gone = here - self.start
        out = float(np.linalg.norm(gone))  # how far the point is from where it began
        if self.ran and n > 0 and out > STROKE_WAY_MIN:
            along = float(np.dot(here - self.trail[-1 - n], gone)) / (n * self.dt * out)
            self.met = self.met or along < -STALL_RUN_FACTOR * self.config.stall_speed
        # A halt counts where the point is as far out as it ever went: a
        # part bouncing off its stop halts for an instant at each turn, short
        # of the stop (apartment's drawer, 1.7 cm short, then sprang back as
        # the force eased).
        self.frontier = max(self.frontier, out)
        out_there = out >= self.frontier - STALL_FRONTIER
        if v > STALL_RUN_FACTOR * self.config.stall_speed and not self.ran:
            self.ran = True
            self.cap = min(1.0, max(STALL_FORCE_MARGIN * self.level, STROKE_MIN_CAP))
        if len(self.trail) == self.window:
            moved = float(np.linalg.norm(here - self.trail[0]))
            self.slow = self.window if moved < self.stall_move else 0
        if self.slow >= self.window:
            if not self.ran and self.level >= 1.0:  # never moved: blocked, nothing to ease
                return 0.0
            # A stall is a halt under the stroke's whole force (its cap), not
            # one while the force ramps back up after friction stopped the part.
            if self.ran and self.level >= self.cap and out_there:
                self.eased, self.anchor = 0, here
        # The force ramps up (STROKE_RAMP_SECONDS) and eases off near the top
        # speed. Without the ramp the whole force on the spout threw its point
        # past 3 m/s in a step, and every stroke ended there (a point a hand
        # cannot follow), short of the stop.
        # Once the part ran, the force is capped at STALL_FORCE_MARGIN times
        # the share that started it: a hand presses a light part gently. Under
        # the whole force a faucet's spout (0.2 kg) rattled 8 mm at its stop
        # for the stroke's 3 s and never stalled.
        wanted = (
            self.cap
            if self.met
            else float(np.clip(2.0 * (1.0 - v / self.config.stroke_speed), 0.0, self.cap))
        )
        self.level = min(wanted, self.level + self.ramp)
        return self.level

    def stalled(self) -> bool:
        """Whether the stroke ends now: blocked all along, or the stall's hold is over."""
        blocked = self.slow >= self.window and not self.ran and self.level >= 1.0
        timed_out = self.eased < 0 and self.steps >= self.drive_steps
        return blocked or timed_out or self.eased >= self.ease + self.hold

    def stalled_from(self, dt: float) -> float | None:
        """When the stall's measurement began [s], if the part moved and stalled there.

        The hold's last two thirds: in its first the part settles out of the
        soft stop (a burner from 2 mm beyond it to 0.2 mm in 0.1 s).
        """
        if self.eased < self.ease + self.hold or self.lost:
            return None
        return (self.steps - (2 * self.hold) // 3) * dt


#: How far the point may leave where a stroke stalled while the force eases
#: and holds [m]: farther, the eased force let the part go (an undamped drawer
#: of ``apartment`` sprang 15 cm back off its stop) and the stall measures
#: nothing; a burner settling out of its soft stop moves 8 mm.
STALL_DRIFT = 0.01
#: The share of the force a stalled stroke eases down to and holds while its stall is measured.
STALL_HOLD_SHARE = 0.02
#: A stroke's point counts as having moved once it ran this many times the stall speed.
STALL_RUN_FACTOR = 3.0
#: The physics steps over which a stroke's point speed is averaged for its ease.
SPEED_STEPS = 6
#: Once a stroke's part runs, its force is capped at this many times the share
#: of the force that started it (or the whole force), and a halt under that
#: cap is its stall: a halt of a part the force still ramps up for (one
#: friction stopped) is not.
STALL_FORCE_MARGIN = 4.0
#: How far a stroke's point must have gone [m] before its speed is taken
#: along the way it went (:class:`_Stroke`); nearer, its speed is the rate.
STROKE_WAY_MIN = 0.01
#: How far short of the farthest it went a stroke's point may halt and stall [m].
STALL_FRONTIER = 0.005
#: The least cap of a stroke's share of the force, once its part ran.
STROKE_MIN_CAP = 0.1
#: The time a stroke's force takes to ramp from nothing to the whole force [s]:
#: near what a light part needs to start it, not a multiple of it.
STROKE_RAMP_SECONDS = 0.5


def _ends_early(
    m: "mujoco.MjModel",
    d: "mujoco.MjData",
    *,
    body: int,
    point_body: FloatArray,
    config: PushConfig,
    step: int,
    push_steps: int,
) -> int:
    """The action's length in steps: ``step`` if the contact point is too fast to follow now."""
    if step < push_steps and _point_speed(m, d, body, point_body) > config.max_contact_speed:
        return step
    return push_steps


def _point_speed(
    m: "mujoco.MjModel", d: "mujoco.MjData", body: int, point_body: FloatArray
) -> float:
    """Speed of a body-fixed point [m/s] (poses and velocities of the last step)."""
    vel = np.zeros(6)
    mujoco.mj_objectVelocity(m, d, mujoco.mjtObj.mjOBJ_XBODY, body, vel, 0)
    r = d.xmat[body].reshape(3, 3) @ point_body
    w, v = vel[:3], vel[3:]
    v_point = v + np.array(
        [w[1] * r[2] - w[2] * r[1], w[2] * r[0] - w[0] * r[2], w[0] * r[1] - w[1] * r[0]]
    )
    return float(np.sqrt(v_point @ v_point))


#: The warnings with which MuJoCo resets a simulation that went unstable.
_RESET_WARNINGS = (
    mujoco.mjtWarning.mjWARN_BADQPOS,
    mujoco.mjtWarning.mjWARN_BADQVEL,
    mujoco.mjtWarning.mjWARN_BADQACC,
)


def _resets(d: "mujoco.MjData") -> int:
    """How often MuJoCo has reset ``d`` for instability."""
    return sum(int(d.warning[w].number) for w in _RESET_WARNINGS)


class _Snapshot:
    """The state before an action, to put back if MuJoCo resets an unstable simulation."""

    def __init__(self, m: "mujoco.MjModel", d: "mujoco.MjData") -> None:
        self.qpos, self.qvel = np.array(d.qpos), np.array(d.qvel)
        self.act, self.ctrl = np.array(d.act), np.array(d.ctrl)
        self.mocap = np.array(d.mocap_pos)
        self.time = float(d.time)
        self.resets = _resets(d)

    def unstable(self, d: "mujoco.MjData") -> bool:
        """Whether MuJoCo has reset the state since (a bad position, speed or acceleration)."""
        return _resets(d) != self.resets

    def check(self, world: World, what: str) -> None:
        """Raise, with the state put back, if MuJoCo reset an unstable simulation since.

        Raises:
            SceneError: names ``what`` went unstable.
        """
        if self.unstable(world.data):
            self.restore(world.model, world.data)
            raise SceneError(
                f"world {world.name!r}: the simulation went unstable during {what} "
                "(MuJoCo reset its state); the world is put back as before the action"
            )

    def restore(self, m: "mujoco.MjModel", d: "mujoco.MjData") -> None:
        """Put the state back, at rest."""
        d.qpos[:], d.qvel[:] = self.qpos, self.qvel
        d.act[:], d.ctrl[:] = self.act, self.ctrl
        d.mocap_pos[:] = self.mocap
        d.time = self.time
        d.qacc_warmstart[:] = 0.0
        d.xfrc_applied[:] = 0.0
        mujoco.mj_forward(m, d)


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
    track: ActionTrack,
    contact: Contact,
    rng: np.random.Generator,
    config: PushConfig,
    *,
    qadr: int,
    dt: float,
    sim_seconds: float,
    kind: str = "push",
) -> Interaction:
    """What the sensor reports of a simulated action: noisy poses, ``moved``, timing.

    Shared by every agent (the flying ball here, the robot in
    :mod:`dofscout.agents.robot`), so that all of them observe alike.
    ``force_world`` is the commanded force: towards the centre of mass for a
    push, along :attr:`Contact.pull_direction_world` for a pull.
    """
    p_obs, quat_obs = observe_poses(
        track.p_world, track.quat_xyzw, rng, config.position_noise, config.orientation_noise
    )
    direction = contact.pull_direction_world if kind == "pull" else contact.direction_world
    p_before, quat_before = _watched_before(track.p_world, track.quat_xyzw, rng, config)
    n_before = len(p_before)
    others: tuple[Interaction, ...] = ()
    if track.others:
        # The other objects' noise from a stream of its own (spawning draws
        # nothing from ``rng``): where nothing else moved, the acted object's
        # observation and everything drawn after it are what they were.
        sub = rng.spawn(1)[0]
        others = tuple(
            _passive_interaction(o, track, contact, sub, config, dt=dt, kind=kind)
            for o in track.others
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
            held=_held_samples(track, dt),
        ),
        contact_world=contact.point_world,
        force_world=config.force * np.asarray(direction, dtype=float),
        push_duration=track.push_steps * dt,
        sim_seconds=sim_seconds,
        q_true=track.q if qadr >= 0 else None,
        kind=kind,
        agent_seconds=sim_seconds,
        contact_geom=contact.geom,
        stroke=config.stroke,
        stalled_from=track.stalled_from,
        p_before=p_before if n_before else None,
        quat_before=quat_before if n_before else None,
        others=others,
    )


def _watched_before(
    p: FloatArray, quat: FloatArray, rng: np.random.Generator, config: PushConfig
) -> tuple[FloatArray, FloatArray]:
    """The object at rest before contact, as the sensor saw it during the approach."""
    n_before = round(config.watch_before * config.sensor_rate)
    return observe_poses(
        np.repeat(p[:1], n_before, axis=0), np.repeat(quat[:1], n_before, axis=0),
        rng, config.position_noise, config.orientation_noise,
    )  # fmt: skip


def _passive_interaction(
    other: tuple[str, FloatArray, FloatArray, FloatArray],
    track: ActionTrack,
    contact: Contact,
    rng: np.random.Generator,
    config: PushConfig,
    *,
    dt: float,
    kind: str,
) -> Interaction:
    """What the sensor saw of an object that moved while another was acted on.

    Observed as the acted object is (noise, ``moved`` beyond it, the poses
    watched before), with no contact of its own and no force on it. During a
    stroke it was driven as long as the acted part was (``stroke``), so its
    motion has no free slide to infer dynamics from; where the acted part
    stalled is no stall of its own (``stalled_from`` is left unset).
    """
    name, p, quat, q = other
    p_obs, quat_obs = observe_poses(p, quat, rng, config.position_noise, config.orientation_noise)
    p_before, quat_before = _watched_before(p, quat, rng, config)
    return Interaction(
        object=name, t=track.t, p_world=p_obs, quat_world=quat_obs,
        moved=moved_beyond_noise(
            p_obs, quat_obs, rest_n=track.rest_n, position_noise=config.position_noise,
            orientation_noise=config.orientation_noise, alpha=config.moved_alpha,
        ),
        contact_world=np.full(3, np.nan), force_world=np.zeros(3),
        push_duration=track.push_steps * dt, sim_seconds=0.0, q_true=q, kind=kind,
        contact_geom=-1, p_before=p_before if len(p_before) else None,
        quat_before=quat_before if len(quat_before) else None, stroke=config.stroke,
        passive=True,
    )  # fmt: skip


def check_action(world: World, name: str, kind: str, contact: Contact | None = None) -> None:
    """Raise if ``kind`` is not an action, or the action cannot be done on ``name``.

    A pull grips by suction, so it needs something solid: an object none of
    whose geoms collides (``contype`` and ``conaffinity`` both 0: a purely
    visual body) cannot be gripped, nor can a contact whose geom does not
    belong to the object's body.

    Raises:
        ConfigError: unknown kind (the message lists :data:`ACTION_KINDS`).
        SceneError: unknown object, a contact on another body, or a pull on an
            object that cannot be gripped.
    """
    if kind not in ACTION_KINDS:
        raise ConfigError(f"action kind {kind!r} unknown; allowed: {', '.join(ACTION_KINDS)}")
    obj = world.object(name)
    m = world.model
    mine = obj.bodies or (obj.body,)
    if contact is not None and contact.geom >= 0 and int(m.geom_bodyid[contact.geom]) not in mine:
        raise SceneError(
            f"object {name!r}: the contact's geom {contact.geom} belongs to another body"
        )
    if kind == "pull" and not any(
        int(m.geom_contype[g]) or int(m.geom_conaffinity[g]) for g in obj.contact_geoms or obj.geoms
    ):
        raise SceneError(
            f"object {name!r} cannot be gripped for a pull: none of its geoms collides "
            "(contype = conaffinity = 0); push it instead"
        )


def _route_to(world: World, ball: FlyingBall, contact: Contact, config: PushConfig) -> FloatArray:
    """The contact's route if it starts where the ball is, else a freshly planned one."""
    route = contact.route
    if route is not None and np.allclose(route[0], ball.position, atol=1e-9):
        return route
    goal = _precontact(world, contact.point_world, contact.normal_world, config)
    route = ball.route(goal, contact.normal_world, contact.approach_length(config))
    if route is None:
        raise SceneError(
            f"contact at {np.round(contact.point_world, 3).tolist()}: the ball's mover "
            "finds no route there from where the ball is"
        )
    return route


def act(
    world: World,
    name: str,
    rng: np.random.Generator,
    config: PushConfig | None = None,
    *,
    ball: FlyingBall | None = None,
    kind: str = "push",
    contact: Contact | None = None,
    on_sample: Callable[[World, float], None] | None = None,
) -> Interaction:
    """Act on one object once (push or pull) and observe it; the world keeps its end state.

    Args:
        world: the world, modified in place.
        name: the object.
        rng: randomness of the contact point (when drawn) and the sensor noise.
        config: action and sensor settings; :class:`PushConfig` defaults if ``None``.
        ball: the flying ball to use; if ``None``, a new one on ``world`` whose
            every move is planned (RRT-Connect, optimisation, timing).
        kind: ``"push"`` or ``"pull"`` (:data:`ACTION_KINDS`).
        contact: where to act (e.g. from :func:`candidate_contacts`); if
            ``None``, a uniformly random reachable point (:func:`sample_contact`).
        on_sample: called after every pose sample with the world and the time
            since first contact [s], and along the travel with times < 0.

    Returns:
        The interaction: ``t`` from first contact, ``kind``, ``agent_seconds``
        (travel, action and observation [s]), and ``q_true`` the true joint
        coordinate for revolute and prismatic objects.

    Raises:
        ConfigError: unknown kind.
        SceneError: unknown object, no reachable surface point, a contact the
            ball cannot reach, or a pull on an object that cannot be gripped.
    """
    config = config if config is not None else PushConfig()
    check_action(world, name, kind, contact)
    if ball is None:
        from dofscout.motion import OmplMover  # noqa: PLC0415 — motion builds on agents

        ball = FlyingBall(world, mover=OmplMover(rng))
    m, d = world.model, world.data
    obj = world.object(name)
    if contact is None:
        contact = sample_contact(world, obj.name, rng, ball, config)
    contact = contact.on_body_now(world)
    route = _route_to(world, ball, contact, config)
    if on_sample is not None:
        _show_travel(world, ball, route, config.sensor_rate, on_sample)
    travel = ball.follow(route[1:])
    mujoco.mj_forward(m, d)
    joint = world.truth[obj.name].scored_joint  # the true coordinate recorded, for the evaluation
    qadr = int(m.jnt_qposadr[joint]) if joint is not None else -1
    config = _turn_config(world, obj.name, contact, kind, config)
    track = simulate_action(
        world, body=obj.body, contact=contact, qadr=qadr, config=config,
        on_sample=on_sample, kind=kind, watch=watched_objects(world, obj.name),
    )  # fmt: skip
    dt = float(m.opt.timestep)
    return observe_interaction(
        obj.name, track, contact, rng, config, qadr=qadr, dt=dt,
        sim_seconds=travel + track.steps * dt, kind=kind,
    )  # fmt: skip


def is_turn(contact: Contact) -> bool:
    """Whether a pull at ``contact`` goes along one of its turns (:attr:`Contact.turns`)."""
    pull = contact.pull_direction_world
    return any(float(np.dot(pull, t)) > 1.0 - 1e-6 for t in contact.turns)


def _turn_config(
    world: World, name: str, contact: Contact, kind: str, config: PushConfig
) -> PushConfig:
    """``config`` with a finger's force where the action turns a knob (``turn_torque``)."""
    if kind != "pull" or not is_turn(contact):
        return config
    knob = knob_axis(world, name)
    if knob is None:
        return config
    centre, axis = knob
    r = contact.point_world - centre
    arm = float(np.linalg.norm(r - float(r @ axis) * axis))
    force = min(config.force, config.turn_torque / max(arm, KNOB_MIN_ARM))
    return replace(config, force=force)


def push(
    world: World,
    object_name: str,
    rng: np.random.Generator,
    config: PushConfig | None = None,
    *,
    ball: FlyingBall | None = None,
    on_sample: Callable[[World, float], None] | None = None,
) -> Interaction:
    """The paper's action: push one object once at a random reachable point.

    :func:`act` with ``kind="push"`` and a contact from :func:`sample_contact`;
    the world keeps the state it ends in.

    Args:
        world: the world, modified in place.
        object_name: the object to push.
        rng: randomness of the contact point and the sensor noise.
        config: push and sensor settings; :class:`PushConfig` defaults if ``None``.
        ball: the flying ball to use; if ``None``, a new one on ``world`` whose
            every move is planned (RRT-Connect, optimisation, timing).
        on_sample: called after every pose sample with the world and the time
            since first contact [s] (e.g. to render a video frame).

    Raises:
        SceneError: unknown object, or no reachable surface point.
    """
    return act(world, object_name, rng, config, ball=ball, on_sample=on_sample)


def estimate_action_seconds(
    world: World,
    ball: FlyingBall,
    contact: Contact,
    config: PushConfig | None = None,
    *,
    observe_seconds: float | None = None,
) -> float:
    """A cheap estimate of the agent time of an action at ``contact`` [s], without planning.

    Travel: the length of the ball's unobstructed route from where it is (up
    to its travel altitude, over, down to the approach's start, in along the
    normal) over its speed. Action and observation: ``duration`` plus
    ``observe_seconds`` (default ``rest_window``, the least observation: an
    action that does not move the object; a moving object adds its sliding
    time, up to ``timeout``).
    """
    config = config if config is not None else PushConfig()
    goal = _precontact(world, contact.point_world, contact.normal_world, config)
    approach = contact.approach_length(config)
    entry = goal + approach * contact.normal_world
    here = ball.position
    top = max(ball.altitude, float(here[2]))
    over = max(ball.altitude, float(entry[2]))
    legs = (
        (top - float(here[2]))
        + float(np.linalg.norm(entry[:2] - here[:2]))
        + abs(top - over)
        + (over - float(entry[2]))
        + approach
    )
    observe = config.rest_window if observe_seconds is None else observe_seconds
    return legs / ball.speed + config.duration + observe
