"""A video of a planned motion: the agent set along its trajectory, frame by frame."""

from collections.abc import Callable
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

from dofscout.errors import ConfigError
from dofscout.motion.timing import Trajectory
from dofscout.worlds.world import World

__all__ = ["write_motion_video"]

FloatArray = NDArray[np.float64]


def write_motion_video(
    world: World,
    trajectory: Trajectory,
    place: Callable[[FloatArray], None],
    path: str | Path,
    *,
    fps: float = 30.0,
    width: int = 640,
    height: int = 480,
) -> int:
    """Render ``trajectory`` in real time to ``path`` (``.mp4`` or ``.gif``).

    Args:
        world: the world the agent moves in (its state changes while rendering).
        trajectory: the timed motion.
        place: puts the agent at a configuration in ``world``.
        path: the video file.
        fps: frames per second.
        width: frame width [pixels].
        height: frame height [pixels].

    Returns:
        Number of frames written.
    """
    import imageio.v2 as imageio  # noqa: PLC0415  (video only when asked)

    from dofscout.viz import default_camera, make_renderer, render_frame  # noqa: PLC0415

    path = Path(path)
    if path.suffix.lower() not in (".mp4", ".gif"):
        raise ConfigError(f"{path}: video format must be .mp4 or .gif")
    times = np.arange(0.0, trajectory.duration + 1e-9, 1.0 / fps)
    camera = default_camera(world)
    frames = []
    with make_renderer(world, width, height) as renderer:
        for t in times:
            k = min(int(np.searchsorted(trajectory.t, t)), len(trajectory.t) - 1)
            place(trajectory.q[k])
            frames.append(render_frame(renderer, world, camera=camera, shadows=False))
    if path.suffix.lower() == ".mp4":
        writer = imageio.get_writer(path, fps=fps, macro_block_size=1)
    else:
        writer = imageio.get_writer(path, duration=1000.0 / fps)
    with writer:
        for frame in frames:
            writer.append_data(frame)
    return len(frames)
