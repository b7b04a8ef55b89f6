import numpy as np
import pytest
from perception_reference import (
    along_track_dense,
    along_track_search_numpy,
    correlated_grid_dense,
    revolute_clamped_numpy,
    revolute_errors_numpy,
    revolute_system,
    support_range_numpy,
    traversed_support_numpy,
    twist_aligned_numpy,
)

from dofscout.perception.circle_lm import revolute_lm, twist_aligned_orientation
from dofscout.perception.circle_system import (
    _add_orientation_row_jit,
    _add_position_row_jit,
    system_jit,
)
from dofscout.perception.hypotheses import distinct_samples
from dofscout.perception.kernels import (
    _pairwise_sum_jit,
    along_track_kalman,
    along_track_kalman_batch,
    along_track_search,
    beyond_support,
    correlated_grid,
    em_outlier_ratio,
    line_clamped_errors,
    line_errors,
    orientation_errors,
    passing_poses,
    point_errors,
    principal_line,
    quat_mean_jit,
    relative_angle,
    revolute_clamped_errors,
    rotvec_relative,
    smallest_k,
    support_range,
    wrap_jit,
)
from dofscout.perception.likelihood import (
    CHI2_95,
    density_ratio,
    log_outlier_density,
    mixture_loglik,
    outlier_ratio_em,
)
from dofscout.perception.models import RevoluteModel, revolute_errors, wrap_angle
from dofscout.perception.models.base import perp_basis
from dofscout.perception.models.revolute import refit_revolute
from dofscout.perception.rotations import (
    quat_angle,
    quat_conjugate,
    quat_mean,
    quat_multiply,
    quat_normalize,
    rotvec_from_quat,
)
from dofscout.perception.scoring import Scorer
from dofscout.perception.selection import legendre, unit_interval
from dofscout.perception.support import traversed_support
from dofscout.perception.synthetic import synthetic_trajectory


def test_em_kernel_matches_the_numpy_reference():
    rng = np.random.default_rng(0)
    m2 = rng.chisquare(3, size=(1, 400))
    m2[0, rng.random(400) < 0.2] += 300.0
    ratio = density_ratio(m2, CHI2_95[3], 10.0)
    gamma, s = em_outlier_ratio(ratio, max_iter=500, tol=1e-10)
    ref = outlier_ratio_em(ratio, max_iter=500, tol=1e-10)
    assert gamma[0] == pytest.approx(ref[0], abs=1e-8)
    kw = dict(threshold=CHI2_95[3], sigma_pos=0.005, sigma_ori=0.05, with_orientation=False,
              outlier_penalty=10.0)  # fmt: skip
    ll = 400 * log_outlier_density(**kw) + s[0]
    assert ll == pytest.approx(mixture_loglik(ratio, gamma, **kw)[0], rel=1e-12)


@pytest.mark.parametrize("with_ori", [False, True])
def test_compiled_normal_equations_match_the_numpy_jacobian(with_ori):
    rng = np.random.default_rng(1)
    tr = synthetic_trajectory("revolute", rng=rng, n=40, noise_pos=0.005, noise_ori=0.02)
    quat = tr.quat_world if with_ori else None
    w = rng.uniform(0.2, 1.0, 40)
    c, a, r = tr.point + 0.01, tr.axis, tr.radius * 1.05
    r0 = quat_normalize(tr.quat_world[3] + 0.01)
    ref = np.array([0.3, 0.5, 0.2])  # not ⊥ axis: the twist rows project it
    res, jac = revolute_system(p := tr.p_world, quat, np.sqrt(w), center=c, axis=a, radius=r,
                                r0=r0 if with_ori else None, reference=ref, sp=0.005,
                                so=0.02)  # fmt: skip
    assert res.shape == (40 * (6 if with_ori else 2),)  # h, d, 3 swing, twist rows
    jtj, jtr = np.zeros((9, 9)), np.zeros(9)
    q_arr = tr.quat_world if with_ori else np.zeros((40, 4))
    cost = system_jit(p, q_arr, np.sqrt(w), c, a, r, r0, ref, with_ori, 0.005, 0.02, jtj, jtr,
                       True)  # fmt: skip
    m = 9 if with_ori else 6
    assert cost == pytest.approx(res @ res, rel=1e-12)
    assert np.allclose(jtj[:m, :m], (jac.T @ jac)[:m, :m], rtol=1e-10, atol=1e-8)
    assert np.allclose(jtr[:m], (jac.T @ res)[:m], rtol=1e-10, atol=1e-8)


