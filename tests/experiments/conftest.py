"""The explore tests render scene_belief.png headless: EGL unless told otherwise."""

import os

os.environ.setdefault("MUJOCO_GL", "egl")
