"""The mobile manipulator: Fetch reaches a pre-contact pose, pushes or pulls, withdraws.

A push with the robot: a surface point of the object is drawn (a ray from a
uniformly random direction towards the centre of mass, as for the ball) and
kept when mink's IK finds a collision-free pre-contact configuration with the
finger tip :attr:`RobotConfig.offset` out along the surface normal; the
robot plans there (:func:`~dofscout.motion.plan_motion`: RRT-Connect,
shortcutting, optimisation, TOPP-RA timing) from where it stands, moves
straight in to the contact, and the push is the paper's: a fixed force
towards the centre of mass at the contact for the configured duration
(``xfrc_applied``, exactly the configured force, as the ball's push). The
robot's geoms do not collide in the simulation, so the object then slides
free; the robot withdraws to the pre-contact pose while it is observed.

A pull with the robot is suction at the gripper, not a grasp: the tip holds
the surface at the contact through the same connect equality as the ball's
(:func:`dofscout.agents.push.act`, the grip's anchor at the finger tip), is
pulled out along :attr:`~dofscout.agents.push.Contact.pull_direction_world`
for the configured duration with the configured force, and lets go; the
arm's kinematic configuration is not driven along with it during those
0.1 s, only the grip's anchor.

In the exploration loop the robot acts where the strategy chose, as the
ball does: an object's candidate contacts are the ball's (drawn on its geoms,
handles first, :func:`~dofscout.agents.push.candidate_contacts`) that the arm
reaches, a collision-free pre-contact and contact configuration found for
each (:meth:`RobotPusherAgent.candidate_contacts`). Where the arm cannot reach
the chosen contact when it acts (no configuration or no path there any more),
it acts at a point of its own instead and says why
(:attr:`RobotPusherAgent.fallback`); where it reaches none of an object's
candidates, the loop lets it pick its own point as before.

The robot is kinematic: its joints are set along the timed trajectories.
When the world to push in has no robot (it was loaded without
:func:`~dofscout.motion.load_fetch_world`), the robot lives in a companion
world of the same scene whose object joints are copied from the pushed world
before every plan: physics and observation are those of the given world.
"""

import itertools
import time
import warnings
from collections.abc import Callable, Iterator
from dataclasses import dataclass, field, replace

import numpy as np
from numpy.typing import NDArray

from dofscout.agents.ball import FlyingBall
from dofscout.agents.push import (
    Contact,
    PushConfig,
    candidate_contacts,
    check_action,
    geom_surface_points,
    observe_interaction,
    simulate_action,
    surface_points,
    watched_objects,
)
from dofscout.errors import ConfigError, DofscoutError, PlanningError, SceneError
from dofscout.motion.fetch import ROBOT_GROUP
from dofscout.motion.fetch_ik import FetchIK, IKConfig, precontact_configuration
from dofscout.motion.fetch_robot import FetchRobot, has_fetch, load_fetch_world
from dofscout.motion.planner import MotionPlan, PlannerConfig, plan_motion
from dofscout.motion.space import StateChecker
from dofscout.motion.timing import Trajectory, time_polyline
from dofscout.observation import Interaction
from dofscout.worlds._mj import mujoco
from dofscout.worlds.world import World

__all__ = [
    "PlanTimer",
    "RobotConfig",
    "RobotContact",
    "RobotPusher",
    "RobotPusherAgent",
    "make_robot_pusher",
    "push_with_robot",
]

FloatArray = NDArray[np.float64]


@dataclass(frozen=True)
class RobotConfig:
    """Settings of the robot agent.

    Attributes:
        margin: clearance the planned motions keep from everything [m].
        offset: distance of the pre-contact tip point from the surface [m].
        touch: distance of the tip from the surface while pushing [m].
        heights: lowest and highest contact point considered [m].
        max_tries: surface points drawn per push before giving up.
        attempts: pushes of one object planned before a planning failure is raised.
        planner: motion planner settings.
        ik: inverse kinematics settings.
    """

    margin: float = 0.01
    offset: float = 0.08
    touch: float = 0.002
    heights: tuple[float, float] = (0.05, 1.6)
    max_tries: int = 60
    attempts: int = 3
    planner: PlannerConfig = field(default_factory=lambda: PlannerConfig(timeout=3.0))
    ik: IKConfig = field(default_factory=IKConfig)

    def __post_init__(self) -> None:
        if not (self.margin >= 0 and self.offset > self.margin and self.touch >= 0):
            raise ConfigError("RobotConfig: need margin >= 0, offset > margin, touch >= 0")
        if not self.heights[0] < self.heights[1]:
            raise ConfigError(f"RobotConfig.heights: need low < high, got {self.heights}")
        if self.max_tries < 1 or self.attempts < 1:
            raise ConfigError("RobotConfig: max_tries and attempts must be >= 1")


