"""What is seen before any action: objects with a handle, or hand-sized, start likelier movable."""

import numpy as np
import pytest

from dofscout.belief import SceneBelief
from dofscout.errors import ConfigError
from dofscout.experiments.config import EpisodeConfig, SceneWorldConfig
from dofscout.experiments.environment import make_environment
from dofscout.experiments.episode import Exploration
from dofscout.experiments.physical import hand_sized


def _movable_counts(world: SceneWorldConfig) -> dict[str, float]:
    env = make_environment(world, seed=0, run=0)
    ex = Exploration(env, SceneBelief(env.names, EpisodeConfig(world=world).belief_config()))
    return {n: float(ex.belief.object_counts[i, 1]) for i, n in enumerate(env.names)}


def test_hand_sized_is_the_longest_extent():
    assert hand_sized(np.array([[0.0, 0.0, 0.0], [0.2, 0.08, 0.3]]))  # a cereal box
    assert not hand_sized(np.array([[0.0, 0.0, 0.0], [0.58, 0.04, 0.2]]))  # a cabinet door
    assert not hand_sized(np.array([[0.0, 0.0, 0.0], [0.05, 0.05, 0.36]]))


@pytest.mark.slow
def test_home_cereal_box_starts_likelier_movable_than_the_carcasses():
    counts = _movable_counts(SceneWorldConfig(scene="home", planner="straight"))
    base = counts["sofa"]
    # No handle, but hand-sized: the free cereal box (and the static faucet,
    # which no view tells from it) start as likely movable as a handled door.
    assert counts["cereal_box"] == counts["faucet"] == counts["fridge_door"] == base + 1.0
    # A handle and hand-sized: both counts.
    assert counts["kettle"] == counts["tap_lever"] == base + 2.0
    for carcass in ("walls", "fridge", "base_cabinet", "sideboard", "coffee_table"):
        assert counts[carcass] == base
    paper = _movable_counts(
        SceneWorldConfig(scene="home", planner="straight", small_prior=0.0, handle_prior=0.0)
    )
    assert len(set(paper.values())) == 1  # the paper's uniform prior


def test_the_seen_priors_refuse_a_negative_or_infinite_count():
    for bad in (-1.0, float("inf"), float("nan")):
        with pytest.raises(ConfigError, match="small_prior must be a finite count"):
            SceneWorldConfig(small_prior=bad)
