"""The Gymnasium environment over the episode loop: ``dofscout/Explore-v0``.

Importing this module registers the environment::

    import gymnasium
    import dofscout.gym  # noqa: F401  (registers dofscout/Explore-v0)

    env = gymnasium.make("dofscout/Explore-v0", scene="apartment", agent="ball", max_steps=30)
    obs, info = env.reset(seed=0)
    obs, reward, terminated, truncated, info = env.step(
        env.action_space.sample(mask=info["action_mask"])
    )

:class:`ExploreEnv` is a thin shell around the project's one episode loop
(:class:`dofscout.experiments.episode.Exploration`): every step is one
:meth:`Exploration.step`, so the records are the ones ``dofscout explore``
writes for the same seed and choices.

Actions
    ``Discrete(n_objects * n_kinds)``: action ``a`` is object
    ``a // n_kinds`` acted on with kind ``kinds[a % n_kinds]``
    (:attr:`ExploreEnv.kinds`: the scene's configured kinds, e.g.
    ``("push", "pull")``; ``("touch",)`` in a toy world). The loop's
    candidate actions change every step (contacts are resampled); an
    (object, kind) takes the first candidate of that object and kind (handles
    come first among a scene's contacts). ``info["action_mask"]`` (int8,
    shape ``(n_objects * n_kinds,)``) marks the pairs that have a candidate
    now (none once the episode is over); an unmasked action is refused with
    a :class:`~dofscout.errors.ConfigError` (use
    ``action_space.sample(mask=info["action_mask"])``).
    :meth:`ExploreEnv.step_candidate` takes any candidate (any contact) by its
    index into ``exploration.actions``.

Observation
    A ``Dict`` of the belief's arrays, float32 (``n`` objects):
    ``object_counts`` (n, 2) and ``joint_counts`` (n, K) pseudo-counts
    (K = 3 where the belief holds the free type, scenes by default),
    ``theta_mean`` and ``theta_sd`` (n, 2, 3) of (lower, upper, friction) per
    joint type, ``entropies`` (n,) [nats], ``joint_q`` (n,) the last observed
    joint coordinate (0 where unknown) with ``joint_q_known`` (n,) in {0, 1},
    and ``action_outcomes`` (n, 3, 2) counts of (moved, not moved) per
    action kind (touch, push, pull).

Reward
    ``reward="entropy"``: the decrease of the belief's total entropy [nats];
    ``reward="identified"``: the change of the number of identified objects
    (read from the ground truth: a training signal a real robot lacks).

Episode end
    ``terminated`` when no candidate action is left
    (:attr:`Exploration.done`), ``truncated`` after ``max_steps`` actions.
    A world with no candidate at all after ``reset`` shows an all-zero
    ``action_mask``, and :meth:`ExploreEnv.step` refuses every action.

Info
    ``action_mask``, ``candidates`` (how many candidate actions there are
    now), ``candidate`` (the one taken), and ``record``: the step's
    :class:`~dofscout.experiments.episode.StepRecord` as a row, less its
    wall-clock ``wall_*`` columns (they differ between identical runs; the
    full records are :attr:`ExploreEnv.records`).

Rendering
    ``render_mode="rgb_array"``: a scene is drawn offscreen (``MUJOCO_GL=egl``)
    with each object as transparent as it is unknown
    (:func:`dofscout.viz.render_frame`); a toy world as a bar chart of each
    object's entropy.

Seeding
    ``reset(seed=s)`` runs the episode of ``EpisodeConfig(seed=s, run=run)``:
    the same seed and actions give the same trajectory. ``reset()`` without a
    seed draws the episode's seed from the environment's ``np_random``.
"""

from __future__ import annotations

import io
from collections.abc import Mapping
from dataclasses import replace
from typing import Any, Protocol, SupportsFloat

import gymnasium
import numpy as np
from gymnasium import spaces
from numpy.typing import NDArray

