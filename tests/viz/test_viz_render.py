"""Belief files, transparency, offscreen pictures and push videos."""

import json
import os
import subprocess
import sys

import imageio.v3 as iio
import imageio_ffmpeg
import numpy as np
import pytest

from dofscout.cli import main
from dofscout.errors import ConfigError
from dofscout.viz import BeliefView, belief_alphas, load_belief, parse_belief, render_scene
from dofscout.viz.render import render_push_video
from dofscout.worlds import load_world

SIZE = {"width": 160, "height": 120}


@pytest.fixture(scope="module")
def world():
    return load_world("apartment")


def test_alpha_is_one_minus_entropy_over_scale():
    view = parse_belief({"objects": [{"name": "a", "entropy": 4.0}, {"name": "b", "entropy": 1.0}]})
    alphas = belief_alphas(view, ["a", "b", "c"], min_alpha=0.1)
    assert alphas == pytest.approx({"a": 0.1, "b": 0.75, "c": 1.0})
    scaled = BeliefView({"a": 4.0, "b": 1.0, "n": -2.0}, entropy_scale=8.0)
    assert belief_alphas(scaled, ["a", "b", "n"]) == pytest.approx({"a": 0.5, "b": 0.875, "n": 1.0})
    flat = BeliefView({"a": 0.0})
    assert belief_alphas(flat, ["a"]) == {"a": 1.0}


@pytest.mark.parametrize(
    ("doc", "words"),
    [
        ({}, "field 'objects'"),
        ({"objects": [{"entropy": 1}]}, "object #1: field 'name'"),
        ({"objects": [{"name": "a"}]}, "object 'a': field 'entropy': required"),
        (
            {"objects": [{"name": "a", "entropy": "high"}]},
            "field 'entropy': must be a finite number",
        ),
        ({"objects": [{"name": "a", "entropy": 1, "p_static": 1.5}]}, "field 'p_static'"),
        ({"objects": [{"name": "a", "entropy": 1, "colour": 1}]}, "unknown field 'colour'"),
        ({"objects": [], "entropy_scale": -1}, "field 'entropy_scale'"),
    ],
)
def test_bad_beliefs_are_named(doc, words):
    with pytest.raises(ConfigError, match=words):
        parse_belief(doc, "b.json")


def test_belief_file_round_trip(tmp_path):
    path = tmp_path / "belief.json"
    path.write_text(json.dumps({"objects": [{"name": "door_left", "entropy": 2.5, "p_revolute": 0.7,
                                             "lower": -0.4, "upper": None}]}))  # fmt: skip
    assert load_belief(path).entropy == {"door_left": 2.5}
    path.write_text("{")
    with pytest.raises(ConfigError, match="not valid JSON"):
        load_belief(path)


def test_unknown_object_in_belief(world):
    with pytest.raises(ConfigError, match="'fridge' is not in the scene"):
        belief_alphas(BeliefView({"fridge": 1.0}), world.names)


def test_transparency_changes_the_pixels_of_that_object(world):
    world.reset()
    plain = render_scene(world, None, shadows=False, **SIZE)
    assert plain.shape == (120, 160, 3) and plain.dtype == np.uint8
    assert plain.std() > 10  # a picture, not a blank
    solid = render_scene(
        world, {"objects": [{"name": "box", "entropy": 0.0}]}, shadows=False, **SIZE
    )
    np.testing.assert_array_equal(plain, solid)  # zero entropy draws as without a belief
    unknown = {"objects": [{"name": "box", "entropy": 3.0}, {"name": "table", "entropy": 0.0}]}
    faded = render_scene(world, unknown, shadows=False, **SIZE)
    changed = np.any(plain != faded, axis=2)
    assert changed.sum() > 20
    # Only the box's pixels change: they all lie in one small patch of the image.
    rows, cols = np.nonzero(changed)
    assert np.ptp(rows) < 40 and np.ptp(cols) < 40


def test_render_cli_writes_image_and_video(tmp_path, capsys):
    belief = tmp_path / "belief.json"
    belief.write_text(json.dumps({"objects": [{"name": "door_left", "entropy": 3.0}]}))
    out, video = tmp_path / "scene.png", tmp_path / "push.mp4"
    argv = ["render", "apartment", "--out", str(out), "--belief", str(belief), "--width", "160",
            "--height", "120", "--video", str(video), "--object", "drawer_high"]  # fmt: skip
    assert main(argv) == 0
    assert iio.imread(out).shape == (120, 160, 3)
    # Counted by ffmpeg itself: imageio's frame reader leaves its pipes to the
    # garbage collector, which pytest reports as unclosed files.
    frames, seconds = imageio_ffmpeg.count_frames_and_secs(str(video))
    assert frames > 30  # the approach and the push, at 30 frames per second
    assert seconds == pytest.approx(frames / 30, abs=0.1)
    assert main(["render", "apartment", "--out", str(out), "--video", str(video)]) == 2
    assert "--video and --object" in capsys.readouterr().err


def test_push_video_returns_the_interaction(world, tmp_path):
    world.reset()
    it = render_push_video(world, "door_side", np.random.default_rng(0), tmp_path / "p.gif", **SIZE)
    assert it.moved
    frames = iio.imread(tmp_path / "p.gif", index=None)
    assert frames.shape[1:3] == (120, 160) and len(frames) > 30
    assert np.any(frames[0] != frames[-1])  # the ball flew in, the door swung
    with pytest.raises(ConfigError, match="mp4 or .gif"):
        render_push_video(world, "door_side", np.random.default_rng(0), tmp_path / "p.avi", **SIZE)


def test_a_broken_gl_backend_fails_rendering_only(tmp_path):
    env = {**os.environ, "MUJOCO_GL": "no-such-backend"}
    cli = [sys.executable, "-m", "dofscout"]
    check = subprocess.run(
        [*cli, "scene", "check", "wall-and-door"],
        env=env,
        capture_output=True,
        text=True,
        check=False,
    )
    assert check.returncode == 0, check.stderr
    out = str(tmp_path / "x.png")
    render = subprocess.run(
        [*cli, "render", "wall-and-door", "--out", out],
        env=env,
        capture_output=True,
        text=True,
        check=False,
    )
    assert render.returncode == 2
    assert render.stderr.startswith("dofscout: error: offscreen rendering unavailable")
    assert "MUJOCO_GL=no-such-backend" in render.stderr and "libosmesa6" in render.stderr
    assert len(render.stderr.strip().splitlines()) == 1
