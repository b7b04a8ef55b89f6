"""Type selection under correlated noise, smooth warp and free motion."""

import json

import numpy as np
import pytest
from scipy.stats import multivariate_normal

from dofscout.cli import main
from dofscout.errors import ConfigError
from dofscout.perception import FitConfig, FreeModel, fit
from dofscout.perception.selection import (
    correlated_loglik,
    legendre,
    smooth_path_outliers,
    unit_interval,
)
from dofscout.perception.synthetic import RealisticErrors, realistic_track, synthetic_trajectory

#: The issue's recording: AR(1) noise 2.5 mm (ρ 0.9), a warp bowing straight tracks by 5 mm.
ISSUE_ERRORS = RealisticErrors(ar_sigma=0.0025, ar_rho=0.9, ori_sigma=0.02, warp=0.005)


def _drawer(seed):
    rng = np.random.default_rng(seed)
    tr = synthetic_trajectory("prismatic", rng=rng, n=80, noise_pos=0.0, opening_m=(0.45, 0.45))
    return realistic_track(tr, ISSUE_ERRORS, rng=rng)


def _door(seed):
    rng = np.random.default_rng(seed)
    tr = synthetic_trajectory("revolute", rng=rng, n=80, noise_pos=0.0, radius=(0.4, 0.4),
                              opening_rad=(np.pi / 2, np.pi / 2))  # fmt: skip
    return realistic_track(tr, ISSUE_ERRORS, rng=rng)


def _fit_joint(tmp_path, capsys, t, p):
    f = tmp_path / "track.txt"
    np.savetxt(f, np.c_[t, p], fmt="%.7f")
    assert main(["fit-joint", str(f), "--json"]) == 0
    return json.loads(capsys.readouterr().out)


@pytest.mark.parametrize("seed", range(4))
def test_fit_joint_defaults_call_a_bowed_drawer_under_ar_noise_prismatic(tmp_path, capsys, seed):
    t, p, _ = _drawer(seed)
    out = _fit_joint(tmp_path, capsys, t, p)
    assert out["type"] == "prismatic"
    assert out["probabilities"]["prismatic"] > 0.8


@pytest.mark.parametrize("seed", range(4))
def test_fit_joint_defaults_call_a_door_under_the_same_errors_revolute(tmp_path, capsys, seed):
    t, p, _ = _door(seed)
    out = _fit_joint(tmp_path, capsys, t, p)
    assert out["type"] == "revolute"
    assert out["radius"] == pytest.approx(0.4, abs=0.05)


def test_the_white_bic_at_the_old_default_sigma_reads_the_bowed_drawer_as_a_door():
    # the fault the correlated selection removes (issue: drawers called doors of radius 4–6 m)
    from dofscout.perception import FitConfig  # noqa: PLC0415

    wrong = 0
    for seed in range(4):
        t, p, _ = _drawer(seed)
        f = fit(p, t=t, sigma_pos=0.002, rng=np.random.default_rng(0),
                config=FitConfig(selection="white"))  # fmt: skip
        wrong += f.joint_type == "revolute"
    assert wrong >= 2


@pytest.mark.parametrize(
    ("opening", "warp", "seed0"), [((0.05, 0.5), 0.0, 100), ((0.05, 0.10), 0.003, 200)]
)
def test_free_motion_from_positions_is_free_and_realistic_joints_are_not(opening, warp, seed0):
    # S-shaped slides, also short ones (5-10 cm) whose swerve is as wide as
    # the slide: the free path follows the distance travelled, not the line
    hits = 0
    for seed in range(10):
        rng = np.random.default_rng(seed0 + seed)
        tr = synthetic_trajectory("free", rng=rng, n=100, noise_pos=0.0, opening_m=opening)
        errors = RealisticErrors(ar_sigma=0.0025, ar_rho=0.9, warp=warp)
        t, p, _ = realistic_track(tr, errors, rng=rng)
        hits += fit(p, t=t, rng=rng).joint_type == "free"
    assert hits >= 9
    for seed in range(4):
        for make in (_drawer, _door):
            t, p, quat = make(seed)
            for q in (None, quat):
                f = fit(p, q, t=t, rng=np.random.default_rng(seed))
                assert f.probabilities["free"] < 0.2
                assert f.joint_type != "free"


