"""dofscout/Explore-v0: Gymnasium's checker, seeding, the loop's records, masks, rewards, render."""

import textwrap

import gymnasium
import numpy as np
import pyarrow.parquet as pq
import pytest
from gymnasium.utils.env_checker import check_env

import dofscout.gym  # noqa: F401  (registers the environment)
from dofscout.dynamics import InferenceConfig
from dofscout.errors import ConfigError
from dofscout.experiments.config import EpisodeConfig, world_config
from dofscout.experiments.episode import run_episode
from dofscout.experiments.explore_job import run_explore_job
from dofscout.gym import ENV_ID, TIMING_COLUMNS, ExploreEnv
from dofscout.observation import ACTION_KINDS

FAST = InferenceConfig(n_walkers=16, n_burn=40, n_steps=40, n_candidates=300, n_rounds=2)
SCENE = {"planner": "straight", "inference": FAST}
# The belief's means and the paper's differential entropies have no bound:
# their Boxes are honestly infinite, which the checker warns about.
INFINITE_BOUNDS = "ignore:.*A Box observation space (maximum|minimum) value is:UserWarning"


def make(scene, **kw):
    return gymnasium.make(ENV_ID, scene=scene, **kw)


def deterministic(rows):
    return [{k: v for k, v in r.items() if k not in TIMING_COLUMNS} for r in rows]


def rollout(env, seed, steps, action_seed=0):
    """A random masked episode: every (obs, reward, terminated, truncated, info)."""
    rng = np.random.default_rng(action_seed)
    obs, info = env.reset(seed=seed)
    out = [(obs, 0.0, False, False, info)]
    for _ in range(steps):
        a = int(rng.choice(np.flatnonzero(info["action_mask"])))
        obs, reward, terminated, truncated, info = env.step(a)
        out.append((obs, reward, terminated, truncated, info))
        if terminated or truncated:
            break
    return out


def same(a, b):
    from gymnasium.utils.env_checker import data_equivalence  # noqa: PLC0415

    return data_equivalence(a, b, exact=True)


@pytest.mark.filterwarnings(INFINITE_BOUNDS)
def test_check_env_passes_for_a_toy_world():
    env = make("toy:five", max_steps=5, render_mode="rgb_array")
    check_env(env.unwrapped)
    assert env.action_space == gymnasium.spaces.Discrete(5)  # one kind: touch
    env.close()


@pytest.mark.filterwarnings(INFINITE_BOUNDS)
def test_check_env_passes_for_the_apartment():
    env = make("apartment", agent="ball", max_steps=30, render_mode="rgb_array", width=64,
               height=48, **SCENE)  # fmt: skip
    check_env(env.unwrapped)
    u = env.unwrapped
    assert u.kinds == ("push", "pull")
    assert env.action_space == gymnasium.spaces.Discrete(16 * 2)
    obs, info = env.reset(seed=0)
    assert obs in env.observation_space
    n = len(u.names)
    assert obs["theta_mean"].shape == (n, 2, 3) and obs["action_outcomes"].shape == (n, 3, 2)
    assert obs["joint_counts"].shape == (n, u.exploration.belief.joint_counts.shape[1])
    assert all(v.dtype == np.float32 for v in obs.values())
    np.testing.assert_allclose(obs["entropies"], u.exploration.belief.entropies(), rtol=1e-6)
    assert info["record"]["step"] == 0 and not set(TIMING_COLUMNS) & set(info["record"])
    env.close()


def test_the_same_seed_and_actions_give_the_same_trajectory():
    env = make("toy:five", noise=0.1, max_steps=8)
    a, b = rollout(env, seed=7, steps=8), rollout(env, seed=7, steps=8)
    assert same(a, b)
    c = rollout(env, seed=8, steps=8)
    assert not same([x[0] for x in a], [x[0] for x in c])  # another seed, another world
    assert a[-1][3] and len(a) == 9  # truncated after max_steps
    with pytest.raises(ConfigError, match="episode is over"):
        env.step(0)


def test_a_scene_trajectory_is_seeded():
    env = make("wall-and-door", max_steps=3, **SCENE)
    a, b = rollout(env, seed=1, steps=3), rollout(env, seed=1, steps=3)
    assert same(a, b)
    assert len(a) == 4 and a[-1][3] and not a[-1][2]


def test_an_eig_episode_of_the_env_gives_the_records_of_dofscout_explore(tmp_path):
    """The env's records equal run_episode's and the explore job's steps.parquet (any contact)."""
    steps, seed = 4, 1
    env = make("wall-and-door", max_steps=steps, **SCENE).unwrapped
    obs, info = env.reset(seed=seed)
    rewards, done = [], False
    while not done:
        obs, reward, terminated, truncated, info = env.step_candidate(env.policy_candidate("eig"))
        rewards.append(reward)
        done = terminated or truncated
    config = EpisodeConfig(
        world=world_config("wall-and-door", **SCENE), strategy="eig", steps=steps, seed=seed
    )
    mine = deterministic(r.to_row() for r in env.records)
    assert mine == deterministic(run_episode(config).rows)
    run_explore_job(config, tmp_path, quiet=True)  # what `dofscout explore` runs
    assert mine == deterministic(pq.read_table(tmp_path / "steps.parquet").to_pylist())
    assert info["record"] == mine[-1]
    assert any(r["moved"] and r["fit_type"] == "prismatic" for r in mine)  # not a trivial episode
    b = env.exploration.belief
    np.testing.assert_array_equal(obs["joint_q_known"], np.isfinite(b.joint_q))
    np.testing.assert_allclose(obs["joint_q"], np.nan_to_num(b.joint_q, nan=0.0), rtol=1e-6)
    np.testing.assert_array_equal(obs["action_outcomes"], b.action_outcomes)
    np.testing.assert_allclose(obs["theta_sd"], b.theta_sd(), rtol=1e-6)
    h = [r["total_entropy"] for r in mine]
    np.testing.assert_allclose(rewards, -np.diff(h), rtol=0, atol=1e-12)


