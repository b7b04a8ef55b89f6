import warnings

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from dofscout.errors import ConfigError, TrajectoryError
from dofscout.perception import (
    FitConfig,
    PrismaticModel,
    RevoluteModel,
    TrajectoryWarning,
    default_config,
    fit,
)
from dofscout.perception.synthetic import synthetic_trajectory


def _angle_deg(a, b):
    return np.degrees(np.arccos(min(1.0, abs(float(a @ b)))))


@pytest.mark.parametrize("with_ori", [False, True])
@pytest.mark.parametrize("seed", [0, 1, 2])
def test_revolute_recovery(seed, with_ori):
    rng = np.random.default_rng(seed)
    tr = synthetic_trajectory("revolute", rng=rng, n=100, noise_pos=0.005, noise_ori=0.02)
    f = fit(tr.p_world, tr.quat_world if with_ori else None, sigma_pos=0.005, sigma_ori=0.02,
            rng=rng)  # fmt: skip
    assert f.joint_type == "revolute"
    assert f.probabilities["revolute"] > 0.99
    m = f.model
    assert isinstance(m, RevoluteModel)
    assert _angle_deg(m.axis, tr.axis) < 5.0  # single draws; the median is benchmarked
    assert np.linalg.norm(m.center - tr.point) < 0.03
    assert m.radius == pytest.approx(tr.radius, abs=0.02)
    # signed q: same sign as the truth once the axes agree; per-pose angle noise is σ/radius
    sign = np.sign(m.axis @ tr.axis)
    err = sign * f.q - tr.q_true
    assert np.sqrt(np.mean(err**2)) < 2.0 * 0.005 / tr.radius + np.radians(1.0)
    lo, hi = f.q_range
    assert hi - lo == pytest.approx(np.ptp(tr.q_true), abs=6.0 * 0.005 / tr.radius)
    assert f.residual_rms < 0.01


@pytest.mark.parametrize("with_ori", [False, True])
@pytest.mark.parametrize("seed", [0, 1, 2])
def test_prismatic_recovery(seed, with_ori):
    rng = np.random.default_rng(10 + seed)
    tr = synthetic_trajectory("prismatic", rng=rng, n=100, noise_pos=0.002, noise_ori=0.02)
    f = fit(tr.p_world, tr.quat_world if with_ori else None, sigma_pos=0.002, sigma_ori=0.02,
            rng=rng)  # fmt: skip
    assert f.joint_type == "prismatic"
    m = f.model
    assert isinstance(m, PrismaticModel)
    assert _angle_deg(m.direction, tr.axis) < 1.0
    sign = np.sign(m.direction @ tr.axis)
    assert np.max(np.abs(sign * f.q - tr.q_true)) < 0.01
    assert f.q_range[1] - f.q_range[0] == pytest.approx(np.ptp(tr.q_true), abs=0.005)


@pytest.mark.parametrize("kind", ["rigid", "prismatic", "revolute"])
@pytest.mark.parametrize("noise", [0.001, 0.005, 0.01])
def test_type_selection_across_noise_with_orientations(kind, noise):
    rng = np.random.default_rng(int(noise * 1e4))
    hits = 0
    for _ in range(5):
        tr = synthetic_trajectory(kind, rng=rng, n=100, noise_pos=noise, noise_ori=0.02)
        f = fit(tr.p_world, tr.quat_world, sigma_pos=noise, sigma_ori=0.02, rng=rng)
        hits += f.joint_type == kind
    assert hits >= 4  # type accuracy is measured properly by benchmarks/bench_articulation.py


def test_outliers_are_tolerated_and_counted():
    rng = np.random.default_rng(5)
    tr = synthetic_trajectory("revolute", rng=rng, n=150, noise_pos=0.005, outlier_ratio=0.15)
    f = fit(tr.p_world, tr.quat_world, sigma_pos=0.005, sigma_ori=0.02, rng=rng)
    assert f.joint_type == "revolute"
    assert _angle_deg(f.axis, tr.axis) < 3.0
    assert f.outlier_ratio == pytest.approx(tr.outlier.mean(), abs=0.03)
    inl = f.models["revolute"].inlier
    assert np.mean(inl == ~tr.outlier) > 0.95


def _door_with_a_smooth_error(seed):
    """A door whose track is off its circle by a smooth 5 mm error, white noise 0.5 mm."""
    rng = np.random.default_rng(seed)
    n, s = 90, np.linspace(0.0, 1.0, 90)
    progress = 0.5 - 0.5 * np.cos(np.pi * np.clip((s - 0.15) / 0.7, 0.0, 1.0))
    radius, angle = rng.uniform(0.25, 0.4), np.deg2rad(rng.uniform(70.0, 100.0))
    q = angle * progress
    r = radius + 0.005 * np.sin(3.0 * np.pi * progress + rng.uniform(0.0, 2.0 * np.pi))
    h = 0.004 * np.cos(2.0 * np.pi * progress + rng.uniform(0.0, 2.0 * np.pi))
    p = np.c_[r * np.cos(q), r * np.sin(q), h] + rng.normal(scale=0.0005, size=(n, 3))
    return p, radius


