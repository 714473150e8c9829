"""PX4 ULog files, parsed with pyulog (used as a library).

Topics used:

* ``sensor_combined``: ``timestamp`` (µs since boot), ``gyro_rad[3]`` (rad/s),
  ``accelerometer_m_s2[3]`` (m/s², specific force), both in the FRD body frame. Its timestamps are
  the log's time base: t = timestamp · 1e-6 s.
* Magnetometer, the first of: ``vehicle_magnetometer`` ``magnetometer_ga[3]`` (calibrated, FRD),
  ``sensor_mag`` ``x, y, z`` (instance 0, assumed already rotated into FRD by the driver), or the
  ``magnetometer_ga[3]`` embedded in old ``sensor_combined`` messages (new reading where
  ``timestamp + magnetometer_timestamp_relative`` changes). Each reading is put on the first IMU
  row at or after its timestamp (nearest previous reading for that row); rows without a new
  reading are NaN. Gauss are kept (direction only).
* ``vehicle_attitude`` ``q[4]``: Hamilton w,x,y,z rotating FRD body into NED earth, interpolated
  (normalized linear interpolation with sign continuity) onto the IMU time base as ``onboard``;
  NaN outside its time range. It is PX4's estimate, a reference, not truth.

Frame changes (estimator.frames): v_udb = C_UDB_FRD @ v_frd, so a level board at rest, reading
(0, 0, -9.81) m/s² in FRD, reads (0, 0, -1) g in udb;
R_wnd_udb = C_WND_NED @ R_ned_frd @ C_UDB_FRDᵀ.
"""

from __future__ import annotations

import contextlib
import io
import logging
from pathlib import Path
from typing import IO, Any

import numpy as np
import numpy.typing as npt
from pyulog import ULog

from estimator.errors import LogFormatError
from estimator.frames import C_UDB_FRD, C_WND_NED, quat_wxyz_to_matrix
from estimator.importers._source import source_bytes
from estimator.log import ImuLog

logger = logging.getLogger(__name__)

FloatArray = npt.NDArray[np.float64]
G0 = 9.80665  # m/s^2 per g
ULOG_MAGIC = b"ULog\x01\x12\x35"
TOPICS = ["sensor_combined", "vehicle_magnetometer", "sensor_mag", "vehicle_attitude"]
RELATIVE_TIMESTAMP_INVALID = 0x7FFFFFFF


def sniff(head: bytes) -> bool:
    """True if ``head`` starts with the ULog magic bytes."""
    return head[:7] == ULOG_MAGIC


def _topic(ulog: ULog, name: str) -> dict[str, np.ndarray] | None:
    """Data of the lowest ``multi_id`` instance of ``name``, or None if absent/empty."""
    found = [d for d in ulog.data_list if d.name == name and len(d.data.get("timestamp", ())) > 0]
    if not found:
        return None
    return min(found, key=lambda d: d.multi_id).data


def _fields(data: dict[str, np.ndarray], topic: str, names: list[str]) -> FloatArray:
    missing = [n for n in names if n not in data]
    if missing:
        raise LogFormatError(
            f"topic {topic!r} lacks field(s) {', '.join(missing)}", column=missing[0]
        )
    return np.column_stack([np.asarray(data[n], dtype=np.float64) for n in names])


def _imu(
    sc: dict[str, np.ndarray], warnings: list[str]
) -> tuple[np.ndarray, FloatArray, FloatArray]:
    """Time (µs, int), gyro (rad/s, udb) and accel (g, udb) from sensor_combined, cleaned."""
    ts = np.asarray(sc["timestamp"], dtype=np.int64)
    gyro = _fields(sc, "sensor_combined", [f"gyro_rad[{i}]" for i in range(3)])
    acc = _fields(sc, "sensor_combined", [f"accelerometer_m_s2[{i}]" for i in range(3)])
    keep = np.isfinite(gyro).all(axis=1) & np.isfinite(acc).all(axis=1)
    if not keep.all():
        warnings.append(f"sensor_combined: {int((~keep).sum())} samples with NaN/Inf dropped")
    # keep only strictly increasing timestamps (a corrupt or reordered message would break t)
    running = np.maximum.accumulate(np.where(keep, ts, np.iinfo(np.int64).min))
    mono = keep & (ts > np.concatenate([[np.iinfo(np.int64).min], running[:-1]]))
    if (keep & ~mono).any():
        warnings.append(
            f"sensor_combined: {int((keep & ~mono).sum())} samples with non-increasing "
            "timestamp dropped"
        )
    if mono.sum() < 2:
        raise LogFormatError(
            "topic 'sensor_combined' has fewer than 2 valid samples", column="sensor_combined"
        )
    return ts[mono], gyro[mono] @ C_UDB_FRD.T, acc[mono] @ C_UDB_FRD.T / G0


def _mag_readings(
    ulog: ULog, sc: dict[str, np.ndarray]
) -> tuple[np.ndarray, FloatArray, str] | None:
    """(timestamps µs, (M, 3) FRD readings, source name) of the best magnetometer, or None."""
    vm = _topic(ulog, "vehicle_magnetometer")
    if vm is not None and "magnetometer_ga[0]" in vm:
        vals = _fields(vm, "vehicle_magnetometer", [f"magnetometer_ga[{i}]" for i in range(3)])
        return np.asarray(vm["timestamp"], np.int64), vals, "vehicle_magnetometer"
    sm = _topic(ulog, "sensor_mag")
    if sm is not None and "x" in sm:
        return (
            np.asarray(sm["timestamp"], np.int64),
            _fields(sm, "sensor_mag", ["x", "y", "z"]),
            "sensor_mag",
        )
    if "magnetometer_ga[0]" in sc and "magnetometer_timestamp_relative" in sc:
        rel = np.asarray(sc["magnetometer_timestamp_relative"], np.int64)
        ts = np.asarray(sc["timestamp"], np.int64) + rel
        vals = _fields(sc, "sensor_combined", [f"magnetometer_ga[{i}]" for i in range(3)])
        new = (rel != RELATIVE_TIMESTAMP_INVALID) & np.concatenate([[True], np.diff(ts) != 0])
        return ts[new], vals[new], "sensor_combined.magnetometer_ga"
    return None


