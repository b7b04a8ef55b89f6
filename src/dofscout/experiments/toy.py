"""The toy-world experiment: runs × strategies × steps on a preset toy world.

Within one run every strategy meets the same world (same seed: common random
numbers), so strategies compare paired. Each strategy's own randomness (ties,
the random strategy) comes from a stream keyed by the strategy's name.
"""

from __future__ import annotations

import zlib
from dataclasses import asdict, dataclass, field
from typing import Any

import numpy as np

from dofscout.belief import BeliefConfig, EntropyMeasure, SceneBelief
from dofscout.errors import ConfigError
from dofscout.progress import progress
from dofscout.strategies import MeasurementModel, SelectionContext, make_strategy
from dofscout.worlds.toy import ToyWorld, make_toy_world

__all__ = [
    "PAPER_STRATEGIES",
    "ToyExperimentConfig",
    "run_toy_episode",
    "run_toy_experiment",
    "true_type_accuracy",
]

PAPER_STRATEGIES: tuple[str, ...] = ("random", "round-robin", "max-entropy", "eig")
TYPE_NAMES = ("static", "revolute", "prismatic")


@dataclass(frozen=True)
class ToyExperimentConfig:
    """Everything that fixes a toy experiment's numbers.

    Attributes:
        world: preset name (``wall-and-door``, ``five``, ``random:N``).
        noise: observation noise probability, in [0, 1].
        runs: number of runs (worlds seeds), ≥ 1.
        steps: interactions per episode, ≥ 1.
        strategies: registry names.
        entropy: ``paper`` or ``chain``.
        seed: the seed of the whole experiment.
        theta_sd: sd of the parameter measurement noise.
    """

    world: str = "wall-and-door"
    noise: float = 0.0
    runs: int = 20
    steps: int = 30
    strategies: tuple[str, ...] = (*PAPER_STRATEGIES, "oracle")
    entropy: EntropyMeasure = "paper"
    seed: int = 0
    theta_sd: float = 1.0
    belief: BeliefConfig = field(default_factory=BeliefConfig)

    def __post_init__(self) -> None:
        if not 0.0 <= self.noise <= 1.0:
            raise ConfigError(f"--noise must be in [0, 1], got {self.noise}")
        if self.runs < 1:
            raise ConfigError(f"--runs must be ≥ 1, got {self.runs}")
        if self.steps < 1:
            raise ConfigError(f"--steps must be ≥ 1, got {self.steps}")
        if not self.strategies:
            raise ConfigError("--strategies must name at least one strategy")
        for name in self.strategies:
            make_strategy(name)  # raises with the allowed names
        BeliefConfig(measure=self.entropy)  # validates the measure's name
        make_toy_world(self.world, noise=self.noise, seed=0)  # validates the world name

    def belief_config(self) -> BeliefConfig:
        """The belief's configuration, with this experiment's entropy measure."""
        return BeliefConfig(**{**asdict(self.belief), "measure": self.entropy})

    def sweep_config(self) -> Any:
        """The same experiment as a sweep (one code path for both)."""
        from dofscout.experiments.sweep import SweepConfig  # noqa: PLC0415

        return SweepConfig(
            target=f"toy:{self.world}",
            strategies=self.strategies,
            runs=self.runs,
            steps=self.steps,
            entropy=self.entropy,
            seed=self.seed,
            noise=self.noise,
            theta_sd=self.theta_sd,
        )

    def make_world(self, run: int) -> ToyWorld:
        """The world of one run (shared by every strategy of that run)."""
        return make_toy_world(
            self.world, noise=self.noise, theta_sd=self.theta_sd, seed=world_seed(self.seed, run)
        )

    def to_dict(self) -> dict[str, Any]:
        """Plain JSON-able form."""
        d = asdict(self)
        d["strategies"] = list(self.strategies)
        d["belief"] = {k: list(v) if isinstance(v, tuple) else v for k, v in d["belief"].items()}
        d["belief"]["measure"] = self.entropy
        return d


def toy_measurement_model(noise: float, theta_sd: float) -> MeasurementModel:
    """The toy world's own observation model, as the expected-change strategy assumes it."""
    return MeasurementModel(noise=noise, theta_cov=np.tile(theta_sd**2 * np.eye(3), (2, 1, 1)))


