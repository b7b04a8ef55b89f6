import numpy as np
import pytest

from dofscout.errors import ConfigError
from dofscout.perception import FitConfig, PrismaticModel, fit
from dofscout.perception.models import JOINT_MODELS
from dofscout.perception.support import traversed_support
from dofscout.perception.synthetic import synthetic_trajectory


def test_support_drops_an_isolated_pose_and_keeps_the_track():
    q = np.r_[np.linspace(0.0, 0.1, 50), 0.6]  # a far pose the model happened to claim
    inlier = np.ones(51, dtype=bool)
    mid, half = traversed_support(q, inlier, 0.002, periodic=False)
    assert mid - half == pytest.approx(-0.006) and mid + half == pytest.approx(0.106)
    # a second stretch of the track, beyond a gap, is kept
    q2 = np.r_[np.linspace(0.0, 0.1, 50), np.linspace(0.3, 0.4, 50)]
    mid, half = traversed_support(q2, np.ones(100, dtype=bool), 0.002, periodic=False)
    assert mid + half == pytest.approx(0.406)
    assert traversed_support(q[:1], inlier[:1], 0.002, periodic=False) is None
    # angles: found around their circular mean, across ±π
    ang = np.linspace(3.0, 3.4, 40)
    mid, half = traversed_support(np.angle(np.exp(1j * ang)), np.ones(40, bool), 0.01,
                                  periodic=True)  # fmt: skip
    assert half == pytest.approx(0.2 + 0.03) and np.cos(mid - 3.2) == pytest.approx(1.0)


def test_the_support_covers_poses_a_smooth_path_explains():
    q = np.r_[np.linspace(0.0, 0.1, 50), 0.6]
    inlier = np.ones(51, dtype=bool)
    smooth = np.zeros(51, dtype=bool)
    smooth[-1] = True  # the far pose lies on the track's smooth path in time
    mid, half = traversed_support(q, inlier, 0.002, periodic=False, smooth=smooth)
    assert mid + half == pytest.approx(0.606)
    a = np.r_[np.linspace(3.0, 3.1, 50), -3.1]  # an angle across ±π
    mid, half = traversed_support(a, inlier, 0.002, periodic=True, smooth=smooth)
    assert half == pytest.approx(0.5 * (2.0 * np.pi - 6.2 + 0.1) + 0.006)


def test_a_door_pushed_fast_through_part_of_its_arc_keeps_every_pose():
    # 0.8 rad in six poses, then 0.4 rad over the rest: each fast pose was a
    # group of its own beyond a gap and the polynomial in time could not
    # follow the corner, so the EM called the first poses outliers (6 %) and
    # reported a third of the range (0.41 rad of 1.2)
    for seed in range(6):
        rng = np.random.default_rng(seed)
        n = 100
        slow = 0.8 + 0.4 * (0.5 - 0.5 * np.cos(np.pi * np.linspace(0.0, 1.0, n - 6)))
        q = np.r_[np.linspace(0.0, 0.8, 7)[:-1], slow]
        radius = rng.uniform(0.3, 0.5)
        p = np.c_[radius * np.cos(q), radius * np.sin(q), np.zeros(n)]
        f = fit(p + rng.normal(scale=0.001, size=(n, 3)), rng=np.random.default_rng(0))
        assert f.joint_type == "revolute" and f.outlier_ratio < 0.01
        assert f.q_range[1] - f.q_range[0] == pytest.approx(1.2, abs=0.03)


def test_clamped_errors_change_nothing_inside_the_support():
    m = PrismaticModel(np.zeros(3), np.array([1.0, 0.0, 0.0]))
    p = np.array([[0.05, 0.01, 0.0], [0.5, 0.0, 0.0]])
    e_p, _, q = m.errors(p)
    e_c, _ = m.clamped_errors(p, None, q, (0.05, 0.05))
    assert e_c[0] == pytest.approx(e_p[0]) and e_c[1] == pytest.approx(0.4)


def test_short_drawers_with_outliers_stay_prismatic():
    rng = np.random.default_rng(21)
    hits = 0
    for _ in range(10):
        tr = synthetic_trajectory("prismatic", rng=rng, n=80, noise_pos=0.005,
                                  outlier_ratio=0.1, opening_m=(0.05, 0.1))  # fmt: skip
        f = fit(tr.p_world, sigma_pos=0.005, rng=rng)
        hits += f.joint_type == "prismatic"
    assert hits >= 9


@pytest.mark.parametrize("with_ori", [False, True])
def test_complexity_schemes_change_only_the_penalty(with_ori):
    tr = synthetic_trajectory("revolute", rng=np.random.default_rng(4), n=60, noise_pos=0.003)
    quat = tr.quat_world if with_ori else None
    fits = {
        s: fit(
            tr.p_world,
            quat,
            sigma_pos=0.003,
            rng=np.random.default_rng(0),
            config=FitConfig(complexity=s, selection="white"),
        )  # fmt: skip
        for s in ("sturm", "free", "bic")
    }
    log_n = np.log(60)
    for kind in ("rigid", "prismatic", "revolute"):
        ll = fits["sturm"].log_likelihood[kind]
        assert fits["free"].log_likelihood[kind] == ll and fits["bic"].log_likelihood[kind] == ll
        model = next(m for m in JOINT_MODELS if m.name == kind)
        k_free = model.parameter_count("free", with_orientation=with_ori)
        dk = (k_free - model.parameter_count("sturm", with_orientation=with_ori)) * log_n
        assert fits["free"].bic[kind] - fits["sturm"].bic[kind] == pytest.approx(dk)
        latent = 60 * (kind != "rigid") * log_n  # "bic" charges each latent q once, not twice
        assert fits["bic"].bic[kind] == pytest.approx(fits["free"].bic[kind] - latent)
    with pytest.raises(ConfigError, match="allowed are sturm, free, bic"):
        FitConfig(complexity="aic")