def test_the_free_path_length_is_the_distance_travelled():
    t = np.linspace(0.0, 2.0, 90)
    s = 0.3 * (0.5 - 0.5 * np.cos(np.pi * t / 2.0))
    line = np.c_[s, 2.0 * s, np.zeros(90)]
    length = FreeModel.path_length(line, t)
    assert length[0] == 0.0 and np.all(np.diff(length) >= 0.0)
    assert length[-1] == pytest.approx(0.3 * np.sqrt(5.0), rel=1e-3)
    # out and back: the distance keeps growing where the position does not
    back = np.r_[s, s[::-1]][:, None] * np.array([1.0, 0.0, 0.0])
    tb = np.linspace(0.0, 4.0, 180)
    assert FreeModel.path_length(back, tb)[-1] == pytest.approx(0.6, rel=0.05)
    # the free path's argument: the distance along the smooth path follows
    # where the body is far closer than its measured position along the line,
    # whose noise a path with a slope would read as motion across it or turn
    rng = np.random.default_rng(11)
    noisy = line + rng.normal(0.0, 0.0025, line.shape)
    true = np.sqrt(5.0) * (s - s[0])
    measured = (noisy - noisy[0]) @ np.array([1.0, 2.0, 0.0]) / np.sqrt(5.0)
    smooth_err = FreeModel.path_length(noisy, t) - true
    measured_err = measured - true
    assert np.std(smooth_err) < 0.4 * np.std(measured_err)


def test_free_bodies_that_turn_under_drift_wobble_and_offset_read_free():
    # slides that turn 20-90 degrees, seen with orientations, 2.5 mm AR(1) noise,
    # 5 mm drift, 1.5 degree wobble, 3 cm marker offset: scored as a function
    # of the measured position along the line, the path read the noise along
    # the line as turn and 4 of these 40 read as doors (three at P > 0.99)
    err = RealisticErrors(
        ar_sigma=0.0025, ar_rho=0.9, ori_sigma=0.02, drift=0.005,
        wobble=np.deg2rad(1.5), marker_offset=0.03,
    )  # fmt: skip
    rng = np.random.default_rng(7)
    hits = 0
    for _ in range(40):
        n = int(rng.integers(60, 201))
        tr = synthetic_trajectory("free", rng=rng, n=n, noise_pos=0.0, noise_ori=0.0)
        t, p, quat = realistic_track(tr, err, rng=rng)
        hits += fit(p, quat, t=t, rng=rng).joint_type == "free"
    assert hits >= 39


def test_a_free_fit_has_no_axis_and_no_joint_coordinate():
    rng = np.random.default_rng(103)
    tr = synthetic_trajectory("free", rng=rng, n=100, noise_pos=0.0)
    t, p, _ = realistic_track(tr, RealisticErrors(ar_sigma=0.0025, ar_rho=0.9), rng=rng)
    f = fit(p, t=t, rng=rng)
    assert f.joint_type == "free"
    assert f.axis is None and np.all(np.isnan(f.q))
    assert set(f.probabilities) == {"rigid", "prismatic", "revolute", "free"}
    assert sum(f.probabilities.values()) == pytest.approx(1.0)


def test_correlated_loglik_is_the_gaussian_marginal():
    # r = B c + e, e AR(1) with jittered times, c ~ N(0, τ² I): against a dense Gaussian
    rng = np.random.default_rng(3)
    n, sigma, rho, tau = 40, 0.003, 0.8, 0.004
    t = np.cumsum(rng.uniform(0.5, 1.5, n))
    step = np.median(np.diff(t))
    lag = np.abs(t[:, None] - t[None, :]) / step
    basis = legendre(unit_interval(t), 3)
    cov = sigma**2 * rho**lag + tau**2 * basis @ basis.T
    r = rng.multivariate_normal(np.zeros(n), cov, size=2).T
    got = correlated_loglik(r, t, drift=basis, tau=tau, sigma=sigma, rho_grid=np.array([rho]))
    want = sum(multivariate_normal(np.zeros(n), cov).logpdf(r[:, j]) for j in range(2))
    assert got.loglik == pytest.approx(want, abs=1e-6)
    assert got.sigma == sigma and got.rho == rho


