"""The "laplace" scheme (latent q integrated out) and the revolute refit's convergence."""

import numpy as np
import pytest

from dofscout.perception import FitConfig, RevoluteModel, fit
from dofscout.perception.likelihood import latent_occam_factor
from dofscout.perception.models import JOINT_MODELS
from dofscout.perception.models.revolute import algebraic_circle
from dofscout.perception.synthetic import synthetic_trajectory


def test_latent_occam_factor_is_the_laplace_width_ratio():
    assert latent_occam_factor(1.0, 0.1) == pytest.approx(np.sqrt(2.0 * np.pi) * 0.1)
    assert latent_occam_factor(0.1, 1.0) == 1.0  # a range narrower than the noise
    assert latent_occam_factor(0.0, 0.1) == 1.0
    assert latent_occam_factor(np.inf, 0.1) == 1.0
    for model in JOINT_MODELS:
        for ori in (False, True):
            extra = 0 if model.name == "rigid" else 2
            k = model.parameter_count("laplace", with_orientation=ori)
            assert k == model.parameter_count("free", with_orientation=ori) + extra


def test_laplace_charges_moving_models_by_their_traversed_range():
    tr = synthetic_trajectory("prismatic", rng=np.random.default_rng(1), n=120, noise_pos=0.005)
    fits = {
        s: fit(
            tr.p_world,
            sigma_pos=0.005,
            rng=np.random.default_rng(0),
            config=FitConfig(complexity=s, selection="white"),
        )  # fmt: skip
        for s in ("bic", "laplace")
    }
    assert fits["laplace"].log_likelihood["rigid"] == fits["bic"].log_likelihood["rigid"]
    # each inlier pose pays log(W / (√(2π) σ)) for its q, W the stroke plus 6 σ
    width = np.ptp(tr.q_true) + 6 * 0.005
    expected = 120 * np.log(width / (np.sqrt(2 * np.pi) * 0.005))
    drop = fits["bic"].log_likelihood["prismatic"] - fits["laplace"].log_likelihood["prismatic"]
    assert drop == pytest.approx(expected, rel=0.05)
    assert fits["laplace"].joint_type == "prismatic"


def test_short_noisy_drawers_with_orientations_are_not_rigid():
    # A 5 cm stroke seen with 10 mm noise and 10 % outliers: charged log n a
    # pose for its latent q ("bic") a drawer reads as a rigid body whose
    # poses scatter; with q integrated out it is a drawer.
    rng = np.random.default_rng(0)
    hits = {"bic": 0, "laplace": 0}
    for _ in range(12):
        tr = synthetic_trajectory("prismatic", rng=rng, n=150, noise_pos=0.01, noise_ori=0.02,
                                  outlier_ratio=0.1, opening_m=(0.05, 0.06))  # fmt: skip
        for scheme in hits:
            f = fit(tr.p_world, tr.quat_world, sigma_pos=0.01, sigma_ori=0.02,
                    rng=np.random.default_rng(1),
                    config=FitConfig(complexity=scheme, selection="white"))  # fmt: skip
            hits[scheme] += f.joint_type == "prismatic"
    assert hits["laplace"] >= 11
    assert hits["bic"] <= 6  # the fault this scheme removes


def test_algebraic_circle_recovers_a_short_arc_and_flattens_on_a_line():
    rng = np.random.default_rng(5)
    center, radius = np.array([0.2, -0.1, 0.5]), 0.4
    u, v = np.array([1.0, 0.0, 0.0]), np.array([0.0, 0.6, 0.8])
    prev = RevoluteModel(np.zeros(3), np.cross(u, v), 1.0, u)
    for degrees, noise, tol in ((15.0, 0.0, 1e-9), (30.0, 0.0005, 0.03)):
        angle = np.linspace(0.0, np.deg2rad(degrees), 200)
        p = center + radius * (np.cos(angle)[:, None] * u + np.sin(angle)[:, None] * v)
        p += rng.normal(scale=noise, size=p.shape)
        got = algebraic_circle(p, np.ones(200), prev)
        assert got is not None
        assert got.radius == pytest.approx(radius, rel=tol)
        assert np.linalg.norm(got.center - center) < max(tol, 1e-9)
        assert abs(got.axis @ np.cross(u, v)) > 0.999
    line = np.linspace(0.0, 0.3, 100)[:, None] * np.array([0.0, 0.0, 1.0])
    line += rng.normal(scale=0.001, size=line.shape)
    flat = algebraic_circle(line, np.ones(100), prev)
    assert flat is not None and flat.radius > 1.0
    assert algebraic_circle(p[:2], np.ones(2), prev) is None


@pytest.mark.parametrize("seed", [1, 9, 19, 26])  # without the algebraic start: 2–12 nats short
def test_revolute_refit_converges_on_short_noisy_doors(seed):
    # Sample consensus on a short arc drawn with 5 mm noise starts far along
    # the valley of near-flat circles, where the geometric steps crawl; the
    # default fit must reach the optimum that a long refit finds.
    rng = np.random.default_rng(100 + seed)
    tr = synthetic_trajectory("revolute", rng=rng, n=250, noise_pos=0.005,
                              radius=(0.2, 0.3), opening_rad=(0.3, 0.4),
                              outlier_ratio=0.1)  # fmt: skip
    default = fit(tr.p_world, sigma_pos=0.005, rng=np.random.default_rng(seed))
    long = fit(tr.p_world, sigma_pos=0.005, rng=np.random.default_rng(seed),
               config=FitConfig(refine_iterations=100, lsq_max_nfev_positions=500))  # fmt: skip
    assert default.log_likelihood["revolute"] >= long.log_likelihood["revolute"] - 0.5
