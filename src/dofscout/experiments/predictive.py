"""Friction's predictive check: the learned point-mass model against a fresh push.

Friction has no direct ground truth in the agent's coordinate (the simulator's
dry friction, damping and imperfectly elastic limits all slow a joint), so it
is scored by what it is for: predicting motion. For each explored movable
object of the right type, a fresh push on a copy of the final state is
observed, projected onto the object's fitted joint, and the rest displacement
predicted by the point-mass model with the belief's mean θ (started from the
observed position and velocity when the force stops) is compared with the
observed one.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from dofscout.dynamics import simulate_one
from dofscout.errors import DofscoutError
from dofscout.observation import JOINT_TYPES
from dofscout.worlds._mj import mujoco

__all__ = ["friction_predictive_check"]


def _start_state(q: np.ndarray, dt: float) -> tuple[float, float]:
    """Position and velocity at the first sample, by a line through the first few."""
    k = min(4, q.size)
    t = np.arange(k) * dt
    slope, intercept = np.polyfit(t, q[:k], 1)
    return float(intercept), float(slope)


def friction_predictive_check(episode: Any, *, seed: int, run: int) -> list[dict[str, Any]]:
    """Predicted vs observed travel of a fresh push for every eligible object."""
    env = episode.env
    world, belief = env.world, episode.belief
    dt = env.dt
    out: list[dict[str, Any]] = []
    for acc in episode.final_score.objects:
        if "lower_error" not in acc:
            continue
        i = belief.names.index(acc["name"])
        track = episode.tracks[i]
        k = JOINT_TYPES.index(acc.get("scored_as", acc["truth"]))  # a dial: its door's hinge
        saved = (world.data.qpos.copy(), world.data.qvel.copy(), world.data.mocap_pos.copy())
        rng = np.random.default_rng(np.random.SeedSequence(seed, spawn_key=(run, i, 10**6)))
        try:
            fresh = env.random_push(acc["name"], rng)
            free = fresh.t >= fresh.push_duration - 1e-9
            q = track.coordinates(
                track.last_fit, fresh.p_world[free], fresh.quat_world[free], JOINT_TYPES[k]
            )
        except DofscoutError:
            continue
        finally:
            world.data.qpos[:], world.data.qvel[:], world.data.mocap_pos[:] = saved
            mujoco.mj_forward(world.model, world.data)
        q = q[np.isfinite(q)]
        if q.size < 5 or not fresh.moved:
            continue
        p0, v0 = _start_state(q, dt)
        lo, hi, f = belief.theta_mean[i, k]
        lo, hi = min(lo, p0), max(hi, p0)  # the model needs L ≤ p0 ≤ U
        pred = simulate_one(lo, hi, max(f, 0.0), p0=p0, v0=v0, n=q.size, dt=dt, substeps=8)
        observed = float(np.median(q[-3:]) - p0)
        predicted = float(pred[-1] - p0)
        scale = max(abs(observed), 0.02 * (acc["upper_truth"] - acc["lower_truth"]))
        out.append(
            {
                "name": acc["name"],
                "observed_travel": observed,
                "predicted_travel": predicted,
                "relative_error": abs(predicted - observed) / scale,
            }
        )
    return out