def test_unrolled_rows_add_what_a_loop_over_the_row_adds_to_the_bit():
    # the upper triangle of JᵀJ and Jᵀr, a row at a time, as a loop over its entries
    def loop(jtj, jtr, row, r):
        for a in range(9):
            if row[a] != 0.0:
                jtr[a] += row[a] * r
                for b in range(a, 9):
                    jtj[a, b] += row[a] * row[b]

    rng = np.random.default_rng(31)
    for _ in range(20):
        want_j, want_r = np.zeros((9, 9)), np.zeros(9)
        got_j, got_r = np.zeros((9, 9)), np.zeros(9)
        for _ in range(50):
            row = rng.normal(size=9) * 10.0 ** rng.uniform(-4, 4, 9)
            row[rng.uniform(size=9) < 0.2] = 0.0  # entries that are 0 add nothing
            r = float(rng.normal() * 10.0 ** rng.uniform(-3, 3))
            if rng.uniform() < 0.5:
                row[6:] = 0.0  # a position row: centre, tilt and radius only
                _add_position_row_jit(got_j, got_r, r, *row[:6])
            else:
                _add_orientation_row_jit(got_j, got_r, r, *row)
            loop(want_j, want_r, row, r)
        np.testing.assert_array_equal(got_j, want_j)
        np.testing.assert_array_equal(got_r, want_r)


def test_compiled_clamped_line_errors_are_numpys_to_the_bit():
    rng = np.random.default_rng(33)
    for n in (1, 2, 7, 100, 301):
        p = rng.normal(size=(n, 3)) * 10.0 ** rng.uniform(-3, 1)
        d = rng.normal(size=3)
        d /= np.linalg.norm(d)
        o = rng.normal(size=3)
        q = rng.normal(size=n) * 0.3
        q[rng.uniform(size=n) < 0.1] = np.nan
        for lo, hi in ((-0.1, 0.2), (0.0, 0.0), (-np.inf, np.inf), (np.nan, 0.1), (0.3, -0.3)):
            want = np.sqrt(
                np.sum((p - (o + np.minimum(np.maximum(q, lo), hi)[:, None] * d)) ** 2, -1)
            )
            got = line_clamped_errors(o, d, p, q, lo=lo, hi=hi)
            np.testing.assert_array_equal(got, want)


@pytest.mark.parametrize("periodic", [False, True])
@pytest.mark.parametrize("with_ori", [False, True])
def test_compiled_passing_test_is_the_numpy_expression(periodic, with_ori):
    rng = np.random.default_rng(34)
    for n in (1, 2, 3, 4, 50):
        q = np.cumsum(rng.normal(0.05, 0.1, n)) * (3.0 if periodic else 0.1)
        e_p, e_o = np.abs(rng.normal(0, 0.01, n)), np.abs(rng.normal(0, 0.05, n))
        idx = np.flatnonzero(rng.uniform(size=n) < 0.6)
        got = passing_poses(idx, q, e_p, e_o if with_ori else None, periodic=periodic,
                            sigma_pos=0.005, sigma_ori=0.02, limit=9.0)  # fmt: skip
        if n < 3:
            assert not got.any() and got.shape == idx.shape
            continue
        a = np.clip(idx - 1, 0, n - 3)
        d1, d2 = q[a + 1] - q[a], q[a + 2] - q[a + 1]
        if periodic:
            d1, d2 = wrap_angle(d1), wrap_angle(d2)
        m2 = (e_p[idx] / 0.005) ** 2 + ((e_o[idx] / 0.02) ** 2 if with_ori else 0.0)
        np.testing.assert_array_equal(got, (d1 * d2 >= 0.0) & (m2 < 9.0))


def test_angle_wrap_is_the_modulo_to_the_bit():
    rng = np.random.default_rng(32)
    edge = [
        np.pi,
        -np.pi,
        0.0,
        2 * np.pi,
        -2 * np.pi,
        3 * np.pi,
        np.nextafter(np.pi, 0.0),
        np.nextafter(-np.pi, 0.0),
        np.nextafter(np.pi, 4.0),
        np.nextafter(-np.pi, -4.0),
    ]
    for x in [*edge, *rng.uniform(-4.0, 4.0, 2000), *rng.uniform(-30.0, 30.0, 2000)]:
        assert wrap_jit(float(x)) == np.pi - ((np.pi - float(x)) % (2.0 * np.pi))


