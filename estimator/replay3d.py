"""Attitudes for the 3D replay: a run's R_earth_body at any instant, in the viewer's world frame.

The estimator's earth frame is WND (x = West, y = North, z = Down, DESIGN.md); 3D viewers
(viser, three.js) expect a z-up world. The viewer world used here is **ENU**: x = East,
y = North, z = Up, so ``v_world = WORLD_FROM_EARTH @ v_earth`` with
``WORLD_FROM_EARTH = diag(-1, 1, -1)`` (a 180° turn about North, so it is a proper rotation).
The body frame is not changed: a board model is built in body "udb" axes (x = left wing,
y = nose, z = down) and posed with ``R_world_body = WORLD_FROM_EARTH @ R_earth_body``.

Checks (``tests/server/test_viewer3d.py``): level, nose north -> nose along world +y (North),
left wing along world -x (West), body down along world -z; heading 90° -> nose along +x (East);
positive roll -> right wing (body -x) below the board's centre.
"""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np
import numpy.typing as npt

from estimator.frames import exp_so3, log_so3, matrix_to_quat_wxyz, orthonormalize

FloatArray = npt.NDArray[np.float64]

RMAT_KEYS = tuple(f"r{i}" for i in range(9))
WORLD_FROM_EARTH = np.diag([-1.0, 1.0, -1.0])
"""(3, 3) WND earth -> ENU viewer world (x = East, y = North, z = Up)."""


def rmat_rows(series: Mapping[str, npt.ArrayLike], prefix: str = "") -> FloatArray:
    """Stack ``{prefix}r0..{prefix}r8`` of a run's (or log's) series into (N, 9) float64."""
    return np.stack([np.asarray(series[prefix + k], dtype=np.float64) for k in RMAT_KEYS], -1)


def attitude_at(t: FloatArray, rows: FloatArray, when: float | FloatArray) -> FloatArray:
    """R_earth_body at time(s) ``when``, interpolated on SO(3) and normalized.

    The two bracketing samples are projected onto the nearest rotation, then interpolated
    along the geodesic (slerp) between them; outside ``[t[0], t[-1]]`` the end sample is held.
    A bracket with a NaN sample (unknown truth) gives NaN.

    Args:
        t: (N,) s, strictly increasing.
        rows: (N, 9) row-major R_earth_body (r0..r8), as stored (maybe not orthonormal).
        when: scalar or (M,) s.

    Returns:
        (3, 3) for a scalar ``when``, else (M, 3, 3); proper rotations (or NaN).
    """
    t = np.asarray(t, dtype=np.float64)
    q = np.atleast_1d(np.asarray(when, dtype=np.float64))
    if t.shape[0] > 1:
        hi = np.clip(np.searchsorted(t, q, side="right"), 1, t.shape[0] - 1)
        lo = hi - 1
    else:
        lo = hi = np.zeros(q.shape[0], dtype=np.intp)
    span = np.where(t[hi] > t[lo], t[hi] - t[lo], 1.0)
    s = np.clip((q - t[lo]) / span, 0.0, 1.0)[:, None]
    out = np.full((q.shape[0], 3, 3), np.nan)
    ok = np.isfinite(rows[lo]).all(-1) & np.isfinite(rows[hi]).all(-1)
    if ok.any():
        R0 = orthonormalize(rows[lo[ok]].reshape(-1, 3, 3))
        R1 = orthonormalize(rows[hi[ok]].reshape(-1, 3, 3))
        step = log_so3(np.swapaxes(R0, -1, -2) @ R1)
        out[ok] = orthonormalize(R0 @ exp_so3(step * s[ok]))
    return out[0] if np.ndim(when) == 0 else out


def world_R(R_earth_body: FloatArray) -> FloatArray:
    """R_world_body (..., 3, 3) in the ENU viewer world, from (maybe non-orthonormal) R_earth_body."""
    return WORLD_FROM_EARTH @ orthonormalize(R_earth_body)


def world_wxyz(R_earth_body: FloatArray) -> FloatArray:
    """Viewer quaternion(s) (..., 4) w,x,y,z of R_world_body, for ``handle.wxyz``."""
    return matrix_to_quat_wxyz(world_R(R_earth_body))
