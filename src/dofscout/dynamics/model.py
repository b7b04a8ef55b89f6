"""The 1-D point-mass model of a joint: Coulomb friction and elastic limits.

Paper Eqs. 10–13, with the time step written out (the paper's Eq. 12 omits
it). Units: the joint coordinate ``q`` (and ``p``, ``L``, ``U``) is in rad for
a revolute joint and in m for a prismatic one; ``v`` in rad/s or m/s; ``dt``
in s; the friction ``F`` is a Coulomb deceleration in rad/s² or m/s².

One step from ``(p_t, v_t)``::

    p_{t+1} = p_t + v_t·dt
    v_{t+1} = d·sqrt(max(v_t² − 2·F·|v_t|·dt, 0))

so the kinetic energy drops by ``F`` times the distance travelled (the
original code's friction) and the joint stops after about ``|v0|/F`` seconds.
``dt`` here is the model step ``τ``; the functions below take the sample
interval and a number of ``substeps`` per sample (``τ = dt / substeps``):
when the joint stops within a few samples, one Euler step per sample
underestimates ``F`` by a factor of about ``1 − F·τ/|v0|``, and a few substeps
remove most of that bias. The limits are perfectly elastic (Eq. 13, ``d = −1`` at
a limit): a step that would carry ``p`` past ``U`` ends at ``2·U − p`` with the
velocity pointing inwards (likewise at ``L``), so the path never leaves
``[L, U]`` and the turning point is the limit itself rather than the limit
plus an overshoot of up to ``|v|·dt`` (the original code let ``p`` run past
the limit, which biases the limit estimate by centimetres at 30 Hz).

Optional viscous damping (a joint's ``damping`` over its inertia, a rate
``c`` in 1/s): after the Coulomb update each step multiplies the speed by
``exp(−c·τ)``, so that ``dv/dt = −F·sign(v) − c·v`` to first order in ``τ``.
A damped joint's speed falls geometrically, not linearly; ``c = 0`` (the
default everywhere) multiplies by exactly 1 and gives the undamped model to
the last bit.

Optional restitution at the limits (a coefficient ``e`` in (0, 1]): a step
that would carry ``p`` past ``U`` ends at ``U − e·(p − U)`` and keeps ``e``
times its speed (likewise at ``L``), so each bounce loses ``1 − e²`` of the
kinetic energy, as a simulator's soft limits do (MuJoCo's ``solref`` and
``solimp``: the built scenes' doors keep 91-97 % of the speed). ``e = 1``
(the default everywhere) is the elastic Eq. 13 to the last bit.

Everything is compiled with numba and vectorised over parameter sets: a row
of the parameter array is one hypothesis ``(L, U, F, p0, v0)``, the first three
in the order of :data:`dofscout.observation.THETA_NAMES`.
"""

import numba as nb
import numpy as np
from numpy.typing import NDArray

from dofscout.errors import ConfigError

__all__ = [
    "BOUNCE_KINDS",
    "LANES",
    "advance_step",
    "at_rest",
    "lane_width",
    "bounce_kinds",
    "decay_factor",
    "lane_paths",
    "load_lanes",
    "log_likelihood",
    "log_likelihood_parts",
    "restitution_value",
    "simulate",
    "simulate_one",
    "sse_kernel",
    "step_flagged",
    "step_lanes",
    "stop_order",
]

#: Names of the kinds of bounce, indexed by :func:`bounce_kinds`' code.
BOUNCE_KINDS: tuple[str, ...] = ("none", "lower", "upper", "both")

#: Paths a compiled kernel advances side by side (:func:`step_lanes`).
LANES = 32

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.intp]