def test_compiled_lm_lowers_the_cost_and_recovers_the_circle():
    rng = np.random.default_rng(2)
    tr = synthetic_trajectory("revolute", rng=rng, n=100, noise_pos=0.002)
    w = np.ones(100)
    c, a, r, _, cost = revolute_lm(tr.p_world, None, w, center=tr.point + 0.03,
                                   axis=tr.axis, radius=tr.radius + 0.05, r0=None,
                                   sigma_pos=0.002, sigma_ori=0.02, max_steps=50)  # fmt: skip
    assert cost < 2.0 * 2 * 100  # two residuals a pose, each ~N(0, 1) at the optimum
    assert abs(r) == pytest.approx(tr.radius, abs=0.01)
    assert np.linalg.norm(c - tr.point) < 0.01
    prev = RevoluteModel(tr.point + 0.03, tr.axis, tr.radius + 0.05, np.array([1.0, 0, 0]))
    assert isinstance(refit_revolute(tr.p_world, None, w, prev), RevoluteModel)


@pytest.mark.parametrize("with_ori", [False, True])
def test_compiled_revolute_errors_match_numpy(with_ori):
    rng = np.random.default_rng(3)
    h, n = 20, 30
    c, a = rng.normal(size=(h, 3)), rng.normal(size=(h, 3))
    a /= np.linalg.norm(a, axis=1, keepdims=True)
    u = np.cross(a, rng.normal(size=(h, 3)))
    u /= np.linalg.norm(u, axis=1, keepdims=True)
    radius = rng.uniform(0.0, 1.0, h)
    r0 = quat_normalize(rng.normal(size=(h, 4))) if with_ori else None
    p = rng.normal(size=(n, 3))
    quat = quat_normalize(rng.normal(size=(n, 4))) if with_ori else None
    kw = dict(sigma_pos=0.005, sigma_ori=0.02)
    got = revolute_errors(c, a, u, radius, r0, p, quat, **kw)
    ref = revolute_errors_numpy(c, a, u, radius, r0, p, quat, **kw)
    for x, y in zip(got, ref, strict=True):
        assert (x is None) == (y is None)
        if x is not None:
            assert np.allclose(x, y, atol=1e-12)


def test_compiled_lm_flattens_a_circle_through_a_straight_track():
    # a drawer seen as a door: the circle must flatten, its centre run off far
    # along the radial direction; a tilt about the far centre must not lift the
    # track (the step's Δc·Δa), or each step is cut short and the refit crawls
    rng = np.random.default_rng(4)
    tr = synthetic_trajectory("prismatic", rng=rng, n=150, noise_pos=0.005, noise_ori=0.02)
    normal = np.cross(tr.axis, [0.0, 0.0, 1.0])
    normal /= np.linalg.norm(normal)
    kw = dict(center=tr.p_world.mean(axis=0) - 3.5 * normal, axis=np.cross(normal, tr.axis),
              radius=3.5, r0=tr.quat_world[0], reference=normal, sigma_pos=0.005,
              sigma_ori=0.02)  # fmt: skip
    *_, cost_long = revolute_lm(tr.p_world, tr.quat_world, np.ones(150), **kw, max_steps=100)
    _, _, r, _, cost = revolute_lm(tr.p_world, tr.quat_world, np.ones(150), **kw, max_steps=10)
    assert abs(r) > 10.0
    assert cost < 1.01 * cost_long


def _uneven_track() -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """A drifting, walking along-track series at jittered times with a gap and a near-repeat."""
    rng = np.random.default_rng(7)
    tau = np.cumsum(rng.uniform(0.5, 1.5, 70))
    tau[30:] += 8.0
    tau[12] = tau[11] + 0.01
    tau -= tau[0]
    ramp = 2.0 * tau / tau[-1] - 1.0
    a = 0.002 * tau + np.cumsum(rng.normal(scale=0.001, size=70)) + rng.normal(scale=0.003, size=70)
    return a, tau, ramp


