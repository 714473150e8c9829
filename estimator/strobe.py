"""Strobe-style latency views: the note's long-exposure photographs (figs 13–14), computed.

On the bench, an LED on the spinning board flashes whenever the estimator's heading crosses a
reference heading (north, or N/E/S/W); a long exposure shows each flash where the board really
was at that instant. With an uncompensated magnetometer latency the estimate lags the truth, so
the flashes land ω·latency *past* the reference heading in the direction of the spin.

Here: for each instant the estimated heading crosses a reference heading (the crossing time
interpolated between samples, wrap-around at 360° and both spin directions handled), record the
*reference* heading at that instant (from truth, another variant or the magnetometer: the
"disk angle" of the flash). Per variant: the flashes, the mean lag (circular mean of
flash angle − crossed heading, signed so that a lagging estimate reads positive) in degrees and
in ms (lag / mean spin rate), and the spread (circular standard deviation).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import numpy.typing as npt

from estimator.errors import DizzyError, ParamError
from estimator.frames import euler_deg, from_euler_deg
from estimator.log import ImuLog

FloatArray = npt.NDArray[np.float64]

DEFAULT_MIN_RATE_DPS = 10.0
"""Crossings while the estimate turns slower than this (°/s) are ignored: at rest the heading
dithers around a reference heading and would fire flashes that say nothing about latency."""


class NothingToStrobeError(DizzyError, ValueError):
    """The log (or window) has nothing a strobe could show: no magnetometer, or no crossing."""


@dataclass(frozen=True)
class HeadingTrack:
    """A heading time series: what is strobed, or what the flashes are drawn with.

    Attributes:
        label: for the user ("truth", "variant full", "magnetometer heading").
        t: (M,) s, increasing.
        heading_deg: (M,) degrees clockwise from north, any wrap; NaN where unknown.
    """

    label: str
    t: FloatArray
    heading_deg: FloatArray


@dataclass(frozen=True)
class StrobeResult:
    """One variant's virtual long exposure.

    Attributes:
        label: the strobed variant.
        reference_label: what the flash angles are measured with (``HeadingTrack.label``).
        refs_deg: the reference headings that fire a flash.
        t: (F,) s, flash instants.
        target_deg: (F,) the reference heading crossed at each flash.
        angle_deg: (F,) [0, 360) the reference heading at each flash: where the LED shows.
        lag_deg: (F,) (−180, 180] angle − target, positive when the estimate lags.
        rate_dps: (F,) reference spin rate at each flash, °/s (signed, + = clockwise).
        mean_lag_deg, mean_lag_ms, spread_deg, mean_rate_dps: summaries (``None`` if no flash).
    """

    label: str
    reference_label: str
    refs_deg: tuple[float, ...]
    t: FloatArray
    target_deg: FloatArray
    angle_deg: FloatArray
    lag_deg: FloatArray
    rate_dps: FloatArray
    mean_lag_deg: float | None = None
    mean_lag_ms: float | None = None
    spread_deg: float | None = None
    mean_rate_dps: float | None = None
    notes: list[str] = field(default_factory=list)

    @property
    def n_flashes(self) -> int:
        return int(self.t.shape[0])

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready: ``flashes`` as ``[{t, angle_deg, target_deg, lag_deg}]`` plus summaries."""
        flashes = [
            {"t": float(a), "angle_deg": float(b), "target_deg": float(c), "lag_deg": float(d)}
            for a, b, c, d in zip(
                self.t, self.angle_deg, self.target_deg, self.lag_deg, strict=True
            )
        ]
        return {
            "label": self.label,
            "reference_label": self.reference_label,
            "refs_deg": list(self.refs_deg),
            "flashes": flashes,
            "n_flashes": self.n_flashes,
            "mean_lag_deg": self.mean_lag_deg,
            "mean_lag_ms": self.mean_lag_ms,
            "spread_deg": self.spread_deg,
            "mean_rate_dps": self.mean_rate_dps,
            "notes": list(self.notes),
        }


def wrap180(angle_deg: npt.ArrayLike) -> FloatArray:
    """Angles wrapped into (−180, 180] degrees."""
    a = np.asarray(angle_deg, dtype=np.float64)
    return 180.0 - np.mod(180.0 - a, 360.0)


def heading_of_rows(rows: FloatArray) -> FloatArray:
    """Heading (deg, [0, 360)) of (N, 9) row-major R_earth_body, normalized first."""
    return euler_deg(np.asarray(rows, dtype=np.float64).reshape(-1, 3, 3))[:, 2]


