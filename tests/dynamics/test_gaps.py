"""Reached limits described by gaps: the lane kernel against the one-path reference."""

import numpy as np

from dofscout.dynamics.gaps import gaps_from_limits, limits_from_gaps, reference_extremes

DT = 1.0 / 30.0


def _candidates(m: int = 75):
    rng = np.random.default_rng(7)
    x = np.column_stack(
        [rng.uniform(-1.0, 0.0, m), rng.uniform(0.0, 1.0, m), rng.uniform(0.0, 4.0, m),
         rng.uniform(-0.2, 0.2, m), rng.uniform(-2.0, 2.0, m)]
    )  # fmt: skip
    hit_lo, hit_up = rng.random(m) < 0.5, rng.random(m) < 0.5
    gap_lo, gap_up = np.exp(rng.uniform(-8.0, -1.0, (2, m)))
    return x, hit_lo, hit_up, gap_lo, gap_up


def test_lane_placement_is_the_one_path_reference_to_the_last_bit():
    x, hit_lo, hit_up, gap_lo, gap_up = _candidates()
    for substeps in (1, 3):
        placed = x.copy()
        limits_from_gaps(
            placed, hit_lo=hit_lo, hit_up=hit_up, gap_lo=gap_lo, gap_up=gap_up, n=90, dt=DT,
            substeps=substeps,
        )  # fmt: skip
        for i in range(x.shape[0]):
            lo, hi, _, _ = reference_extremes(
                *x[i], hit_lo[i], hit_up[i], gap_lo[i], gap_up[i], 90, DT / substeps, substeps,
                True, 1.0,
            )  # fmt: skip
            assert (placed[i, 0], placed[i, 1]) == (lo, hi)
        np.testing.assert_array_equal(placed[:, 2:], x[:, 2:])


def test_gaps_round_trip():
    x, hit_lo, hit_up, gap_lo, gap_up = _candidates()
    limits_from_gaps(
        x, hit_lo=hit_lo, hit_up=hit_up, gap_lo=gap_lo, gap_up=gap_up, n=90, dt=DT, substeps=2
    )
    back_lo, back_up = np.zeros_like(gap_lo), np.zeros_like(gap_up)
    gaps_from_limits(
        x, hit_lo=hit_lo, hit_up=hit_up, gap_lo=back_lo, gap_up=back_up, n=90, dt=DT, substeps=2
    )
    np.testing.assert_allclose(back_lo[hit_lo], gap_lo[hit_lo], rtol=1e-9, atol=1e-12)
    np.testing.assert_allclose(back_up[hit_up], gap_up[hit_up], rtol=1e-9, atol=1e-12)