def test_correlated_loglik_profiles_the_fixed_basis_out_by_generalised_least_squares():
    rng = np.random.default_rng(4)
    n, sigma, rho = 50, 0.002, 0.9
    t = np.cumsum(rng.uniform(0.5, 1.5, n))
    lag = np.abs(t[:, None] - t[None, :]) / np.median(np.diff(t))
    cov = sigma**2 * rho**lag
    fixed = legendre(unit_interval(t), 2)
    r = rng.multivariate_normal(np.zeros(n), cov, size=3).T + fixed @ rng.normal(size=(2, 3))
    got = correlated_loglik(r, t, drift=None, tau=0.0, fixed=fixed, sigma=sigma,
                            rho_grid=np.array([rho]))  # fmt: skip
    ci = np.linalg.inv(cov)
    beta = np.linalg.solve(fixed.T @ ci @ fixed, fixed.T @ ci @ r)
    want = multivariate_normal(np.zeros(n), cov).logpdf((r - fixed @ beta).T).sum()
    assert got.loglik == pytest.approx(want, abs=1e-6)
    # σ free: the grid's best lies near the true σ, within a grid step of its likelihood
    free = correlated_loglik(r, t, drift=None, tau=0.0, fixed=fixed, rho_grid=np.array([rho]))
    assert free.loglik >= want - 1.0 and free.sigma == pytest.approx(sigma, rel=0.3)


def test_own_along_correlation_must_be_a_bool():
    with pytest.raises(ConfigError, match="own_along_correlation"):
        FitConfig(own_along_correlation=1)  # type: ignore[arg-type]


def test_sigma_auto_fixed_and_bad():
    t, p, _ = _drawer(0)
    rng = np.random.default_rng(0)
    assert fit(p, t=t, sigma_pos=0.0025, rng=rng).joint_type == "prismatic"
    with pytest.raises(ConfigError, match="sigma_pos"):
        fit(p, sigma_pos="guess", rng=rng)
    with pytest.raises(ConfigError, match="sigma_ori"):
        fit(p, sigma_ori=-1.0, rng=rng)


def test_an_arc_too_short_to_resolve_is_about_as_likely_a_door_as_a_drawer():
    # 10 degrees of a 0.4 m door and a 7 cm drawer bowed 3 mm, positions only,
    # under AR(1) 2.5 mm: no rule can tell them apart, so neither is confident
    err = RealisticErrors(ar_sigma=0.0025, ar_rho=0.9, warp=0.003)
    p_door, p_drawer = [], []
    for seed in range(8):
        rng = np.random.default_rng(300 + seed)
        door = synthetic_trajectory("revolute", rng=rng, n=100, noise_pos=0.0, radius=(0.4, 0.4),
                                    opening_rad=(np.deg2rad(10), np.deg2rad(10)))  # fmt: skip
        t, p, _ = realistic_track(door, err, rng=rng)
        p_door.append(fit(p, t=t, rng=np.random.default_rng(0)).probabilities["revolute"])
        drawer = synthetic_trajectory("prismatic", rng=rng, n=100, noise_pos=0.0,
                                      opening_m=(0.07, 0.07))  # fmt: skip
        t, p, _ = realistic_track(drawer, err, rng=rng)
        p_drawer.append(fit(p, t=t, rng=np.random.default_rng(0)).probabilities["revolute"])
    assert 0.2 < np.mean(p_door) < 0.7 and 0.2 < np.mean(p_drawer) < 0.7


def test_a_door_under_strongly_correlated_noise_is_a_door_from_positions():
    # AR(1) 2.5 mm, ρ 0.95: the door's channels across the track, bent less
    # than a line's, preferred a smaller, less correlated noise than the push
    # along it, and scored at theirs the door lost 20-30 nats along the track
    # (3 of these 12 read as drawers or free bodies, P(door) 0.02-0.05)
    err = RealisticErrors(ar_sigma=0.0025, ar_rho=0.95, ori_sigma=0.02)
    for seed in range(12):
        rng = np.random.default_rng(seed)
        door = synthetic_trajectory("revolute", rng=rng, n=145, noise_pos=0.0, noise_ori=0.0,
                                    radius=(0.8, 0.9), opening_rad=(0.4, 0.5))  # fmt: skip
        t, p, _ = realistic_track(door, err, rng=rng)
        f = fit(p, None, t=t, rng=rng)
        assert f.joint_type == "revolute" and f.probabilities["revolute"] > 0.95, seed


