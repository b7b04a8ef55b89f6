"""Contact sampling looks at an object from outside its solids, never from within one."""

import textwrap

import numpy as np

from dofscout.agents import FlyingBall, StraightMover
from dofscout.agents.push import PushConfig, candidate_contacts, geom_surface_points
from dofscout.worlds import load_world
from dofscout.worlds._mj import mujoco

#: A solid cabinet block with a knob on its front (one body), beside a solid counter.
BLOCK = """\
<mujoco>
  <compiler angle="radian"/>
  <worldbody>
    <geom name="floor" type="plane" size="3 3 0.1"/>
    <geom name="counter" type="box" size="0.4 0.3 0.45" pos="1.0 0 0.45"/>
    <body name="cabinet" pos="0 0 0.45">
      <geom name="carcass" type="box" size="0.5 0.3 0.45"/>
      <geom name="knob" type="cylinder" size="0.03 0.02" pos="0.2 -0.305 0.2" euler="1.5708 0 0"/>
    </body>
    <body name="dial" pos="1.0 -0.31 0.6">
      <joint type="hinge" axis="0 1 0" range="-1 1"/>
      <geom type="cylinder" size="0.025 0.012" euler="1.5708 0 0"/>
    </body>
  </worldbody>
</mujoco>
"""


def _inside_a_solid(world, point, normal):
    """Whether a point lifted 1 mm off its surface lies inside some colliding geom."""
    m, d = world.model, world.data
    geom, n = np.zeros(1, np.int32), np.zeros(3)
    with world.physical_rays():
        dist = mujoco.mj_ray(
            m, d, point + 1e-3 * normal, normal, None, 1, world.effector_body, geom, n
        )
    return dist >= 0 and float(n @ normal) > 0.0  # the ray left a geom: it started inside


def test_no_sampled_surface_point_lies_under_another_solid(tmp_path):
    scene = tmp_path / "block.xml"
    scene.write_text(textwrap.dedent(BLOCK))
    world = load_world(str(scene))
    config = PushConfig(contact_views=64)
    for name in ("cabinet", "dial"):
        for seed in range(3):
            points, normals, geoms = geom_surface_points(
                world, name, np.random.default_rng(seed), config
            )
            assert len(points) > 50
            bad = [i for i in range(len(points)) if _inside_a_solid(world, points[i], normals[i])]
            assert not bad, (name, seed, len(bad), len(points))
    ball = FlyingBall(world, mover=StraightMover())
    contacts = candidate_contacts(world, "dial", np.random.default_rng(0), 8, ball=ball)
    assert contacts and not any(
        _inside_a_solid(world, c.point_world, c.normal_world) for c in contacts
    )
