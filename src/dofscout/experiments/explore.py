"""The integrated physical exploration loop (paper Sec. VI–VII-B).

strategy → agent → push → articulation fit → dynamics MCMC → belief, step
after step. The belief is built from what the agent perceives (the object
table's names), never from the ground truth; the ground truth is read only
by :mod:`dofscout.experiments.accuracy` to score each step.

Randomness: the k-th push of object i in run r draws its contact point,
sensor noise, fit and sampler streams from ``SeedSequence(seed, (r, i, k))``,
so every strategy of a run meets the same world randomness.
"""

from __future__ import annotations

import copy
import time
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from dofscout.belief import BeliefConfig, SceneBelief
from dofscout.dynamics import InferenceConfig
from dofscout.errors import ConfigError, DofscoutError
from dofscout.experiments.accuracy import evaluate
from dofscout.experiments.interpret import ObjectTrack, interpret
from dofscout.experiments.measurement import ContractionModel
from dofscout.observation import JOINT_TYPES, Observation
from dofscout.progress import progress
from dofscout.strategies import SelectionContext, make_strategy
from dofscout.worlds._mj import mujoco

__all__ = [
    "AGENTS",
    "Episode",
    "ExploreConfig",
    "run_episode",
    "run_sweep_episode",
    "scene_object_names",
    "validate_explore",
]

AGENTS = ("ball", "robot")
PLANNERS = ("ompl", "straight")


@dataclass(frozen=True)
class ExploreConfig:
    """One exploration episode.

    Attributes:
        scene: shipped scene name, TOML scene or MJCF path.
        exclude: body-name prefixes left out of the object table.
        agent: ``ball`` or ``robot``.
        planner: the ball's motion: ``ompl`` (RRT-Connect, then optimised) or
            ``straight`` (straight legs that stop before collisions).
        strategy: registry name.
        steps: interactions, ≥ 1.
        entropy: ``paper`` or ``chain``.
        seed: the episode's seed.
        run: the run index within a sweep (keys the world randomness).
        belief: priors of the belief.
        inference: dynamics sampler settings.
    """

    scene: str = "apartment"
    exclude: tuple[str, ...] = ()
    agent: str = "ball"
    planner: str = "ompl"
    strategy: str = "eig"
    steps: int = 30
    entropy: str = "chain"
    seed: int = 0
    run: int = 0
    belief: BeliefConfig = field(default_factory=BeliefConfig)
    inference: InferenceConfig = field(default_factory=InferenceConfig)

    def __post_init__(self) -> None:
        if self.agent not in AGENTS:
            raise ConfigError(f"unknown agent {self.agent!r}; allowed: {', '.join(AGENTS)}")
        if self.planner not in PLANNERS:
            raise ConfigError(f"unknown planner {self.planner!r}; allowed: {', '.join(PLANNERS)}")
        if self.steps < 1:
            raise ConfigError(f"--steps must be ≥ 1, got {self.steps}")
        make_strategy(self.strategy)
        BeliefConfig(measure=self.entropy)  # type: ignore[arg-type]

    def belief_config(self) -> BeliefConfig:
        """The belief's configuration with this episode's entropy measure."""
        from dataclasses import replace  # noqa: PLC0415

        return replace(self.belief, measure=self.entropy)  # type: ignore[arg-type]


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


def _make_pusher(
    world: Any, config: ExploreConfig, rng: np.random.Generator, on_sample: Any = None
) -> tuple[Any, _TimedMover]:
    """A callable (name, rng) → Interaction for the agent, and its planning timer."""
    from dofscout.agents import FlyingBall, PushConfig, StraightMover, push  # noqa: PLC0415

    if config.agent == "robot":
        try:
            from dofscout.agents.robot import make_robot_pusher  # noqa: PLC0415
        except ImportError:
            raise ConfigError("--agent robot is not available in this build") from None
        pusher: tuple[Any, Any] = make_robot_pusher(world, rng=rng, on_sample=on_sample)
        return pusher
    if config.planner == "ompl":
        from dofscout.motion import OmplMover  # noqa: PLC0415

        inner: Any = OmplMover(rng=rng)
    else:
        inner = StraightMover()
    timer = _TimedMover(inner)
    ball = FlyingBall(world, mover=timer)  # type: ignore[arg-type]
    push_config = PushConfig()

    def do_push(name: str, rng: np.random.Generator) -> Any:
        return push(world, name, rng, push_config, ball=ball, on_sample=on_sample)

    do_push.config = push_config  # type: ignore[attr-defined]
    return do_push, timer


@dataclass
class Episode:
    """The records of one episode."""

    rows: list[dict[str, Any]]
    belief: SceneBelief
    final_accuracy: dict[str, Any]
    world: Any
    tracks: list[ObjectTrack]
    pusher: Any


