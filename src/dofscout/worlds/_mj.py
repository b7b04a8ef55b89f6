"""The one place that imports MuJoCo, after choosing the offscreen GL backend.

MuJoCo picks its OpenGL backend from ``MUJOCO_GL`` when it is first imported,
so the default (EGL, headless) must be set before that import.
"""

import os

os.environ.setdefault("MUJOCO_GL", "egl")

import mujoco  # noqa: E402  (must follow the environment default above)

__all__ = ["mujoco"]
