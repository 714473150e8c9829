"""NumPy ``.npz`` archives of raw IMU data, laid out as VQF's test data (``imu_data.npz``).

Arrays (names as VQF's examples use them, with common aliases):

* ``gyr`` (``gyro``) (N, 3) rad/s and ``acc`` (``accel``) (N, 3) m/s², required;
* ``mag`` (N, 3), any unit (µT in VQF's data), optional;
* time: ``t`` (N,) s, or ``sampling_rate`` (Hz) or ``Ts`` (s) as a scalar.

Frames: as in BROAD (the same lab's convention, established from the data: at rest the
accelerometer reads +9.81 m/s² along the axis that points up). The axes are read as
x = right, y = forward, z = up and turned into the udb body frame with the same half turn
about y as ``broad.C_UDB_IMU``; accel is divided by g0. A magnetometer sample that repeats the
previous one exactly is a held reading and becomes a NaN row (no new reading). Only numeric
arrays are read: ``allow_pickle`` stays off, so an archive cannot run code.
"""

from __future__ import annotations

import io
import zipfile
from pathlib import Path
from typing import IO, Any

import numpy as np
import numpy.typing as npt

from estimator.errors import LogFormatError
from estimator.importers._source import source_bytes
from estimator.importers.broad import C_UDB_IMU, G0, hold_to_nan
from estimator.log import ImuLog

FloatArray = npt.NDArray[np.float64]
ZIP_MAGIC = b"PK\x03\x04"
ALIASES: dict[str, tuple[str, ...]] = {
    "gyro": ("gyr", "gyro", "imu_gyr"),
    "accel": ("acc", "accel", "imu_acc"),
    "mag": ("mag", "imu_mag"),
}


def sniff(head: bytes) -> bool:
    """True for a zip archive whose first member is a ``.npy`` array (an ``.npz``)."""
    if not head.startswith(ZIP_MAGIC) or len(head) < 30:
        return False
    name_len = int.from_bytes(head[26:28], "little")
    return head[30 : 30 + name_len].endswith(b".npy")


def _array(arrays: Any, key: str, *, width: int | None, n: int | None) -> FloatArray:
    try:
        arr = np.asarray(arrays[key], dtype=np.float64)
    except (ValueError, TypeError) as exc:
        raise LogFormatError(f"array {key!r} is not numeric: {exc}", column=key) from None
    want = (n, width) if width else (n,)
    if arr.ndim != len(want) or (width and arr.shape[1] != width) or (n and arr.shape[0] != n):
        shape = "(N, 3)" if width else "(N,)"
        raise LogFormatError(f"array {key!r} has shape {arr.shape}, expected {shape}", column=key)
    if width:
        bad = np.flatnonzero(~np.isfinite(arr).all(axis=1))
    else:
        bad = np.flatnonzero(~np.isfinite(arr))
    if bad.size:
        raise LogFormatError(
            f"array {key!r}: sample {int(bad[0])} is not finite ({bad.size} such samples)",
            column=key,
        )
    return arr


def _find(arrays: Any, group: str) -> str | None:
    return next((k for k in ALIASES[group] if k in arrays.files), None)


def _time(arrays: Any, n: int) -> FloatArray:
    if "t" in arrays.files:
        t = _array(arrays, "t", width=None, n=n)
        bad = np.flatnonzero(np.diff(t) <= 0)
        if bad.size:
            k = int(bad[0]) + 1
            raise LogFormatError(
                f"array 't': sample {k} ({t[k]:g} s) is not after sample {k - 1} ({t[k - 1]:g} s)",
                column="t",
            )
        return t
    for key, to_rate in (("sampling_rate", lambda v: v), ("Ts", lambda v: 1.0 / v)):
        if key in arrays.files:
            value = np.asarray(arrays[key], dtype=np.float64)
            if value.shape != () or not np.isfinite(value) or value <= 0:
                raise LogFormatError(f"{key!r} must be one positive number", column=key)
            return np.arange(n) / float(to_rate(float(value)))
    raise LogFormatError("no time base: give 't' (s), 'sampling_rate' (Hz) or 'Ts' (s)")


def read(
    source: str | Path | bytes | IO[bytes], *, mapping: dict[str, Any] | None = None
) -> ImuLog:
    """Read an ``.npz`` of raw IMU arrays into an ``ImuLog`` (udb body, rad/s, g).

    Raises:
        LogFormatError: not an npz, a required array missing, a wrong shape, non-finite values.
    """
    data, name = source_bytes(source)
    if not data:
        raise LogFormatError("the file is empty")
    try:
        arrays = np.load(io.BytesIO(data), allow_pickle=False)
    except (ValueError, OSError, zipfile.BadZipFile, EOFError) as exc:
        raise LogFormatError(f"unreadable .npz archive: {exc}".replace("\n", " ")) from None
    if not isinstance(arrays, np.lib.npyio.NpzFile):
        raise LogFormatError("a single .npy array, not an .npz archive of named arrays")
    with arrays:
        keys = {g: _find(arrays, g) for g in ALIASES}
        for group in ("gyro", "accel"):
            if keys[group] is None:
                have = ", ".join(arrays.files) or "none"
                raise LogFormatError(
                    f"array {ALIASES[group][0]!r} ({group}) is missing; the archive has: {have}",
                    column=ALIASES[group][0],
                )
        gyr = _array(arrays, keys["gyro"], width=3, n=None)  # type: ignore[arg-type]
        n = gyr.shape[0]
        acc = _array(arrays, keys["accel"], width=3, n=n)  # type: ignore[arg-type]
        t = _time(arrays, n)
        warnings: list[str] = []
        mag = None
        if keys["mag"] is not None:
            raw = _array(arrays, keys["mag"], width=3, n=n)
            held, n_held = hold_to_nan(raw)
            mag = held @ C_UDB_IMU.T
            if n_held:
                warnings.append(f"magnetometer: {n_held} held samples marked as no new reading")
        files = list(arrays.files)
    if mapping:
        warnings.append("a column mapping was given but .npz archives are read by name: ignored")
    return ImuLog(
        t=t,
        gyro=gyr @ C_UDB_IMU.T,
        accel=(acc / G0) @ C_UDB_IMU.T,
        mag=mag,
        meta={"format": "npz", "name": name, "arrays": ",".join(files), "frame": "imu rfu -> udb"},
        warnings=warnings,
    )