@dataclass(frozen=True)
class RobotContact:
    """A surface point the robot can push, with its pre-contact and contact configurations.

    Attributes:
        point_world: shape (3,), the contact point [m].
        normal_world: shape (3,), unit outward surface normal.
        direction_world: shape (3,), unit force direction, towards the centre of mass.
        q_pre: shape (11,), collision-free configuration, tip ``offset`` out along the normal.
        q_contact: shape (11,), the tip at the contact (``touch`` out).
    """

    point_world: FloatArray
    normal_world: FloatArray
    direction_world: FloatArray
    q_pre: FloatArray
    q_contact: FloatArray


@dataclass
class PlanTimer:
    """Wall seconds spent planning (IK, collision checks, motion planning); the caller resets it."""

    seconds: float = 0.0


#: Spacing of the floor grid on which a robot added inside furniture looks for a free start [m].
_START_GRID = 0.25
#: Floor the robot's base may use beyond the objects' footprint where that
#: footprint leaves it nowhere to stand, or too little floor while the floor
#: runs on beyond it [m]: about the arm's reach.
_OPEN_FLOOR_PAD = 1.0
#: The least floor the robot must be able to roll over within the objects'
#: footprint to stay within it, in cells of :data:`_START_GRID` (16: 1 m^2).
_MIN_FLOOR_CELLS = 16


