"""What is seen before any action: handles (likelier movable) and the room's structure (static)."""

import numpy as np
import pytest

from dofscout.belief import SceneBelief
from dofscout.errors import ConfigError
from dofscout.experiments.config import EpisodeConfig, SceneWorldConfig
from dofscout.experiments.environment import make_environment
from dofscout.experiments.episode import Exploration
from dofscout.experiments.physical import room_structure


def _box(lo, hi):
    return np.array([lo, hi], dtype=float)


def test_the_room_structure_stands_from_the_floor_to_the_ceiling():
    wall = _box([0, 0, 0], [3.0, 0.1, 2.4])
    door = _box([1, 0, 0], [1.9, 0.04, 2.05])  # a door stands below the ceiling
    shelf = _box([0, 1, 0.5], [0.4, 1.3, 2.4])  # up to the ceiling, not from the floor
    table = _box([1, 1, 0], [2, 2, 0.75])
    assert room_structure([wall, door, shelf, table]) == [True, False, False, False]
    # No room: a cabinet and its door on the floor, both up to the top (1.8 m).
    carcass, cabinet_door = _box([0, 0, 0], [1, 0.6, 1.8]), _box([0, -0.05, 0], [0.5, 0, 1.8])
    assert room_structure([carcass, cabinet_door]) == [False, False]
    assert room_structure([]) == []


@pytest.mark.slow
def test_apartment_walls_start_likelier_static_and_its_doors_do_not():
    def counts(world):
        env = make_environment(world, seed=0, run=0)
        ex = Exploration(env, SceneBelief(env.names, EpisodeConfig(world=world).belief_config()))
        return dict(zip(env.names, ex.belief.object_counts.tolist(), strict=True))

    seen = counts(SceneWorldConfig(scene="apartment", planner="straight"))
    walls = [n for n in seen if n.startswith("wall_")]
    assert len(walls) == 7
    for n, (static, movable) in seen.items():
        assert static == (3.0 if n in walls else 1.0) and movable == 1.0, n
    paper = counts(SceneWorldConfig(scene="apartment", planner="straight", structure_prior=0))
    assert all(c == [1.0, 1.0] for c in paper.values())


def test_the_structure_prior_refuses_a_negative_or_infinite_count():
    for bad in (-1.0, float("inf"), float("nan")):
        with pytest.raises(ConfigError, match="structure_prior must be a finite count"):
            SceneWorldConfig(structure_prior=bad)
