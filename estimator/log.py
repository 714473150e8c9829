"""The canonical in-memory log: ``ImuLog``.

Every importer produces one, in the estimator's frame and units (DESIGN.md):

* body frame "udb": x = left wing, y = nose, z = down; earth frame x = West, y = North, z = Down;
* gyro in rad/s (right-handed about body axes), accelerometer = specific force in g
  (a level board at rest reads z = -1 g), magnetometer in any unit (direction only);
* attitudes (onboard estimate, truth) as row-major body->earth rotation matrices r0..r8.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np
import numpy.typing as npt

from estimator.errors import LogFormatError, NotReplayableError

FloatArray = npt.NDArray[np.float64]

RMAT_NAMES = tuple(f"r{i}" for i in range(9))
TRUE_RMAT_NAMES = tuple(f"true_r{i}" for i in range(9))
SENSOR_COLUMNS = {
    "gyro": ("gx", "gy", "gz"),
    "accel": ("ax", "ay", "az"),
    "mag": ("mx", "my", "mz"),
}


@dataclass
class ImuLog:
    """One log, in canonical frame and units. Arrays are float64 and C-contiguous.

    Attributes:
        t: (N,) seconds, strictly increasing.
        gyro: (N, 3) rad/s, body frame; ``None`` for logs without raw gyro (telemetry).
        accel: (N, 3) specific force in g, body frame; ``None`` together with gyro.
        mag: (N, 3) magnetometer, any unit, body frame; rows of NaN where there is no new
            reading (the estimator holds the last one). ``None`` if the log has no magnetometer.
        onboard: (N, 9) the logger's own attitude estimate r0..r8 (body->earth), NaN rows where
            absent; ``None`` if none.
        truth: (N, 9) ground-truth attitude r0..r8 (body->earth), NaN rows where unknown.
        score_mask: (N,) bool, the samples metrics score (e.g. BROAD's ``movement``); ``None``
            means all samples with truth.
        extra: other columns of the file, kept for plotting: name -> (N,) float64.
        meta: ``# key: value`` header lines and importer facts (``source``, ``format`` ...).
        warnings: recoverable problems found while importing, for the user to read.
    """

    t: FloatArray
    gyro: FloatArray | None
    accel: FloatArray | None
    mag: FloatArray | None = None
    onboard: FloatArray | None = None
    truth: FloatArray | None = None
    score_mask: npt.NDArray[np.bool_] | None = None
    extra: dict[str, FloatArray] = field(default_factory=dict)
    meta: dict[str, Any] = field(default_factory=dict)
    warnings: list[str] = field(default_factory=list)

    def __post_init__(self) -> None:
        self.t = np.ascontiguousarray(self.t, dtype=np.float64)
        n = self.t.shape[0]
        for name in ("gyro", "accel", "mag", "onboard", "truth"):
            arr = getattr(self, name)
            if arr is None:
                continue
            arr = np.ascontiguousarray(arr, dtype=np.float64)
            width = 9 if name in ("onboard", "truth") else 3
            if arr.shape != (n, width):
                raise ValueError(f"{name} must have shape ({n}, {width}), got {arr.shape}")
            setattr(self, name, arr)
        if (self.gyro is None) != (self.accel is None):
            raise ValueError("gyro and accel must both be present or both absent")
        if self.score_mask is not None:
            self.score_mask = np.asarray(self.score_mask, dtype=bool)
        self.extra = {k: np.ascontiguousarray(v, dtype=np.float64) for k, v in self.extra.items()}

    @property
    def n_samples(self) -> int:
        return int(self.t.shape[0])

    @property
    def duration_s(self) -> float:
        return float(self.t[-1] - self.t[0]) if self.n_samples > 1 else 0.0

    @property
    def rate_hz(self) -> float:
        """Median sample rate (robust to gaps)."""
        if self.n_samples < 2:
            return 0.0
        return float(1.0 / np.median(np.diff(self.t)))

    @property
    def has_truth(self) -> bool:
        return self.truth is not None

    @property
    def replayable(self) -> bool:
        return self.gyro is not None

    @property
    def sensors(self) -> list[str]:
        """Names of the sensor groups present: gyro, accel, mag, onboard, truth."""
        return [
            name
            for name in ("gyro", "accel", "mag", "onboard", "truth")
            if getattr(self, name) is not None
        ]

    def require_replayable(self) -> None:
        """Raise ``NotReplayableError`` for a log without raw gyro/accel."""
        if not self.replayable:
            raise NotReplayableError(
                "this log has no raw gyro/accelerometer data (e.g. MatrixPilot telemetry): "
                "it can be plotted but not replayed through an estimator"
            )

    def columns(self) -> dict[str, FloatArray]:
        """Every column by its canonical name (t, gx.., ax.., mx.., r0.., true_r0.., extras)."""
        out: dict[str, FloatArray] = {"t": self.t}
        for group, names in SENSOR_COLUMNS.items():
            arr = getattr(self, group)
            if arr is not None:
                out.update({nm: arr[:, i] for i, nm in enumerate(names)})
        if self.onboard is not None:
            out.update({nm: self.onboard[:, i] for i, nm in enumerate(RMAT_NAMES)})
        if self.truth is not None:
            out.update({nm: self.truth[:, i] for i, nm in enumerate(TRUE_RMAT_NAMES)})
        out.update(self.extra)
        return out


def check_time(t: FloatArray, *, first_line: int = 2) -> None:
    """Check that ``t`` is finite and strictly increasing.

    Args:
        t: (N,) seconds.
        first_line: file line number of ``t[0]`` so the error can name the line.

    Raises:
        LogFormatError: naming the first offending line.
    """
    if t.shape[0] == 0:
        raise LogFormatError("the log has no data rows")
    bad = np.flatnonzero(~np.isfinite(t))
    if bad.size:
        raise LogFormatError(
            "time is not a finite number", line=first_line + int(bad[0]), column="t"
        )
    step = np.diff(t)
    bad = np.flatnonzero(step <= 0)
    if bad.size:
        i = int(bad[0]) + 1
        kind = "duplicate" if step[i - 1] == 0 else "decreasing"
        raise LogFormatError(
            f"{kind} timestamp {float(t[i])} after {float(t[i - 1])}: time must strictly increase",
            line=first_line + i,
            column="t",
        )
