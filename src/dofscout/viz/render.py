"""Pictures and videos of a world, with each object's transparency showing its entropy."""

from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from dofscout.agents.push import PushConfig, push
from dofscout.errors import ConfigError
from dofscout.observation import Interaction
from dofscout.viz.belief import BeliefView, belief_alphas, parse_belief
from dofscout.viz.offscreen import default_camera, make_renderer, render_frame
from dofscout.worlds.world import World

__all__ = ["render_push_video", "render_scene"]


def _alphas(
    world: World, belief: BeliefView | Mapping[str, Any] | None, min_alpha: float
) -> dict[str, float] | None:
    if belief is None:
        return None
    view = belief if isinstance(belief, BeliefView) else parse_belief(belief)
    return belief_alphas(view, world.names, min_alpha=min_alpha)


def render_scene(
    world: World,
    belief: BeliefView | Mapping[str, Any] | None = None,
    path: str | Path | None = None,
    *,
    width: int = 640,
    height: int = 480,
    shadows: bool = True,
    min_alpha: float = 0.15,
) -> NDArray[np.uint8]:
    """Draw the world's current state, objects as transparent as they are unknown.

    Args:
        world: the world to draw.
        belief: a :class:`BeliefView` or a belief document in the JSON schema of
            :mod:`dofscout.viz.belief`; ``None`` draws every object solid.
        path: where to write the image (format from the suffix, e.g. ``.png``);
            nothing is written if ``None``.
        width: image width [pixels].
        height: image height [pixels].
        shadows: whether to draw shadows.
        min_alpha: opacity of the least known object.

    Returns:
        Shape (height, width, 3) RGB image.
    """
    alphas = _alphas(world, belief, min_alpha)
    with make_renderer(world, width, height) as renderer:
        image = render_frame(renderer, world, alphas=alphas, shadows=shadows)
    if path is not None:
        import imageio.v3 as iio  # noqa: PLC0415  (imaging only when writing)

        iio.imwrite(Path(path), image)
    return image


def render_push_video(
    world: World,
    object_name: str,
    rng: np.random.Generator,
    path: str | Path,
    *,
    config: PushConfig | None = None,
    belief: BeliefView | Mapping[str, Any] | None = None,
    width: int = 640,
    height: int = 480,
    shadows: bool = False,
    min_alpha: float = 0.15,
) -> Interaction:
    """Push one object and write a video of it: the ball's approach, the push, the slide.

    Frames are taken at the sensor rate of ``config`` and played at that rate
    (real time). The world keeps the state the push leaves.

    Args:
        world: the world, modified in place as by :func:`dofscout.agents.push`.
        object_name: the object to push.
        rng: randomness of the push.
        path: the video file (``.mp4`` through imageio-ffmpeg, or ``.gif``).
        config: push settings.
        belief: optional transparency, as in :func:`render_scene`.
        width: frame width [pixels].
        height: frame height [pixels].
        shadows: whether to draw shadows (off by default: a video has many frames).
        min_alpha: opacity of the least known object.

    Returns:
        The push's interaction.
    """
    import imageio.v2 as imageio  # noqa: PLC0415  (video only when asked)

    config = config if config is not None else PushConfig()
    alphas = _alphas(world, belief, min_alpha)
    camera = default_camera(world)
    path = Path(path)
    if path.suffix.lower() not in (".mp4", ".gif"):
        raise ConfigError(f"{path}: video format must be .mp4 or .gif")
    with make_renderer(world, width, height) as renderer:
        frames: list[NDArray[np.uint8]] = []

        def grab(w: World, _t: float) -> None:
            frames.append(render_frame(renderer, w, alphas=alphas, camera=camera, shadows=shadows))

        interaction = push(world, object_name, rng, config, on_sample=grab)
    if path.suffix.lower() == ".mp4":
        # Sizes divisible by 16 keep ffmpeg from resizing (and from warning about it).
        writer = imageio.get_writer(path, fps=config.sensor_rate, macro_block_size=1)
    else:
        writer = imageio.get_writer(path, duration=1000.0 / config.sensor_rate)
    with writer:
        for frame in frames:
            writer.append_data(frame)
    return interaction