@pytest.mark.parametrize("rho", [0.0, 0.6, 0.95])
@pytest.mark.parametrize("n_fixed", [1, 2])
@pytest.mark.parametrize("drift", [0.0, 0.004])
@pytest.mark.parametrize("smooth", [False, True])
def test_along_track_filter_matches_the_dense_gaussian(rho, n_fixed, drift, smooth):
    # jittered times, a gap and a near-repeated time stamp: the filter's steps are uneven
    a, tau, ramp = _uneven_track()
    s_grid = np.geomspace(1e-5, 0.01, 5)
    kw = dict(sigma=0.003, rho=rho, s_grid=s_grid, drift_scale=drift, n_fixed=n_fixed,
              smooth=smooth)  # fmt: skip
    got = along_track_kalman(a, tau, ramp, **kw)
    want = along_track_dense(a, tau, ramp, **kw)
    np.testing.assert_allclose(got, want, rtol=1e-7, atol=1e-6)


@pytest.mark.parametrize("n_fixed", [1, 2])
@pytest.mark.parametrize("drift", [0.0, 0.004])
def test_batched_walk_filter_matches_the_dense_gaussian_at_every_noise(n_fixed, drift):
    # the two-state filter with the drift integrated in closed form, every
    # noise and step scale side by side: each row is the dense Gaussian's
    a, tau, ramp = _uneven_track()
    sigmas, rhos = np.array([0.003, 0.001, 0.006]), np.array([0.0, 0.6, 0.95])
    s_grids = np.stack([np.geomspace(1e-5, 0.01, 5) * f for f in (1.0, 0.5, 2.0)])
    got = along_track_kalman_batch(a, tau, ramp, sigmas=sigmas, rhos=rhos, s_grids=s_grids,
                                   drift_scale=drift, n_fixed=n_fixed)  # fmt: skip
    assert got.shape == (3, 5)
    for c in range(3):
        want = along_track_dense(a, tau, ramp, sigma=sigmas[c], rho=rhos[c], s_grid=s_grids[c],
                                 drift_scale=drift, n_fixed=n_fixed, smooth=False)  # fmt: skip
        np.testing.assert_allclose(got[c], want, rtol=1e-7, atol=1e-6)
    smooth = along_track_kalman_batch(a, tau, ramp, sigmas=sigmas, rhos=rhos, s_grids=s_grids,
                                      drift_scale=drift, n_fixed=n_fixed, smooth=True)  # fmt: skip
    for c in range(3):
        want = along_track_dense(a, tau, ramp, sigma=sigmas[c], rho=rhos[c], s_grid=s_grids[c],
                                 drift_scale=drift, n_fixed=n_fixed, smooth=True)  # fmt: skip
        np.testing.assert_allclose(smooth[c], want, rtol=1e-7, atol=1e-6)


@pytest.mark.parametrize("with_ori", [False, True])
def test_compiled_clamped_revolute_errors_match_the_numpy_reference(with_ori):
    rng = np.random.default_rng(7)
    tr = synthetic_trajectory("revolute", rng=rng, n=60, noise_pos=0.005, noise_ori=0.02)
    quat = tr.quat_world if with_ori else None
    rel = tr.p_world[0] - tr.point
    u0 = rel - (rel @ tr.axis) * tr.axis
    m = RevoluteModel(tr.point + 0.01, tr.axis, tr.radius * 1.05, u0 / np.linalg.norm(u0),
                      quat_normalize(tr.quat_world[0] + 0.01))  # fmt: skip
    q = m.errors(tr.p_world, quat)[2]
    # a support narrower than the track and one wrapped across ±π: both clamp poses
    for support in ((float(np.median(q)), 0.25 * float(np.ptp(q))), (3.0, 0.4)):
        args = (m.center, m.axis, m.reference, m.radius, m.orientation, tr.p_world, quat, q)
        e_p, e_o = revolute_clamped_errors(*args, support)
        r_p, r_o = revolute_clamped_numpy(*args, support)
        assert np.allclose(e_p, r_p, rtol=1e-12, atol=1e-14)
        assert (e_o is None) == (r_o is None) == (not with_ori)
        if with_ori:
            assert np.allclose(e_o, r_o, rtol=1e-10, atol=1e-12)
        clamped = np.abs(wrap_angle(q - support[0])) > support[1]
        assert np.any(clamped)  # the check clamps something