class RobotPusherAgent:
    """Fetch as the exploring agent: reach, push, withdraw, each timed in simulated seconds.

    Args:
        world: the world pushes happen in.
        rng: randomness of the motion planner.
        config: robot settings.
        timer: accumulates planning wall time; a new one if ``None``.

    Attributes:
        robot: the Fetch robot (in ``world``, or in a companion world of the same scene).
        last_plan: the last travel's motion plan.
        last_steps: simulated seconds of the last push's steps: ``reach``, ``approach``,
            ``push`` (force and observation), ``withdraw``.
        fallback: why the last action was not carried out at the contact it was
            given (the arm could not reach it) and acted at a point of its own;
            ``None`` when it was, or when none was given.
    """

    def __init__(
        self,
        world: World,
        rng: np.random.Generator,
        config: RobotConfig | None = None,
        *,
        timer: PlanTimer | None = None,
    ) -> None:
        self.world = world
        self.rng = rng
        self.config = config if config is not None else RobotConfig()
        self.timer = timer if timer is not None else PlanTimer()
        t0 = time.perf_counter()
        plan_world = world if has_fetch(world) else _companion_world(world)
        self.robot = FetchRobot(plan_world)
        self._sync = _joint_map(world, plan_world) if plan_world is not world else None
        self.ik = FetchIK(self.config.ik)
        self.last_plan: MotionPlan | None = None
        self._lead_in: Trajectory | None = None
        self.last_steps: dict[str, float] = {}
        self.fallback: str | None = None
        # The configurations found for the candidate contacts handed out, by point and normal
        # (the loop offers several actions at one point: a push inward, drags, side pulls).
        self._reached: dict[bytes, RobotContact] = {}
        self._ball: FlyingBall | None = None
        start = self._free_start()
        if start is None or self._cramped(start):
            # No room to stand within the objects' footprint, or too little
            # while the floor runs on beyond it (no walls: a kitchen's
            # fixtures, a part on the floor, a door on a robosuite table).
            self.robot = FetchRobot(plan_world, pad=_OPEN_FLOOR_PAD)
            start = self._free_start()
        self.robot.place(start if start is not None else self.robot.stow())
        self.timer.seconds += time.perf_counter() - t0

    def _free_start(self) -> FloatArray | None:
        """The stowed configuration where the robot stands, or at the nearest free spot.

        The robot is added at the scene's origin, where a scene written for
        another robot may have furniture (a kitchen's counter): it then
        stands, stowed and facing the scene's centre, at the free spot
        nearest the origin on a grid of :data:`_START_GRID` over its space.

        Returns:
            The configuration; ``None`` where no spot of its space is free.
        """
        here = self.robot.stow()
        checker = self.robot.checker(margin=self.config.margin)
        if checker.valid(here):
            return here
        space = self.robot.space
        xs = np.arange(space.lower[0], space.upper[0] + 1e-9, _START_GRID)
        ys = np.arange(space.lower[1], space.upper[1] + 1e-9, _START_GRID)
        grid = np.stack(np.meshgrid(xs, ys, indexing="ij"), axis=-1).reshape(-1, 2)
        grid = grid[np.argsort(np.linalg.norm(grid - here[:2], axis=1), kind="stable")]
        centre = np.asarray(self.world.ball_home[:2], dtype=float)
        for xy in grid:
            yaw = float(np.arctan2(*(centre - xy)[::-1]))
            q = self.robot.stow(np.array([xy[0], xy[1], yaw]))
            if checker.valid(np.clip(q, space.lower, space.upper)):
                return np.clip(q, space.lower, space.upper)
        return None

    def _cramped(self, start: FloatArray) -> bool:
        """Whether the objects' footprint leaves the robot little floor and more lies beyond.

        The base's box is the objects' footprint (:class:`FetchRobot`): in a
        room, its walls. Where the furniture fills it and no walls close it
        (a robosuite task: a table and the door standing on it), the robot
        stood squeezed into a strip beside the table and reached nothing.
        The floor is searched on a grid of :data:`_START_GRID`, stowed and
        facing the scene's centre as :meth:`_free_start` places it, from
        ``start`` to its free neighbours, up to :data:`_OPEN_FLOOR_PAD`
        beyond the footprint: cramped when fewer than
        :data:`_MIN_FLOOR_CELLS` of the cells it reaches lie within the
        footprint and one beyond it is reached. A room with walls keeps
        its box (the shipped scenes' floors are many square metres).
        """
        checker = self.robot.checker(margin=self.config.margin)
        space = self.robot.space
        lo, hi = space.lower[:2], space.upper[:2]
        step = _START_GRID
        nx, ny = (np.ceil((hi - lo + 2 * _OPEN_FLOOR_PAD) / step)).astype(int) + 1
        origin = lo - _OPEN_FLOOR_PAD
        centre = np.asarray(self.world.ball_home[:2], dtype=float)
        free: dict[tuple[int, int], bool] = {}

        def is_free(cell: tuple[int, int]) -> bool:
            if cell not in free:
                xy = origin + step * np.asarray(cell, dtype=float)
                yaw = float(np.arctan2(*(centre - xy)[::-1]))
                q = self.robot.stow(np.array([xy[0], xy[1], yaw]))
                free[cell] = checker.clearance(q, checker.margin) >= checker.margin
            return free[cell]

        first = tuple(int(v) for v in np.round((start[:2] - origin) / step))
        todo, seen = [(first[0], first[1])], {(first[0], first[1])}
        inside, beyond = 0, False
        while todo and inside < _MIN_FLOOR_CELLS:
            i, j = todo.pop()
            xy = origin + step * np.array([i, j], dtype=float)
            if np.any(xy < lo) or np.any(xy > hi):
                beyond = True
            else:
                inside += 1
            for cell in ((i + 1, j), (i - 1, j), (i, j + 1), (i, j - 1)):
                if cell not in seen and 0 <= cell[0] < nx and 0 <= cell[1] < ny and is_free(cell):
                    seen.add(cell)
                    todo.append(cell)
        return inside < _MIN_FLOOR_CELLS and beyond

    def _synced(self) -> None:
        """Copy the pushed world's object joints into the robot's world."""
        if self._sync is not None:
            src, dst = self._sync
            rw = self.robot.world
            rw.data.qpos[dst] = self.world.data.qpos[src]
            mujoco.mj_kinematics(rw.model, rw.data)

    def sample_contact(self, name: str, rng: np.random.Generator) -> RobotContact:
        """Draw a surface point of ``name`` the robot can reach without collision.

        Raises:
            SceneError: unknown object, or no reachable point in ``max_tries`` draws.
        """
        t0 = time.perf_counter()
        try:
            return self._sample_contact(name, rng)
        finally:
            self.timer.seconds += time.perf_counter() - t0

    def _sample_contact(self, name: str, rng: np.random.Generator) -> RobotContact:
        self._synced()
        groups = np.ones(6, dtype=np.uint8)
        groups[ROBOT_GROUP] = 0  # rays see the scene through the robot
        checker = self.robot.checker(margin=self.config.margin)
        low, high = self.config.heights
        world = self.robot.world
        # The paper's points first (uniform directions at the centre of mass),
        # then points on each geom in turn: a small dial or switch that few
        # uniform rays hit is still tried.
        seen, in_reach = 0, 0
        for point, n, direction in itertools.chain(
            surface_points(world, name, rng, self.config.max_tries, groups),
            self._per_geom_points(name, rng, groups),
        ):
            seen += 1
            if not low <= point[2] <= high:
                continue
            in_reach += 1
            found = self._configurations(point, n, direction, checker, rng)
            if found is not None:
                return found
        if seen == 0:
            why = "no ray reaches its surface unoccluded"
        elif in_reach == 0:
            why = (
                f"none of {seen} visible surface points lies within its heights "
                f"({low:g} to {high:g} m)"
            )
        else:
            why = f"no collision-free arm configuration at {in_reach} points within its heights"
        raise SceneError(f"object {name!r}: no surface point the robot can reach: {why}")

    def _configurations(
        self,
        point: FloatArray,
        n: FloatArray,
        direction: FloatArray,
        checker: StateChecker,
        rng: np.random.Generator,
    ) -> RobotContact | None:
        """IK for the pre-contact and contact poses at ``point``; ``None`` if out of reach."""
        q_pre = precontact_configuration(self.ik, checker, point + self.config.offset * n, n, rng)
        if q_pre is None:
            return None
        _, axis = self.ik.tip_frame(q_pre)
        q_contact, pos_err, ang_err = self.ik.solve(point + self.config.touch * n, axis, q_pre)
        if not self.ik.ok(pos_err, ang_err) or not self.robot.space.contains(q_contact):
            return None
        # The straight approach must not swing the arm round: a short joint move.
        if float(np.max(np.abs(q_contact - q_pre))) > 0.5:
            return None
        return RobotContact(point, n, direction, q_pre, q_contact)

    def _per_geom_points(
        self, name: str, rng: np.random.Generator, groups: NDArray[np.uint8]
    ) -> Iterator[tuple[FloatArray, FloatArray, FloatArray]]:
        """Up to ``max_tries`` points on the object's geoms in turn, drawn when first asked."""
        world = self.robot.world
        points, normals, _ = geom_surface_points(world, name, rng, groups=groups)
        com = world.centre_of_mass(name)
        for point, n in zip(points[: self.config.max_tries], normals, strict=False):
            yield point, n, _towards(com, point, n)

    def candidate_contacts(
        self, name: str, rng: np.random.Generator, n: int, config: PushConfig | None = None
    ) -> list[Contact]:
        """Up to ``n`` contacts on ``name`` the arm reaches, handles first.

        The ball's candidates (:func:`~dofscout.agents.push.candidate_contacts`:
        points on the object's geoms, seen unoccluded, with room for the
        ball and its approach), ``2 n`` of them, kept in their
        order where IK finds a collision-free pre-contact and contact
        configuration (:meth:`contact_at` reuses it while it stays valid).

        Returns:
            The contacts; empty where the arm reaches none of them (or none
            was drawn): the caller may let the robot pick its own point.
        """
        t0 = time.perf_counter()
        try:
            world = self.world
            if self._ball is None:
                self._ball = FlyingBall(world)
            groups = np.ones(6, dtype=np.uint8)
            groups[ROBOT_GROUP] = 0  # rays see the scene through the robot
            try:
                drawn = candidate_contacts(
                    world, name, rng, 2 * n, ball=self._ball, config=config, groups=groups
                )
            except SceneError:
                return []
            self._synced()
            checker = self.robot.checker(margin=self.config.margin)
            if len(self._reached) > 4096:  # contacts handed out long ago
                self._reached.clear()
            out: list[Contact] = []
            for ct in drawn:
                found = self._configurations(
                    ct.point_world, ct.normal_world, ct.direction_world, checker, rng
                )
                if found is not None:
                    self._reached[_place(ct)] = found
                    out.append(ct)
                    if len(out) == n:
                        break
            return out
        finally:
            self.timer.seconds += time.perf_counter() - t0

    def contact_at(self, contact: Contact, rng: np.random.Generator) -> RobotContact:
        """The robot's configurations for a given contact (e.g. from :meth:`candidate_contacts`).

        Those found when the contact was handed out are reused while the
        pre-contact pose stays collision-free (the scene may have moved since).

        Raises:
            SceneError: the arm cannot reach it without collision.
        """
        t0 = time.perf_counter()
        try:
            self._synced()
            checker = self.robot.checker(margin=self.config.margin)
            kept = self._reached.get(_place(contact))
            found: RobotContact | None = None
            if kept is not None and checker.valid(kept.q_pre):
                found = replace(kept, direction_world=np.asarray(contact.direction_world))
            if found is None:
                found = self._configurations(
                    contact.point_world, contact.normal_world, contact.direction_world,
                    checker, rng,
                )  # fmt: skip
        finally:
            self.timer.seconds += time.perf_counter() - t0
        if found is None:
            raise SceneError(
                f"contact at {np.round(contact.point_world, 3).tolist()}: "
                "the robot finds no collision-free pose there"
            )
        return found

    def plan_to(self, goal: FloatArray) -> MotionPlan:
        """Plan a collision-free motion from where the robot stands to ``goal``, shape (11,).

        Raises:
            PlanningError: see :func:`~dofscout.motion.plan_motion`.
        """
        t0 = time.perf_counter()
        try:
            self._synced()
            checker = self.robot.checker(margin=self.config.margin)
            start = self.robot.q
            if not checker.valid(start):
                start = self._way_out(checker, start)
            plan = plan_motion(
                checker,
                start,
                goal,
                self.rng,
                vmax=self.robot.vmax,
                amax=self.robot.amax,
                config=self.config.planner,
            )
        finally:
            self.timer.seconds += time.perf_counter() - t0
        self.last_plan = plan
        return plan

    def _way_out(self, checker: StateChecker, start: FloatArray) -> FloatArray:
        """A valid configuration near an invalid start, reached by a straight move first.

        The robot does not collide in the simulation, so an object can come to
        rest against it (a door swinging back from its limit): this move
        leaves it, unchecked, before the planned (checked) motion.

        Raises:
            PlanningError: ``start_in_collision`` when nothing valid is near.
        """
        space = self.robot.space
        candidates = [self.robot.stow(start[:3])]
        for radius in (0.1, 0.2, 0.3, 0.5):
            for _ in range(10):
                q = start + self.rng.uniform(-radius, radius, size=space.dim)
                candidates.append(np.clip(q, space.lower, space.upper))
                candidates.append(self.robot.stow(np.clip(q, space.lower, space.upper)[:3]))
        for q in candidates:
            if checker.valid(q):
                lead = self._straight(start, q)
                self.robot.place(q)
                self._lead_in = lead
                return q
        c = checker.clearance(start, 1.0)
        raise PlanningError(
            "start_in_collision",
            f"robot start in collision: clearance {c:.4f} m < margin {checker.margin} m, "
            "and no valid configuration near it",
        )

    def _straight(self, a: FloatArray, b: FloatArray) -> Trajectory:
        return time_polyline(np.stack([a, b]), self.robot.space, self.robot.vmax, self.robot.amax)

    def reach(
        self, contact: RobotContact, on_sample: Callable[[World, float], None] | None = None
    ) -> float:
        """Travel to the pre-contact pose, then straight in to the contact.

        Args:
            contact: where to go.
            on_sample: called along the motion at 30 Hz with times before contact (< 0).

        Returns:
            Simulated seconds of travel [s].

        Raises:
            PlanningError: no collision-free motion to the pre-contact pose.
        """
        self._lead_in = None
        plan = self.plan_to(contact.q_pre)
        approach = self._straight(contact.q_pre, contact.q_contact)
        legs = [plan.trajectory, approach]
        if self._lead_in is not None:
            legs.insert(0, self._lead_in)
        self.last_steps = {
            "escape": self._lead_in.duration if self._lead_in is not None else 0.0,
            "reach": plan.trajectory.duration,
            "approach": approach.duration,
        }
        total = float(sum(leg.duration for leg in legs))
        if on_sample is not None:
            self._play(legs, -total, on_sample)
        self.robot.place(contact.q_contact)
        return total

    def _play(
        self,
        trajectories: list[Trajectory],
        t_start: float,
        on_sample: Callable[[World, float], None],
        rate: float = 30.0,
    ) -> None:
        t = t_start
        for traj in trajectories:
            for s in np.arange(0.0, traj.duration, 1.0 / rate):
                k = min(int(np.searchsorted(traj.t, s)), len(traj.t) - 1)
                self.robot.place(traj.q[k])
                on_sample(self.world, t + s)
            t += traj.duration

    def withdraw_trajectory(self, contact: RobotContact) -> Trajectory:
        """The straight move from the contact back to the pre-contact pose."""
        return self._straight(contact.q_contact, contact.q_pre)