@pytest.mark.parametrize(
    "err",
    [
        RealisticErrors(ar_sigma=0.0025, ar_rho=0.9),
        RealisticErrors(
            ar_sigma=0.0025, ar_rho=0.9, drift=0.005, wobble=np.deg2rad(1.5), marker_offset=0.03
        ),  # fmt: skip
    ],
    ids=["ar_0.9", "drift_wobble_offset"],
)
def test_a_door_bending_well_beyond_a_warp_is_a_door_though_its_push_is_no_walk(err):
    # the coordinate along the track (an eased push the walk does not fit)
    # shared its noise with the channels across: its misfit drew every
    # channel's noise to σ 4.9 mm, ρ 0.97 (the channels across wanted about
    # 2.3 mm, 0.86), where a 15-30 mm sagitta no longer beat a line; with the
    # coordinate's own ρ 11 and 13 of these 16 were doors, and P(door) was
    # 0.22-0.98 on eight of them (bench_articulation seed 1, ar_0.9 and
    # drift_wobble_offset doors by position: 0.909 and 0.886)
    shared = FitConfig(own_along_correlation=False)
    doors_shared = 0
    for seed in range(16):
        rng = np.random.default_rng(seed)
        door = synthetic_trajectory("revolute", rng=rng, n=150, noise_pos=0.0, noise_ori=0.0,
                                    radius=(0.4, 0.8), opening_rad=(0.49, 0.56))  # fmt: skip
        t, p, _ = realistic_track(door, err, rng=rng)
        f = fit(p, None, t=t, rng=np.random.default_rng(seed))
        assert f.joint_type == "revolute" and f.probabilities["revolute"] > 0.9, seed
        g = fit(p, None, t=t, rng=np.random.default_rng(seed), config=shared)
        doors_shared += g.joint_type == "revolute"
    assert doors_shared <= 14  # the shared noise, as before: what the own ρ buys


def test_fixed_parts_that_drift_rarely_gain_the_coordinates_own_correlation():
    # the coordinate along a joint has its own ρ, a parameter a fixed part
    # lacks: uncharged, 2 of these 24 (the benchmark's "all" errors: drift
    # 5 mm, ρ 0.95, wobble, offset, warp, gaps, jitter) read as drawers, P
    # 0.02 and 0.06; charged ½·log n, one, at P(fixed) 0.14 (a drift of
    # twice the noise is the track of a drawer pushed 5 mm at constant speed)
    misread, p_fixed = 0, []
    for seed in range(24):
        rng = np.random.default_rng(seed)
        err = RealisticErrors(ar_sigma=0.0025, ar_rho=0.95, drift=0.005, wobble=np.deg2rad(1.5),
                              marker_offset=0.03, gaps=2, jitter=0.5,
                              warp=float(rng.uniform(0.003, 0.01)))  # fmt: skip
        part = synthetic_trajectory("rigid", rng=rng, n=int(rng.integers(60, 201)),
                                    noise_pos=0.0, noise_ori=0.0)  # fmt: skip
        t, p, _ = realistic_track(part, err, rng=rng)
        f = fit(p, None, t=t, rng=np.random.default_rng(seed))
        misread += f.joint_type != "rigid"
        p_fixed.append(f.probabilities["rigid"])
    assert misread <= 1 and np.mean(p_fixed) > 0.9


def test_a_drawer_bowed_by_a_warp_is_a_drawer_not_a_door_of_metres():
    # the warp drift had no constant, and the line fitted to the poses had
    # already taken the mean of the warp's bow off its residuals, so the
    # drift could not absorb the bow and the line paid its mean as noise:
    # before fa8a690 one of these 16 read as a door of radius 2.7 m and
    # four more as drawers at P 0.82-0.88
    err = RealisticErrors(ar_sigma=0.0011, ar_rho=0.95, warp=0.004)
    for seed in range(16):
        rng = np.random.default_rng(seed)
        drawer = synthetic_trajectory("prismatic", rng=rng, n=90, noise_pos=0.0, noise_ori=0.0,
                                      opening_m=(0.3, 0.45))  # fmt: skip
        t, p, _ = realistic_track(drawer, err, rng=rng)
        f = fit(p, None, t=t, rng=np.random.default_rng(seed))
        assert f.joint_type == "prismatic" and f.probabilities["prismatic"] > 0.95, seed