def _stream(seed: int, run: int, i: int, k: int) -> np.random.Generator:
    return np.random.default_rng(np.random.SeedSequence(seed, spawn_key=(run, i, k)))


class _Explorer:
    """The mutable state of one episode and its one push-and-learn step."""

    def __init__(self, config: ExploreConfig, world: Any, on_sample: Any) -> None:
        self.config, self.world = config, world
        if not world.names:
            raise ConfigError(f"scene {config.scene!r}: no objects to explore")
        plan_rng = _stream(config.seed, config.run, 2**21, 0)
        self.pusher, self.timer = _make_pusher(world, config, plan_rng, on_sample)
        push_cfg = self.pusher.config
        self.dt = 1.0 / push_cfg.sensor_rate
        self.sigma_pos = max(push_cfg.position_noise, 1e-4)
        self.sigma_ori = max(push_cfg.orientation_noise, 1e-3)
        self.belief = SceneBelief(world.names, config.belief_config())
        self.contraction = ContractionModel(np.diag(np.asarray(self.belief.config.theta_sd) ** 2))
        self.tracks = [ObjectTrack() for _ in world.names]
        self.unreachable = np.zeros(len(world.names), dtype=bool)

    def stream(self, i: int) -> np.random.Generator:
        """The randomness of object i's next push (contact, noise, fit, sampler)."""
        return _stream(self.config.seed, self.config.run, i, self.tracks[i].pushes)

    def _interpret(self, i: int, interaction: Any, track: ObjectTrack, rng: Any) -> Any:
        prior = (self.belief.theta_mean[i].copy(), self.belief.theta_cov[i].copy())
        return interpret(
            i, interaction, track, theta_prior=prior, dt=self.dt, sigma_pos=self.sigma_pos,
            sigma_ori=self.sigma_ori, rng=rng, inference_config=self.config.inference,
        )  # fmt: skip

    def peek(self, i: int) -> Observation:
        """The oracle's view: the observation the next push of object i would give.

        The push is simulated from a saved state, which is then restored; it
        draws from the very stream the real push of object i would, so the
        peeked observation is the actual one. Costly (a push and an inference
        per object per step): a reference, not a strategy a robot could run.
        """
        d = self.world.data
        saved = (d.qpos.copy(), d.qvel.copy(), d.mocap_pos.copy(), d.time)
        rng = self.stream(i)
        try:
            interaction = self.pusher(self.belief.names[i], rng)
            track = copy.deepcopy(self.tracks[i])
            observation: Observation = self._interpret(i, interaction, track, rng).observation
            return observation
        except DofscoutError:
            return Observation(object=i, moved=False)
        finally:
            d.qpos[:], d.qvel[:], d.mocap_pos[:] = saved[0], saved[1], saved[2]
            d.time = saved[3]
            mujoco.mj_forward(self.world.model, d)

    def step(self, i: int) -> dict[str, Any]:
        """Push object i, interpret, update the belief; the row's extra columns."""
        rng = self.stream(i)
        self.timer.seconds = 0.0
        t0 = time.perf_counter()
        try:
            interaction = self.pusher(self.belief.names[i], rng)
        except DofscoutError as exc:
            self.unreachable[i] = True
            return {"error": str(exc)}
        push_wall = time.perf_counter() - t0
        prior_cov = self.belief.theta_cov[i].copy()
        result = self._interpret(i, interaction, self.tracks[i], rng)
        t1 = time.perf_counter()
        obs = result.observation
        self.belief.update(obs)
        if obs.theta_joint is not None and obs.theta_cov is not None:
            self.contraction.observe(obs.theta_joint, prior_cov[obs.theta_joint], obs.theta_cov)
        extra: dict[str, Any] = {
            "moved": bool(interaction.moved),
            "sim_seconds": float(interaction.sim_seconds),
            "wall_plan": self.timer.seconds,
            "wall_push": push_wall - self.timer.seconds,
            "wall_fit": result.fit_seconds,
            "wall_infer": result.infer_seconds,
            "wall_update": time.perf_counter() - t1,
            "note": result.note,
        }
        if result.fit is not None:
            f = result.fit
            extra.update(
                fit_type=f.joint_type,
                p_rigid=f.probabilities["rigid"],
                p_prismatic=f.probabilities["prismatic"],
                p_revolute=f.probabilities["revolute"],
                fit_axis=None if f.axis is None else [float(x) for x in f.axis],
            )
        if result.posterior is not None and obs.theta_joint is not None:
            post = result.posterior
            extra.update(
                inferred_joint=JOINT_TYPES[obs.theta_joint],
                lower=float(post.mean[0]), lower_sd=float(post.sd[0]),
                upper=float(post.mean[1]), upper_sd=float(post.sd[1]),
                friction=float(post.mean[2]), friction_sd=float(post.sd[2]),
                mcmc_acceptance=float(post.acceptance), mcmc_ess_min=float(post.ess_min),
            )  # fmt: skip
        return extra

    def row(self, step: int, name: str | None, extra: dict[str, Any]) -> dict[str, Any]:
        """One record: entropies and accuracy after the step, and its extra columns."""
        h = self.belief.entropies()
        acc = evaluate(self.belief, self.world.truth, self.tracks)
        row: dict[str, Any] = {
            "step": step,
            "object": name,
            "total_entropy": float(h.sum()),
            "object_entropy": h.tolist(),
            "type_accuracy": acc["type_accuracy"],
            "limit_error": acc["limit_error"],
            "axis_error_deg": acc["axis_error_deg"],
        }
        for key in _ROW_KEYS:  # every row has every column, for Parquet
            row[key] = extra.get(key)
        return row


