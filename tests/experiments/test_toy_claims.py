"""The paper's claims on the toy world (Sec. VII-A, Figs. 6–7), 20 runs."""

import numpy as np
import pytest

from dofscout.belief import BeliefConfig
from dofscout.experiments.config import ToyWorldConfig
from dofscout.experiments.summary import summarize_strategies
from dofscout.experiments.sweep import SweepConfig, all_tasks, run_task
from dofscout.experiments.toy import belief_after_each_explored

CASES = [(noise, measure) for noise in (0.0, 0.05) for measure in ("paper", "chain")]


@pytest.fixture(scope="module", params=CASES, ids=[f"noise{n}-{m}" for n, m in CASES])
def experiment(request):
    noise, measure = request.param
    config = SweepConfig(
        world=ToyWorldConfig(noise=noise), runs=20, steps=30,
        strategies=("random", "round-robin", "eig"), entropy=measure,
    )  # fmt: skip
    rows = [r for task in all_tasks(config) for r in run_task(config, task)]
    return config, rows, summarize_strategies(rows, ("wall", "door"), config.strategies)


def test_claim_i_door_more_interesting_after_five_each(experiment):
    config, _, _ = experiment
    fig6 = belief_after_each_explored(
        config.world, runs=config.runs, seed=config.seed,
        belief_config=BeliefConfig(measure=config.entropy), times=5,
    )  # fmt: skip
    wall, door = fig6["objects"].index("wall"), fig6["objects"].index("door")
    assert fig6["eig"][door] > fig6["eig"][wall]
    assert fig6["total"][door] > fig6["total"][wall]


def test_claim_ii_eig_focuses_on_the_door(experiment):
    _, rows, _ = experiment
    late = [r["object"] for r in rows if r["strategy"] == "eig" and 6 <= r["step"] <= 30]
    assert np.mean([o == "door" for o in late]) >= 0.70


def test_claim_iii_eig_area_not_larger_than_heuristics(experiment):
    config, _, summary = experiment
    if config.entropy == "chain":
        # Under the chain measure the claim fails, and we report why rather
        # than tune it away: discovering the door's joint raises P(J = k) and
        # with it the weight of θ_k's large quantized entropy, so exploring
        # the door raises total entropy while each wall visit lowers it. The
        # test pins that finding so a change to it is noticed.
        assert summary["eig"]["auc"] > summary["round-robin"]["auc"]
        return
    assert summary["eig"]["auc"] <= summary["round-robin"]["auc"]
    assert summary["eig"]["auc"] <= summary["random"]["auc"]


def test_type_accuracy_reaches_one_without_noise(experiment):
    config, _, summary = experiment
    if config.world.noise == 0.0:
        assert summary["eig"]["final_type_accuracy"] == 1.0