def test_a_wobbling_drawer_seen_with_orientations_is_scored_about_its_whole_track():
    # the EM, its orientation noise scale exceeded by the wobble, called a
    # third to two thirds of such a drawer's poses outliers and fitted its
    # line to a stretch of the track, tilted by the warp's bow there; scored
    # on all the poses about that line, 2 of these 12 read as free bodies or
    # doors (P(drawer) 0.00 and 0.23)
    err = RealisticErrors(ar_sigma=0.0025, ar_rho=0.95, ori_sigma=0.02, drift=0.005,
                          wobble=np.deg2rad(1.5), marker_offset=0.03, gaps=2, jitter=0.5,
                          warp=0.008)  # fmt: skip
    rng = np.random.default_rng(2)
    for i in range(12):
        n = int(rng.integers(60, 201))
        drawer = synthetic_trajectory("prismatic", rng=rng, n=n, noise_pos=0.0, noise_ori=0.0,
                                      opening_m=(0.15, 0.5))  # fmt: skip
        t, p, q = realistic_track(drawer, err, rng=rng)
        f = fit(p, q, t=t, rng=np.random.default_rng(i))
        assert f.joint_type == "prismatic", i


def test_fixed_parts_seen_with_orientations_stay_fixed():
    # a revolute reading of a fixed part: its warp along its own noisy angle
    # regressed the twist's disagreement on that angle's noise, which they
    # share; with the angle from position and twist together that gained
    # 35 nats, and 6 of these 30 read as doors of radius 0.4-0.9 m
    for seed in range(30):
        rng = np.random.default_rng(seed)
        tr = synthetic_trajectory("rigid", rng=rng, n=int(rng.integers(30, 301)), noise_pos=0.01,
                                  noise_ori=0.02)  # fmt: skip
        f = fit(tr.p_world, tr.quat_world, rng=np.random.default_rng(seed))
        assert f.joint_type == "rigid" and f.probabilities["rigid"] > 0.9, seed


def test_fixed_parts_with_gross_outliers_seen_with_orientations_stay_fixed():
    # a joint refitted to the scored poses (a wobble the EM called outliers)
    # weighed a gross outlier's random orientation too, and a door refitted
    # so explained it as a turn: 2 of these 80 read as doors, P(rigid) 0.0
    for seed in range(80):
        rng = np.random.default_rng(seed)
        tr = synthetic_trajectory("rigid", rng=rng, n=int(rng.integers(30, 301)), noise_pos=0.01,
                                  noise_ori=0.02, outlier_ratio=0.1)  # fmt: skip
        f = fit(tr.p_world, tr.quat_world, rng=np.random.default_rng(seed))
        assert f.joint_type == "rigid" and f.probabilities["rigid"] > 0.9, seed


def test_a_short_door_seen_with_orientations_is_a_door_and_a_straight_drawer_stays_one():
    # a 12 degree turn of a 0.2 m door under AR(1) noise measured twice over
    # (by position, σp/R = 12.5 mrad, and by twist, 20 mrad): the angle read
    # from either and their difference counted as independent charged the
    # door 0.17 nats a pose, and 7 of 12 such doors read as drawers
    err = RealisticErrors(ar_sigma=0.0025, ar_rho=0.9, ori_sigma=0.02, warp=0.003)
    for seed in (0, 1, 5, 6):
        rng = np.random.default_rng(seed)
        door = synthetic_trajectory("revolute", rng=rng, n=150, noise_pos=0.0, noise_ori=0.0,
                                    opening_rad=(np.deg2rad(11), np.deg2rad(13)))  # fmt: skip
        t, p, q = realistic_track(door, err, rng=rng)
        f = fit(p, q, t=t, rng=rng)
        assert f.joint_type == "revolute" and f.probabilities["revolute"] > 0.95
        drawer = synthetic_trajectory("prismatic", rng=rng, n=150, noise_pos=0.0, noise_ori=0.0,
                                      opening_m=(0.05, 0.1))  # fmt: skip
        t, p, q = realistic_track(drawer, err, rng=rng)
        assert fit(p, q, t=t, rng=rng).joint_type == "prismatic"


