"""Bidirectional RRT (OMPL's RRT-Connect) in a configuration space, and shortcutting.

OMPL samples with its own generator, seeded once per process
(:func:`seed_ompl`); the seed comes from the caller's ``numpy`` generator, so a
fresh process with the same seed repeats itself. Shortcutting is ours and
draws from the generator it is given.
"""

import time

import numpy as np
from numpy.typing import NDArray

from dofscout.errors import PlanningError
from dofscout.motion.space import StateChecker, path_length

__all__ = ["rrt_connect", "seed_ompl", "shortcut"]

FloatArray = NDArray[np.float64]
_SEEDED = False


def seed_ompl(rng: np.random.Generator) -> None:
    """Seed OMPL's process-wide generator from ``rng``; later calls do nothing.

    OMPL accepts a seed only before its first random number, so only the
    first planning of a process decides it.
    """
    global _SEEDED  # noqa: PLW0603  (OMPL's generator is process-wide too)
    if _SEEDED:
        return
    from ompl import util as ou  # noqa: PLC0415  (OMPL loads only when planning)

    ou.setLogLevel(ou.LogLevel.LOG_ERROR)
    ou.RNG.setSeed(int(rng.integers(1, 2**31 - 1)))
    _SEEDED = True


def rrt_connect(
    checker: StateChecker,
    start: FloatArray,
    goal: FloatArray,
    rng: np.random.Generator,
    *,
    timeout: float = 1.0,
    step: float | None = None,
) -> FloatArray:
    """A collision-free piecewise-linear path from ``start`` to ``goal`` by RRT-Connect.

    Motions are checked at the space's resolution (OMPL's discrete motion
    validator with the resolution's smallest step). Start and goal must be
    valid: the caller reports which one is not.

    Args:
        checker: collision checking in the agent's space.
        start: shape (n,), valid start configuration.
        goal: shape (n,), valid goal configuration.
        rng: seeds OMPL on the first call of the process.
        timeout: planning time limit [s].
        step: RRT extension range in configuration units; OMPL's default
            (a fifth of the space's extent) if ``None``.

    Returns:
        Shape (k, n) waypoints, from ``start`` to ``goal``.

    Raises:
        PlanningError: ``timeout`` when no path was found in time.
    """
    from ompl import base as ob  # noqa: PLC0415  (OMPL loads only when planning)
    from ompl import geometric as og  # noqa: PLC0415

    seed_ompl(rng)
    space = checker.space
    n = space.dim
    if checker.segment_valid(start, goal):
        return np.stack([start, goal])
    ospace = ob.RealVectorStateSpace(n)
    bounds = ob.RealVectorBounds(n)
    for i in range(n):
        bounds.setLow(i, float(space.lower[i]))
        bounds.setHigh(i, float(space.upper[i]))
    ospace.setBounds(bounds)
    si = ob.SpaceInformation(ospace)
    buffer = np.empty(n)
    valid = checker.valid

    def is_valid(state: "ob.State") -> bool:
        for i in range(n):
            buffer[i] = state[i]
        return valid(buffer)

    si.setStateValidityChecker(is_valid)
    # OMPL's resolution is a fraction of the space's extent (the diagonal).
    si.setStateValidityCheckingResolution(
        float(np.min(space.resolution)) / float(np.linalg.norm(space.upper - space.lower))
    )
    si.setup()
    s, g = ospace.allocState(), ospace.allocState()
    for i in range(n):
        s[i], g[i] = float(start[i]), float(goal[i])
    pdef = ob.ProblemDefinition(si)
    pdef.setStartAndGoalStates(s, g)
    planner = og.RRTConnect(si)
    if step is not None:
        planner.setRange(step)
    planner.setProblemDefinition(pdef)
    planner.setup()
    t0 = time.perf_counter()
    status = planner.solve(timeout)
    if not pdef.hasExactSolution():
        raise PlanningError(
            "timeout",
            f"no path found in {time.perf_counter() - t0:.2f} s (limit {timeout} s, "
            f"status {status}); the goal may be enclosed",
        )
    sol = pdef.getSolutionPath()
    path = np.array([[sol.getState(k)[i] for i in range(n)] for k in range(sol.getStateCount())])
    path[0], path[-1] = start, goal
    return path


def shortcut(
    checker: StateChecker,
    path: FloatArray,
    rng: np.random.Generator,
    *,
    tries: int = 60,
) -> FloatArray:
    """Shorten ``path`` by replacing stretches with straight segments that are valid.

    First every waypoint that can be skipped is dropped (greedy, from the
    start), then random pairs of points on the path are joined when the
    straight segment between them is valid. Never longer than the input.

    Args:
        checker: collision checking in the agent's space.
        path: shape (k, n), a valid path.
        rng: draws the random pairs.
        tries: random shortcut attempts.

    Returns:
        Shape (k', n), a valid path no longer than ``path``.
    """
    pts = [path[0]]
    i = 0
    while i < len(path) - 1:
        j = len(path) - 1
        while j > i + 1 and not checker.segment_valid(path[i], path[j]):
            j -= 1
        pts.append(path[j])
        i = j
    out = np.array(pts)
    for _ in range(tries):
        if len(out) < 3:
            break
        seg = np.linalg.norm(np.diff(out, axis=0), axis=1)
        ends = np.concatenate([[0.0], np.cumsum(seg)])
        sa, sb = np.sort(rng.uniform(0.0, ends[-1], size=2))
        ia = int(np.searchsorted(ends, sa, side="right")) - 1
        ib = int(np.searchsorted(ends, sb, side="right")) - 1
        if ib <= ia:
            continue
        pa = out[ia] + (sa - ends[ia]) / max(seg[ia], 1e-12) * (out[ia + 1] - out[ia])
        pb = out[ib] + (sb - ends[ib]) / max(seg[min(ib, len(seg) - 1)], 1e-12) * (
            out[min(ib + 1, len(out) - 1)] - out[ib]
        )
        if checker.segment_valid(pa, pb):
            candidate = np.concatenate([out[: ia + 1], [pa, pb], out[ib + 1 :]])
            if path_length(candidate) < path_length(out):
                out = candidate
    return out
