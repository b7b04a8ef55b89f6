"""An unnamed grab bar on a panel is a handle, as a person sees it without a label."""

import textwrap
from pathlib import Path

import numpy as np
import pytest

from dofscout.worlds import load_world
from dofscout.worlds._mj import mujoco
from dofscout.worlds.world import is_bar_on_a_panel, is_handle_geom

FIXTURES = Path(__file__).parent / "fixtures"


def _geom(world, body, kind):
    m = world.model
    b = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, body)
    start, n = int(m.body_geomadr[b]), int(m.body_geomnum[b])
    return [g for g in range(start, start + n) if int(m.geom_type[g]) == int(kind)]


@pytest.fixture(scope="module")
def kitchen():
    return load_world(FIXTURES / "kitchen.xml", exclude=("panda0_",))


def test_the_kitchen_sliding_panels_bar_is_its_handle(kitchen):
    (bar,) = [
        g for g in _geom(kitchen, "slidelink", mujoco.mjtGeom.mjGEOM_CAPSULE)
        if kitchen.model.geom_contype[g]
    ]  # fmt: skip
    assert mujoco.mj_id2name(kitchen.model, mujoco.mjtObj.mjOBJ_GEOM, bar) is None
    assert kitchen.object("slidelink").handle_geoms == (bar,)


def test_a_knobs_ridge_a_kettles_spout_and_carcass_boards_are_no_handles(kitchen):
    for name in ("knob 1", "knob 2", "knob 3", "knob 4", "hingecabinet", "slidecabinet",
                 "microroot", "counters1", "Burner 1"):  # fmt: skip
        assert kitchen.object(name).handle_geoms == (), name
    # The kettle's handle is named; its unnamed spout stands off its side, not a face.
    m = kitchen.model
    kettle = kitchen.object("kettleroot")
    names = [mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_GEOM, g) for g in kettle.handle_geoms]
    assert names == ["kettle_handle"]


def test_the_shipped_homes_handles_are_its_named_ones():
    home = load_world("home")
    m = home.model
    for o in home.objects:
        for g in o.handle_geoms:
            name = mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_GEOM, g) or ""
            body = mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_BODY, int(m.geom_bodyid[g])) or ""
            assert "handle" in name.lower() or "handle" in body.lower(), (o.name, g)


@pytest.mark.parametrize(
    ("bar", "expected"),
    [
        ('<geom type="box" size="0.01 0.012 0.08" pos="0 -0.03 0"/>', True),  # on the face
        ('<geom type="capsule" size="0.01 0.08" pos="0.1 -0.03 0"/>', True),
        ('<geom type="box" size="0.01 0.012 0.08" pos="0.35 0 0"/>', False),  # off its edge
        ('<geom type="box" size="0.01 0.005 0.08" pos="0 0 0"/>', False),  # inside it
        ('<geom type="box" size="0.03 0.03 0.08" pos="0 -0.06 0"/>', False),  # too thick
        ('<geom type="box" size="0.01 0.01 0.4" pos="0 -0.03 0"/>', False),  # a rail
        ('<geom type="box" size="0.01 0.01 0.02" pos="0 -0.03 0"/>', False),  # a stud
    ],
)
def test_a_bar_on_a_panel(tmp_path, bar, expected):
    scene = tmp_path / "drawer.xml"
    scene.write_text(
        textwrap.dedent(
            f"""\
            <mujoco>
              <worldbody>
                <geom name="floor" type="plane" size="3 3 0.1"/>
                <body name="front" pos="0 0 0.5">
                  <joint type="slide" axis="0 1 0" range="-0.3 0"/>
                  <geom type="box" size="0.3 0.01 0.2"/>
                  {bar}
                </body>
              </worldbody>
            </mujoco>
            """
        )
    )
    world = load_world(scene)
    g = int(world.model.body_geomadr[world.object("front").body]) + 1
    assert is_bar_on_a_panel(world.model, g) is expected
    assert is_handle_geom(world.model, g) is expected
    assert (g in world.object("front").handle_geoms) is expected


def test_a_named_geom_is_a_handle_only_by_its_name(tmp_path):
    scene = tmp_path / "drawer.xml"
    scene.write_text(
        """<mujoco><worldbody><body name="front" pos="0 0 0.5">
        <joint type="slide" axis="0 1 0" range="-0.3 0"/>
        <geom type="box" size="0.3 0.01 0.2"/>
        <geom name="trim" type="box" size="0.01 0.012 0.08" pos="0 -0.03 0"/>
        </body></worldbody></mujoco>"""
    )
    world = load_world(scene)
    g = int(world.model.body_geomadr[world.object("front").body]) + 1
    assert is_bar_on_a_panel(world.model, g)
    assert not is_handle_geom(world.model, g)
    assert np.size(world.object("front").handle_geoms) == 0
