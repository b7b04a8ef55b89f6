"""The integrated loop, short: it runs in seconds, is deterministic and is honest."""

import json
import subprocess
import sys
import textwrap

import numpy as np
import pyarrow.parquet as pq
import pytest

from dofscout.dynamics import InferenceConfig
from dofscout.errors import ConfigError
from dofscout.experiments.config import EpisodeConfig, SceneWorldConfig
from dofscout.experiments.episode import run_episode

FAST = InferenceConfig(n_walkers=16, n_burn=40, n_steps=40, n_candidates=300, n_rounds=2)


EPISODE_FIELDS = ("strategy", "steps", "entropy", "seed", "run")


def _config(**kw):
    base = {"scene": "wall-and-door", "planner": "straight", "steps": 4, "inference": FAST}
    merged = {**base, **kw}
    episode = {k: merged.pop(k) for k in EPISODE_FIELDS if k in merged}
    return EpisodeConfig(world=SceneWorldConfig(**merged), **episode)


def test_short_loop_learns_the_door_and_is_deterministic():
    # The paper's loop: push only, no free type, the paper's uniform prior
    # (the wall, floor to ceiling, would start likelier static).
    paper = dict(actions=("push",), free_objects=False, structure_prior=0.0)
    a = run_episode(_config(strategy="round-robin", **paper))
    b = run_episode(_config(strategy="round-robin", **paper))
    keys = ("object", "moved", "total_entropy", "fit_type", "lower", "upper", "friction")
    assert [[r[k] for k in keys] for r in a.rows] == [[r[k] for k in keys] for r in b.rows]
    names = a.belief.names
    door = [n for n in names if a.world.truth[n].kind == "prismatic"][0]
    wall = [n for n in names if a.world.truth[n].kind == "static"][0]
    door_rows = [r for r in a.rows if r["object"] == door]
    assert door_rows and all(r["moved"] for r in door_rows)
    assert {r["fit_type"] for r in door_rows} == {"prismatic"}
    assert not any(r["moved"] for r in a.rows if r["object"] == wall)
    i = names.index(door)
    assert a.belief.p_joint()[i].argmax() == 2  # prismatic
    assert a.final_score.type_accuracy == 1.0
    h = [r["total_entropy"] for r in a.rows]
    assert np.all(np.isfinite(h))
    assert h[-1] < h[0]
    for r in door_rows:
        assert r["wall_fit"] >= 0 and r["wall_infer"] > 0


def test_a_static_only_scene_gives_honest_records(tmp_path):
    scene = tmp_path / "boxes.xml"
    scene.write_text(
        textwrap.dedent(
            """\
            <mujoco>
              <worldbody>
                <geom name="floor" type="plane" size="3 3 0.1"/>
                <body name="crate" pos="0 0 0.3"><geom type="box" size="0.3 0.3 0.3"/></body>
                <body name="pillar" pos="1 0 0.5"><geom type="box" size="0.1 0.1 0.5"/></body>
              </worldbody>
            </mujoco>
            """
        )
    )
    ep = run_episode(_config(scene=str(scene), strategy="eig", steps=3))
    assert len(ep.rows) == 4
    assert not any(r["moved"] for r in ep.rows[1:] if r["error"] is None)
    assert ep.final_score.type_accuracy == 1.0
    assert ep.final_score.limit_error is None


def test_bad_names_are_refused():
    with pytest.raises(ConfigError, match="unknown strategy"):
        _config(strategy="greedy")
    with pytest.raises(ConfigError, match="unknown agent"):
        _config(agent="drone")
    with pytest.raises(ConfigError, match="unknown planner"):
        _config(planner="teleport")


