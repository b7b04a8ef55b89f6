"""The configurations of the experiments layer, one per concern, and the world registry.

- :class:`ToyWorldConfig`: a toy world (no physics) and its observer's noise;
- :class:`SceneWorldConfig`: a physical scene, the agent, its planner and actions;
- :class:`EpisodeConfig`: one episode over either world (strategy, steps, seed);
- :func:`world_config`: the registry from a target name — ``toy:NAME``, a
  shipped scene name, a TOML scene or an MJCF/URDF path — to a world config.

Every config validates on construction and raises a one-line ConfigError
naming the field and what is allowed.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, field
from typing import Any

from dofscout.belief import BeliefConfig, EntropyMeasure
from dofscout.dynamics import InferenceConfig
from dofscout.errors import ConfigError
from dofscout.strategies import make_strategy

__all__ = [
    "ACTIONS",
    "AGENTS",
    "FREE_PRIOR",
    "FRICTION_PRIOR",
    "NO_MOTION_EVIDENCE",
    "PLANNERS",
    "EpisodeConfig",
    "SceneWorldConfig",
    "ToyWorldConfig",
    "WorldConfig",
    "world_config",
    "world_config_from_dict",
]

AGENTS = ("ball", "robot")
PLANNERS = ("ompl", "straight")
#: Kinds of physical action an episode may use.
ACTIONS = ("push", "pull")
#: How a no-motion counts towards "static": ``weighted`` by how likely a
#: movable object would have moved under the action, or one ``count`` per
#: action as in the paper.
NO_MOTION_EVIDENCE = ("weighted", "count")
#: Prior pseudo-count of the free type (against 1 each for revolute and
#: prismatic): free bodies are rarer than hinges and slides in a room.
FREE_PRIOR = 0.5
#: The belief's prior (mean, sd) of a joint's friction in a physical scene, a
#: Coulomb deceleration [m/s² or rad/s²]. The original code's N(0, 1.09²)
#: fits its own simulation; real mechanisms span about 0.5 (a heavy door
#: on good hinges) to 15 (a tap lever's cartridge). Under the original
#: prior a short free motion that stops at once is explained by a limit, not
#: by friction: measured on ``home``'s tap lever (friction 14.7 rad/s²), a
#: pull that turned it by 0.28 rad and stopped gave an upper limit of
#: 0.277 ± 0.015 rad (truth 0.8) and a friction of 3.8; under N(3, 5²)
#: the friction after one such pull was 11.9, after three 14.6.
FRICTION_PRIOR = (3.0, 5.0)


@dataclass(frozen=True)
class ToyWorldConfig:
    """A toy world: preset objects and a noisy observer.

    Attributes:
        world: preset name (``wall-and-door``, ``five``, ``random:N``).
        noise: observation noise probability, in [0, 1].
        theta_sd: sd of the parameter measurement noise, > 0.
    """

    world: str = "wall-and-door"
    noise: float = 0.0
    theta_sd: float = 1.0

    def __post_init__(self) -> None:
        from dofscout.worlds.toy import check_toy_world_name  # noqa: PLC0415

        if not 0.0 <= self.noise <= 1.0:
            raise ConfigError(f"--noise must be in [0, 1], got {self.noise}")
        if not self.theta_sd > 0.0:
            raise ConfigError(f"--theta-sd must be > 0, got {self.theta_sd}")
        check_toy_world_name(self.world)

    @property
    def target(self) -> str:
        """The registry name of this world."""
        return f"toy:{self.world}"

    def to_dict(self) -> dict[str, Any]:
        """Plain JSON-able form, tagged with its kind."""
        return {"kind": "toy", **asdict(self)}


@dataclass(frozen=True)
class SceneWorldConfig:
    """A physical scene and the agent that explores it.

    Attributes:
        scene: shipped scene name, TOML scene or MJCF/URDF path.
        exclude: body-name prefixes left out of the object table.
        keep_robots: keep a robot standing in the scene among the objects
            (:mod:`dofscout.worlds.robots`; by default it is left out).
        agent: ``ball`` or ``robot``.
        planner: the ball's motion: ``ompl`` (RRT-Connect, then optimised) or
            ``straight`` (straight legs that stop before collisions).
        actions: kinds of action the agent may take (:data:`ACTIONS`);
            ``("push",)`` is the paper's.
        contacts: candidate contacts drawn per object and step.
        no_motion: :data:`NO_MOTION_EVIDENCE`.
        free_objects: whether the belief holds the ``free`` type (a body
            that moves but no one-DOF joint explains); the paper's belief
            has no such type.
        handle_prior: movable pseudo-counts an object with a handle starts
            with (a handle is made for moving the part it is on); 0 keeps
            the paper's uniform prior.
        structure_prior: static pseudo-counts a body of the room's structure
            starts with (one that stands from the floor to the ceiling, a
            wall: :func:`~dofscout.experiments.physical.room_structure`), as
            a robot's map has it; 0 keeps the paper's uniform prior.
        friction_prior: the belief's prior (mean, sd) of the friction
            (:data:`FRICTION_PRIOR`), where the episode's belief keeps the
            original code's θ prior.
        inference: dynamics sampler settings.
        strokes: whether each action may also be a stroke, held until the
            part stalls (:attr:`~dofscout.agents.push.PushConfig.stroke`:
            a stall measures the stop met), besides the impulse; only for the
            flying ball, and not with the paper's ``("push",)``.
    """

    scene: str = "apartment"
    exclude: tuple[str, ...] = ()
    keep_robots: bool = False
    agent: str = "ball"
    planner: str = "ompl"
    actions: tuple[str, ...] = ("push", "pull")
    contacts: int = 6
    no_motion: str = "weighted"
    free_objects: bool = True
    handle_prior: float = 1.0
    structure_prior: float = 2.0
    friction_prior: tuple[float, float] = FRICTION_PRIOR
    inference: InferenceConfig = field(default_factory=InferenceConfig)
    strokes: bool = True

    def __post_init__(self) -> None:
        if self.agent not in AGENTS:
            raise ConfigError(f"unknown agent {self.agent!r}; allowed: {', '.join(AGENTS)}")
        if self.planner not in PLANNERS:
            raise ConfigError(f"unknown planner {self.planner!r}; allowed: {', '.join(PLANNERS)}")
        if not self.actions:
            raise ConfigError(f"--actions must name at least one of {', '.join(ACTIONS)}")
        for kind in self.actions:
            if kind not in ACTIONS:
                raise ConfigError(f"unknown action kind {kind!r}; allowed: {', '.join(ACTIONS)}")
        if len(set(self.actions)) != len(self.actions):
            raise ConfigError(f"--actions lists a kind twice: {','.join(self.actions)}")
        if self.contacts < 1:
            raise ConfigError(f"--contacts must be ≥ 1, got {self.contacts}")
        for name in ("handle_prior", "structure_prior"):
            c = getattr(self, name)
            if not (c >= 0.0 and c < float("inf")):
                raise ConfigError(f"{name} must be a finite count ≥ 0, got {c}")
        mean, sd = self.friction_prior
        if not (abs(mean) < float("inf") and 0.0 < sd < float("inf")):
            raise ConfigError(
                f"friction_prior: a finite mean and an sd > 0, got {self.friction_prior}"
            )
        if self.no_motion not in NO_MOTION_EVIDENCE:
            raise ConfigError(
                f"unknown no-motion evidence {self.no_motion!r}; "
                f"allowed: {', '.join(NO_MOTION_EVIDENCE)}"
            )

    @property
    def target(self) -> str:
        """The registry name of this world."""
        return self.scene

    def to_dict(self) -> dict[str, Any]:
        """Plain JSON-able form, tagged with its kind."""
        d = asdict(self)
        d["exclude"] = list(self.exclude)
        d["actions"] = list(self.actions)
        d["friction_prior"] = list(self.friction_prior)
        return {"kind": "scene", **d}


WorldConfig = ToyWorldConfig | SceneWorldConfig


def world_config(target: str, **options: Any) -> WorldConfig:
    """The world a target names: ``toy:NAME`` or a scene (name, TOML, MJCF or URDF path).

    Options that do not apply to the target's kind are refused (e.g.
    ``noise`` for a scene), so that nothing is silently ignored. Options
    that are ``None`` are left at their defaults.
    """
    options = {k: v for k, v in options.items() if v is not None}
    toy = target.startswith("toy:")
    allowed = (
        {"noise", "theta_sd"}
        if toy
        else {
            "exclude",
            "keep_robots",
            "agent",
            "planner",
            "actions",
            "contacts",
            "no_motion",
            "free_objects",
            "handle_prior",
            "structure_prior",
            "friction_prior",
            "inference",
            "strokes",
        }
    )
    wrong = sorted(set(options) - allowed)
    if wrong:
        flags = ", ".join("--" + w.replace("_", "-") for w in wrong)
        kind = "toy: worlds" if toy else "scenes"
        raise ConfigError(f"{flags} do(es) not apply to {kind} ({target!r})")
    if toy:
        return ToyWorldConfig(world=target[4:], **options)
    return SceneWorldConfig(scene=target, **options)


def world_config_from_dict(d: dict[str, Any]) -> WorldConfig:
    """Inverse of ``to_dict`` of either world config."""
    d = dict(d)
    kind = d.pop("kind", None)
    if kind == "toy":
        return ToyWorldConfig(**d)
    if kind == "scene":
        inference = d.pop("inference", None)
        inf = InferenceConfig(**inference) if isinstance(inference, dict) else InferenceConfig()
        return SceneWorldConfig(
            **{
                **d,
                "exclude": tuple(d.get("exclude", ())),
                "actions": tuple(d.get("actions", ())),
                "friction_prior": tuple(d.get("friction_prior", FRICTION_PRIOR)),
            },
            inference=inf,
        )
    raise ConfigError(f"unknown world kind {kind!r}; allowed: toy, scene")


@dataclass(frozen=True)
class EpisodeConfig:
    """One episode: a strategy acting ``steps`` times in a world.

    Attributes:
        world: the world.
        strategy: registry name.
        steps: interactions, ≥ 1.
        entropy: ``paper`` or ``chain``.
        seed: the seed of the whole experiment.
        run: the run index within a sweep (keys the world randomness).
        belief: priors of the belief.
    """

    world: WorldConfig = field(default_factory=SceneWorldConfig)
    strategy: str = "eig"
    steps: int = 30
    entropy: EntropyMeasure = "chain"
    seed: int = 0
    run: int = 0
    belief: BeliefConfig = field(default_factory=BeliefConfig)

    def __post_init__(self) -> None:
        if self.steps < 1:
            raise ConfigError(f"--steps must be ≥ 1, got {self.steps}")
        if self.seed < 0 or self.run < 0:
            raise ConfigError(
                f"seed and run must be integers ≥ 0, got seed {self.seed}, run {self.run}"
            )
        make_strategy(self.strategy)
        BeliefConfig(measure=self.entropy)

    def belief_config(self) -> BeliefConfig:
        """The belief's configuration: this episode's entropy measure, and free objects.

        The free type gets the prior pseudo-count :data:`FREE_PRIOR` where the
        world has free objects (and the belief does not set its own); a
        scene's friction prior replaces the original code's where the
        belief keeps that one's θ prior.
        """
        from dataclasses import replace  # noqa: PLC0415

        world = self.world if isinstance(self.world, SceneWorldConfig) else None
        free = self.belief.free_count
        if free is None and world is not None and world.free_objects:
            free = FREE_PRIOR
        out = replace(self.belief, measure=self.entropy, free_count=free)
        original = BeliefConfig()
        if world is not None and (out.theta_mean, out.theta_sd) == (
            original.theta_mean,
            original.theta_sd,
        ):
            mean, sd = world.friction_prior
            out = replace(
                out, theta_mean=(*out.theta_mean[:2], mean), theta_sd=(*out.theta_sd[:2], sd)
            )
        return out

    def to_dict(self) -> dict[str, Any]:
        """Plain JSON-able form."""
        return {
            "world": self.world.to_dict(),
            "strategy": self.strategy,
            "steps": self.steps,
            "entropy": self.entropy,
            "seed": self.seed,
            "run": self.run,
        }