def _companion_world(world: World) -> World:
    """The scene of ``world`` loaded again with the robot in it, its load warnings unsaid.

    They are the scene's, said when ``world`` was loaded (the robot's own
    attachment warns of nothing on the shipped scenes and the foreign
    fixtures); with ``--agent robot`` each was printed twice before.
    """
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return load_fetch_world(
            str(world.source), exclude=world.exclude, keep_robots=world.keep_robots
        )


def _place(contact: Contact) -> bytes:
    """A contact's point and normal, as a key: the actions offered there share the arm's poses."""
    return np.concatenate([contact.point_world, contact.normal_world]).astype(float).tobytes()


def _towards(com: FloatArray, point: FloatArray, normal: FloatArray) -> FloatArray:
    """Unit direction from ``point`` to ``com``; into the surface when they coincide."""
    to_com = com - point
    length = float(np.linalg.norm(to_com))
    return to_com / length if length > 1e-12 else -np.asarray(normal, dtype=float)


def _joint_map(world: World, other: World) -> tuple[NDArray[np.int64], NDArray[np.int64]]:
    """``qpos`` addresses of ``world``'s joints and of the same-named joints in ``other``."""
    src: list[int] = []
    dst: list[int] = []
    m, o = world.model, other.model
    for j in range(m.njnt):
        name = mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_JOINT, j)
        k = mujoco.mj_name2id(o, mujoco.mjtObj.mjOBJ_JOINT, name) if name else -1
        if k < 0:
            continue
        width = {0: 7, 1: 4}.get(int(m.jnt_type[j]), 1)
        a, b = int(m.jnt_qposadr[j]), int(o.jnt_qposadr[k])
        src.extend(range(a, a + width))
        dst.extend(range(b, b + width))
    return np.array(src, dtype=np.int64), np.array(dst, dtype=np.int64)


