"""Fig. 6 at scale: the objects of highest entropy, histograms over all, a readable figure."""

import numpy as np
from PIL import Image

from dofscout.belief import BeliefConfig
from dofscout.experiments.config import ToyWorldConfig
from dofscout.experiments.toy import FIG6_TOP_K, belief_after_each_explored, fig6_summary
from dofscout.experiments.toy_figures import plot_belief_fig6


def _fig6(world: str, noise: float = 0.3) -> dict:
    return belief_after_each_explored(
        ToyWorldConfig(world=world, noise=noise), runs=2, seed=4, belief_config=BeliefConfig()
    )


def test_many_objects_keep_the_top_k_and_histograms_of_all(tmp_path):
    full = _fig6("random:300")
    small = fig6_summary(full)
    assert small["n_objects"] == 300
    assert len(small["objects"]) == len(small["total"]) == len(small["eig"]) == FIG6_TOP_K
    total = np.asarray(full["total"])
    shown = [full["objects"].index(o) for o in small["objects"]]
    rest = np.setdiff1d(np.arange(300), shown)
    assert total[shown].min() >= total[rest].max()
    assert np.all(np.diff(np.asarray(small["total"])) <= 0)  # by decreasing entropy
    for key in ("total", "eig"):
        h = small["histograms"][key]
        assert sum(h["counts"]) == 300 and len(h["edges"]) == len(h["counts"]) + 1
    path = tmp_path / "fig6.png"
    plot_belief_fig6(small, path)
    with Image.open(path) as im:
        assert im.size[0] > 1500  # six panels


def test_few_objects_are_drawn_one_bar_each(tmp_path):
    full = _fig6("five", noise=0.0)
    assert fig6_summary(full) is full
    path = tmp_path / "fig6.png"
    plot_belief_fig6(full, path)
    with Image.open(path) as im:
        assert im.size == (1500, 320)  # five panels