@nb.njit(cache=True, inline="always")
def step_flagged(  # noqa: PLR0913, PLR0917  # a compiled kernel: scalars are cheaper than a packed tuple
    p: float, v: float, f: float, lo: float, hi: float, dt: float, decay: float, rest: float
) -> tuple[float, float, int]:
    """One Euler step with Coulomb friction, viscous decay and reflection at the limits.

    ``decay`` is the viscous factor of one step, ``exp(−c·dt)`` (1 undamped:
    then the step is the undamped one to the last bit); ``rest`` the
    restitution coefficient ``e`` of the limits (1 elastic, to the last bit:
    a step past ``U`` ends at ``U − e·(p − U)`` with ``e`` times the speed).

    Returns ``(p, v, bounced)``: ``bounced`` has bit 0 set if the step
    reflected off the lower limit, bit 1 if off the upper one.
    """
    p_new = p + v * dt
    speed2 = v * v - 2.0 * f * abs(v) * dt
    speed = (np.sqrt(speed2) if speed2 > 0.0 else 0.0) * decay
    direction = 1.0 if v >= 0.0 else -1.0
    bounced = 0
    # A path that leaves [lo, hi] is folded back in; the loop covers the rare
    # step longer than the whole range (a huge velocity or a tiny range).
    for _ in range(8):
        if p_new > hi:
            p_new = 2.0 * hi - p_new if rest == 1.0 else hi - rest * (p_new - hi)
            speed *= rest
            direction = -1.0
            bounced |= 2
        elif p_new < lo:
            p_new = 2.0 * lo - p_new if rest == 1.0 else lo + rest * (lo - p_new)
            speed *= rest
            direction = 1.0
            bounced |= 1
        else:
            break
    p_new = min(max(p_new, lo), hi)
    return p_new, direction * speed, bounced


@nb.njit(cache=True, inline="always")
def _lanes_pass(  # noqa: PLR0913, PLR0917  # a compiled kernel: one array per lane field
    p: FloatArray,
    v: FloatArray,
    f: FloatArray,
    lo: FloatArray,
    hi: FloatArray,
    kind: IntArray,
    p_old: FloatArray,
    v_old: FloatArray,
    tau: float,
    decay: float,
    damped: bool,
    rest: float,
    elastic: bool,
) -> bool:
    """The branch-free pass of :func:`step_lanes`; whether a lane needs the one-path step."""
    redo = False
    for b in range(p.shape[0]):
        pb, vb, low, high = p[b], v[b], lo[b], hi[b]
        p_new = pb + vb * tau
        speed2 = vb * vb - 2.0 * f[b] * abs(vb) * tau
        speed = np.sqrt(speed2) if speed2 > 0.0 else 0.0
        if damped:
            speed *= decay
        up = p_new > high
        if elastic:
            p_new = 2.0 * high - p_new if up else p_new
            down = (not up) and p_new < low
            p_new = 2.0 * low - p_new if down else p_new
        else:
            p_new = high - rest * (p_new - high) if up else p_new
            down = (not up) and p_new < low
            p_new = low + rest * (low - p_new) if down else p_new
            speed *= rest if (up or down) else 1.0
        direction = -1.0 if up else (1.0 if down else (1.0 if vb >= 0.0 else -1.0))
        kind[b] |= (2 if up else 0) | (1 if down else 0)
        redo |= (p_new > high) | (p_new < low)
        p_old[b], v_old[b] = pb, vb
        p[b] = min(max(p_new, low), high)
        v[b] = direction * speed
    return redo


@nb.njit(cache=True, inline="always")
def step_lanes(  # noqa: PLR0913, PLR0917  # a compiled kernel: one array per lane field
    p: FloatArray,
    v: FloatArray,
    f: FloatArray,
    lo: FloatArray,
    hi: FloatArray,
    kind: IntArray,
    p_old: FloatArray,
    v_old: FloatArray,
    tau: float,
    decay: float,
    rest: float,
) -> None:
    """:func:`step_flagged` on every lane of ``p, v`` (shape (LANES,)) in place; bits into ``kind``.

    One path is a chain of dependent steps whose latency bounds it; written
    without branches, the lanes' steps become SIMD instructions, which is
    several times faster. The branch-free pass folds a path back once; the
    rare step that leaves the range even then (longer than twice the range)
    sends every lane through :func:`step_flagged` again from ``p_old,
    v_old``, so the results are the scalar kernel's to the last bit.
    """
    # Undamped, the pass without the decay: the multiply in the chain of
    # dependent steps cost 5-10 % of the kernel's time.
    # Elastic limits, likewise: the old arithmetic to the last bit.
    damped, elastic = decay != 1.0, rest == 1.0
    if not damped and elastic:
        redo = _lanes_pass(p, v, f, lo, hi, kind, p_old, v_old, tau, 1.0, False, 1.0, True)
    elif elastic:
        redo = _lanes_pass(p, v, f, lo, hi, kind, p_old, v_old, tau, decay, True, 1.0, True)
    else:
        redo = _lanes_pass(p, v, f, lo, hi, kind, p_old, v_old, tau, decay, damped, rest, False)
    if redo:
        for b in range(p.shape[0]):
            p[b], v[b], bounced = step_flagged(
                p_old[b], v_old[b], f[b], lo[b], hi[b], tau, decay, rest
            )
            kind[b] |= bounced