def push_with_robot(
    world: World,
    robot: RobotPusherAgent,
    object_name: str,
    rng: np.random.Generator,
    config: PushConfig | None = None,
    *,
    kind: str = "push",
    contact: Contact | None = None,
    fallback: bool = False,
    on_sample: Callable[[World, float], None] | None = None,
) -> Interaction:
    """Push or pull one object once with the robot and observe it; the world keeps its end state.

    Args:
        world: the world, modified in place (the robot's ``world``).
        robot: the robot agent.
        object_name: the object to push.
        rng: randomness of the contact point and the sensor noise.
        config: push and sensor settings (force, duration, sensor); defaults if ``None``.
        kind: ``"push"`` or ``"pull"`` (suction at the gripper, see the module).
        contact: where to act (e.g. from
            :func:`~dofscout.agents.push.candidate_contacts`, with rays that
            do not see the robot's geom group); a reachable random point if ``None``.
        fallback: where the arm cannot reach ``contact`` (no collision-free
            configuration or no path), act at a reachable point of its own
            and say why in ``robot.fallback``; else raise.
        on_sample: called with the world and the time since first contact [s]
            along the travel (negative times) and after every pose sample.

    Returns:
        The interaction; ``sim_seconds`` covers travel, approach, push and
        observation, and whatever of the withdrawal outlasts the observation.

    Raises:
        ConfigError: unknown kind.
        SceneError: unknown object, no reachable surface point, or a pull on
            an object that cannot be gripped.
        PlanningError: no collision-free motion in ``robot.config.attempts`` contacts.
    """
    config = config if config is not None else PushConfig()
    if world is not robot.world:
        raise SceneError("push_with_robot: the robot agent belongs to another world")
    check_action(world, object_name, kind, contact)
    obj = world.object(object_name)
    robot.fallback = None
    at, travel = _reach(robot, obj.name, rng, contact, fallback=fallback, on_sample=on_sample)
    if robot.fallback is not None:
        contact = None  # acted at the robot's own point
    m, d = world.model, world.data
    mujoco.mj_forward(m, d)
    joint = world.truth[obj.name].scored_joint  # the true coordinate recorded, for the evaluation
    qadr = int(m.jnt_qposadr[joint]) if joint is not None else -1
    withdraw = robot.withdraw_trajectory(at)
    push_end = max(1, round(config.duration / float(m.opt.timestep))) * float(m.opt.timestep)

    def follow(w: World, t: float) -> None:
        # The robot withdraws once the force stops, while the object is observed.
        s = t - push_end
        if s >= 0:
            k = min(int(np.searchsorted(withdraw.t, s)), len(withdraw.t) - 1)
            robot.robot.place(withdraw.q[k])
        if on_sample is not None:
            on_sample(w, t)

    # The given contact keeps its geom, handle and pull direction.
    contact_pt = contact if contact is not None else Contact(
        at.point_world, at.normal_world, at.direction_world, at.point_world[None],
    )  # fmt: skip
    track = simulate_action(
        world,
        body=obj.body,
        contact=contact_pt,
        qadr=qadr,
        config=config,
        on_sample=follow,
        kind=kind,
        watch=watched_objects(world, obj.name),
    )  # fmt: skip
    robot.robot.place(at.q_pre)
    d.mocap_pos[world.effector_mocap] = world.ball_home
    mujoco.mj_kinematics(m, d)
    dt = float(m.opt.timestep)
    observed = track.steps * dt
    robot.last_steps.update(push=observed, withdraw=withdraw.duration)
    return observe_interaction(
        obj.name, track, contact_pt, rng, config, qadr=qadr, dt=dt,
        sim_seconds=travel + observed + max(withdraw.duration - (observed - push_end), 0.0),
        kind=kind,
    )  # fmt: skip


