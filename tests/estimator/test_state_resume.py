"""A run can stop after sample k and resume from its state with identical results."""

from __future__ import annotations

import numpy as np
import pytest

from estimator.attitude_init import initial_attitude
from estimator.presets import PRESETS
from estimator.run import KernelInputs, run_kernel
from estimator.setup import initial_state
from tests.conftest import synthetic_log


@pytest.mark.parametrize("preset", ["baseline", "full", "exact"])
@pytest.mark.parametrize("split", [1, 137, 599])
def test_resume_equals_one_run(preset: str, split: int) -> None:
    log = synthetic_log(n=600, seed=5)
    params = PRESETS[preset]
    inputs = KernelInputs.from_log(log)
    R0 = initial_attitude(log)
    whole = run_kernel(inputs, params, initial_state(R0, params, inputs.t))
    state = initial_state(R0, params, inputs.t)
    first = run_kernel(inputs.slice(0, split), params, state)
    second = run_kernel(inputs.slice(split, 600), params, state)
    np.testing.assert_array_equal(np.concatenate([first, second], axis=1), whole)