@nb.njit(cache=True, inline="always")
def _step(  # noqa: PLR0913, PLR0917  # see step_flagged
    p: float, v: float, f: float, lo: float, hi: float, dt: float, decay: float, rest: float
) -> tuple[float, float]:
    """One Euler step with Coulomb friction, viscous decay and reflection at the limits."""
    p_new, v_new, _ = step_flagged(p, v, f, lo, hi, dt, decay, rest)
    return p_new, v_new


@nb.njit(cache=True, inline="always")
def advance_step(  # noqa: PLR0913, PLR0917  # see _step
    p: float,
    v: float,
    f: float,
    lo: float,
    hi: float,
    tau: float,
    substeps: int,
    decay: float,
    rest: float,
) -> tuple[float, float]:
    """``substeps`` steps of length ``tau``: from one sample to the next."""
    for _ in range(substeps):
        p, v = _step(p, v, f, lo, hi, tau, decay, rest)
    return p, v


@nb.njit(cache=True, inline="always")
def _sse_kind(  # noqa: PLR0913, PLR0917  # see _step
    obs: FloatArray,
    p: float,
    v: float,
    f: float,
    lo: float,
    hi: float,
    tau: float,
    substeps: int,
    decay: float,
    rest: float,
) -> tuple[float, int, int]:
    """Squared residuals of the observed samples along one path, their count, its kind of bounce.

    The kind is that of :func:`bounce_kinds`: the limits reflected off before
    the last sample.
    """
    sse = 0.0
    count = 0
    kind = 0
    n = obs.shape[0]
    for t in range(n):
        o = obs[t]
        # NaN marks a missing sample; the path is still simulated through it.
        if not np.isnan(o):
            r = o - p
            sse += r * r
            count += 1
        if t < n - 1:
            for _ in range(substeps):
                p, v, bounced = step_flagged(p, v, f, lo, hi, tau, decay, rest)
                kind |= bounced
    return sse, count, kind


@nb.njit(cache=True, inline="always")
def sse_kernel(  # noqa: PLR0913, PLR0917  # see _step
    obs: FloatArray,
    p: float,
    v: float,
    f: float,
    lo: float,
    hi: float,
    tau: float,
    substeps: int,
    decay: float,
    rest: float,
) -> tuple[float, int]:
    """Squared residuals of the observed samples along one simulated path, and their count."""
    sse, count, _ = _sse_kind(obs, p, v, f, lo, hi, tau, substeps, decay, rest)
    return sse, count


@nb.njit(cache=True, inline="always")
def load_lanes(  # noqa: PLR0913, PLR0917  # a compiled kernel: one array per lane field
    params: FloatArray,
    rows: IntArray,
    p: FloatArray,
    v: FloatArray,
    f: FloatArray,
    lo: FloatArray,
    hi: FloatArray,
    kind: IntArray,
) -> None:
    """Start lane ``b`` at row ``rows[b]`` of ``params`` (L, U, F, p0, v0, ...); kinds cleared."""
    for b in range(rows.shape[0]):
        i = rows[b]
        lo[b], hi[b], f[b], p[b], v[b] = (
            params[i, 0], params[i, 1], params[i, 2], params[i, 3], params[i, 4]
        )  # fmt: skip
        kind[b] = 0


@nb.njit(cache=True, inline="always")
def _block_rows(start: int, order: IntArray, rows: IntArray) -> int:
    """``order[start], order[start + 1], …`` into ``rows``, the last repeated; how many are real."""
    m = order.shape[0]
    for b in range(rows.shape[0]):
        rows[b] = order[min(start + b, m - 1)]
    return int(min(rows.shape[0], m - start))


