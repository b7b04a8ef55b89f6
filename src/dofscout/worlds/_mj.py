"""The one place that imports MuJoCo, after choosing the offscreen GL backend.

MuJoCo picks its OpenGL backend from ``MUJOCO_GL`` when it is first imported,
so the default (EGL, headless) must be set before that import. A backend that
cannot load (``MUJOCO_GL=osmesa`` without libOSMesa, an unknown value) must
not take physics down with it: MuJoCo is then imported with GL disabled and
:data:`GL_ERROR` says why, for the renderer to report.
"""

import os
import sys

os.environ.setdefault("MUJOCO_GL", "egl")

#: Why the requested GL backend failed to load, or ``None`` when it loaded.
GL_ERROR: str | None = None

try:
    import mujoco
except (ImportError, AttributeError, RuntimeError, OSError) as exc:
    GL_ERROR = f"MUJOCO_GL={os.environ['MUJOCO_GL']}: {type(exc).__name__}: {exc}"
    # Drop the half-imported modules and load MuJoCo again without GL.
    for _name in [n for n in sys.modules if n.split(".")[0] in ("mujoco", "OpenGL")]:
        del sys.modules[_name]
    os.environ["MUJOCO_GL"] = "disable"
    import mujoco

__all__ = ["GL_ERROR", "mujoco"]