def truth_track(log: ImuLog) -> HeadingTrack:
    """The log's true heading.

    Raises:
        ParamError: the log has no truth (field ``reference``).
    """
    if log.truth is None:
        raise ParamError(
            "this log has no ground truth: use reference=mag or reference=run:<id>",
            field="reference",
        )
    known = np.isfinite(log.truth).all(axis=1)
    return HeadingTrack("truth", log.t[known], heading_of_rows(log.truth[known]))


def mag_track(log: ImuLog, tilt_rows: FloatArray) -> HeadingTrack:
    """Magnetometer heading at each reading, tilt-compensated with ``tilt_rows``' roll and pitch.

    heading = atan2(b_W, b_N) of the field levelled into earth axes (the estimator's north
    reference is earth +y). It carries the magnetometer's latency: it *is* the delayed picture.

    Args:
        log: with ``mag`` (NaN rows between readings).
        tilt_rows: (N, 9) an attitude whose roll and pitch level the field (a run, or truth).

    Raises:
        NothingToStrobeError: the log has no magnetometer readings.
    """
    require_strobable(log)
    assert log.mag is not None
    new = np.isfinite(log.mag).all(axis=1) & np.isfinite(tilt_rows).all(axis=1)
    euler = euler_deg(np.asarray(tilt_rows[new], dtype=np.float64).reshape(-1, 3, 3))
    R_level = from_euler_deg(euler[:, 0], euler[:, 1], np.zeros(euler.shape[0]))
    b_earth = np.einsum("nij,nj->ni", R_level, log.mag[new])
    heading = np.mod(np.degrees(np.arctan2(b_earth[:, 0], b_earth[:, 1])), 360.0)
    return HeadingTrack("magnetometer heading (delayed by its latency)", log.t[new], heading)


def require_strobable(log: ImuLog) -> None:
    """Raise ``NothingToStrobeError`` for a log without magnetometer readings."""
    if log.mag is None or not np.isfinite(log.mag).all(axis=1).any():
        raise NothingToStrobeError(
            "this log has no magnetometer: nothing to strobe (the strobe view shows how "
            "magnetometer latency rotates each variant's heading pattern)"
        )


def _unwrapped(track: HeadingTrack) -> tuple[FloatArray, FloatArray]:
    ok = np.isfinite(track.heading_deg) & np.isfinite(track.t)
    t = np.asarray(track.t, dtype=np.float64)[ok]
    if t.shape[0] == 0:
        raise NothingToStrobeError(f"the reference ({track.label}) has no known heading")
    return t, np.degrees(np.unwrap(np.radians(np.asarray(track.heading_deg)[ok])))


def sample_track(track: HeadingTrack, when: FloatArray) -> tuple[FloatArray, FloatArray]:
    """Heading (deg, [0, 360)) and rate (°/s) of ``track`` at ``when``, interpolated on the circle.

    Consecutive samples must differ by less than 180° (true of any spin the logs hold;
    a 4 Hz magnetometer aliases above 720 °/s).
    """
    t, h = _unwrapped(track)
    rate = np.gradient(h, t) if t.shape[0] > 1 else np.zeros_like(h)
    return np.mod(np.interp(when, t, h), 360.0), np.interp(when, t, rate)


def crossings(
    t: FloatArray, heading_deg: FloatArray, refs_deg: Sequence[float], *, min_rate_dps: float = 0.0
) -> tuple[FloatArray, FloatArray, FloatArray]:
    """Every instant ``heading_deg`` crosses one of ``refs_deg``, either way round.

    A crossing between samples k and k+1 is where the heading's offset from the reference
    (continuous over the step, steps < 180°) changes sign; its time is interpolated linearly.

    Returns:
        (times s, crossed reference deg, heading rate °/s over the step), sorted by time.
    """
    t = np.asarray(t, dtype=np.float64)
    h = np.asarray(heading_deg, dtype=np.float64)
    step = wrap180(np.diff(h))
    dt = np.diff(t)
    rate = step / dt
    valid = np.isfinite(step) & (np.abs(rate) >= min_rate_dps) & (step != 0)
    times, targets, rates = [], [], []
    for ref in refs_deg:
        u0 = wrap180(h[:-1] - ref)
        u1 = u0 + step
        hit = valid & (((u0 < 0) & (u1 >= 0)) | ((u0 > 0) & (u1 <= 0)))
        k = np.flatnonzero(hit)
        times.append(t[k] + (-u0[k] / step[k]) * dt[k])
        targets.append(np.full(k.shape[0], float(np.mod(ref, 360.0))))
        rates.append(rate[k])
    tc, tg, rt = (np.concatenate(x) if x else np.empty(0) for x in (times, targets, rates))
    order = np.argsort(tc, kind="stable")
    return tc[order], tg[order], rt[order]