def test_the_em_can_weigh_a_joint_by_its_own_noise_where_the_noise_is_estimated():
    # the track's noise (its wander about a smooth path in time, ~0.5 mm)
    # misses an error smooth in time: weighed by it, the EM called up to 13 %
    # of these doors' poses outliers and fitted radii up to 5 % off
    own = FitConfig(em_noise=True)
    ratios, radii = [], []
    for seed in range(20):
        p, radius = _door_with_a_smooth_error(seed)
        f = fit(p, rng=np.random.default_rng(0), config=own)
        door = f.models["revolute"]
        ratios.append(door.outlier_ratio)
        radii.append(door.model.radius / radius)
        assert f.joint_type == "revolute"
        assert door.noise[0] > 0.0015  # its own errors' scale, not the track's
    assert max(ratios) < 0.02
    assert max(abs(np.log(radii))) < np.log(1.03)
    # a fixed noise is the user's and stays; without em_noise the EM keeps the track's
    p, _ = _door_with_a_smooth_error(0)
    f = fit(p, sigma_pos=0.0005, rng=np.random.default_rng(0), config=own)
    assert f.models["revolute"].noise[0] == 0.0005
    f = fit(p, rng=np.random.default_rng(0), config=FitConfig(em_noise=False))
    assert f.models["revolute"].noise[0] < 0.0015
    assert default_config().em_noise  # the default since the seventh session


def test_no_motion_is_rigid_and_two_three_poses_do_not_crash():
    rng = np.random.default_rng(6)
    still = np.tile([0.3, 0.2, 1.0], (40, 1)) + rng.normal(scale=0.005, size=(40, 3))
    assert fit(still, sigma_pos=0.005, rng=rng).joint_type == "rigid"
    exact = np.tile([0.3, 0.2, 1.0], (10, 1))  # identical poses: degenerate for every sample set
    f = fit(exact, np.tile([0, 0, 0, 1.0], (10, 1)), rng=rng)
    assert f.joint_type == "rigid" and np.all(f.q == 0.0)
    for n in (1, 2, 3):
        p = np.c_[np.linspace(0, 0.2, n), np.zeros(n), np.zeros(n)]
        f = fit(p, rng=rng)
        assert sum(f.probabilities.values()) == pytest.approx(1.0)
        assert f.q.shape == (n,)


def test_heavy_noise_and_huge_values_never_crash():
    rng = np.random.default_rng(7)
    for scale in (0.5, 1e6):
        p = rng.normal(scale=scale, size=(30, 3))
        with warnings.catch_warnings():  # poses beyond the trajectory's bound are dropped
            warnings.simplefilter("ignore", TrajectoryWarning)
            f = fit(p, Rotation.random(30, random_state=1).as_quat(), rng=rng)
        assert f.joint_type in ("rigid", "prismatic", "revolute", "free")


def test_nan_rows_are_dropped_with_a_warning_and_q_keeps_alignment():
    rng = np.random.default_rng(8)
    tr = synthetic_trajectory("prismatic", rng=rng, n=60, noise_pos=0.002)
    p = tr.p_world.copy()
    p[[0, 10]] = np.nan
    with pytest.warns(TrajectoryWarning, match="dropped 2 of 60"):
        f = fit(p, sigma_pos=0.002, rng=rng)
    assert f.n == 58 and f.q.shape == (60,)
    assert np.isnan(f.q[[0, 10]]).all() and f.q[1] == pytest.approx(
        0.0, abs=1e-12
    )  # reference moved to the first kept pose


def test_repeated_timestamps_duplicate_poses():
    rng = np.random.default_rng(9)
    tr = synthetic_trajectory("revolute", rng=rng, n=50, noise_pos=0.003)
    idx = np.repeat(np.arange(50), 2)  # each pose twice, as a sensor repeating frames would
    f = fit(tr.p_world[idx], tr.quat_world[idx], sigma_pos=0.003, sigma_ori=0.02, rng=rng)
    assert f.joint_type == "revolute" and _angle_deg(f.axis, tr.axis) < 4.0


def test_spinning_about_own_centre():
    rng = np.random.default_rng(11)
    n, axis = 80, np.array([0.0, 0.6, 0.8])
    angles = np.linspace(0.0, 1.5, n)
    base = Rotation.random(random_state=3)
    quat = (Rotation.from_rotvec(angles[:, None] * axis) * base).as_quat()
    p = np.array([0.5, -0.2, 0.9]) + rng.normal(scale=0.002, size=(n, 3))
    f = fit(p, quat, sigma_pos=0.002, sigma_ori=0.01, rng=rng)
    assert f.joint_type == "revolute"
    assert f.model.radius < 0.01 and _angle_deg(f.axis, axis) < 1.0
    assert np.max(np.abs(f.q - angles)) < 0.02  # axis oriented so the motion is positive
    # positions alone cannot see a spin
    assert fit(p, sigma_pos=0.002, rng=rng).joint_type == "rigid"