from dofscout.belief import BeliefConfig, EntropyMeasure, SceneBelief
from dofscout.dynamics import InferenceConfig
from dofscout.errors import ConfigError
from dofscout.experiments.config import (
    EpisodeConfig,
    SceneWorldConfig,
    WorldConfig,
    world_config,
)
from dofscout.experiments.environment import Environment, make_environment, object_names
from dofscout.experiments.episode import Exploration, StepRecord, strategy_rng
from dofscout.observation import ACTION_KINDS
from dofscout.strategies import Strategy, make_strategy

__all__ = [
    "ENV_ID",
    "REWARDS",
    "TIMING_COLUMNS",
    "ExploreEnv",
]

#: The registered id.
ENV_ID = "dofscout/Explore-v0"
#: What the reward counts: entropy decrease [nats] or newly identified objects.
REWARDS = ("entropy", "identified")
#: Step-record columns left out of ``info["record"]``: wall-clock times.
TIMING_COLUMNS: tuple[str, ...] = tuple(
    name for name in StepRecord.__dataclass_fields__ if name.startswith("wall_")
)

Observation = dict[str, NDArray[np.float32]]


class _Painter(Protocol):
    """Draws the episode's current state."""

    def __call__(self, exploration: Exploration) -> NDArray[np.uint8]: ...

    def close(self) -> None: ...


class _SceneFrames:
    """Offscreen frames of a scene, objects as transparent as they are unknown."""

    def __init__(self, width: int, height: int) -> None:
        self.width, self.height = width, height
        self._renderer: Any = None
        self._model: Any = None

    def __call__(self, exploration: Exploration) -> NDArray[np.uint8]:
        from dofscout.viz import belief_alphas, make_renderer, parse_belief, render_frame  # noqa: PLC0415

        world = exploration.env.world  # type: ignore[attr-defined]
        if self._model is not world.model:  # a new episode loads a new world
            self.close()
            self._renderer = make_renderer(world, self.width, self.height)
            self._model = world.model
        view = parse_belief(exploration.belief.to_dict())
        frame: NDArray[np.uint8] = render_frame(
            self._renderer, world, alphas=belief_alphas(view, world.names)
        )
        return frame

    def close(self) -> None:
        if self._renderer is not None:
            self._renderer.close()
        self._renderer = self._model = None


class _EntropyBars:
    """A bar chart of each object's entropy (toy worlds have no geometry to draw)."""

    def __init__(self, width: int, height: int) -> None:
        self.width, self.height = width, height

    def __call__(self, exploration: Exploration) -> NDArray[np.uint8]:
        from matplotlib.figure import Figure  # noqa: PLC0415

        belief = exploration.belief
        prior = SceneBelief(belief.names[:1], belief.config).total_entropy()
        dpi = 100
        fig = Figure(figsize=(self.width / dpi, self.height / dpi), dpi=dpi)
        ax = fig.add_subplot()
        ax.bar(range(len(belief)), belief.entropies(), color="tab:blue")
        ax.axhline(prior, color="grey", linestyle="--", linewidth=1, label="prior")
        ax.set_xticks(range(len(belief)), belief.names, rotation=30, ha="right", fontsize=8)
        ax.set_ylabel("entropy [nats]")
        ax.set_title(f"step {exploration.step_index}")
        ax.legend(loc="upper right", fontsize=8)
        fig.tight_layout()
        buffer = io.BytesIO()
        fig.savefig(buffer, format="rgba", dpi=dpi)
        w, h = (int(round(x)) for x in fig.get_size_inches() * dpi)
        rgba = np.frombuffer(buffer.getvalue(), dtype=np.uint8).reshape(h, w, 4)
        return rgba[..., :3].copy()

    def close(self) -> None:
        pass


