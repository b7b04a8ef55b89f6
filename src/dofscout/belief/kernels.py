"""Compiled kernels for the hot paths: every object's entropy, and Eq. 8.

The NumPy functions in :mod:`dofscout.belief.entropy` are the reference (and
return each term); these numba kernels compute the same totals in one pass
over the objects without temporaries, which is what a strategy scoring
10,000 objects per decision needs. Tests check both agree.
"""

import math
from typing import Any

import numba
import numpy as np
from numpy.typing import NDArray

from dofscout.belief.entropy import (
    MIXTURE_N_RHO,
    MIXTURE_N_W,
    MIXTURE_RHO_MAX,
    MIXTURE_RHO_MIN,
    mixture_table,
)

__all__ = ["MEASURE_CODES", "eig_kernel", "entropy_kernel"]

FloatArray = NDArray[np.float64]
MEASURE_CODES = {"paper": 0, "chain": 1}
_HALF_LOG_2PI_E = 0.5 * np.log(2.0 * np.pi * np.e)
_DRHO = (MIXTURE_RHO_MAX - MIXTURE_RHO_MIN) / (MIXTURE_N_RHO - 1)

_jit: Any = numba.njit(cache=True, fastmath=False, nogil=True)


@_jit
def _xlogx(p: float) -> float:
    return p * np.log(p) if p > 0.0 else 0.0


@_jit
def _nil_mix(w: float, sigma: float, sigma_nil: float, table: FloatArray) -> float:
    rho = np.log(sigma / sigma_nil)
    rho_c = min(max(rho, MIXTURE_RHO_MIN), MIXTURE_RHO_MAX)
    u = np.arccos(min(max(1.0 - 2.0 * w, -1.0), 1.0)) / np.pi * (MIXTURE_N_W - 1)
    i = min(max(int(np.floor(u)), 0), MIXTURE_N_W - 2)
    fu = u - i
    r = (rho_c - MIXTURE_RHO_MIN) / _DRHO
    j = min(max(int(np.floor(r)), 0), MIXTURE_N_RHO - 2)
    fr = r - j
    g = (
        (1 - fu) * (1 - fr) * table[i, j]
        + fu * (1 - fr) * table[i + 1, j]
        + (1 - fu) * fr * table[i, j + 1]
        + fu * fr * table[i + 1, j + 1]
    )
    return np.log(sigma_nil) + g + w * (rho - rho_c)


@_jit
def _ndtr(x: float) -> float:
    return 0.5 * (1.0 + math.erf(x / np.sqrt(2.0)))


@_jit
def _quantized(sigma: float, delta: float) -> float:
    r = sigma / delta
    if r >= 8.0:
        return _HALF_LOG_2PI_E + np.log(r) + 1.0 / (24.0 * r * r)
    r = max(r, 1e-12)
    h = 0.0
    for k in range(-70, 71):
        p = _ndtr((k + 0.5) / r) - _ndtr((k - 0.5) / r)
        h -= _xlogx(min(max(p, 0.0), 1.0))
    return max(h, 0.0)


@_jit
def _entropy(
    ps: float,
    pr: float,
    sd: FloatArray,
    measure: int,
    sigma_nil: float,
    delta: FloatArray,
    table: FloatArray,
) -> float:
    """One object's entropy; sd has shape (2, 3)."""
    pm = 1.0 - ps
    h = -_xlogx(ps) - _xlogx(pm)
    w = (pm * pr, pm * (1.0 - pr))
    if measure == 0:
        h += pm * (-_xlogx(ps) - _xlogx(w[0]) - _xlogx(w[1]))
        for k in range(2):
            for d in range(3):
                h += w[k] * _nil_mix(w[k], sd[k, d], sigma_nil, table)
    else:
        h += pm * (-_xlogx(pr) - _xlogx(1.0 - pr))
        for k in range(2):
            for d in range(3):
                h += w[k] * _quantized(sd[k, d], delta[d])
    return h


@_jit
def _entropies(oc, jc, sd, measure, sigma_nil, delta, table):
    n = oc.shape[0]
    out = np.empty(n)
    for i in range(n):
        ps = oc[i, 0] / (oc[i, 0] + oc[i, 1])
        pr = jc[i, 0] / (jc[i, 0] + jc[i, 1])
        out[i] = _entropy(ps, pr, sd[i], measure, sigma_nil, delta, table)
    return out


