"""Shared helpers: an analytic checker (spheres in a box) for fast, exact tests."""

import numpy as np
import pytest

from dofscout.motion import ConfigSpace, StateChecker


class SpheresChecker(StateChecker):
    """A point among spherical obstacles: the clearance is exact and analytic."""

    def __init__(self, centres, radii, lower, upper, *, margin=0.005, resolution=0.01):
        self.centres = np.asarray(centres, float)
        self.radii = np.asarray(radii, float)
        n = self.centres.shape[1]
        self.space = ConfigSpace(
            tuple(f"q{i}" for i in range(n)),
            np.asarray(lower, float),
            np.asarray(upper, float),
            np.full(n, resolution),
        )
        self.margin = margin

    def _all(self, q):
        return np.linalg.norm(self.centres - q, axis=1) - self.radii

    def clearance(self, q, cap):
        return float(min(self._all(q).min(), cap))

    def clearance_gradient(self, q, cap):
        d = self._all(q)
        i = int(np.argmin(d))
        if d[i] >= cap:
            return float(cap), np.zeros_like(q)
        away = q - self.centres[i]
        norm = np.linalg.norm(away)
        return float(d[i]), away / norm if norm > 0 else np.zeros_like(q)


@pytest.fixture
def spheres_checker():
    # A 2-D room with a big disc in the middle between start and goal.
    return SpheresChecker([[0.0, 0.0], [0.6, 0.7]], [0.5, 0.15], [-1.5, -1.5], [1.5, 1.5])


@pytest.fixture
def make_spheres():
    return SpheresChecker
