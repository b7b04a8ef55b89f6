"""Offscreen rendering of worlds with entropy-driven transparency, and push videos."""

from dofscout.viz.belief import BeliefView, belief_alphas, load_belief, parse_belief
from dofscout.viz.offscreen import RenderError, default_camera, make_renderer, render_frame
from dofscout.viz.render import render_push_video, render_scene

__all__ = [
    "BeliefView",
    "RenderError",
    "belief_alphas",
    "default_camera",
    "load_belief",
    "make_renderer",
    "parse_belief",
    "render_frame",
    "render_push_video",
    "render_scene",
]