@_jit
def _posterior_diag(cov, meas):
    """diag(Σ − Σ(Σ + R)⁻¹Σ) for 3×3 matrices, by an explicit inverse."""
    s = cov + meas
    a, b, c = s[0, 0], s[0, 1], s[0, 2]
    d, e, f = s[1, 0], s[1, 1], s[1, 2]
    g, h, k = s[2, 0], s[2, 1], s[2, 2]
    det = a * (e * k - f * h) - b * (d * k - f * g) + c * (d * h - e * g)
    inv = np.empty((3, 3))
    inv[0, 0], inv[0, 1], inv[0, 2] = e * k - f * h, c * h - b * k, b * f - c * e
    inv[1, 0], inv[1, 1], inv[1, 2] = f * g - d * k, a * k - c * g, c * d - a * f
    inv[2, 0], inv[2, 1], inv[2, 2] = d * h - e * g, b * g - a * h, a * e - b * d
    out = np.empty(3)
    for r in range(3):
        acc = 0.0
        for p in range(3):
            for q in range(3):
                acc += cov[r, p] * inv[p, q] * cov[q, r]
        out[r] = max(cov[r, r] - acc / det, 1e-300)
    return out


@_jit
def _discrete(ps: float, pr: float, measure: int) -> tuple[float, float, float]:
    """H(O) + P(movable)·H(J) and the weights P(J = revolute), P(J = prismatic)."""
    pm = 1.0 - ps
    w0, w1 = pm * pr, pm * (1.0 - pr)
    h = -_xlogx(ps) - _xlogx(pm)
    if measure == 0:
        h += pm * (-_xlogx(ps) - _xlogx(w0) - _xlogx(w1))
    else:
        h += pm * (-_xlogx(pr) - _xlogx(1.0 - pr))
    return h, w0, w1


@_jit
def _w_coord(w: float) -> tuple[int, float]:
    u = np.arccos(min(max(1.0 - 2.0 * w, -1.0), 1.0)) / np.pi * (MIXTURE_N_W - 1)
    i = min(max(int(np.floor(u)), 0), MIXTURE_N_W - 2)
    return i, u - i


@_jit
def _rho_coord(sigma: float, sigma_nil: float) -> tuple[int, float, float]:
    rho = np.log(sigma / sigma_nil)
    rho_c = min(max(rho, MIXTURE_RHO_MIN), MIXTURE_RHO_MAX)
    r = (rho_c - MIXTURE_RHO_MIN) / _DRHO
    j = min(max(int(np.floor(r)), 0), MIXTURE_N_RHO - 2)
    return j, r - j, rho - rho_c


@_jit
def _paper_theta(w, wi, wf, rj, rf, rx, log_nil, table):  # noqa: ANN001
    """w·Σ_d entropy of the nil mixture, from precomputed grid coordinates."""
    acc = 0.0
    for d in range(3):
        j, fr = rj[d], rf[d]
        g = (
            (1 - wf) * (1 - fr) * table[wi, j]
            + wf * (1 - fr) * table[wi + 1, j]
            + (1 - wf) * fr * table[wi, j + 1]
            + wf * fr * table[wi + 1, j + 1]
        )
        acc += log_nil + g + w * rx[d]
    return w * acc


