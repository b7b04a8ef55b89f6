"""Offscreen OpenGL rendering of a world: the renderer, the default camera, one frame.

``MUJOCO_GL`` defaults to ``egl`` (headless, set before MuJoCo is imported, see
:mod:`dofscout.worlds._mj`); when EGL cannot start, ``osmesa`` is tried; when
neither works the error says what to install.
"""

import os
from collections.abc import Mapping

import numpy as np
from numpy.typing import NDArray

from dofscout.errors import ConfigError, DofscoutError
from dofscout.worlds._mj import GL_ERROR, mujoco
from dofscout.worlds.world import World

__all__ = ["RenderError", "default_camera", "make_renderer", "render_frame"]


class RenderError(DofscoutError):
    """Offscreen rendering is not available on this machine."""


def _osmesa_context() -> type | None:
    try:
        from mujoco.osmesa import GLContext  # noqa: PLC0415  (optional backend, loaded on failure only)
    except (ImportError, OSError, AttributeError):
        return None
    return GLContext  # type: ignore[no-any-return]


def make_renderer(world: World, width: int = 640, height: int = 480) -> "mujoco.Renderer":
    """An offscreen renderer for ``world`` of the given size [pixels].

    Raises:
        ConfigError: a size beyond the model's offscreen buffer.
        RenderError: neither EGL nor OSMesa could create a GL context.
    """
    if width < 16 or height < 16:
        raise ConfigError(f"render size: width and height must be >= 16, got {width}x{height}")
    hint = (
        "use MUJOCO_GL=egl (needs libEGL: apt-get install libegl1) "
        "or MUJOCO_GL=osmesa (apt-get install libosmesa6)"
    )
    if GL_ERROR is not None:
        raise RenderError(f"offscreen rendering unavailable ({GL_ERROR}); {hint}")
    m = world.model
    # The offscreen buffer bounds the image size; grow it before the first context.
    m.vis.global_.offwidth = max(int(m.vis.global_.offwidth), width)
    m.vis.global_.offheight = max(int(m.vis.global_.offheight), height)
    try:
        return mujoco.Renderer(m, height, width)
    except Exception as first:  # noqa: BLE001  (GL start-up raises many kinds; all mean "no GL")
        backend = os.environ.get("MUJOCO_GL", "")
        context = _osmesa_context() if backend == "egl" else None
        if context is not None:
            from mujoco.rendering.classic import gl_context  # noqa: PLC0415

            gl_context.GLContext = context
            try:
                return mujoco.Renderer(m, height, width)
            except Exception:  # noqa: BLE001, S110  (reported below with the first error)
                pass
        tried = "egl, then osmesa" if backend == "egl" else backend
        reason = str(first).splitlines()[0] if str(first) else type(first).__name__
        raise RenderError(
            f"offscreen rendering failed (MUJOCO_GL tried: {tried}; {reason}); {hint}"
        ) from None


def default_camera(world: World) -> "mujoco.MjvCamera":
    """A free camera that frames every object, from the front (-y) and above."""
    boxes = np.stack([o.aabb_world for o in world.objects]) if world.objects else None
    cam = mujoco.MjvCamera()
    cam.type = mujoco.mjtCamera.mjCAMERA_FREE
    if boxes is None:
        cam.lookat[:] = world.model.stat.center
        cam.distance = 3.0 * float(world.model.stat.extent)
    else:
        lo, hi = boxes[:, 0].min(axis=0), boxes[:, 1].max(axis=0)
        cam.lookat[:] = 0.5 * (lo + hi)
        radius = 0.5 * float(np.linalg.norm(hi - lo))
        fovy = np.deg2rad(float(world.model.vis.global_.fovy))
        cam.distance = 0.85 * radius / np.sin(0.5 * fovy)
    cam.azimuth = 90.0
    cam.elevation = -38.0
    return cam


def render_frame(
    renderer: "mujoco.Renderer",
    world: World,
    *,
    alphas: Mapping[str, float] | None = None,
    camera: "mujoco.MjvCamera | None" = None,
    shadows: bool = True,
) -> NDArray[np.uint8]:
    """Render the world's current state.

    Args:
        renderer: from :func:`make_renderer`.
        world: the world to draw.
        alphas: opacity per object name; others keep their own.
        camera: the view; :func:`default_camera` if ``None``.
        shadows: whether to draw shadows (slower in software GL).

    Returns:
        Shape (height, width, 3) RGB image.
    """
    m = world.model
    saved = np.array(m.geom_rgba[:, 3])
    try:
        for obj in world.objects:
            a = None if alphas is None else alphas.get(obj.name)
            if a is not None:
                m.geom_rgba[list(obj.geoms), 3] = saved[list(obj.geoms)] * a
        renderer.update_scene(
            world.data, camera=camera if camera is not None else default_camera(world)
        )
        renderer.scene.flags[mujoco.mjtRndFlag.mjRND_SHADOW] = int(shadows)
        return np.array(renderer.render())
    finally:
        m.geom_rgba[:, 3] = saved
