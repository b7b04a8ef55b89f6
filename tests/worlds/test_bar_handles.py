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


# The collision geometry of a Franka-kitchen-style cabinet (hinged door, sliding
# panel, microwave door), as that kitchen models it: unnamed primitives of a
# collision class (contype 0, conaffinity 1), handles 2.2 cm cylinders on two
# stand-offs, no geom or body named after a handle.
FRANKA_STYLE = """
<mujoco><compiler angle="radian"/>
  <default><default class="col"><geom contype="0" conaffinity="1" group="4"/></default></default>
  <worldbody>
    <body name="hingecab" pos="0 0 1">
      <geom class="col" type="box" size="0.04 0.3 0.2"/>
      <geom class="col" type="box" size="0.02 0.3 0.2" pos="0.38 0 0"/>
      <body name="hingeleftdoor" pos="-0.38 -0.32 0">
        <joint name="leftdoorhinge" axis="0 0 1" range="-1.57 0"/>
        <geom class="col" type="box" size="0.193 0.03 0.2" pos="0.184 -0.015 0"/>
        <geom class="col" type="cylinder" size="0.022 0.16" pos="0.302 -0.128 0"/>
        <geom class="col" type="cylinder" size="0.019 0.053" pos="0.302 -0.061 0.114"
              euler="1.57 0 0"/>
        <geom class="col" type="cylinder" size="0.019 0.053" pos="0.302 -0.061 -0.114"
              euler="1.57 0 0"/>
      </body>
    </body>
    <body name="slide" pos="1.2 0 1">
      <geom class="col" type="box" size="0.226 0.3 0.2" pos="0.224 0 0"/>
      <body name="slidelink" pos="-0.225 -0.32 0">
        <joint name="slidedoor_joint" type="slide" axis="1 0 0" range="0 0.44"/>
        <geom class="col" type="box" size="0.225 0.03 0.195" pos="0 -0.02 0"/>
        <geom class="col" type="cylinder" size="0.019 0.053" pos="-0.183 -0.06 0.114"
              euler="1.57 0 0"/>
        <geom class="col" type="cylinder" size="0.022 0.159" pos="-0.183 -0.123 0"/>
      </body>
    </body>
    <body name="microroot" pos="0 1.2 1">
      <geom class="col" type="box" size="0.207 0.169 0.019" pos="-0.08 -0.007 0.355"/>
      <body name="microdoorroot" pos="-0.345 -0.176 0.192">
        <joint name="microjoint" axis="0 0 1" range="-2.094 0"/>
        <geom class="col" type="capsule" size="0.02 0.13" pos="0.475 -0.108 0"/>
        <geom class="col" type="capsule" size="0.02 0.03" pos="0.475 -0.075 0.13" euler="1.57 0 0"/>
        <geom class="col" type="box" size="0.259 0.024 0.185" pos="0.259 -0.026 0"/>
      </body>
    </body>
    <body name="knob 1" pos="0 -1 1" euler="1.57 0 0">
      <joint name="knob1_joint" axis="0 0 1" range="-1.57 0"/>
      <geom class="col" type="box" size="0.014 0.048 0.018" pos="0 0 0.038"/>
      <geom class="col" type="cylinder" size="0.05 0.008" pos="0 0 0.013"/>
    </body>
  </worldbody>
</mujoco>
"""


def test_a_franka_kitchen_style_handle_a_hand_closes_round_is_found(tmp_path):
    path = tmp_path / "franka_style.xml"
    path.write_text(FRANKA_STYLE)
    world = load_world(path)
    m = world.model
    for door, size in (("hingeleftdoor", 0.16), ("slidelink", 0.159), ("microdoorroot", 0.13)):
        handles = world.object(door).handle_geoms
        # The bar, not its stand-offs nor the panel.
        assert len(handles) == 1, door
        assert m.geom_size[handles[0], 1] == pytest.approx(size), door
    assert world.object("knob 1").handle_geoms == ()  # its ridge is no bar
    assert world.object("hingecab").handle_geoms == ()


WELDED = """
<mujoco><compiler angle="radian"/>
  <default><default class="col"><geom contype="0" conaffinity="1"/></default></default>
  <worldbody>
    <body name="cab" pos="0 0 1">
      <geom class="col" type="box" size="0.04 0.3 0.2"/>
      <body name="door" pos="0.38 -0.32 0">
        <joint name="hinge" axis="0 0 1" range="0 1.57"/>
        <geom class="col" type="box" size="0.193 0.03 0.2" pos="-0.185 -0.015 0"/>
        <body name="grip" pos="-0.302 -0.128 0" euler="0 0 0.2">
          <geom class="col" type="cylinder" size="0.022 0.16"/>
          <body name="grip_top" pos="0 0.067 0.114" euler="1.57 0 0">
            <geom class="col" type="cylinder" size="0.019 0.053"/>
          </body>
        </body>
      </body>
    </body>
    <body name="wall" pos="0 1 1">
      <geom class="col" type="box" size="0.5 0.02 0.5"/>
      <body name="rail" pos="0 -0.1 0">
        <geom class="col" type="cylinder" size="0.015 0.2" euler="0 1.57 0"/>
      </body>
    </body>
  </worldbody>
</mujoco>
"""


def test_a_handle_modelled_as_a_body_welded_to_its_door_is_found(tmp_path):
    path = tmp_path / "welded.xml"
    path.write_text(WELDED)
    world = load_world(path)
    m = world.model
    grip = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, "grip")
    (bar,) = world.object("door").handle_geoms
    assert int(m.geom_bodyid[bar]) == grip  # the bar, not its stand-off
    # A rail welded to a wall (no joint anywhere): as before, only the bar's
    # own body is searched for a panel, so a fixture gains no handle.
    assert world.object("wall").handle_geoms == ()
