"""The compiled kernel agrees with the readable reference for every preset."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from estimator.attitude_init import initial_attitude
from estimator.presets import PRESETS
from estimator.reference import run_reference
from estimator.run import run_variant
from estimator.setup import OUT_NAMES
from tests.conftest import synthetic_log


@pytest.mark.parametrize("preset", list(PRESETS))
@pytest.mark.parametrize("jitter", [0.0, 0.3])
def test_kernel_matches_reference(preset: str, jitter: float) -> None:
    log = synthetic_log(n=600, jitter=jitter, seed=3)
    params = replace(PRESETS[preset], mag_latency_s=0.033)  # not a whole number of samples
    fast = run_variant(log, params)
    slow = run_reference(log.t, log.gyro, log.accel, log.mag, params, initial_attitude(log))
    for name in OUT_NAMES:
        np.testing.assert_allclose(
            fast.series[name], slow[name], rtol=1e-9, atol=1e-11, err_msg=name
        )


def test_features_change_the_result() -> None:
    """Each preset differs from the previous one on a spinning log (no switch is dead)."""
    log = synthetic_log(n=600, seed=4)
    previous = None
    for name, params in PRESETS.items():
        r = run_variant(log, params).series
        if previous is not None:
            assert not np.allclose(r["r0"], previous["r0"], rtol=0, atol=1e-12), name
        previous = r