def test_compiled_relative_rotation_vectors_match_the_numpy_rotations():
    rng = np.random.default_rng(8)
    quat = quat_normalize(rng.normal(size=(50, 4)))
    quat[3] = quat[0]  # the identity relative rotation: the small-angle limit
    for r0 in (quat[0], quat_normalize(rng.normal(size=(50, 4)))):
        ref = rotvec_from_quat(quat_multiply(quat, quat_conjugate(r0)))
        assert np.allclose(rotvec_relative(quat, r0), ref, rtol=1e-12, atol=1e-15)


def test_compiled_line_errors_match_the_numpy_projection():
    rng = np.random.default_rng(9)
    p = rng.normal(size=(40, 3))
    origin = rng.normal(size=(5, 3))
    direction = quat_normalize(np.c_[rng.normal(size=(5, 3)), np.zeros(5)])[:, :3]
    direction /= np.linalg.norm(direction, axis=1, keepdims=True)
    e_p, q = line_errors(origin, direction, p)
    rel = p[None] - origin[:, None]
    ref_q = np.einsum("hnk,hk->hn", rel, direction)
    ref_e = np.linalg.norm(rel - ref_q[..., None] * direction[:, None], axis=-1)
    assert np.allclose(q, ref_q, rtol=1e-13, atol=1e-15)
    assert np.allclose(e_p, ref_e, rtol=1e-12, atol=1e-15)


@pytest.mark.parametrize(("kf", "k", "c"), [(0, 0, 2), (0, 1, 3), (0, 4, 3), (5, 4, 2), (3, 0, 3)])
def test_correlated_grid_matches_the_dense_gaussian(kf, k, c):
    # jittered times, a drift basis and an unpenalised basis at once, over a
    # (ρ, σ²) grid: against dense matrices and a different whitening
    rng = np.random.default_rng(10 + kf + k + c)
    n = 60
    t = np.cumsum(rng.uniform(0.6, 1.4, n))
    s = unit_interval(t)
    drift = legendre(s, k) * rng.uniform(0.3, 1.0, k) if k else None
    fixed = legendre(unit_interval(t + 0.3 * s**2), kf) if kf else None
    r = rng.normal(scale=0.003, size=(n, c)) + np.cumsum(rng.normal(scale=1e-3, size=(n, c)), 0)
    rho, s2 = np.array([0.0, 0.5, 0.9, 0.97]), np.array([1e-6, 4e-6, 2.5e-5])
    dt = np.diff(t)
    expo = dt / np.median(dt)
    kw = dict(drift=drift, tau=0.004, fixed=fixed, s2_grid=s2, rho_grid=rho)
    got = correlated_grid(r, expo, phi_max=0.995, **kw)
    want = correlated_grid_dense(r, t, **kw)
    np.testing.assert_allclose(got, want, rtol=1e-9, atol=1e-7)


def test_correlated_grid_holds_a_drift_basis_the_fixed_one_spans():
    # drift columns that the unpenalised basis already spans (and a repeated
    # one) add nothing: the likelihood is that of the fixed basis alone
    rng = np.random.default_rng(11)
    n = 50
    t = np.arange(n, dtype=np.float64)
    fixed = legendre(unit_interval(t), 3)
    drift = np.column_stack([fixed[:, 0], fixed[:, 0], fixed[:, 1]])
    r = rng.normal(scale=0.002, size=(n, 2))
    kw = dict(fixed=fixed, s2_grid=np.array([4e-6]), rho_grid=np.array([0.0, 0.8]), phi_max=0.995)
    with_drift = correlated_grid(r, np.ones(n - 1), drift=drift, tau=0.01, **kw)
    without = correlated_grid(r, np.ones(n - 1), drift=None, tau=0.0, **kw)
    np.testing.assert_allclose(with_drift, without, rtol=1e-10)


