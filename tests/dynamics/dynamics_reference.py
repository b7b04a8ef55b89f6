"""Reference paths written out in Python, used only by the tests."""

import numpy as np


def inelastic_path(row, n, restitution, *, dt=1.0 / 30.0, substeps=8):
    """From ``row`` (L, U, F, p0, v0): a bounce keeps ``restitution`` of the speed."""
    lo, hi, f, p, v = row
    tau = dt / substeps
    out = np.empty(n)
    for t in range(n):
        out[t] = p
        for _ in range(substeps):
            p_new = p + v * tau
            speed = np.sqrt(max(v * v - 2.0 * f * abs(v) * tau, 0.0))
            direction = 1.0 if v >= 0.0 else -1.0
            if p_new > hi:
                p_new, direction, speed = hi - restitution * (p_new - hi), -1.0, speed * restitution
            elif p_new < lo:
                p_new, direction, speed = lo + restitution * (lo - p_new), 1.0, speed * restitution
            p, v = p_new, direction * speed
    return out