def test_projection_shares_reference_and_sign_across_pushes():
    rng = np.random.default_rng(12)
    tr = synthetic_trajectory("revolute", rng=rng, n=120, noise_pos=0.003)
    a, b = slice(0, 60), slice(60, 120)  # two pushes of one object, fitted together
    f = fit(tr.p_world, tr.quat_world, sigma_pos=0.003, sigma_ori=0.02, rng=rng)
    assert f.q[0] == pytest.approx(0.0, abs=1e-9)
    assert np.mean(f.q[f.models["revolute"].inlier]) >= 0.0
    qa = f.project(tr.p_world[a], tr.quat_world[a])
    qb = f.project(tr.p_world[b], tr.quat_world[b])
    assert np.allclose(np.r_[qa, qb], f.q, atol=1e-9)
    # every 1-DOF model projects, winner or not
    qp = f.project(tr.p_world, joint_type="prismatic")
    assert qp.shape == (120,) and qp[0] == pytest.approx(0.0, abs=1e-9)
    # an axis hint decides the sign
    g = fit(tr.p_world, tr.quat_world, sigma_pos=0.003, sigma_ori=0.02, rng=rng,
            axis_hint=-f.axis)  # fmt: skip
    assert g.axis @ f.axis < 0 and np.allclose(g.q, -f.q, atol=np.radians(0.5))
    with pytest.raises(TrajectoryError, match="allowed are"):
        f.project(tr.p_world, joint_type="screw")
    with pytest.raises(TrajectoryError, match="shape"):
        f.project(np.zeros((3, 2)))


def test_reference_index():
    rng = np.random.default_rng(13)
    tr = synthetic_trajectory("prismatic", rng=rng, n=50, noise_pos=0.002)
    f = fit(tr.p_world, sigma_pos=0.002, rng=rng, reference=25)
    assert f.q[25] == pytest.approx(0.0, abs=1e-12)
    with pytest.raises(TrajectoryError, match="reference"):
        fit(tr.p_world, rng=rng, reference=50)


def test_seeded_fit_is_deterministic():
    tr = synthetic_trajectory("revolute", rng=np.random.default_rng(14), outlier_ratio=0.1)
    f1 = fit(tr.p_world, tr.quat_world, rng=np.random.default_rng(1))
    f2 = fit(tr.p_world, tr.quat_world, rng=np.random.default_rng(1))
    assert f1.bic == f2.bic and np.array_equal(f1.q, f2.q)


def test_bad_settings_and_input():
    rng = np.random.default_rng(0)
    p = np.zeros((5, 3))
    with pytest.raises(ConfigError, match="sigma_pos"):
        fit(p, sigma_pos=0.0, rng=rng)
    with pytest.raises(ConfigError, match="sac_iterations"):
        FitConfig(sac_iterations=0)
    with pytest.raises(TrajectoryError, match="axis_hint"):
        fit(p, rng=rng, axis_hint=[0, 0, 0])
    with pytest.raises(TrajectoryError, match="not numeric"):
        fit("abc", rng=rng)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        fit(p, rng=rng)  # an all-identical track raises no numpy warning


def test_joint_evidence_order_follows_joint_types():
    rng = np.random.default_rng(15)
    tr = synthetic_trajectory("prismatic", rng=rng, n=80, noise_pos=0.002)
    f = fit(tr.p_world, tr.quat_world, sigma_pos=0.002, sigma_ori=0.02, rng=rng)
    ev = f.joint_evidence()
    assert ev.sum() == pytest.approx(1.0) and ev[1] > 0.99  # JOINT_TYPES = (revolute, prismatic)


def test_repeated_timestamps_are_spread_not_read_as_one_instant():
    # A 40 cm drawer stroke stamped to a coarse clock: two poses share each
    # stamp. Read as one instant, AR(1) noise took the motion between them for
    # impossible noise and the fit said rigid at P = 1.0.
    rng = np.random.default_rng(3)
    s = np.linspace(0.0, 0.4, 60)
    p = np.column_stack([s, np.zeros_like(s), np.zeros_like(s)]) + rng.normal(0, 0.001, (60, 3))
    t = np.repeat(np.arange(30) * 0.1, 2)
    with pytest.warns(TrajectoryWarning, match="30 repeated timestamps"):
        result = fit(p, t=t, rng=np.random.default_rng(0))
    assert result.joint_type == "prismatic"
    assert result.probabilities["prismatic"] > 0.9
