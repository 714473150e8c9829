"""Shared fixtures: paths to the real data and a small synthetic log factory."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from estimator.frames import exp_so3
from estimator.log import ImuLog

REPO = Path(__file__).resolve().parents[1]
SHARED_DATA = REPO.parent / "shared" / "data"
SAMPLE_LOGS = REPO / "sample_logs"


def synthetic_log(
    n: int = 400, rate_hz: float = 50.0, seed: int = 0, *, jitter: float = 0.0
) -> ImuLog:
    """A short log with smoothly varying rotation, consistent accel and 5 Hz mag, plus truth.

    Irregular time steps when ``jitter`` > 0 (fraction of the nominal step).
    """
    rng = np.random.default_rng(seed)
    dt = (1.0 / rate_hz) * (1.0 + jitter * rng.uniform(-1, 1, n))
    t = np.cumsum(dt)
    phase = rng.uniform(0, 2 * np.pi, 3)
    omega = np.stack(
        [np.sin(0.7 * t + phase[0]), np.cos(0.5 * t + phase[1]), 6.0 * np.sin(0.2 * t + phase[2])],
        -1,
    )
    R = np.empty((n, 3, 3))
    R[0] = exp_so3(rng.normal(0, 0.3, 3))
    for k in range(1, n):
        R[k] = R[k - 1] @ exp_so3(omega[k] * (t[k] - t[k - 1]))
    accel = -R[:, 2, :] + rng.normal(0, 0.01, (n, 3))
    field_earth = np.array([0.0, 0.5, 0.85])
    mag = np.einsum("nji,j->ni", R, field_earth)
    mag[np.arange(n) % int(rate_hz / 5) != 0] = np.nan
    gyro = omega * 1.02 + rng.normal(0, 0.005, (n, 3))
    return ImuLog(t=t, gyro=gyro, accel=accel, mag=mag, truth=R.reshape(n, 9))


@pytest.fixture
def small_log() -> ImuLog:
    return synthetic_log()