def test_eig_through_the_discrete_actions_gives_run_episodes_records_in_a_toy_world():
    env = make("toy:five", noise=0.05, max_steps=12)
    env.reset(seed=4)
    done = False
    while not done:
        *_, terminated, truncated, _ = env.step(env.unwrapped.policy_action("eig"))
        done = terminated or truncated
    ep = run_episode(
        EpisodeConfig(world=world_config("toy:five", noise=0.05), strategy="eig", steps=12, seed=4)
    )
    assert [r.to_row() for r in env.unwrapped.records] == ep.rows


def test_with_one_contact_the_discrete_eig_policy_is_run_episodes_eig():
    # One contact and the paper's push alone: one candidate per (object, kind).
    options = {**SCENE, "contacts": 1, "actions": ("push",)}
    env = make("wall-and-door", max_steps=3, **options)
    _, info = env.reset(seed=1)
    truncated = False
    while not truncated:
        # At most one candidate per (object, kind): its first is the strategy's own.
        assert info["candidates"] == info["action_mask"].sum() > 0
        _, _, _, truncated, info = env.step(env.unwrapped.policy_action("eig"))
    assert not info["action_mask"].any()  # the episode is over: nothing is accepted
    ep = run_episode(
        EpisodeConfig(
            world=world_config("wall-and-door", **options), strategy="eig", steps=3, seed=1
        )  # fmt: skip
    )
    assert deterministic(r.to_row() for r in env.unwrapped.records) == deterministic(ep.rows)


def test_an_action_maps_to_the_first_candidate_of_its_object_and_kind(tmp_path):
    scene = tmp_path / "hidden.xml"
    scene.write_text(
        textwrap.dedent(
            """\
            <mujoco>
              <worldbody>
                <geom name="floor" type="plane" size="3 3 0.1"/>
                <body name="crate" pos="0 0 0.3"><geom type="box" size="0.3 0.3 0.3"/></body>
                <body name="hidden" pos="0 0 0.3">
                  <geom type="box" size="0.05 0.05 0.05" contype="0" conaffinity="0"/>
                </body>
              </worldbody>
            </mujoco>
            """
        )
    )
    env = make(str(scene), planner="straight", max_steps=3)
    u = env.unwrapped
    _, info = env.reset(seed=0)
    assert u.names == ("crate", "hidden") and u.kinds == ("push", "pull")
    # The hidden box is unreachable: neither of its actions is available.
    assert info["action_mask"].tolist() == [1, 1, 0, 0]
    assert info["action_mask"].dtype == np.int8
    actions = u.exploration.actions
    for a in np.flatnonzero(info["action_mask"]):
        i, s = divmod(int(a), 2)
        kind = ACTION_KINDS.index(u.kinds[s])
        first = int(np.flatnonzero((actions.object == i) & (actions.kind == kind))[0])
        assert u.action_of_candidate(first) == a
        _, _, _, _, step_info = env.step(int(a))
        assert step_info["candidate"] == first
        assert step_info["record"]["object"] == "crate"
        assert step_info["record"]["action"] == u.kinds[s]
        actions = u.exploration.actions
    with pytest.raises(ConfigError, match=r"action 2 \(push 'hidden'\) has no candidate now"):
        env.step(2)
    with pytest.raises(ConfigError, match=r"action 4; allowed 0\.\.3"):
        env.step(4)


def test_the_identified_reward_counts_newly_identified_objects():
    # A precise observer: a few touches identify the door's limits within 5 %.
    env = make("toy:wall-and-door", theta_sd=0.02, reward="identified", max_steps=6)
    _, info = env.reset(seed=0)
    first = info["record"]["dof_identified"]
    total = 0.0
    for _ in range(6):
        _, reward, _, truncated, info = env.step(env.unwrapped.policy_action("round-robin"))
        assert reward == int(reward)
        total += reward
    assert truncated
    assert info["record"]["dof_identified"] == info["record"]["dof_total"] == 2
    assert total == 2 - first > 0


def test_rgb_array_renders_the_belief():
    toy = make("toy:five", render_mode="rgb_array", width=320, height=240)
    toy.reset(seed=0)
    bars = toy.render()
    assert bars.shape == (240, 320, 3) and bars.dtype == np.uint8 and bars.std() > 0
    scene = make("wall-and-door", render_mode="rgb_array", width=96, height=64, **SCENE)
    scene.reset(seed=1)
    before = scene.render()
    assert before.shape == (64, 96, 3) and before.dtype == np.uint8 and before.std() > 0
    u = scene.unwrapped
    for _ in range(2):  # the door moves and becomes less transparent
        scene.unwrapped.step_candidate(u.policy_candidate("eig"))
    assert not np.array_equal(scene.render(), before)
    scene.close()
    scene.close()  # closing twice is allowed
    assert ExploreEnv("toy:five").render() is None  # no render_mode


def test_bad_options_get_one_line_errors():
    with pytest.raises(ConfigError, match="unknown reward 'gain'; allowed: entropy, identified"):
        ExploreEnv("toy:five", reward="gain")
    with pytest.raises(ConfigError, match="max_steps must be ≥ 1"):
        ExploreEnv("toy:five", max_steps=0)
    with pytest.raises(ConfigError, match="--noise do"):
        ExploreEnv("apartment", noise=0.1)
    with pytest.raises(ConfigError, match="unknown render_mode 'human'"):
        ExploreEnv("toy:five", render_mode="human")
    with pytest.raises(ConfigError, match="call reset"):
        ExploreEnv("toy:five").step(0)