def circular_mean_std_deg(angles_deg: FloatArray) -> tuple[float, float]:
    """Circular mean (−180, 180] and circular standard deviation sqrt(−2 ln R̄), degrees."""
    z = np.exp(1j * np.radians(angles_deg)).mean()
    r = min(float(abs(z)), 1.0)
    spread = float(np.degrees(np.sqrt(-2.0 * np.log(r)))) if r > 0 else float("inf")
    return float(wrap180(np.degrees(np.angle(z)))), spread


def strobe(
    estimate: HeadingTrack,
    reference: HeadingTrack,
    *,
    refs_deg: Sequence[float] = (0.0,),
    t0: float | None = None,
    t1: float | None = None,
    min_rate_dps: float = DEFAULT_MIN_RATE_DPS,
) -> StrobeResult:
    """One variant's long exposure over ``[t0, t1]`` (the whole log by default).

    Args:
        estimate: the variant's estimated heading (what fires the flashes).
        reference: where the board really is (truth, another variant, the magnetometer).
        refs_deg: reference headings that fire a flash, e.g. ``(0,)`` or ``(0, 90, 180, 270)``.
        t0, t1: the exposure window, s.
        min_rate_dps: ignore crossings while the estimate turns slower (see the constant).
    """
    t = np.asarray(estimate.t, dtype=np.float64)
    lo = 0 if t0 is None else int(np.searchsorted(t, t0, side="left"))
    hi = t.shape[0] if t1 is None else int(np.searchsorted(t, t1, side="right"))
    refs = tuple(float(np.mod(r, 360.0)) for r in refs_deg)
    tc, target, est_rate = crossings(
        t[lo:hi], estimate.heading_deg[lo:hi], refs, min_rate_dps=min_rate_dps
    )
    angle, ref_rate = sample_track(reference, tc)
    lag = wrap180(angle - target) * np.sign(est_rate)
    result = StrobeResult(
        label=estimate.label,
        reference_label=reference.label,
        refs_deg=refs,
        t=tc,
        target_deg=target,
        angle_deg=angle,
        lag_deg=lag,
        rate_dps=ref_rate,
    )
    if tc.shape[0] == 0:
        result.notes.append("no heading crossing in this window")
        return result
    mean, spread = circular_mean_std_deg(lag)
    rate = float(np.mean(np.abs(ref_rate)))
    ms = mean / rate * 1000.0 if rate >= max(min_rate_dps, 1e-9) else None
    if ms is None:
        result.notes.append("the reference is not turning: no lag in ms")
    return StrobeResult(
        **{
            **result.__dict__,
            "mean_lag_deg": mean,
            "mean_lag_ms": ms,
            "spread_deg": spread,
            "mean_rate_dps": rate,
        },
    )


def strobe_runs(
    log: ImuLog,
    runs: Mapping[str, FloatArray],
    *,
    reference: str = "truth",
    refs_deg: Sequence[float] = (0.0,),
    t0: float | None = None,
    t1: float | None = None,
    min_rate_dps: float = DEFAULT_MIN_RATE_DPS,
) -> dict[str, StrobeResult]:
    """Strobe every run of ``log`` against one reference.

    Args:
        log: the runs' log (its time base, truth and magnetometer).
        runs: label -> (N, 9) R_earth_body rows r0..r8 on ``log.t``.
        reference: ``truth``, ``mag`` (tilt-compensated with truth, else the first run) or
            ``run:<label>`` (one of ``runs``).

    Raises:
        NothingToStrobeError: no magnetometer, or no run has a crossing in the window.
        ParamError: unknown reference (field ``reference``), or no truth for ``truth``.
    """
    require_strobable(log)
    if reference == "truth":
        ref = truth_track(log)
    elif reference == "mag":
        tilt = log.truth if log.truth is not None else next(iter(runs.values()))
        ref = mag_track(log, tilt)
    elif reference.startswith("run:") and reference[4:] in runs:
        name = reference[4:]
        ref = HeadingTrack(f"variant {name}", log.t, heading_of_rows(runs[name]))
    else:
        raise ParamError(
            f"unknown strobe reference {reference!r}: use truth, mag or run:<one of "
            f"{', '.join(runs)}>",
            field="reference",
        )
    out = {
        name: strobe(
            HeadingTrack(name, log.t, heading_of_rows(rows)),
            ref,
            refs_deg=refs_deg,
            t0=t0,
            t1=t1,
            min_rate_dps=min_rate_dps,
        )
        for name, rows in runs.items()
    }
    if not any(r.n_flashes for r in out.values()):
        raise NothingToStrobeError(
            "no variant's heading crosses the reference heading(s) in this window while "
            f"turning faster than {min_rate_dps:g} °/s: nothing to strobe"
        )
    return out