def _mag_on(t_us: np.ndarray, ts: np.ndarray, vals: FloatArray) -> FloatArray:
    """Readings onto the IMU rows: each row gets the latest reading at or before it, once."""
    order = np.argsort(ts, kind="stable")
    ts, vals = ts[order], vals[order]
    idx = np.searchsorted(ts, t_us, side="right") - 1
    new = (idx >= 0) & (idx != np.concatenate([[-1], idx[:-1]]))
    out = np.full((t_us.shape[0], 3), np.nan)
    out[new] = vals[idx[new]]
    out[~np.isfinite(out).all(axis=1)] = np.nan
    return out @ C_UDB_FRD.T


def _attitude_on(t_us: np.ndarray, va: dict[str, np.ndarray]) -> FloatArray:
    """vehicle_attitude q (FRD->NED) interpolated onto t_us, as (N, 9) R_wnd_udb rows."""
    ts = np.asarray(va["timestamp"], dtype=np.float64)
    q = _fields(va, "vehicle_attitude", [f"q[{i}]" for i in range(4)])
    ok = np.isfinite(q).all(axis=1) & (np.linalg.norm(np.nan_to_num(q), axis=1) > 0.5)
    ts, q = ts[ok], q[ok]
    keep = np.concatenate([[True], np.diff(ts) > 0])
    ts, q = ts[keep], q[keep]
    out = np.full((t_us.shape[0], 9), np.nan)
    if ts.size < 2:
        return out
    flips = np.concatenate([[1.0], np.sign(np.einsum("ij,ij->i", q[1:], q[:-1]))])
    q = q * np.cumprod(np.where(flips == 0, 1.0, flips))[:, None]
    inside = (t_us >= ts[0]) & (t_us <= ts[-1])
    qi = np.column_stack([np.interp(t_us[inside], ts, q[:, k]) for k in range(4)])
    R_ned_frd = quat_wxyz_to_matrix(qi)
    out[inside] = (C_WND_NED @ R_ned_frd @ C_UDB_FRD.T).reshape(-1, 9)
    return out


def _load(data: bytes) -> tuple[ULog, str]:
    """Parse with pyulog, turning its exceptions and stdout chatter into errors/warnings."""
    chatter = io.StringIO()
    try:
        with contextlib.redirect_stdout(chatter):
            ulog = ULog(io.BytesIO(data), TOPICS)
    except Exception as exc:  # pyulog raises ULogException, struct.error, IndexError ...
        reason = str(exc).replace("\n", " ") or type(exc).__name__
        raise LogFormatError(f"unreadable ULog file (pyulog: {reason})") from None
    return ulog, chatter.getvalue().strip()


def read(
    source: str | Path | bytes | IO[bytes], *, mapping: dict[str, Any] | None = None
) -> ImuLog:
    """Read a PX4 ULog into an ``ImuLog`` (udb body, WND earth, rad/s, g, onboard attitude).

    Raises:
        LogFormatError: not a ULog, truncated header, or no usable ``sensor_combined``.
    """
    data, name = source_bytes(source)
    if not data:
        raise LogFormatError("the file is empty")
    if not sniff(data):
        raise LogFormatError("not a ULog file (missing the 'ULog' magic bytes)")
    ulog, chatter = _load(data)
    warnings: list[str] = []
    if chatter:
        logger.info("pyulog: %s", chatter)
        warnings.append(f"pyulog: {chatter[:200]}")
    if ulog.file_corruption:
        warnings.append("the ULog file is corrupt or truncated: only its readable part was used")
    sc = _topic(ulog, "sensor_combined")
    if sc is None:
        have = sorted({d.name for d in ulog.data_list})
        raise LogFormatError(
            f"no 'sensor_combined' topic (raw gyro/accel) in this ULog; topics: {', '.join(have)}",
            column="sensor_combined",
        )
    t_us, gyro, accel = _imu(sc, warnings)
    mag = None
    found = _mag_readings(ulog, sc)
    if found is not None:
        mag = _mag_on(t_us, found[0], found[1])
        if np.isnan(mag).all():
            mag = None
    else:
        warnings.append("no magnetometer topic in this ULog")
    va = _topic(ulog, "vehicle_attitude")
    onboard = _attitude_on(t_us, va) if va is not None else None
    if mapping:
        warnings.append("a column mapping was given but ULog topics have a fixed layout: ignored")
    meta: dict[str, Any] = {
        "format": "ulog",
        "frame": "udb (from PX4 FRD/NED)",
        "mag_source": found[2] if found else None,
        "onboard_source": "vehicle_attitude" if va is not None else None,
        "start_timestamp_us": int(ulog.start_timestamp),
    }
    if name:
        meta["name"] = name
    return ImuLog(
        t=t_us * 1e-6,
        gyro=gyro,
        accel=accel,
        mag=mag,
        onboard=onboard,
        meta=meta,
        warnings=warnings,
    )
