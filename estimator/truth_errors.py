"""Tilt and heading error against truth for every sample, compiled (numba).

Same definitions as ``frames.tilt_error_deg`` / ``frames.heading_error_deg`` (the readable
versions these are tested against): the estimate is first projected onto the nearest
rotation (Newton-Schulz steps on the 3x3, which converge from the ~1e-3 deviation the linear
update leaves), then

* tilt = angle between the estimated and true earth Down (rows 2), and
* heading = the rotation about earth Down of E = R_est R_trueᵀ, in (-180, 180].
"""

from __future__ import annotations

import math

import numpy as np
import numpy.typing as npt
from numba import njit

FloatArray = npt.NDArray[np.float64]


@njit(cache=True, nogil=True)
def _errors_kernel(est, truth, tilt, heading):  # pragma: no cover - numba
    """est: (9, N) rows r0..r8; truth: (N, 9); tilt, heading: (N,) out, degrees."""
    rad2deg = 180.0 / math.pi
    for k in range(truth.shape[0]):
        if not np.isfinite(truth[k, 0] + truth[k, 4] + truth[k, 8] + truth[k, 6] + truth[k, 7]):
            tilt[k] = np.nan
            heading[k] = np.nan
            continue
        x = np.empty(9)
        for q in range(9):
            x[q] = est[q, k]
        for _ in range(3):  # X <- X (3I - XᵀX) / 2
            g00 = x[0] * x[0] + x[3] * x[3] + x[6] * x[6]
            g11 = x[1] * x[1] + x[4] * x[4] + x[7] * x[7]
            g22 = x[2] * x[2] + x[5] * x[5] + x[8] * x[8]
            g01 = x[0] * x[1] + x[3] * x[4] + x[6] * x[7]
            g02 = x[0] * x[2] + x[3] * x[5] + x[6] * x[8]
            g12 = x[1] * x[2] + x[4] * x[5] + x[7] * x[8]
            a00, a11, a22 = 1.5 - 0.5 * g00, 1.5 - 0.5 * g11, 1.5 - 0.5 * g22
            a01, a02, a12 = -0.5 * g01, -0.5 * g02, -0.5 * g12
            for row in range(3):
                u, v, w = x[3 * row], x[3 * row + 1], x[3 * row + 2]
                x[3 * row] = u * a00 + v * a01 + w * a02
                x[3 * row + 1] = u * a01 + v * a11 + w * a12
                x[3 * row + 2] = u * a02 + v * a12 + w * a22
        # tilt: angle between rows 2
        cx = x[7] * truth[k, 8] - x[8] * truth[k, 7]
        cy = x[8] * truth[k, 6] - x[6] * truth[k, 8]
        cz = x[6] * truth[k, 7] - x[7] * truth[k, 6]
        dot = x[6] * truth[k, 6] + x[7] * truth[k, 7] + x[8] * truth[k, 8]
        tilt[k] = math.atan2(math.sqrt(cx * cx + cy * cy + cz * cz), dot) * rad2deg
        # heading: E = X Tᵀ, E[i][j] = row i of X · row j of T
        e00 = x[0] * truth[k, 0] + x[1] * truth[k, 1] + x[2] * truth[k, 2]
        e01 = x[0] * truth[k, 3] + x[1] * truth[k, 4] + x[2] * truth[k, 5]
        e10 = x[3] * truth[k, 0] + x[4] * truth[k, 1] + x[5] * truth[k, 2]
        e11 = x[3] * truth[k, 3] + x[4] * truth[k, 4] + x[5] * truth[k, 5]
        heading[k] = math.atan2(e10 - e01, e00 + e11) * rad2deg


def truth_errors_deg(est_rows: FloatArray, truth: FloatArray) -> tuple[FloatArray, FloatArray]:
    """(tilt, heading) in degrees, NaN where truth is unknown.

    Args:
        est_rows: (9, N) estimated r0..r8 (any layout numpy can view as rows).
        truth: (N, 9) true R_earth_body row-major, NaN rows where unknown.
    """
    n = truth.shape[0]
    tilt, heading = np.empty(n), np.empty(n)
    _errors_kernel(np.ascontiguousarray(est_rows), np.ascontiguousarray(truth), tilt, heading)
    return tilt, heading