@nb.njit(cache=True, inline="always")
def lane_width(real: int) -> int:
    """Lanes a block of ``real`` rows advances: all LANES, or a partial block's rows to 4.

    A block of a few rows (a line search, a stencil's last points, a single
    row) then costs about what its rows do, not LANES paths' worth (four
    doubles make one AVX2 vector).
    """
    return LANES if real >= LANES else max(4, (real + 3) // 4 * 4)


@nb.njit(cache=True)
def stop_order(params: FloatArray, idx: IntArray) -> IntArray:
    """The rows ``idx`` of ``params`` (L, U, F, p0, v0, ...) by when their paths come to rest.

    A path stops after about ``|v0| / F`` (friction takes ``F·τ`` of the
    speed each step; a bounce keeps it): in this order the LANES paths a
    kernel advances together stop at nearly the same time, so the whole
    block comes to rest early (:func:`at_rest`). A single block is kept as
    it is.
    """
    m = idx.shape[0]
    if m <= LANES:
        return idx.copy()
    key = np.empty(m)
    for a in range(m):
        i = idx[a]
        f = params[i, 2]
        key[a] = abs(params[i, 4]) / f if f > 0.0 else np.inf
    return idx[np.argsort(key, kind="mergesort")]


@nb.njit(cache=True, inline="always")
def at_rest(v: FloatArray) -> bool:
    """Whether every lane's velocity is exactly 0.

    A path at rest stays there to the last bit (a step from ``v = 0`` moves
    by ``0·τ`` and keeps the speed 0), so a block of such lanes needs no
    more steps: the rest of its samples are its current positions.
    """
    still = True
    for b in range(v.shape[0]):
        still &= v[b] == 0.0
    return still


@nb.njit(cache=True)
def lane_paths(  # noqa: PLR0912, PLR0913, PLR0917  # a compiled kernel: flat arguments, one loop
    params: FloatArray,
    obs: FloatArray,
    n: int,
    tau: float,
    substeps: int,
    what: int,
    decay: float,
    rest: float,
) -> tuple[FloatArray, FloatArray, IntArray]:
    """Every row's path, its kind of bounce and, by ``what``, more of it.

    ``decay`` is the viscous factor of one model step and ``rest`` the
    limits' restitution (see :func:`step_flagged`).

    Returns:
        ``(samples, values, kinds)``: ``samples`` shape (m, n) for ``what``
        0 (else (0, n)); ``values`` shape (m, 2): for ``what`` 1 the SSE
        against ``obs`` in column 0, for 3 the (min, max) over the samples;
        ``kinds`` shape (m,), the codes of :func:`bounce_kinds`.
    """
    m = params.shape[0]
    path = np.empty((m, n) if what == 0 else (0, n))
    # A block's samples go to a (n, LANES) buffer first: contiguous stores.
    block = np.empty((n if what == 0 else 0, LANES))
    values = np.zeros((m, 2))
    kinds = np.zeros(m, dtype=np.intp)
    buf = np.empty((11, LANES))
    kind_all = np.empty(LANES, dtype=np.intp)
    rows_all = np.empty(LANES, dtype=np.intp)
    order = stop_order(params, np.arange(m))
    for start in range(0, m, LANES):
        w = lane_width(min(LANES, m - start))
        p, v, f, lo, hi = buf[0, :w], buf[1, :w], buf[2, :w], buf[3, :w], buf[4, :w]
        p_old, v_old, acc, low, high = buf[5, :w], buf[6, :w], buf[7, :w], buf[8, :w], buf[9, :w]
        kind, rows = kind_all[:w], rows_all[:w]
        real = _block_rows(start, order, rows)
        load_lanes(params, rows, p, v, f, lo, hi, kind)
        acc[:] = 0.0
        low[:] = p
        high[:] = p
        moving = True
        for t in range(n):
            if what == 0:
                block[t, :w] = p
            elif what == 3:
                for b in range(w):
                    low[b] = min(low[b], p[b])
                    high[b] = max(high[b], p[b])
            elif what == 1:
                o = obs[t]
                # NaN marks a missing sample; the path is still simulated through it.
                if not np.isnan(o):
                    for b in range(w):
                        r = o - p[b]
                        acc[b] += r * r
            if t < n - 1 and moving:
                for _ in range(substeps):
                    step_lanes(p, v, f, lo, hi, kind, p_old, v_old, tau, decay, rest)
                moving = not at_rest(v)
        for b in range(real):
            i = rows[b]
            kinds[i] = kind[b]
            if what == 0:
                path[i] = block[:, b]
            elif what == 1:
                values[i, 0] = acc[b]
            elif what == 3:
                values[i, 0], values[i, 1] = low[b], high[b]
    return path, values, kinds


@nb.njit(cache=True)
def _log_likelihood(  # noqa: PLR0913, PLR0917  # a compiled kernel: flat arguments
    params: FloatArray, obs: FloatArray, dt: float, substeps: int, damping: float, rest: float
) -> tuple[FloatArray, FloatArray, IntArray]:
    tau = dt / substeps
    decay = np.exp(-damping * tau)
    _, values, kinds = lane_paths(params, obs, obs.shape[0], tau, substeps, 1, decay, rest)
    sse = values[:, 0].copy()
    count = 0
    for t in range(obs.shape[0]):
        if not np.isnan(obs[t]):
            count += 1
    half_log_2pi = 0.5 * np.log(2.0 * np.pi)
    out = np.empty(params.shape[0])
    for i in range(params.shape[0]):
        sigma = params[i, 5]
        out[i] = -0.5 * sse[i] / (sigma * sigma) - count * (np.log(sigma) + half_log_2pi)
    return out, sse, kinds


def decay_factor(damping: float, tau: float) -> float:
    """The viscous factor of one model step ``τ`` [s]: ``exp(−c·τ)`` for a damping rate ``c`` [1/s].

    Exactly 1.0 for ``c = 0``, so an undamped path is the same to the last bit.
    """
    c = float(damping)
    if not (np.isfinite(c) and c >= 0.0):
        raise ConfigError(f"damping: must be a finite rate >= 0 [1/s], got {damping!r}")
    return float(np.exp(-c * float(tau)))


def restitution_value(restitution: float) -> float:
    """The limits' restitution coefficient ``e``, checked: in (0, 1], 1 elastic."""
    e = float(restitution)
    if not (np.isfinite(e) and 0.0 < e <= 1.0):
        raise ConfigError(
            f"restitution: must be a coefficient in (0, 1] (1 elastic), got {restitution!r}"
        )
    return e


def simulate(  # noqa: PLR0913  # the series' timing and the model's two optional effects
    params: FloatArray,
    n: int,
    dt: float,
    *,
    substeps: int = 1,
    damping: float = 0.0,
    restitution: float = 1.0,
) -> FloatArray:
    """Simulate many parameter sets at once.

    Args:
        params: shape (m, 5) or more columns, rows ``(L, U, F, p0, v0, ...)``:
            limits ``L <= p0 <= U`` [rad or m], Coulomb deceleration
            ``F >= 0`` [rad/s² or m/s²], initial position [rad or m], initial
            velocity [rad/s or m/s]; extra columns are ignored.
        n: number of samples, the first being ``p0``.
        dt: sample interval [s].
        substeps: model steps per sample; the step is ``τ = dt / substeps``.
        damping: viscous damping rate ``c`` [1/s] (damping over inertia):
            besides the Coulomb deceleration the speed decays as
            ``exp(−c·t)``; 0, the paper's model, by default.
        restitution: the limits' restitution coefficient ``e`` in (0, 1]: a
            bounce keeps ``e`` times the speed (and of the overshoot); 1,
            the paper's elastic limits, by default.

    Returns:
        shape (m, n), positions at ``t = 0, dt, …, (n−1)·dt`` [rad or m].
    """
    arr = np.ascontiguousarray(params, dtype=np.float64)
    k = max(int(substeps), 1)
    tau = float(dt) / k
    decay, rest = decay_factor(damping, tau), restitution_value(restitution)
    return np.asarray(lane_paths(arr, np.empty(0), int(n), tau, k, 0, decay, rest)[0])


def simulate_one(
    lower: float,
    upper: float,
    friction: float,
    *,
    p0: float,
    v0: float,
    n: int,
    dt: float,
    substeps: int = 1,
    damping: float = 0.0,
    restitution: float = 1.0,
) -> FloatArray:
    """Simulate one parameter set; shape (n,) [rad or m]. See :func:`simulate`."""
    row = np.array([[lower, upper, friction, p0, v0]], dtype=np.float64)
    return np.asarray(
        simulate(row, n, dt, substeps=substeps, damping=damping, restitution=restitution)[0]
    )


def log_likelihood(  # noqa: PLR0913  # the series' timing and the model's two optional effects
    params: FloatArray,
    obs: FloatArray,
    dt: float,
    *,
    substeps: int = 1,
    damping: float = 0.0,
    restitution: float = 1.0,
) -> FloatArray:
    """Gaussian log-likelihood of a series under many parameter sets (Eq. 10).

    Args:
        params: shape (m, 6), rows ``(L, U, F, p0, v0, sigma)`` as in
            :func:`simulate` plus the observation noise sd ``sigma > 0``
            [rad or m].
        obs: shape (n,), observed positions [rad or m]; NaN entries are
            missing samples and add nothing.
        dt: sample interval [s].
        substeps: model steps per sample, as in :func:`simulate`.
        damping: viscous damping rate [1/s], as in :func:`simulate`.
        restitution: the limits' restitution coefficient, as in :func:`simulate`.

    Returns:
        shape (m,), ``log p(obs | params)`` [nats].
    """
    return log_likelihood_parts(
        params, obs, dt, substeps=substeps, damping=damping, restitution=restitution
    )[0]


def log_likelihood_parts(  # noqa: PLR0913  # the series' timing and the model's two optional effects
    params: FloatArray,
    obs: FloatArray,
    dt: float,
    *,
    substeps: int = 1,
    damping: float = 0.0,
    restitution: float = 1.0,
) -> tuple[FloatArray, FloatArray, NDArray[np.intp]]:
    """:func:`log_likelihood`, each path's squared residuals and its kind, from one pass.

    Returns:
        ``(log_lik, sse, kinds)``, each shape (m,): [nats], the sum of
        squared residuals over the observed samples, and the codes of
        :func:`bounce_kinds`.
    """
    arr = np.ascontiguousarray(params, dtype=np.float64)
    o = np.ascontiguousarray(obs, dtype=np.float64)
    decay_factor(damping, 1.0)  # validates
    rest = restitution_value(restitution)
    ll, sse, kinds = _log_likelihood(arr, o, float(dt), max(int(substeps), 1), float(damping), rest)
    return np.asarray(ll), np.asarray(sse), np.asarray(kinds)


def bounce_kinds(  # noqa: PLR0913  # the series' timing and the model's two optional effects
    params: FloatArray,
    n: int,
    dt: float,
    *,
    substeps: int = 1,
    damping: float = 0.0,
    restitution: float = 1.0,
) -> NDArray[np.intp]:
    """Which limits each path reflects off over its ``n`` samples.

    Args:
        params: shape (m, 5) or more columns, rows ``(L, U, F, p0, v0, ...)``
            as in :func:`simulate`.
        n: number of samples; the steps after the last one do not count.
        dt: sample interval [s].
        substeps: model steps per sample.
        damping: viscous damping rate [1/s], as in :func:`simulate`.
        restitution: the limits' restitution coefficient, as in :func:`simulate`.

    Returns:
        shape (m,), codes into :data:`BOUNCE_KINDS`: 0 none, 1 the lower limit
        only, 2 the upper only, 3 both. A path reflects off ``U`` exactly when
        the same path without ``U`` would pass it (the two agree until then).
    """
    arr = np.ascontiguousarray(params, dtype=np.float64)
    k = max(int(substeps), 1)
    tau = float(dt) / k
    decay, rest = decay_factor(damping, tau), restitution_value(restitution)
    return np.asarray(lane_paths(arr, np.empty(0), int(n), tau, k, 2, decay, rest)[2])