def test_compiled_support_range_matches_the_numpy_reference():
    rng = np.random.default_rng(12)
    options = np.array([6.0, 10.0, 3.0, 0.05])
    cases = [rng.uniform(0.0, 0.3, 80), np.array([0.1, 0.2])]
    track = rng.uniform(0.0, 0.3, 60)
    cases.append(np.r_[track, 0.9, 0.91])  # an isolated pair far off the track
    cases.append(np.r_[-0.8, track, 1.5])  # single poses at both ends
    cases.append(np.r_[0.0, 0.001, 1.0, 1.001, 2.0, 2.001])  # only small groups, all as big
    cases.append(np.r_[0.0, 0.001, 1.0, 1.001, 1.002, 2.0])  # the biggest of small groups
    for case in cases:
        for sigma_q in (1e-4, 0.01):
            sel = rng.permutation(case)
            got = support_range(sel, sigma_q, options)
            assert got == support_range_numpy(sel, sigma_q, options)


def test_compiled_step_scale_search_matches_the_numpy_reference_to_the_bit():
    rng = np.random.default_rng(23)
    for trial in range(12):
        n = int(rng.integers(20, 160))
        t = np.cumsum(rng.uniform(0.5, 1.5, n))
        tau = t - t[0]
        a = 0.3 * (1.0 - np.cos(np.linspace(0.0, np.pi, n))) + rng.normal(scale=0.003, size=n)
        ramp = np.linspace(-1.0, 1.0, n)
        sigmas = 10.0 ** rng.uniform(-3.5, -2.0, 7)
        rhos = rng.choice([0.0, 0.5, 0.9, 0.97], 7)
        smooth = trial % 3 == 2
        geom = np.geomspace(1e-3, 3.0, 8) if smooth else np.geomspace(3e-3, 1.0, 6)
        scale = np.maximum(float(np.ptp(a)), sigmas) / max(tau[-1], 1.0) ** (1.5 if smooth else 0.5)
        kw = {
            "sigmas": sigmas, "rhos": rhos, "scale": scale, "geom": geom,
            "log_geom": np.log(geom), "drift_scale": 0.002 * (trial % 2), "n_fixed": 2,
            "smooth": smooth, "pattern_steps": trial % 4,
        }  # fmt: skip
        got = along_track_search(a, tau, ramp, **kw)
        want = along_track_search_numpy(a, tau, ramp, **kw)
        np.testing.assert_array_equal(got[0], want[0])
        np.testing.assert_array_equal(got[1], want[1])


def test_compiled_beyond_support_matches_numpy():
    rng = np.random.default_rng(24)
    for trial in range(200):
        n = int(rng.integers(0, 200))
        q = rng.uniform(-4.0, 4.0, n)
        q[rng.random(n) < 0.05] = np.nan
        mid, inner = float(rng.uniform(-3.0, 3.0)), float(rng.uniform(-0.1, 2.0))
        periodic = trial % 2 == 1
        off = wrap_angle(q - mid) if periodic else q - mid
        want = np.flatnonzero((np.abs(off) > inner + 1e-9 * (abs(inner) + 1.0)) & np.isfinite(q))
        np.testing.assert_array_equal(beyond_support(q, mid, inner, periodic=periodic), want)


def test_pairwise_sum_is_numpys_sum_to_the_bit():
    rng = np.random.default_rng(21)
    for n in (*range(1, 300), 1000, 4099):
        x = rng.normal(size=n) * 10.0 ** rng.uniform(-3, 3)
        assert _pairwise_sum_jit(x, 0, n) == np.sum(x)
    x = rng.normal(size=500)
    assert _pairwise_sum_jit(x, 37, 300) == np.sum(x[37:337])


def test_compiled_traversed_support_matches_the_numpy_reference_to_the_bit():
    rng = np.random.default_rng(22)
    options = np.array([6.0, 10.0, 3.0, 0.05])
    for trial in range(300):
        n = int(rng.integers(1, 260))
        periodic = trial % 2 == 1
        q = np.cumsum(rng.normal(0.004, 0.01, n)) + rng.uniform(-3.5, 3.5)
        if periodic:
            q = np.angle(np.exp(1j * q))  # across ±π at times
        q[rng.random(n) < 0.05] = np.nan
        inlier = rng.random(n) < 0.9
        smooth = (rng.random(n) < 0.1) if trial % 3 else None
        sigma_q = float(10.0 ** rng.uniform(-4, -1))
        kw = {"periodic": periodic, "smooth": smooth}
        want = traversed_support_numpy(q, inlier, sigma_q, options=options, margin=3.0, **kw)
        assert traversed_support(q, inlier, sigma_q, **kw) == want
    # a range that, with its margins, wraps the whole circle clamps nothing
    whole = np.linspace(-np.pi, np.pi, 40, endpoint=False)
    assert traversed_support(whole, np.ones(40, dtype=bool), 0.05, periodic=True) is None
    assert traversed_support(whole, np.ones(40, dtype=bool), 0.01, periodic=True) is not None


