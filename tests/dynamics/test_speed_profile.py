"""The speed line: |v0| and F read off a series, bounces or not."""

import numpy as np
import pytest

from dofscout.dynamics import synthetic_series
from dofscout.dynamics.speed_profile import speed_line

DT = 1.0 / 30.0


@pytest.mark.parametrize(
    ("lower", "upper", "friction", "p0", "v0"),
    [
        (-1.0, 1.0, 1.0, 0.0, 0.8),  # no bounce
        (-0.2272, 0.1319, 0.4625, 0.0992, 0.8097),  # both limits, U before the 2nd sample
        (-0.9973, 1.5793, 2.6847, 1.5511, 1.5815),  # U within the first interval
    ],
)
def test_speed_line_recovers_speed_and_friction(lower, upper, friction, p0, v0):
    obs, _ = synthetic_series(
        lower, upper, friction, p0=p0, v0=v0, n=150, dt=DT, noise_sd=0.002,
        rng=np.random.default_rng(0),
    )  # fmt: skip
    line = speed_line(obs, DT, 0.002)
    assert line is not None
    assert line[0] == pytest.approx(abs(v0), rel=0.05)
    assert line[1] == pytest.approx(friction, rel=0.1)


def test_speed_line_ignores_missing_samples():
    obs, _ = synthetic_series(
        -1.0, 1.0, 1.0, p0=0.0, v0=0.8, n=150, dt=DT, noise_sd=0.002,
        rng=np.random.default_rng(1),
    )  # fmt: skip
    obs[[5, 6, 20]] = np.nan
    line = speed_line(obs, DT, 0.002)
    assert line is not None and line[1] == pytest.approx(1.0, rel=0.1)


def test_speed_line_of_a_still_series_is_none():
    obs = 0.3 + 0.002 * np.random.default_rng(2).standard_normal(100)
    assert speed_line(obs, DT, 0.002) is None
