"""Helpers and fixtures of the twin's tests: a synthetic episode, its run directory, a perfect twin.

The synthetic episode is what the loop would leave after pushing every object
a few times: static objects seen not to move, each door and drawer seen moving
through part of its range (true poses plus sensor noise, fitted by the real
articulation estimator), and the belief holding the true θ as its posterior,
expressed in the loop's shared coordinate (q = 0 at the first observed pose).
"""

from __future__ import annotations

import types
from pathlib import Path

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from dofscout.belief import SceneBelief
from dofscout.experiments.interpret import ObjectTrack
from dofscout.experiments.records import write_json_atomic
from dofscout.export.model import LearnedObject, LearnedScene, learned_model
from dofscout.observation import JOINT_TYPES, Interaction, Observation
from dofscout.perception import fit
from dofscout.worlds import load_world

SIGMA_POS, SIGMA_ORI = 0.002, 0.01


def _poses(world, name: str, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """True body poses (positions, xyzw quaternions) at joint offsets q from the load state."""
    gt = world.truth[name]
    p0, quat0 = world.pose(name)
    if gt.kind == "prismatic":
        return p0 + q[:, None] * gt.axis_world, np.tile(quat0, (q.size, 1))
    turn = Rotation.from_rotvec(q[:, None] * gt.axis_world)
    p = gt.anchor_world + turn.apply(p0 - gt.anchor_world)
    return p, (turn * Rotation.from_quat(quat0)).as_quat()


def synthetic_episode(scene: str, *, seed: int = 0, pushes: int = 3, measured: bool = True):
    """An episode-like object (belief, tracks, world) of ``scene`` after ``pushes`` pushes each."""
    rng = np.random.default_rng(seed)
    world = load_world(scene)
    belief = SceneBelief(world.names)
    tracks = [ObjectTrack() for _ in world.names]
    for i, name in enumerate(world.names):
        gt = world.truth[name]
        if gt.kind not in JOINT_TYPES:
            for _ in range(pushes):
                belief.update(Observation(object=i, moved=False))
                tracks[i].pushes += 1
            continue
        q0 = world.joint_q(name)
        span = 0.6 * min(gt.upper - q0, 1.0)
        q = np.linspace(0.0, span, 60)
        p, quat = _poses(world, name, q)
        p_obs = p + rng.normal(scale=SIGMA_POS, size=p.shape)
        noise = Rotation.from_rotvec(rng.normal(scale=SIGMA_ORI, size=p.shape))
        quat_obs = (noise * Rotation.from_quat(quat)).as_quat()
        art = fit(
            p_obs, quat_obs, sigma_pos=SIGMA_POS, sigma_ori=SIGMA_ORI, rng=rng, reference=0,
            axis_hint=gt.axis_world,
        )  # fmt: skip
        tracks[i].moving.append(
            Interaction(
                object=name,
                t=np.arange(60) / 30.0,
                p_world=p_obs,
                quat_world=quat_obs,
                moved=True,
                contact_world=p[0],
                force_world=np.zeros(3),
                push_duration=0.1,
                sim_seconds=2.0,
            )  # fmt: skip
        )
        tracks[i].pushes = pushes
        tracks[i].last_fit = art
        k = JOINT_TYPES.index(gt.kind)
        # θ in the shared coordinate: the fit's q = 0 is the first observed pose, at q0
        theta = np.array([gt.lower - q0, gt.upper - q0, gt.friction_decel])
        evidence = np.eye(2)[k]
        for _ in range(pushes):
            belief.update(
                Observation(
                    object=i,
                    moved=True,
                    joint_evidence=evidence,
                    theta_joint=k if measured else None,
                    theta_mean=theta if measured else None,
                    theta_cov=np.diag([1e-6, 1e-6, 1e-6]) if measured else None,
                    theta_is_posterior=True,
                )  # fmt: skip
            )
    return types.SimpleNamespace(belief=belief, tracks=tracks, world=world)


def perfect_model(world) -> LearnedScene:
    """The learned model a perfect explorer would reach: the ground truth, at the load state."""
    objects = []
    for o in world.objects:
        gt = world.truth[o.name]
        kind = gt.kind if gt.kind in ("static", *JOINT_TYPES, "free") else "static"
        p, quat = world.pose(o.name)
        one_dof: dict = {"axis_world": None, "anchor_world": None}
        if kind in JOINT_TYPES:
            q0 = world.joint_q(o.name)
            one_dof = {
                "axis_world": gt.axis_world,
                "anchor_world": gt.anchor_world,
                "theta_mean": np.array([gt.lower - q0, gt.upper - q0, gt.friction_decel]),
                "theta_sd": np.zeros(3),
            }
        objects.append(
            LearnedObject(
                name=o.name,
                body=o.body,
                probabilities={"static": float(kind == "static")},
                best_type=kind,
                identified=True,
                joint_type=kind,
                p_world=p,
                quat_world=quat,
                **one_dof,
            )  # fmt: skip
        )
    return LearnedScene(scene=world.name, objects=tuple(objects))


@pytest.fixture(scope="session")
def apartment_episode():
    """A synthetic episode of the apartment: every object identified."""
    return synthetic_episode("apartment")


@pytest.fixture(scope="session")
def apartment_run(tmp_path_factory, apartment_episode) -> Path:
    """A run directory holding the apartment episode's model.json."""
    run = tmp_path_factory.mktemp("apartment_run")
    write_json_atomic(learned_model(apartment_episode, scene="apartment"), run / "model.json")
    return run


@pytest.fixture(scope="session")
def door_run(tmp_path_factory) -> Path:
    """A wall-and-door run directory where the door was pushed once: not identified."""
    run = tmp_path_factory.mktemp("door_run")
    episode = synthetic_episode("wall-and-door", pushes=1)
    write_json_atomic(learned_model(episode, scene="wall-and-door"), run / "model.json")
    return run