def true_type_accuracy(belief: SceneBelief, true_types: tuple[str, ...]) -> float:
    """Fraction of objects whose most probable type (static/revolute/prismatic) is right."""
    best = np.argmax(belief.p_joint(), axis=1)
    truth = np.array([TYPE_NAMES.index(t) for t in true_types])
    return float(np.mean(best == truth))


def strategy_rng(seed: int, run: int, strategy: str) -> np.random.Generator:
    """The strategy's own stream, keyed by its name so subsets do not shift it."""
    key = zlib.crc32(strategy.encode())
    return np.random.default_rng(np.random.SeedSequence(seed, spawn_key=(run, key)))


def world_seed(seed: int, run: int) -> int:
    """The world seed of one run, shared by every strategy of that run."""
    return int(np.random.SeedSequence(seed, spawn_key=(run,)).generate_state(1)[0])


def run_toy_episode(
    world: ToyWorld,
    strategy_name: str,
    *,
    steps: int,
    belief_config: BeliefConfig,
    rng: np.random.Generator,
) -> list[dict[str, Any]]:
    """One episode: ``steps`` interactions chosen by the strategy.

    Returns:
        One row per step 0..steps (step 0 is the prior, ``object`` None):
        step, object, total_entropy, object_entropy (list), type_accuracy.
    """
    strategy = make_strategy(strategy_name)
    belief = SceneBelief(world.names, belief_config)
    model = MeasurementModel(
        noise=world.noise, theta_cov=np.tile(world.theta_sd**2 * np.eye(3), (2, 1, 1))
    )
    truth = world.true_types()

    def row(step: int, obj: str | None) -> dict[str, Any]:
        h = belief.entropies()
        return {
            "step": step,
            "object": obj,
            "total_entropy": float(h.sum()),
            "object_entropy": h.tolist(),
            "type_accuracy": true_type_accuracy(belief, truth),
        }

    rows = [row(0, None)]
    for step in range(steps):
        ctx = SelectionContext(step=step, model=model, peek=world.peek)
        i = strategy.select(belief, rng, ctx)
        belief.update(world.observe(i))
        rows.append(row(step + 1, world.names[i]))
    return rows


def run_toy_experiment(config: ToyExperimentConfig, *, quiet: bool = False) -> list[dict[str, Any]]:
    """All runs × strategies in memory: the sweep's tasks, without files."""
    from dofscout.experiments.sweep import all_tasks, run_task  # noqa: PLC0415

    sweep = config.sweep_config()
    tasks = all_tasks(sweep)
    rows: list[dict[str, Any]] = []
    for task in progress(tasks, total=len(tasks), desc="toy", quiet=quiet):
        rows.extend(run_task(sweep, task))
    return rows


def belief_after_each_explored(config: ToyExperimentConfig, times: int = 5) -> dict[str, Any]:
    """The paper's Fig. 6 data: the belief once every object was explored ``times`` times.

    Each run's world is explored round robin for ``times × n`` steps; the
    returned per-object values are means over runs: probabilities of the
    object and joint types (with nil), each entropy term, the total entropy and
    the expected change of entropy (Eq. 8) under the configured measure.
    """
    from dofscout.strategies import expected_change_of_entropy  # noqa: PLC0415 — keeps imports light

    belief_config = config.belief_config()
    acc: dict[str, list[np.ndarray]] = {}
    names: tuple[str, ...] = ()
    for run in range(config.runs):
        world = make_toy_world(
            config.world,
            noise=config.noise,
            theta_sd=config.theta_sd,
            seed=world_seed(config.seed, run),
        )
        names = world.names
        belief = SceneBelief(world.names, belief_config)
        for _ in range(times):
            for i in range(len(world.names)):
                belief.update(world.observe(i))
        model = MeasurementModel(
            noise=config.noise, theta_cov=np.tile(config.theta_sd**2 * np.eye(3), (2, 1, 1))
        )
        values = dict(belief.entropy_terms())
        pj = belief.p_joint()
        values.update(
            p_static=pj[:, 0],
            p_nil=pj[:, 0],
            p_revolute=pj[:, 1],
            p_prismatic=pj[:, 2],
            p_movable=1.0 - pj[:, 0],
            eig=expected_change_of_entropy(belief, model),
        )
        for key, v in values.items():
            acc.setdefault(key, []).append(np.asarray(v))
    return {
        "objects": list(names),
        "times": times,
        "measure": config.entropy,
        **{k: np.mean(v, axis=0).tolist() for k, v in acc.items()},
    }