def test_compiled_mixture_matches_the_scorer_ratio_and_em():
    rng = np.random.default_rng(13)
    e_p = np.abs(rng.normal(scale=0.005, size=120))
    e_p[::9] += 0.1
    for e_o in (None, np.abs(rng.normal(scale=0.02, size=120))):
        sc = Scorer(0.005, 0.02, with_ori=e_o is not None, penalty=10.0, em_iter=200, em_tol=1e-6)
        ratio = sc.ratio(e_p, e_o) * 0.3
        ll, gamma = sc.evaluate(ratio[None])
        got_ll, got_gamma, got_ratio = sc.mixture(e_p, e_o, 0.3)
        np.testing.assert_array_equal(got_ratio, ratio)
        assert got_gamma == gamma[0] and got_ll == ll[0]


def test_compiled_twist_alignment_matches_the_numpy_reference():
    rng = np.random.default_rng(14)
    tr = synthetic_trajectory("revolute", rng=rng, n=50, noise_pos=0.003, noise_ori=0.02)
    w = rng.uniform(0.0, 1.0, 50)
    axis = tr.axis
    u0 = np.cross(axis, np.cross(np.array([0.3, 0.2, 0.9]), axis))
    u0 /= np.linalg.norm(u0)
    r0 = quat_normalize(tr.quat_world[0] + np.array([0.05, -0.02, 0.03, 0.0]))
    kw = dict(center=tr.point, axis=axis, u0=u0, r0=r0, scale=3.0)
    got = twist_aligned_orientation(tr.p_world, tr.quat_world, w, **kw)
    want = twist_aligned_numpy(tr.p_world, tr.quat_world, w, **kw)
    np.testing.assert_allclose(got, want, atol=1e-12)
    # position and orientation now agree on the angle: aligning again turns nothing
    again = twist_aligned_orientation(tr.p_world, tr.quat_world, w, **{**kw, "r0": got})
    np.testing.assert_allclose(again, got, atol=1e-12)


def _unit_quats(rng, n):
    return quat_normalize(rng.normal(size=(n, 4)))


def test_compiled_orientation_errors_match_the_numpy_angles():
    rng = np.random.default_rng(21)
    quat = _unit_quats(rng, 60)
    r0 = np.vstack([_unit_quats(rng, 6), quat[:2], -quat[3:4]])  # equal and opposite: angle 0
    d = np.minimum(np.abs(r0 @ quat.T), 1.0)
    ref = 2.0 * np.arctan2(np.sqrt((1.0 - d) * (1.0 + d)), d)
    out = orientation_errors(r0, quat)
    assert out.shape == (9, 60)
    assert np.allclose(out, ref, rtol=1e-12, atol=1e-15)
    # the same angles as the relative rotation's, pose by pose
    rel = quat_angle(quat_multiply(quat_conjugate(r0[0]), quat))
    assert np.allclose(out[0], rel, atol=1e-7)
    assert out[6, 0] < 1e-7 and out[8, 3] < 1e-7


def test_compiled_relative_angle_matches_the_numpy_rotations():
    rng = np.random.default_rng(22)
    quat = _unit_quats(rng, 50)
    r = quat[4].copy()
    ref = quat_angle(quat_multiply(quat_conjugate(r), quat))
    out = relative_angle(quat, r)
    assert np.allclose(out, ref, rtol=1e-13, atol=1e-15)
    assert out[4] == 0.0 and np.all((out >= 0.0) & (out <= np.pi))


def test_compiled_point_errors_match_numpy_distances():
    rng = np.random.default_rng(23)
    p, c = rng.normal(size=(30, 3)), rng.normal(size=(4, 3))
    ref = np.linalg.norm(p[None] - c[:, None], axis=-1)
    assert np.allclose(point_errors(c, p), ref, rtol=1e-13, atol=1e-15)