def run_episode(
    config: ExploreConfig, *, quiet: bool = True, world: Any = None, on_sample: Any = None
) -> Episode:
    """Explore ``config.steps`` times; one row per step (step 0 is the prior).

    Args:
        config: the episode.
        quiet: no progress bar.
        world: a loaded world to explore (default: load ``config.scene``).
        on_sample: called as ``on_sample(world, t)`` after every pose sample
            of every push (e.g. to record a video).
    """
    from dofscout.worlds import load_world  # noqa: PLC0415

    world = world if world is not None else load_world(config.scene, exclude=config.exclude)
    ex = _Explorer(config, world, on_sample)
    strategy = make_strategy(config.strategy)
    strat_rng = _stream(config.seed, config.run, 2**20, 0)
    rows = [ex.row(0, None, {})]
    for step in progress(range(config.steps), total=config.steps, desc="explore", quiet=quiet):
        if ex.unreachable.all():
            break
        ctx = SelectionContext(
            step=step,
            model=ex.contraction.model(),
            available=~ex.unreachable,
            peek=ex.peek if config.strategy == "oracle" else None,
        )
        i = strategy.select(ex.belief, strat_rng, ctx)
        rows.append(ex.row(step + 1, world.names[i], ex.step(i)))
    final = evaluate(ex.belief, world.truth, ex.tracks)
    return Episode(
        rows=rows, belief=ex.belief, final_accuracy=final, world=world, tracks=ex.tracks,
        pusher=ex.pusher,
    )  # fmt: skip


_ROW_KEYS = (
    "moved", "sim_seconds", "wall_plan", "wall_push", "wall_fit", "wall_infer", "wall_update",
    "note", "error", "fit_type", "p_rigid", "p_prismatic", "p_revolute", "fit_axis",
    "inferred_joint", "lower", "lower_sd", "upper", "upper_sd", "friction", "friction_sd",
    "mcmc_acceptance", "mcmc_ess_min",
)  # fmt: skip


def validate_explore(sweep: Any) -> None:
    """Check a physical sweep's configuration (names, agent, scene) before anything runs."""
    from dofscout.worlds import load_world  # noqa: PLC0415

    for name in sweep.strategies:
        ExploreConfig(
            scene=sweep.target, agent=sweep.agent, planner=sweep.planner, strategy=name,
            entropy=sweep.entropy,
        )  # fmt: skip
    if sweep.runs < 1:
        raise ConfigError(f"--runs must be ≥ 1, got {sweep.runs}")
    if sweep.steps < 1:
        raise ConfigError(f"--steps must be ≥ 1, got {sweep.steps}")
    world = load_world(sweep.target, exclude=sweep.exclude)
    if not world.names:
        raise ConfigError(f"scene {sweep.target!r}: no objects to explore")


def scene_object_names(sweep: Any) -> tuple[str, ...]:
    """The perceived objects of a sweep's scene."""
    from dofscout.worlds import load_world  # noqa: PLC0415

    names: tuple[str, ...] = load_world(sweep.target, exclude=sweep.exclude).names
    return names


def run_sweep_episode(sweep: Any, strategy: str, run: int) -> list[dict[str, Any]]:
    """The rows of one (strategy, run) task of a physical sweep."""
    config = ExploreConfig(
        scene=sweep.target, exclude=tuple(sweep.exclude), agent=sweep.agent,
        planner=sweep.planner, strategy=strategy,
        steps=sweep.steps, entropy=sweep.entropy, seed=sweep.seed, run=run,
    )  # fmt: skip
    return run_episode(config).rows