def test_the_flat_circles_prior_mass_falls_with_the_track_length():
    from dofscout.perception.models import RevoluteModel  # noqa: PLC0415

    lengths = (0.02, 0.1, 0.45, 2.0)
    masses = [RevoluteModel.flat_log_mass(length, 0.004, None) for length in lengths]
    assert all(m <= 0.0 for m in masses) and np.all(np.diff(masses) < 0.0)
    assert masses[0] > np.log(0.9) and masses[-1] < np.log(1e-6)
    # orientations resolve a turn of 0.02 rad: a 10 cm track's flat circles
    # must then be over 5 m, not 0.3 m
    turned = RevoluteModel.flat_log_mass(0.1, 0.004, 0.02)
    assert turned < masses[1] and turned < np.log(0.01)


def test_a_circle_that_bends_resolvably_lies_outside_the_flat_region():
    from dofscout.perception.models import RevoluteModel  # noqa: PLC0415

    def circle(radius):
        z, x = np.array([0.0, 0.0, 1.0]), np.array([1.0, 0.0, 0.0])
        return RevoluteModel(np.zeros(3), z, radius, x)

    # a 10 cm track resolving a 4 mm bend: circles flatter than 0.1²/(8·0.004)
    # = 0.31 m are a line to it; with a 0.02 rad turn resolved, flatter than 5 m
    assert circle(0.2).resolved_from_flat(0.1, 0.004, None)
    assert not circle(0.5).resolved_from_flat(0.1, 0.004, None)
    assert circle(0.5).resolved_from_flat(0.1, 0.004, 0.02)
    assert not circle(6.0).resolved_from_flat(0.1, 0.004, 0.02)
    assert not circle(0.2).resolved_from_flat(0.0, 0.004, None)  # no track, nothing resolved


def test_gross_outliers_at_the_ends_of_a_track_are_off_its_smooth_path():
    # a degree-6 polynomial in time passes close to an outlier at either end
    # (leverage near 1), which then was scored as a pose of the track and
    # read as a free body's swerve; 16 of these 200 tracks kept one by raw
    # residuals
    missed = false = 0
    for seed in range(200):
        rng = np.random.default_rng(seed)
        kind = ("rigid", "prismatic", "revolute")[seed % 3]
        tr = synthetic_trajectory(kind, rng=rng, n=40, noise_pos=0.005, outlier_ratio=0.15)
        out = smooth_path_outliers(tr.p_world, np.arange(40.0))
        gross = tr.outlier & (np.linalg.norm(tr.p_world - tr.p_true, axis=1) > 0.05)
        missed += bool(np.any(gross & ~out))
        false += np.count_nonzero(out & ~tr.outlier)
    assert missed <= 5
    assert false <= 40  # of 200 · 40 poses (57 by raw residuals)


def test_a_long_straight_drawer_under_low_white_noise_is_not_a_free_body():
    # the free path spans the warp's basis and escaped its Occam factor: at
    # 1 mm over 45 cm 4 of these 24 drawers read as free bodies (P 0.59-0.97)
    for seed in range(24):
        rng = np.random.default_rng(seed)
        tr = synthetic_trajectory("prismatic", rng=rng, n=100, noise_pos=0.001,
                                  opening_m=(0.45, 0.45))  # fmt: skip
        f = fit(tr.p_world, None, rng=np.random.default_rng(seed))
        assert f.joint_type == "prismatic", seed


def test_a_long_run_off_the_smooth_path_is_motion_not_outliers():
    from dofscout.perception.selection import MAX_OUTLIER_RUN, smooth_path_outliers  # noqa: PLC0415

    rng = np.random.default_rng(0)
    n, fling = 237, 45
    t = np.arange(n) / 30.0
    x = np.zeros((n, 3))
    x[:fling, 0] = 2.0 * (1.0 - np.linspace(0.0, 1.0, fling) ** 0.5)  # flung 2 m, then at rest
    x += rng.normal(0.0, 0.002, x.shape)
    x[150] += [0.3, 0.0, 0.0]  # one gross outlier during the rest
    out = smooth_path_outliers(x, t)
    assert out[150]
    assert not out[:fling].any()  # the fling is a motion, however poorly a polynomial follows it
    # Sporadic outliers are still found, a run of them up to MAX_OUTLIER_RUN too.
    y = rng.normal(0.0, 0.002, (n, 3))
    y[60 : 60 + MAX_OUTLIER_RUN] += [0.0, 0.2, 0.0]
    assert smooth_path_outliers(y, t)[60 : 60 + MAX_OUTLIER_RUN].all()
