"""The compiled truth errors equal the readable ones in frames.py."""

from __future__ import annotations

import numpy as np

from estimator.frames import exp_so3, heading_error_deg, tilt_error_deg
from estimator.truth_errors import truth_errors_deg


def test_compiled_errors_match_the_readable_definitions() -> None:
    rng = np.random.default_rng(1)
    n = 2000
    truth = exp_so3(rng.normal(0, 1.5, (n, 3)))
    est = truth @ exp_so3(rng.normal(0, 0.3, (n, 3)))
    est *= 1.0 - 0.004 * rng.random((n, 1, 1))  # short of orthonormal, as the linear update
    est += rng.normal(0, 5e-4, (n, 3, 3))
    truth_rows = truth.reshape(n, 9).copy()
    truth_rows[::7] = np.nan
    tilt, heading = truth_errors_deg(est.reshape(n, 9).T, truth_rows)
    known = np.isfinite(truth_rows).all(axis=1)
    assert np.isnan(tilt[~known]).all() and np.isnan(heading[~known]).all()
    np.testing.assert_allclose(tilt[known], tilt_error_deg(est[known], truth[known]), atol=1e-9)
    np.testing.assert_allclose(
        heading[known], heading_error_deg(est[known], truth[known]), atol=1e-9
    )
