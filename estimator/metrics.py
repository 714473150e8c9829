"""Scores of a replay against the log's truth: RMSE and max of tilt and heading error, and
the recovery time after a spin stops (the note's "dizzy" test).
"""

from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np
import numpy.typing as npt

from estimator.log import ImuLog

FloatArray = npt.NDArray[np.float64]

RECOVER_TILT_DEG = 2.0  # "back under 2°"
SPIN_DPS = 30.0  # above this the board is spinning
MIN_SPIN_S = 5.0  # a spin lasts at least this long
MIN_REST_S = 5.0  # and is followed by at least this much rest


@dataclass(frozen=True)
class Metrics:
    """Per-variant scores (degrees, seconds); ``None`` where they do not apply."""

    tilt_rmse_deg: float | None
    tilt_max_deg: float | None
    heading_rmse_deg: float | None
    heading_max_deg: float | None
    recover_s: float | None
    """Time from the end of the last spin until the tilt error stays under 2°."""
    spin_end_s: float | None
    """Log time at which the last spin followed by rest ends (None: no such spin)."""

    def to_dict(self) -> dict[str, float | None]:
        return asdict(self)


def _runs(mask: npt.NDArray[np.bool_]) -> list[tuple[int, int]]:
    """(start, stop) index pairs of the True runs of ``mask``."""
    padded = np.concatenate([[False], mask, [False]])
    edges = np.flatnonzero(np.diff(padded.astype(np.int8)))
    return list(zip(edges[::2], edges[1::2], strict=True))


def spin_end(t: FloatArray, spin_dps: FloatArray) -> tuple[int, int] | None:
    """Index where the last sustained spin ends and where the rest after it ends."""
    spinning = spin_dps >= SPIN_DPS
    found = None
    runs = _runs(spinning)
    for i, (start, stop) in enumerate(runs):
        if stop >= t.shape[0] or t[stop - 1] - t[start] < MIN_SPIN_S:
            continue
        rest_stop = runs[i + 1][0] if i + 1 < len(runs) else t.shape[0]
        if t[rest_stop - 1] - t[stop] >= MIN_REST_S:
            found = (int(stop), int(rest_stop))
    return found


def recover_time(
    t: FloatArray, tilt_deg: FloatArray, spin_dps: FloatArray
) -> tuple[float | None, float | None]:
    """(recover_s, spin_end_s): seconds until tilt stays under 2° after the last spin ends."""
    end = spin_end(t, spin_dps)
    if end is None:
        return None, None
    stop, rest_stop = end
    window = tilt_deg[stop:rest_stop]
    above = np.flatnonzero(~(window < RECOVER_TILT_DEG))
    if above.size == 0:
        return 0.0, float(t[stop])
    last = int(above[-1])
    if last == window.shape[0] - 1:
        return None, float(t[stop])  # never recovered before the rest ended
    return float(t[stop + last + 1] - t[stop]), float(t[stop])


def _rmse_max(values: FloatArray) -> tuple[float | None, float | None]:
    if values.size == 0:
        return None, None
    return float(np.sqrt(np.mean(values**2))), float(np.max(np.abs(values)))


def compute_metrics(log: ImuLog, series: dict[str, FloatArray]) -> Metrics:
    """Score one run's ``series`` (as ``RunResult.series``, any variant kind) against
    ``log``'s truth; the spin that stops is the log's raw gyro magnitude."""
    if "tilt_err_deg" not in series:
        return Metrics(None, None, None, None, None, None)
    tilt, heading = series["tilt_err_deg"], series["heading_err_deg"]
    mask = np.isfinite(tilt) & np.isfinite(heading)
    if log.score_mask is not None:
        mask &= log.score_mask
    tilt_rmse, tilt_max = _rmse_max(tilt[mask])
    head_rmse, head_max = _rmse_max(heading[mask])
    spin_dps = series.get("spin_dps")  # the DCM's own: the raw gyro magnitude, deg/s
    if spin_dps is None:
        if log.gyro is not None:
            g = log.gyro
            spin_dps = np.degrees(np.sqrt(g[:, 0] ** 2 + g[:, 1] ** 2 + g[:, 2] ** 2))
        else:
            spin_dps = tilt * 0
    recover, end_s = recover_time(log.t, np.where(np.isfinite(tilt), tilt, np.inf), spin_dps)
    return Metrics(tilt_rmse, tilt_max, head_rmse, head_max, recover, end_s)
