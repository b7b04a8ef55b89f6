"""examples/gym_policies.py runs with tiny arguments and prints honest returns."""

import importlib.util
import json
from pathlib import Path

import numpy as np
import pytest

from dofscout.experiments.config import EpisodeConfig, world_config
from dofscout.experiments.episode import run_episode

EXAMPLE = Path(__file__).parents[2] / "examples" / "gym_policies.py"


@pytest.fixture(scope="module")
def example():
    spec = importlib.util.spec_from_file_location("gym_policies", EXAMPLE)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_the_example_runs_a_random_and_an_eig_policy_in_a_toy_world(example, capsys):
    rows = example.main(["--scene", "toy:five", "--steps", "4", "--seeds", "0,1"])
    lines = [json.loads(line) for line in capsys.readouterr().out.splitlines()]
    assert [(r["policy"], r["seed"]) for r in rows] == [
        ("random", 0), ("random", 1), ("eig", 0), ("eig", 1),
    ]  # fmt: skip
    assert lines[:4] == rows
    assert all(r["steps"] == 4 for r in rows)
    means = lines[4]["mean_return"]
    assert means["eig"] == pytest.approx(np.mean([r["return"] for r in rows[2:]]))
    # In a toy world there is one action per object: the eig policy is run_episode's eig.
    ep = run_episode(EpisodeConfig(world=world_config("toy:five"), strategy="eig", steps=4, seed=1))
    h = [r["total_entropy"] for r in ep.rows]
    assert rows[3]["return"] == pytest.approx(h[0] - h[-1], abs=1e-12)
    assert rows[3]["final_entropy"] == h[-1]


def test_the_example_runs_on_a_scene(example, capsys):
    args = ["--scene", "wall-and-door", "--steps", "2", "--seeds", "0", "--planner", "straight"]
    rows = example.main([*args, "--fast-inference", "--reward", "identified"])
    assert [r["policy"] for r in rows] == ["random", "eig"]
    assert all(r["steps"] == 2 and r["dof_total"] == 2 for r in rows)
    assert all(r["return"] == int(r["return"]) for r in rows)  # objects identified
    assert json.loads(capsys.readouterr().out.splitlines()[-1])["scene"] == "wall-and-door"
