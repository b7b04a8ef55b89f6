"""Generated scenes: sizes, the articulated tenth, determinism, and that they load."""

import numpy as np
import pytest

from dofscout.errors import SceneError
from dofscout.worlds import load_world
from dofscout.worlds.generate import (
    OBJECTS_PER_ROOM,
    articulated_count,
    rooms_scene,
    scene_toml,
    write_rooms_scene,
)


def test_ten_rooms_load_with_a_tenth_articulated(tmp_path):
    path = tmp_path / "rooms.toml"
    spec = write_rooms_scene(path, 10, seed=3)
    assert len(spec.objects) == 10 * OBJECTS_PER_ROOM == 100
    world = load_world(path)
    assert len(world.names) == 100
    kinds = [t.kind for t in world.truth.values()]
    assert kinds.count("revolute") == 5 and kinds.count("prismatic") == 5
    joints = [t for t in world.truth.values() if t.kind != "static"]
    assert all(t.lower < t.upper and np.isfinite(t.frictionloss) for t in joints)
    closed = [t for t in joints if t.q0 in (t.lower, t.upper)]
    assert 0 < len(closed) < len(joints)  # some closed at a limit, some part open
    for t in joints:  # the world starts where the scene says
        assert world.joint_q(t.name) == pytest.approx(t.q0, abs=1e-9)


def test_same_seed_same_scene_other_seed_other_limits():
    a = scene_toml(rooms_scene(4, np.random.default_rng(0)))
    b = scene_toml(rooms_scene(4, np.random.default_rng(0)))
    c = scene_toml(rooms_scene(4, np.random.default_rng(1)))
    assert a == b and a != c
    assert articulated_count(rooms_scene(23, np.random.default_rng(0))) == 23


@pytest.mark.parametrize("rooms", [0, -1, 10_000])
def test_rooms_out_of_range_is_a_scene_error(rooms, tmp_path):
    with pytest.raises(SceneError, match="rooms must be in"):
        write_rooms_scene(tmp_path / "x.toml", rooms)
    assert not (tmp_path / "x.toml").exists()
