"""BROAD benchmark trials (HDF5, read with h5py).

BROAD (Laidig, Caruso, Cereatti, Seel, Data 6(7):72, 2021; CC-BY-4.0) stores per trial:
``imu_gyr`` (N, 3) rad/s, ``imu_acc`` (N, 3) m/s², ``imu_mag`` (N, 3) µT, ``opt_quat`` (N, 4)
w,x,y,z rotating IMU coordinates into ENU (NaN rows where the markers were occluded),
``opt_pos`` (N, 3) m, ``movement`` (N,) bool and the root attribute ``sampling_rate`` (Hz).

Frames (established from the data, checked by the tests over every trial):

* At rest the accelerometer reads about +9.81 m/s² along the IMU axis that points up (specific
  force), and ``opt_quat``'s earth Up seen in IMU axes (row 2 of R_enu_imu) agrees with it, so
  the quaternion is IMU->ENU (body->earth), Hamilton.
* The IMU has no "nose"; we read its axes as x = right, y = forward, z = up ("rfu"), so
  C_UDB_IMU = diag(-1, 1, -1) (a half turn about y). Then an IMU aligned with ENU is the udb board
  level and nose North: R_wnd_udb = C_WND_ENU @ R_enu_imu @ C_UDB_IMUᵀ = I.
* gyro, accel and mag are rotated by C_UDB_IMU; accel is divided by g0 (a level board at rest
  reads (0, 0, -1) g in udb); mag stays in µT, and a sample repeating the previous one exactly is a
  held reading (the magnetometer runs slower than 285.7 Hz) and becomes a NaN row.
* ``movement`` becomes ``score_mask`` and the extra column ``movement`` (0/1); ``opt_pos`` is kept
  as extras ``opt_pos_x/y/z`` (m, optical frame).
"""

from __future__ import annotations

import io
import logging
from pathlib import Path
from typing import IO, Any

import h5py
import numpy as np
import numpy.typing as npt

from estimator.errors import LogFormatError
from estimator.frames import C_WND_ENU, quat_wxyz_to_matrix
from estimator.importers._source import source_bytes
from estimator.log import ImuLog, check_time

logger = logging.getLogger(__name__)

FloatArray = npt.NDArray[np.float64]
G0 = 9.80665  # m/s^2 per g
HDF5_SIGNATURE = b"\x89HDF\r\n\x1a\n"
C_UDB_IMU = np.array([[-1.0, 0, 0], [0, 1, 0], [0, 0, -1]])
"""BROAD IMU axes (read as x right, y forward, z up) -> udb: v_udb = C_UDB_IMU @ v_imu."""
REQUIRED = ("imu_gyr", "imu_acc")


def sniff(head: bytes) -> bool:
    """True for an HDF5 file (signature at offset 0 or at a user-block offset 512, 1024 ...)."""
    return any(head[off : off + 8] == HDF5_SIGNATURE for off in (0, 512, 1024, 2048))


def _dataset(f: h5py.File, name: str, width: int | None, n: int | None) -> FloatArray:
    """Read ``name`` as float64 and check its shape, naming the dataset on failure."""
    if name not in f:
        raise LogFormatError(
            f"HDF5 dataset {name!r} is missing (have: {', '.join(f.keys())})", column=name
        )
    obj = f[name]
    if not isinstance(obj, h5py.Dataset):
        raise LogFormatError(f"{name!r} is a group, not a dataset", column=name)
    arr = np.asarray(obj[()], dtype=np.float64)
    want = (n if n is not None else arr.shape[0],) + ((width,) if width else ())
    if arr.shape != want:
        raise LogFormatError(
            f"dataset {name!r} has shape {arr.shape}, expected {want}", column=name
        )
    return arr


def _require_finite(arr: FloatArray, name: str) -> None:
    bad = np.flatnonzero(~np.isfinite(arr).all(axis=1))
    if bad.size:
        raise LogFormatError(
            f"dataset {name!r}: sample {int(bad[0])} is not finite ({bad.size} such samples)",
            column=name,
        )


def hold_to_nan(mag: FloatArray) -> tuple[FloatArray, int]:
    prev = np.vstack([np.full((1, 3), np.nan), mag[:-1]])
    held = np.all(mag == prev, axis=1)
    out = mag.copy()
    out[held] = np.nan
    return out, int(held.sum())


