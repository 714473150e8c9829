"""The initial attitude of a replay: from the first sensor readings, or identity.

``sensors`` (the default): earth Down in body axes is the first accelerometer reading's
gravity direction (g_b = −f); North is the horizontal part of the first magnetometer
reading when the log has one, otherwise the horizontal part of the nose axis (heading 0).
``identity``: R = I (level, nose north), as MatrixPilot starts.
"""

from __future__ import annotations

from typing import Literal

import numpy as np
import numpy.typing as npt

from estimator.errors import ParamError
from estimator.log import ImuLog

InitMode = Literal["sensors", "identity"]
INIT_MODES: tuple[str, ...] = ("sensors", "identity")


def _horizontal(
    v: npt.NDArray[np.float64], down: npt.NDArray[np.float64]
) -> npt.NDArray[np.float64] | None:
    h = v - np.dot(v, down) * down
    norm = float(np.linalg.norm(h))
    return h / norm if norm > 1e-6 else None


def attitude_from_sensors(
    accel: npt.NDArray[np.float64], mag: npt.NDArray[np.float64] | None = None
) -> npt.NDArray[np.float64]:
    """R_earth_body (3, 3) from one accelerometer reading (g) and optionally a magnetometer one."""
    g_b = -np.asarray(accel, dtype=np.float64)
    norm = float(np.linalg.norm(g_b))
    if not np.isfinite(norm) or norm < 1e-6:
        return np.eye(3)
    down = g_b / norm
    north = _horizontal(np.asarray(mag, dtype=np.float64), down) if mag is not None else None
    if north is None:
        north = _horizontal(np.array([0.0, 1.0, 0.0]), down)
    if north is None:  # nose straight up or down: use the left wing to fix heading
        west = _horizontal(np.array([1.0, 0.0, 0.0]), down)
        assert west is not None
        north = np.cross(down, west)
    west = np.cross(north, down)
    return np.stack([west, north, down])


def initial_attitude(log: ImuLog, mode: str = "sensors") -> npt.NDArray[np.float64]:
    """The replay's starting R_earth_body (3, 3) for ``mode`` in ``INIT_MODES``."""
    if mode == "identity":
        return np.eye(3)
    if mode != "sensors":
        raise ParamError(f"init must be one of {', '.join(INIT_MODES)}, got {mode!r}", field="init")
    log.require_replayable()
    assert log.accel is not None
    mag = None
    if log.mag is not None:
        rows = np.flatnonzero(np.isfinite(log.mag).all(axis=1))
        if rows.size:
            mag = log.mag[rows[0]]
    return attitude_from_sensors(log.accel[0], mag)