@_jit
def _eig_range(out, lo, hi, oc, jc, cov, meas, noise, measure, sigma_nil, delta, table):  # noqa: PLR0912 — one pass, branches inline
    """Eq. 8 for objects lo..hi-1 into ``out``; terms computed once per object.

    Per object the four beliefs (now, and after each outcome) share most of
    their terms: θ_k's sds change only after a movable-k outcome, and the
    nil-mixture weights only through the counts.
    """
    log_nil = np.log(sigma_nil)
    # [state, k, d]: state 0 = now, 1 = after a measurement of joint k.
    rj = np.empty((2, 2, 3), dtype=np.int64)
    rf = np.empty((2, 2, 3))
    rx = np.empty((2, 2, 3))
    q = np.empty((2, 2))
    for i in range(lo, hi):
        for k in range(2):
            post = _posterior_diag(cov[i, k], meas[k])
            q[0, k] = 0.0
            q[1, k] = 0.0
            for d in range(3):
                sd_now = np.sqrt(cov[i, k, d, d])
                sd_post = np.sqrt(post[d])
                if measure == 0:
                    rj[0, k, d], rf[0, k, d], rx[0, k, d] = _rho_coord(sd_now, sigma_nil)
                    rj[1, k, d], rf[1, k, d], rx[1, k, d] = _rho_coord(sd_post, sigma_nil)
                else:
                    q[0, k] += _quantized(sd_now, delta[d])
                    q[1, k] += _quantized(sd_post, delta[d])
        tot_o = oc[i, 0] + oc[i, 1]
        tot_j = jc[i, 0] + jc[i, 1]
        ps = oc[i, 0] / tot_o
        pr = jc[i, 0] / tot_j
        p_out = (
            (1.0 - noise) * ps + noise / 3.0,
            (1.0 - noise) * (1.0 - ps) * pr + noise / 3.0,
            (1.0 - noise) * (1.0 - ps) * (1.0 - pr) + noise / 3.0,
        )
        h0 = 0.0
        expected = 0.0
        # belief 0: now; 1: after static; 2: after movable+revolute; 3: +prismatic
        for b in range(4):
            if b == 0:
                ps_b, pr_b, measured = ps, pr, -1
            elif b == 1:
                ps_b, pr_b, measured = (oc[i, 0] + 1.0) / (tot_o + 1.0), pr, -1
            else:
                measured = b - 2
                ps_b = oc[i, 0] / (tot_o + 1.0)
                pr_b = (jc[i, 0] + (1.0 if measured == 0 else 0.0)) / (tot_j + 1.0)
            h, w0, w1 = _discrete(ps_b, pr_b, measure)
            for k in range(2):
                w = w0 if k == 0 else w1
                state = 1 if k == measured else 0
                if measure == 0:
                    wi, wf = _w_coord(w)
                    h += _paper_theta(
                        w, wi, wf, rj[state, k], rf[state, k], rx[state, k], log_nil, table
                    )
                else:
                    h += w * q[state, k]
            if b == 0:
                h0 = h
            else:
                expected += p_out[b - 1] * h
        out[i] = h0 - expected


@_jit
def _eig(oc, jc, cov, meas, noise, measure, sigma_nil, delta, table):
    out = np.empty(oc.shape[0])
    _eig_range(out, 0, oc.shape[0], oc, jc, cov, meas, noise, measure, sigma_nil, delta, table)
    return out


@numba.njit(cache=True, nogil=True, parallel=True)
def _eig_parallel(oc, jc, cov, meas, noise, measure, sigma_nil, delta, table, chunk):
    n = oc.shape[0]
    out = np.empty(n)
    for c in numba.prange((n + chunk - 1) // chunk):
        lo = c * chunk
        hi = min(n, lo + chunk)
        _eig_range(out, lo, hi, oc, jc, cov, meas, noise, measure, sigma_nil, delta, table)
    return out


#: From this many objects on, Eq. 8 is split over numba's threads in chunks
#: (a sweep's process pool scores a few dozen objects and stays serial).
PARALLEL_MIN_OBJECTS = 4096
_CHUNK = 1024


def entropy_kernel(
    object_counts: FloatArray,
    joint_counts: FloatArray,
    theta_sd: FloatArray,
    *,
    measure: str,
    sigma_nil: float,
    delta: FloatArray,
) -> FloatArray:
    """Shape (n,), the totals of :func:`dofscout.belief.entropy.hybrid_entropy`."""
    table, _ = mixture_table()
    result: FloatArray = _entropies(
        object_counts, joint_counts, theta_sd, MEASURE_CODES[measure], sigma_nil, delta, table
    )
    return result


def eig_kernel(
    object_counts: FloatArray,
    joint_counts: FloatArray,
    theta_cov: FloatArray,
    meas_cov: FloatArray,
    noise: float,
    *,
    measure: str,
    sigma_nil: float,
    delta: FloatArray,
) -> FloatArray:
    """Shape (n,), Eq. 8 per object, as :func:`expected_change_of_entropy` defines it."""
    table, _ = mixture_table()
    args = (
        object_counts, joint_counts, theta_cov, meas_cov, noise, MEASURE_CODES[measure],
        sigma_nil, delta, table,
    )  # fmt: skip
    if object_counts.shape[0] >= PARALLEL_MIN_OBJECTS and numba.get_num_threads() > 1:
        result: FloatArray = _eig_parallel(*args, _CHUNK)
    else:
        result = _eig(*args)
    return result