def _reach(
    robot: RobotPusherAgent,
    name: str,
    rng: np.random.Generator,
    contact: Contact | None,
    *,
    fallback: bool,
    on_sample: Callable[[World, float], None] | None,
) -> tuple[RobotContact, float]:
    """Travel to the given contact, else (``fallback``) to up to ``attempts`` points of its own.

    Returns:
        Where the robot stands at the contact, and the travel's simulated seconds.

    Raises:
        SceneError, PlanningError: the given contact unreachable without
            ``fallback``, or none of the robot's own points reached.
    """
    error: DofscoutError | None = None
    if contact is not None:
        try:
            at = robot.contact_at(contact, rng)
            return at, robot.reach(at, on_sample)
        except (SceneError, PlanningError) as exc:
            if not fallback:
                raise
            robot.fallback = f"the arm could not reach the chosen contact: {exc}"
    for _ in range(robot.config.attempts):
        at = robot.sample_contact(name, rng)
        try:
            return at, robot.reach(at, on_sample)
        except PlanningError as exc:
            error = exc
    assert error is not None
    raise error


class RobotPusher:
    """``pusher(name, rng) -> Interaction`` with the robot, as the exploration loop calls it.

    Attributes:
        config: the push and sensor settings.
        agent: the robot agent.
    """

    def __init__(
        self,
        agent: RobotPusherAgent,
        config: PushConfig,
        on_sample: Callable[[World, float], None] | None = None,
    ) -> None:
        self.agent = agent
        self.config = config
        self.on_sample = on_sample

    def __call__(
        self,
        name: str,
        rng: np.random.Generator,
        kind: str = "push",
        contact: Contact | None = None,
        fallback: bool = False,
    ) -> Interaction:
        """Push or pull ``name`` once; see :func:`push_with_robot`."""
        return push_with_robot(
            self.agent.world, self.agent, name, rng, self.config, kind=kind,
            contact=contact, fallback=fallback, on_sample=self.on_sample,
        )  # fmt: skip


def make_robot_pusher(
    world: World,
    *,
    rng: np.random.Generator,
    config: RobotConfig | None = None,
    push_config: PushConfig | None = None,
    on_sample: Callable[[World, float], None] | None = None,
) -> tuple[RobotPusher, PlanTimer]:
    """The robot's pusher for the exploration loop, and its planning timer.

    Args:
        world: the world to explore (with the robot in it, or a companion
            world of the same scene is loaded for it).
        rng: randomness of the motion planner.
        config: robot settings.
        push_config: push and sensor settings (:class:`PushConfig` defaults).
        on_sample: passed to every push (e.g. video frames).

    Returns:
        ``(pusher, timer)``: ``pusher(name, rng)`` pushes once; ``timer.seconds``
        accumulates planning wall time (the caller resets it).
    """
    timer = PlanTimer()
    agent = RobotPusherAgent(world, rng, config, timer=timer)
    return RobotPusher(
        agent, push_config if push_config is not None else PushConfig(), on_sample
    ), timer