def _truth(q: FloatArray) -> FloatArray:
    """(N, 4) IMU->ENU quaternions (NaN rows allowed) -> (N, 9) R_wnd_udb rows, NaN kept."""
    out = np.full((q.shape[0], 9), np.nan)
    ok = np.isfinite(q).all(axis=1) & (np.linalg.norm(np.nan_to_num(q), axis=1) > 0.5)
    R_enu_imu = quat_wxyz_to_matrix(q[ok])
    out[ok] = (C_WND_ENU @ R_enu_imu @ C_UDB_IMU.T).reshape(-1, 9)
    return out


def _parse(f: h5py.File, name: str) -> ImuLog:
    rate = f.attrs.get("sampling_rate")
    try:
        rate_hz = float(np.asarray(rate).reshape(()))
    except (TypeError, ValueError):
        raise LogFormatError(
            f"root attribute 'sampling_rate' is missing or not a number: {rate!r}",
            column="sampling_rate",
        ) from None
    if not np.isfinite(rate_hz) or rate_hz <= 0:
        raise LogFormatError(f"sampling_rate must be > 0, got {rate_hz}", column="sampling_rate")
    gyr = _dataset(f, "imu_gyr", 3, None)
    n = gyr.shape[0]
    acc = _dataset(f, "imu_acc", 3, n)
    _require_finite(gyr, "imu_gyr")
    _require_finite(acc, "imu_acc")
    t = np.arange(n) / rate_hz
    check_time(t)
    warnings: list[str] = []
    mag = None
    if "imu_mag" in f:
        raw = _dataset(f, "imu_mag", 3, n)
        raw[~np.isfinite(raw).all(axis=1)] = np.nan
        held, n_held = hold_to_nan(raw)
        mag = held @ C_UDB_IMU.T
        if n_held:
            warnings.append(f"magnetometer: {n_held} held samples marked as no new reading")
    truth = score = None
    if "opt_quat" in f:
        q = _dataset(f, "opt_quat", 4, n)
        truth = _truth(q)
        missing = int(np.isnan(truth[:, 0]).sum())
        if missing:
            warnings.append(f"truth: {missing} of {n} samples have no optical reference (occluded)")
    extra: dict[str, FloatArray] = {}
    if "movement" in f:
        score = _dataset(f, "movement", None, n) != 0
        extra["movement"] = score.astype(np.float64)
    if "opt_pos" in f:
        pos = _dataset(f, "opt_pos", 3, n)
        extra.update({f"opt_pos_{a}": pos[:, i] for i, a in enumerate("xyz")})
    meta: dict[str, Any] = {
        "format": "broad",
        "frame": "udb (from BROAD IMU axes read as rfu)",
        "rate_hz": rate_hz,
        "source": "BROAD (Laidig et al., Data 6(7):72, 2021), CC-BY-4.0",
    }
    if name:
        meta["name"] = name
    info = f.attrs.get("info")
    if info is not None:
        meta["info"] = info.decode() if isinstance(info, bytes) else str(info)
    return ImuLog(
        t=t,
        gyro=gyr @ C_UDB_IMU.T,
        accel=acc @ C_UDB_IMU.T / G0,
        mag=mag,
        truth=truth,
        score_mask=score,
        extra=extra,
        meta=meta,
        warnings=warnings,
    )


def read(
    source: str | Path | bytes | IO[bytes], *, mapping: dict[str, Any] | None = None
) -> ImuLog:
    """Read a BROAD trial into an ``ImuLog`` (udb body, WND earth, rad/s, g; truth from opt_quat).

    Args:
        source: path, bytes or binary file object of the ``.hdf5`` file.
        mapping: not used (the layout is fixed); a warning says so if one is given.

    Raises:
        LogFormatError: not HDF5, truncated, or a dataset missing / of the wrong shape.
    """
    data, name = source_bytes(source)
    if not data:
        raise LogFormatError("the file is empty")
    if not sniff(data[:4096]):
        raise LogFormatError("not an HDF5 file (no HDF5 signature)")
    try:
        with h5py.File(io.BytesIO(data), "r") as f:
            log = _parse(f, name)
    except LogFormatError:
        raise
    except (OSError, KeyError, ValueError, TypeError, RuntimeError) as exc:
        reason = str(exc).replace("\n", " ")
        if "truncated" in reason or "eof" in reason.lower():
            reason = f"truncated HDF5 file ({reason})"
        raise LogFormatError(f"unreadable HDF5 file: {reason}") from None
    if mapping:
        log.warnings.append(
            "a column mapping was given but BROAD files have a fixed layout: ignored"
        )
    return log
