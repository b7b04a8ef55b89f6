"""A video of an exploration: frames of every push, written as they come."""

from __future__ import annotations

from pathlib import Path
from typing import Any

__all__ = ["FrameRecorder"]


class FrameRecorder:
    """``on_sample`` callback that renders every ``every``-th pose sample to a video.

    Args:
        path: the video file (``.mp4`` or ``.gif``).
        every: keep one sample in ``every`` (30 Hz sensor → 15 fps by default).
        width: frame width [pixels].
        height: frame height [pixels].
    """

    def __init__(self, path: Path, *, every: int = 2, width: int = 480, height: int = 360) -> None:
        import imageio.v2 as iio  # noqa: PLC0415

        self.path, self.every, self.width, self.height = path, every, width, height
        self._writer = iio.get_writer(str(path), fps=30 // every)
        self._renderer: Any = None
        self._count = 0

    def __call__(self, world: Any, t: float) -> None:
        """Render one sample of the world (every ``every``-th call)."""
        from dofscout.viz import make_renderer, render_frame  # noqa: PLC0415

        self._count += 1
        if self._count % self.every:
            return
        if self._renderer is None:
            self._renderer = make_renderer(world, self.width, self.height)
        self._writer.append_data(render_frame(self._renderer, world, shadows=False))

    def close(self) -> None:
        """Finish the file."""
        self._writer.close()
        if self._renderer is not None:
            self._renderer.close()