@pytest.mark.parametrize("degree", [1, 3, 6])
def test_compiled_legendre_matches_numpy_polynomials(degree):
    s = np.linspace(-1.0, 1.0, 41)
    ref = np.column_stack(
        [np.polynomial.legendre.legval(s, np.eye(degree + 1)[k]) for k in range(1, degree + 1)]
    )
    out = legendre(s, degree)
    assert out.shape == (41, degree)
    assert np.allclose(out, ref, rtol=1e-12, atol=1e-13)


def test_compiled_perp_basis_is_orthonormal_and_takes_the_smallest_component():
    rng = np.random.default_rng(24)
    raw = [*rng.normal(size=(20, 3)), np.array([0.0, 0.0, 1.0]), np.array([1.0, 1.0, 0.0])]
    for d in (v / np.linalg.norm(v) for v in raw):
        b = perp_basis(d)
        frame = np.vstack([d, b])
        assert np.allclose(frame @ frame.T, np.eye(3), atol=1e-14)
        helper = np.eye(3)[int(np.argmin(np.abs(d)))]
        e1 = np.cross(d, helper)
        assert np.allclose(b[0], e1 / np.linalg.norm(e1), rtol=1e-14, atol=1e-15)
        assert np.allclose(b[1], np.cross(d, b[0]), rtol=1e-14, atol=1e-15)


def test_compiled_quat_mean_matches_the_numpy_eigenvector():
    rng = np.random.default_rng(25)
    base = _unit_quats(rng, 1)[0]
    quat = quat_normalize(base + 0.05 * rng.normal(size=(40, 4)))
    quat[::3] *= -1.0  # q and −q are the same rotation
    w = rng.uniform(0.0, 1.0, 40)
    out = quat_mean_jit(quat, w)
    assert np.allclose(out, quat_mean(quat, w), rtol=1e-12, atol=1e-14)
    assert out[3] >= 0.0 and abs(np.linalg.norm(out) - 1.0) < 1e-14


def test_compiled_principal_line_matches_the_numpy_scatter():
    rng = np.random.default_rng(26)
    p = np.outer(np.linspace(-1.0, 1.0, 30), [0.6, 0.0, 0.8]) + 0.01 * rng.normal(size=(30, 3))
    w = rng.uniform(0.2, 1.0, 30)
    mean, top, vec = principal_line(p, w)
    ref_mean = (w @ p) / w.sum()
    rel = p - ref_mean
    vals, vecs = np.linalg.eigh((rel * w[:, None]).T @ rel)
    assert np.allclose(mean, ref_mean, rtol=1e-13, atol=1e-15)
    assert np.isclose(top, vals[-1], rtol=1e-12)
    assert np.allclose(abs(vec @ vecs[:, -1]), 1.0, atol=1e-12)
    assert abs(abs(vec @ [0.6, 0.0, 0.8]) - 1.0) < 1e-3


@pytest.mark.parametrize("k", [1, 2, 3])
def test_compiled_smallest_k_matches_the_stable_argsort(k):
    rng = np.random.default_rng(27)
    r = rng.random((200, 37))
    r[0, :6] = [0.3, 0.1, 0.1, 0.1, 0.0, 0.1]  # ties: the earlier index first
    r[0, 6:] += 1.0
    ref = np.argsort(r, axis=1, kind="stable")[:, :k]
    out = smallest_k(r, k)
    assert out.dtype == np.int64
    assert np.array_equal(out, ref)
    assert np.array_equal(out[0], [4, 1, 2][:k])


def test_distinct_samples_are_distinct_and_follow_the_generator():
    a = distinct_samples(np.random.default_rng(3), 9, 500, 3)
    b = distinct_samples(np.random.default_rng(3), 9, 500, 3)
    assert np.array_equal(a, b)
    assert a.shape == (500, 3) and a.min() >= 0 and a.max() < 9
    assert np.all((a[:, 0] != a[:, 1]) & (a[:, 1] != a[:, 2]) & (a[:, 0] != a[:, 2]))
    # every index drawn, each about equally often (9 × 55 of the 1500 draws is 1/9 each)
    assert np.all(np.abs(np.bincount(a.ravel(), minlength=9) / a.size - 1 / 9) < 0.03)
    with pytest.raises(ValueError, match="1 <= k <= n"):
        distinct_samples(np.random.default_rng(3), 2, 5, 3)