def test_explore_cli_writes_every_file(tmp_path):
    out = tmp_path / "ex"
    cmd = [
        sys.executable, "-m", "dofscout", "explore", "wall-and-door", "--steps", "3",
        "--planner", "straight", "--strategy", "round-robin", "--out", str(out),
    ]  # fmt: skip
    proc = subprocess.run(cmd, check=True, capture_output=True, text=True)
    # The summary line says whether (and from which step) every object was identified.
    line = proc.stdout.strip().splitlines()[-1]
    assert "identified " in line and "None" not in line
    assert "not all at once" in line or "all from step " in line
    for name in ("steps.parquet", "summary.json", "belief.json", "fig_entropy.png",
                 "fig_accuracy.png", "scene_belief.png"):  # fmt: skip
        assert (out / name).exists(), name
    table = pq.read_table(out / "steps.parquet")
    for col in ("step", "object", "total_entropy", "type_accuracy", "moved", "fit_type",
                "lower", "upper_sd", "wall_plan", "wall_infer", "sim_seconds"):  # fmt: skip
        assert col in table.column_names
    belief = json.loads((out / "belief.json").read_text())
    keys = {"name", "p_static", "p_revolute", "p_prismatic", "entropy", "lower", "upper"}
    assert keys <= belief["objects"][0].keys()
    summary = json.loads((out / "summary.json").read_text())
    assert summary["speed"]["steps"] == 3


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["no-such-scene"], "no such scene file"),
        (["wall-and-door", "--strategy", "greedy"], "unknown strategy 'greedy'"),
    ],
)
def test_explore_cli_bad_input(tmp_path, args, message):
    out = tmp_path / "never"
    proc = subprocess.run(
        [sys.executable, "-m", "dofscout", "explore", *args, "--out", str(out)],
        capture_output=True, text=True, check=False,
    )  # fmt: skip
    assert proc.returncode == 2
    assert message in proc.stderr and "Traceback" not in proc.stderr
    assert not out.exists()


def test_an_unreachable_object_is_recorded_not_a_crash(tmp_path):
    # "hidden" sits inside "crate": no point of its surface can be touched.
    scene = tmp_path / "hidden.xml"
    scene.write_text(
        textwrap.dedent(
            """\
            <mujoco>
              <worldbody>
                <geom name="floor" type="plane" size="3 3 0.1"/>
                <body name="crate" pos="0 0 0.5"><geom type="box" size="0.5 0.5 0.5"/></body>
                <body name="hidden" pos="0 0 0.5">
                  <joint type="slide" axis="1 0 0" range="-0.1 0.1"/>
                  <geom type="box" size="0.1 0.1 0.1" contype="0" conaffinity="0"/>
                </body>
              </worldbody>
            </mujoco>
            """
        )
    )
    ep = run_episode(_config(scene=str(scene), strategy="round-robin", steps=4))
    # It is never chosen (no candidate action reaches it), and the reason is on record:
    # seen from outside the crate, no ray reaches it (rays from inside the crate did).
    assert "hidden" in ep.env.reasons
    assert "reaches its surface unoccluded" in ep.env.reasons["hidden"]
    assert all(r["object"] == "crate" for r in ep.rows[1:])
    assert len(ep.rows) == 5


def test_default_loop_pulls_and_learns_the_door_deterministically():
    # A pull on the sliding door's face pulls across its slide: eig learns
    # from those failures to try its other faces, and it moves within 10.
    a = run_episode(_config(strategy="eig", steps=10))
    b = run_episode(_config(strategy="eig", steps=10))
    keys = ("object", "action", "moved", "total_entropy", "fit_type", "lower", "upper")
    assert [[r[k] for k in keys] for r in a.rows] == [[r[k] for k in keys] for r in b.rows]
    assert a.belief.motion_types == ("revolute", "prismatic", "free")
    assert {r["action"] for r in a.rows[1:]} <= {"push", "pull"}
    door = a.belief.names.index("door")
    assert a.belief.p_joint()[door].argmax() == 2  # prismatic
    assert a.final_score.type_accuracy == 1.0
    for r in a.rows[1:]:
        assert 0.0 < r["predicted_p_move"] < 1.0 and r["agent_seconds"] > 0.0


def test_a_scene_with_no_reachable_object_is_one_line_exit_2(tmp_path):
    # The only object sits inside a solid block of the world itself.
    scene = tmp_path / "sealed.xml"
    scene.write_text(
        textwrap.dedent(
            """\
            <mujoco>
              <worldbody>
                <geom name="floor" type="plane" size="3 3 0.1"/>
                <geom name="block" type="box" size="0.5 0.5 0.5" pos="0 0 0.5"/>
                <body name="sealed" pos="0 0 0.5">
                  <joint type="slide" axis="1 0 0" range="-0.1 0.1"/>
                  <geom type="box" size="0.1 0.1 0.1" contype="0" conaffinity="0"/>
                </body>
              </worldbody>
            </mujoco>
            """
        )
    )
    out = tmp_path / "never"
    proc = subprocess.run(
        [sys.executable, "-m", "dofscout", "explore", str(scene), "--steps", "2",
         "--planner", "straight", "--out", str(out)],
        capture_output=True, text=True, check=False,
    )  # fmt: skip
    assert proc.returncode == 2, proc.stderr
    assert "no object can be acted on" in proc.stderr and "sealed" in proc.stderr
    assert "Traceback" not in proc.stderr and len(proc.stderr.strip().splitlines()) == 1
    assert not out.exists()