class ExploreEnv(gymnasium.Env[dict[str, Any], np.int64]):
    """Exploration of a scene or a toy world as a Gymnasium environment.

    See the module docstring for the spaces, reward, episode end, info and
    seeding.

    Args:
        scene: ``toy:NAME`` (``toy:wall-and-door``, ``toy:five``,
            ``toy:random:N``), a shipped scene name, or a TOML, MJCF or URDF
            path (:func:`dofscout.experiments.config.world_config`).
        agent: scenes: ``ball`` or ``robot``.
        planner: scenes: ``ompl`` or ``straight``.
        actions: scenes: the kinds of action, e.g. ``("push", "pull")``.
        inference: scenes: the dynamics sampler's settings
            (an :class:`~dofscout.dynamics.InferenceConfig` or its fields).
        max_steps: actions before ``truncated``, ≥ 1.
        reward: one of :data:`REWARDS`.
        entropy: the belief's entropy measure, ``chain`` or ``paper``.
        belief: the belief's priors (its ``measure`` is replaced by ``entropy``).
        run: the run index (keys the world randomness, as in a sweep).
        render_mode: ``None`` or ``"rgb_array"``.
        width: rendered image width [pixels].
        height: rendered image height [pixels].
        **world_options: the world's other options, passed to
            :func:`~dofscout.experiments.config.world_config` (scenes:
            ``contacts``, ``no_motion``, ``exclude``, ...; toy worlds:
            ``noise``, ``theta_sd``); options of the other kind are refused.

    Attributes:
        episode_config: the loop's episode (its ``seed`` is set by :meth:`reset`).
        world_config: the world explored.
        names: the objects, in index order.
        kinds: the action kinds of the action space, in order.
        exploration: the current episode (None before the first reset).
    """

    metadata: dict[str, Any] = {"render_modes": ["rgb_array"], "render_fps": 2}

    def __init__(
        self,
        scene: str = "apartment",
        *,
        agent: str | None = None,
        planner: str | None = None,
        actions: tuple[str, ...] | list[str] | None = None,
        inference: InferenceConfig | Mapping[str, Any] | None = None,
        max_steps: int = 30,
        reward: str = "entropy",
        entropy: EntropyMeasure = "chain",
        belief: BeliefConfig | None = None,
        run: int = 0,
        render_mode: str | None = None,
        width: int = 640,
        height: int = 480,
        **world_options: Any,
    ) -> None:
        if isinstance(inference, Mapping):
            inference = InferenceConfig(**inference)
        world = world_config(
            scene, agent=agent, planner=planner, inference=inference,
            actions=None if actions is None else tuple(actions),
            **{k: tuple(v) if isinstance(v, list) else v for k, v in world_options.items()},
        )  # fmt: skip
        if int(max_steps) < 1:
            raise ConfigError(f"max_steps must be ≥ 1, got {max_steps}")
        if reward not in REWARDS:
            raise ConfigError(f"unknown reward {reward!r}; allowed: {', '.join(REWARDS)}")
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ConfigError(f"unknown render_mode {render_mode!r}; allowed: None, rgb_array")
        # The loop's own episode config: the belief is the one run_episode builds.
        self.episode_config = EpisodeConfig(
            world=world, strategy="random", steps=int(max_steps), entropy=entropy,
            run=int(run), belief=belief if belief is not None else BeliefConfig(),
        )  # fmt: skip
        self.world_config: WorldConfig = world
        self.max_steps, self.reward_kind, self.run = int(max_steps), reward, int(run)
        self.render_mode = render_mode
        scene_world = isinstance(world, SceneWorldConfig)
        self.kinds: tuple[str, ...] = (
            world.actions if isinstance(world, SceneWorldConfig) else ("touch",)
        )
        self.names: tuple[str, ...] = object_names(world)
        prior = SceneBelief(self.names, self.episode_config.belief_config())
        n, k = len(self.names), len(self.kinds)
        self._slot = np.full(len(ACTION_KINDS), -1, dtype=np.intp)
        self._slot[[ACTION_KINDS.index(kind) for kind in self.kinds]] = np.arange(k)
        self.action_space = spaces.Discrete(n * k)
        self.observation_space = self._observation_space(prior)
        self._painter: _Painter = (
            _SceneFrames(width, height) if scene_world else _EntropyBars(width, height)
        )
        self.exploration: Exploration | None = None
        self._env: Environment | None = None
        self._episode_seed = 0
        self._first = np.full(n * k, -1, dtype=np.intp)
        self._strategies: dict[str, tuple[Strategy, np.random.Generator]] = {}
        self._over = False

    def _observation_space(self, prior: SceneBelief) -> spaces.Dict:
        inf = np.inf
        # Chain entropies are Shannon entropies (≥ 0); the paper's Ĥ is differential.
        h_low = 0.0 if prior.config.measure == "chain" else -inf

        def box(low: float, high: float, like: NDArray[Any]) -> spaces.Box:
            return spaces.Box(low, high, shape=like.shape, dtype=np.float32)

        return spaces.Dict(
            {
                "object_counts": box(0.0, inf, prior.object_counts),
                "joint_counts": box(0.0, inf, prior.joint_counts),
                "theta_mean": box(-inf, inf, prior.theta_mean),
                "theta_sd": box(0.0, inf, prior.theta_mean),
                "entropies": box(h_low, inf, prior.joint_q),
                "joint_q": box(-inf, inf, prior.joint_q),
                "joint_q_known": box(0.0, 1.0, prior.joint_q),
                # One outcome is counted per action.
                "action_outcomes": box(0.0, float(self.max_steps), prior.action_outcomes),
            }
        )

    # -- the episode ---------------------------------------------------------
    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[Observation, dict[str, Any]]:
        """Start the episode of ``seed`` (drawn from ``np_random`` when None).

        Args:
            seed: the episode's seed (``EpisodeConfig.seed``).
            options: unused (Gymnasium's signature).

        Returns:
            ``(observation, info)`` of the prior (step 0).
        """
        super().reset(seed=seed)
        self._episode_seed = (
            int(seed) if seed is not None else int(self.np_random.integers(0, 2**31 - 1))
        )
        if self._env is not None:
            self._env.close()
        config = replace(self.episode_config, seed=self._episode_seed)
        self._env = make_environment(config.world, seed=config.seed, run=config.run)
        self.exploration = Exploration(
            self._env, SceneBelief(self._env.names, config.belief_config())
        )
        self._strategies = {}
        self._over = False
        self._index_actions()
        return self._observation(), self._info(self.exploration.records[-1], None)

    def step(
        self, action: int | np.integer[Any]
    ) -> tuple[Observation, SupportsFloat, bool, bool, dict[str, Any]]:
        """Act on object ``action // n_kinds`` with kind ``kinds[action % n_kinds]``.

        Raises:
            ConfigError: the action is out of range or not in ``info["action_mask"]``,
                or the episode is over.
        """
        self._require_episode()
        if self._over:
            raise ConfigError("the episode is over (terminated or truncated); call reset()")
        a = int(action)
        if not 0 <= a < self._first.size:
            raise ConfigError(f"action {a}; allowed 0..{self._first.size - 1}")
        if self._first[a] < 0:
            i, s = divmod(a, len(self.kinds))
            raise ConfigError(
                f"action {a} ({self.kinds[s]} {self.names[i]!r}) has no candidate now; "
                "allowed: the actions of info['action_mask']"
            )
        return self.step_candidate(int(self._first[a]))

    def step_candidate(
        self, c: int
    ) -> tuple[Observation, SupportsFloat, bool, bool, dict[str, Any]]:
        """Take candidate ``c`` of ``exploration.actions`` (any contact); returns as :meth:`step`.

        Raises:
            ConfigError: ``c`` is out of range or the episode is over.
        """
        ex = self._require_episode()
        if self._over:
            raise ConfigError("the episode is over (terminated or truncated); call reset()")
        before = ex.records[-1]
        record = ex.step(int(c))
        if self.reward_kind == "entropy":
            reward = before.total_entropy - record.total_entropy
        else:
            reward = float(record.dof_identified - before.dof_identified)
        terminated = ex.done
        truncated = not terminated and ex.step_index >= self.max_steps
        self._over = terminated or truncated
        self._index_actions()
        return self._observation(), float(reward), terminated, truncated, self._info(record, c)

    # -- strategies as policies ---------------------------------------------
    def policy_candidate(self, strategy: str) -> int:
        """The candidate the registry strategy ``strategy`` would take now.

        The strategy draws from its own stream of this episode,
        ``strategy_rng(seed, run, strategy)``, and decides in the loop's
        context, as :func:`dofscout.experiments.episode.run_episode` does, so
        ``step_candidate(policy_candidate(s))`` at every step gives the
        records of ``run_episode`` with strategy ``s`` and the same seed
        (each call draws from that stream: ask once per step).

        Returns:
            The index into ``exploration.actions``.
        """
        ex = self._require_episode()
        if ex.done:
            raise ConfigError("no candidate action is left; call reset()")
        if strategy not in self._strategies:
            rng = strategy_rng(self._episode_seed, self.run, strategy)
            self._strategies[strategy] = (make_strategy(strategy), rng)
        chooser, rng = self._strategies[strategy]
        ctx, index = ex.context(chooser)
        return int(index[chooser.select_action(ex.belief, rng, ctx)])

    def policy_action(self, strategy: str) -> int:
        """The action of the (object, kind) that ``strategy`` would act on now.

        :meth:`step` then takes that pair's first candidate, which is the
        strategy's own choice when there is one contact per object
        (``contacts=1``, toy worlds); :meth:`policy_candidate` keeps its contact.
        """
        return self.action_of_candidate(self.policy_candidate(strategy))

    def action_of_candidate(self, c: int) -> int:
        """The action (object, kind) of candidate ``c`` of ``exploration.actions``."""
        actions = self._require_episode().actions
        return int(actions.object[c]) * len(self.kinds) + int(self._slot[int(actions.kind[c])])

    def action_masks(self) -> NDArray[np.bool_]:
        """Shape (n_objects * n_kinds,), the actions that have a candidate now."""
        mask: NDArray[np.bool_] = self._first >= 0
        return mask

    @property
    def records(self) -> list[StepRecord]:
        """The episode's records so far, wall-clock columns included (step 0: the prior)."""
        return list(self._require_episode().records)

    # -- rendering -------------------------------------------------------------
    def render(self) -> NDArray[np.uint8] | None:
        """Shape (height, width, 3) RGB image of the current state, or None without render_mode."""
        if self.render_mode is None:
            return None
        return self._painter(self._require_episode())

    def close(self) -> None:
        """Release the renderer and the world."""
        self._painter.close()
        if self._env is not None:
            self._env.close()
        self._env = None

    # -- helpers -------------------------------------------------------------
    def _require_episode(self) -> Exploration:
        if self.exploration is None:
            raise ConfigError("no episode yet; call reset() first")
        return self.exploration

    def _index_actions(self) -> None:
        """Each action's first candidate in ``exploration.actions`` (−1: none)."""
        actions = self._require_episode().actions
        self._first[:] = -1
        if self._over or len(actions) == 0:
            return
        slot = self._slot[actions.kind]
        keep = np.flatnonzero(slot >= 0)
        key = actions.object[keep] * len(self.kinds) + slot[keep]
        unique, first = np.unique(key, return_index=True)
        self._first[unique] = keep[first]

    def _observation(self) -> Observation:
        b = self._require_episode().belief
        known = np.isfinite(b.joint_q)
        f32 = np.float32
        return {
            "object_counts": b.object_counts.astype(f32),
            "joint_counts": b.joint_counts.astype(f32),
            "theta_mean": b.theta_mean.astype(f32),
            "theta_sd": b.theta_sd().astype(f32),
            "entropies": b.entropies().astype(f32),
            "joint_q": np.where(known, b.joint_q, 0.0).astype(f32),
            "joint_q_known": known.astype(f32),
            "action_outcomes": b.action_outcomes.astype(f32),
        }

    def _info(self, record: StepRecord, candidate: int | None) -> dict[str, Any]:
        row = {k: v for k, v in record.to_row().items() if k not in TIMING_COLUMNS}
        return {
            "action_mask": self.action_masks().astype(np.int8),
            "candidates": len(self._require_episode().actions),
            "candidate": candidate,
            "record": row,
        }


if ENV_ID not in gymnasium.registry:
    gymnasium.register(id=ENV_ID, entry_point="dofscout.gym:ExploreEnv")
