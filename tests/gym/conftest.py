"""The environment's tests render headless: EGL unless the environment says otherwise."""

import os

os.environ.setdefault("MUJOCO_GL", "egl")
