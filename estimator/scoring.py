"""Scoring like BROAD (Laidig et al., Data 6(7):72, 2021): inclination and heading error.

* Inclination error: the angle between the estimated and the true earth vertical (in body
  axes), degrees. The heading offset does not touch it.
* Heading error: the rotation about the earth vertical that takes the true attitude to the
  estimate, ``2 atan2(q_z, q_w)`` of the earth-frame error quaternion (``frames.heading_error_deg``),
  *after removing the constant heading offset* between estimate and truth: an estimator's
  earth frame is only defined up to a heading (magnetic north, or an arbitrary start in 6D),
  and BROAD's optical frame is not aligned with magnetic north.
  The offset is the circular mean of the heading errors over the scored samples (robust to
  wrap-around at ±180°, unlike the arithmetic mean); the corrected error is wrapped to (−180, 180].
* Both as RMSE and max, over ``log.score_mask`` (BROAD's ``movement``; all samples when the
  log has none), skipping samples without truth (NaN, e.g. occluded markers).
"""

from __future__ import annotations

from dataclasses import asdict, dataclass
from typing import Any

import numpy as np
import numpy.typing as npt

from estimator.frames import heading_error_deg, tilt_error_deg
from estimator.log import ImuLog

FloatArray = npt.NDArray[np.float64]

SCORE_METRICS: tuple[str, ...] = (
    "incl_rmse_deg", "incl_max_deg", "heading_rmse_deg", "heading_max_deg",
)  # fmt: skip
"""Names a sweep can minimise (``--metric``) and the evaluation table's columns."""


@dataclass(frozen=True)
class Score:
    """BROAD-style scores of one run on one log (degrees); ``None`` without truth.

    Attributes:
        incl_rmse_deg, incl_max_deg: inclination error RMSE and max.
        heading_rmse_deg, heading_max_deg: heading error RMSE and max, offset removed.
        heading_offset_deg: the removed constant offset (estimate − truth), (−180, 180].
        n_scored: samples scored (in the mask, with truth).
    """

    incl_rmse_deg: float | None
    incl_max_deg: float | None
    heading_rmse_deg: float | None
    heading_max_deg: float | None
    heading_offset_deg: float | None
    n_scored: int

    def to_dict(self) -> dict[str, Any]:
        return asdict(self)


NO_SCORE = Score(None, None, None, None, None, 0)


def wrap_deg(angle: FloatArray) -> FloatArray:
    """Angles (degrees) wrapped to (−180, 180]."""
    out = np.mod(np.asarray(angle, dtype=np.float64) + 180.0, 360.0) - 180.0
    return np.where(out == -180.0, 180.0, out)


def circular_mean_deg(angle: FloatArray) -> float:
    """Circular mean of angles in degrees, in (−180, 180]; NaN for no angles."""
    a = np.radians(np.asarray(angle, dtype=np.float64))
    if a.size == 0:
        return float("nan")
    return float(wrap_deg(np.degrees(np.arctan2(np.mean(np.sin(a)), np.mean(np.cos(a))))))


def error_series(log: ImuLog, series: dict[str, FloatArray]) -> tuple[FloatArray, FloatArray]:
    """(inclination, heading) error (N,) degrees of a run against ``log.truth``, NaN where unknown.

    Uses the run's ``tilt_err_deg``/``heading_err_deg`` when it has them, else computes them
    from ``r0..r8`` (normalized first).
    """
    if "tilt_err_deg" in series and "heading_err_deg" in series:
        return series["tilt_err_deg"], series["heading_err_deg"]
    assert log.truth is not None
    n = log.n_samples
    R_est = np.stack([series[f"r{i}"] for i in range(9)], -1).reshape(n, 3, 3)
    known = np.isfinite(log.truth).all(axis=1)
    incl, head = np.full(n, np.nan), np.full(n, np.nan)
    R_true = log.truth.reshape(n, 3, 3)
    incl[known] = tilt_error_deg(R_est[known], R_true[known])
    head[known] = heading_error_deg(R_est[known], R_true[known])
    return incl, head


def scored_samples(log: ImuLog, incl: FloatArray, heading: FloatArray) -> npt.NDArray[np.bool_]:
    """(N,) bool: in ``log.score_mask`` (if any) and with finite errors."""
    mask = np.isfinite(incl) & np.isfinite(heading)
    if log.score_mask is not None:
        mask &= log.score_mask
    return mask


def score_series(log: ImuLog, series: dict[str, FloatArray]) -> Score:
    """BROAD-style :class:`Score` of one run's ``series`` (as ``RunResult.series``) on ``log``."""
    if log.truth is None:
        return NO_SCORE
    incl, heading = error_series(log, series)
    mask = scored_samples(log, incl, heading)
    if not mask.any():
        return NO_SCORE
    inc = incl[mask]
    offset = circular_mean_deg(heading[mask])
    head = wrap_deg(heading[mask] - offset)
    return Score(
        incl_rmse_deg=float(np.sqrt(np.mean(inc**2))),
        incl_max_deg=float(np.max(np.abs(inc))),
        heading_rmse_deg=float(np.sqrt(np.mean(head**2))),
        heading_max_deg=float(np.max(np.abs(head))),
        heading_offset_deg=offset,
        n_scored=int(mask.sum()),
    )


def combine_scores(scores: list[Score]) -> Score:
    """Scores over several logs: the mean of the logs' RMSEs (each log counts once, whatever
    its length, as BROAD averages over trials), the largest of their maxima.

    ``heading_offset_deg`` is ``None`` (each log has its own offset).
    """
    valid = [s for s in scores if s.n_scored and s.incl_rmse_deg is not None]
    if not valid:
        return NO_SCORE

    def mean(name: str) -> float:
        return float(np.mean([getattr(s, name) for s in valid]))

    return Score(
        incl_rmse_deg=mean("incl_rmse_deg"),
        incl_max_deg=max(float(s.incl_max_deg or 0.0) for s in valid),
        heading_rmse_deg=mean("heading_rmse_deg"),
        heading_max_deg=max(float(s.heading_max_deg or 0.0) for s in valid),
        heading_offset_deg=None,
        n_scored=sum(s.n_scored for s in valid),
    )
