"""MatrixPilot ``SERIAL_UDB_EXTRA`` telemetry (``F2:`` lines), as an OpenLog records it.

Field list (MatrixPilot ``telemetry.c``, SERIAL_UDB_EXTRA; every field is ``<name><value>:``)::

    F2:T<tow ms>:S<radio_on><nav_capable><GPS_steering>:N<lat 1e-7 deg>:E<lon 1e-7 deg>:
    A<alt cm>:W<waypoint>:a<r0>:b<r1>:c<r2>:d<r3>:e<r4>:f<r5>:g<r6>:h<r7>:i<r8>:
    c<cog 1/100 deg>:s<sog cm/s>:cpu<%>:bmv<mV>:as<airspeed cm/s>:wvx<cm/s>:wvy:wvz:
    ma<mag earth x>:mb:mc:svs<satellites>:hd<hdop 1/100>:

``ma mb mc`` (magFieldEarth, the magnetometer vector rotated into the earth frame, raw counts)
and ``svs``/``hd`` are only in newer firmware; older lines end after ``wvz``. Every other F2 line
continues with ``p<n>i<pwm in>:``, ``p<n>o<pwm out>:``, ``imx imy imz`` (m), ``fgs`` (hex flags),
``ofc``, ``tx ty tz`` (cm/s), ``G<x>,<y>,<z>`` and ``stk``; they are kept in ``extra``
(``pwm_in_<n>``, ``pwm_out_<n>``, ``goal_x/y/z``, ``fgs`` parsed as hex). ``c`` appears twice
(r2, then cog): fields are read in order.

Result: ``gyro = accel = None`` (telemetry is not replayable), ``onboard`` = rmat / 16384 (RMAX)
— MatrixPilot's rmat convention is the estimator's own (body->earth, udb body, WND earth), so no
frame change. ``t`` = T / 1000 s (GPS time of week, advanced by 250 ms per line between fixes);
records whose T does not increase are dropped with a warning; if T is 0 throughout (no GPS), t is
synthesized at the nominal 4 Hz. Extras: ``gps_lat_deg``, ``gps_lon_deg``, ``gps_alt_m``,
``cog_deg``, ``sog_mps``, ``waypoint``, ``cpu_pct``, ``batt_mV``, ``airspeed_mps``, ``wind_*_mps``,
``mag_earth_x/y/z`` (earth frame, not body: named so), ``gps_sats``, ``hdop``, and the rest under
their telemetry names. Other line types (``F1:``, ``F4:`` ... ``F16:``, blank, OpenLog banners)
are ignored, counted in ``log.warnings``. A malformed value in an F2 line is an error naming its
line and field, except in the last line of a file that does not end with a newline (an OpenLog
cut off mid-line): that line is dropped with a warning.
"""

from __future__ import annotations

import re
from pathlib import Path
from typing import IO, Any

import numpy as np
import numpy.typing as npt

from estimator.errors import LogFormatError
from estimator.importers._source import source_bytes
from estimator.log import ImuLog

FloatArray = npt.NDArray[np.float64]
RMAX = 16384.0
NOMINAL_RATE_HZ = 4.0
RMAT_FIELDS = tuple("abcdefghi")
# telemetry name -> (extra column name, scale to SI-ish units)
NAMED = {
    "N": ("gps_lat_deg", 1e-7),
    "E": ("gps_lon_deg", 1e-7),
    "A": ("gps_alt_m", 0.01),
    "W": ("waypoint", 1.0),
    "cog": ("cog_deg", 0.01),
    "s": ("sog_mps", 0.01),
    "cpu": ("cpu_pct", 1.0),
    "bmv": ("batt_mV", 1.0),
    "as": ("airspeed_mps", 0.01),
    "wvx": ("wind_x_mps", 0.01),
    "wvy": ("wind_y_mps", 0.01),
    "wvz": ("wind_z_mps", 0.01),
    "ma": ("mag_earth_x", 1.0),
    "mb": ("mag_earth_y", 1.0),
    "mc": ("mag_earth_z", 1.0),
    "svs": ("gps_sats", 1.0),
    "hd": ("hdop", 0.01),
    "imx": ("imu_x_m", 1.0),
    "imy": ("imu_y_m", 1.0),
    "imz": ("imu_z_m", 1.0),
    "tx": ("imu_vx_cmps", 1.0),
    "ty": ("imu_vy_cmps", 1.0),
    "tz": ("imu_vz_cmps", 1.0),
}
_FIELD = re.compile(r"^([A-Za-z]+)(.*)$")
_INT = re.compile(r"^[+-]?\d+$")
_PWM = re.compile(r"^p(\d+)([io])([+-]?\d+)$")


def sniff(head: bytes) -> bool:
    """True if one of the first lines starts with ``F2:T``."""
    text = head.decode("latin-1")
    return any(line.lstrip().startswith("F2:T") for line in text.splitlines()[:50])


def _value(key: str, raw: str, line_no: int) -> float | list[float]:
    """One field's value; raises naming the line and field when it is not a number."""
    if key == "fgs":
        try:
            return float(int(raw, 16))
        except ValueError:
            raise LogFormatError(
                f"field 'fgs' is not hexadecimal: {raw[:20]!r}", line=line_no, column="fgs"
            ) from None
    if key == "G":
        parts = raw.split(",")
        if len(parts) != 3 or not all(_INT.match(p.strip()) for p in parts):
            raise LogFormatError(
                f"field 'G' must be three integers x,y,z: {raw[:30]!r}", line=line_no, column="G"
            )
        return [float(p) for p in parts]
    if not _INT.match(raw):
        raise LogFormatError(
            f"field {key!r} is not an integer: {raw[:20]!r}", line=line_no, column=key
        )
    return float(raw)


def parse_line(line: str, line_no: int) -> dict[str, float]:
    """Parse one ``F2:`` line into telemetry name -> value (``r0..r8`` for rmat, ``cog`` for the
    second ``c``, ``S`` split into ``radio_on``, ``nav_capable``, ``gps_steering``).

    Raises:
        LogFormatError: a field that is not ``<letters><number>``, or missing T / a..i.
    """
    fields = line.strip().split(":")
    out: dict[str, float] = {}
    seen_rmat = 0
    for raw_field in fields[1:]:
        raw_field = raw_field.strip()
        if not raw_field:
            continue
        pwm = _PWM.match(raw_field)
        if pwm:
            kind = "in" if pwm.group(2) == "i" else "out"
            out[f"pwm_{kind}_{pwm.group(1)}"] = float(pwm.group(3))
            continue
        if raw_field.startswith("fgs"):
            key, raw = "fgs", raw_field[3:]
        else:
            found = _FIELD.match(raw_field)
            if not found:
                raise LogFormatError(f"malformed field {raw_field[:20]!r}", line=line_no)
            key, raw = found.groups()
        if key == "S":
            if not re.fullmatch(r"[01]{3}", raw):
                raise LogFormatError(
                    f"field 'S' must be three 0/1 flags: {raw[:10]!r}", line=line_no, column="S"
                )
            out.update(
                radio_on=float(raw[0]), nav_capable=float(raw[1]), gps_steering=float(raw[2])
            )
            continue
        if key in RMAT_FIELDS and seen_rmat < 9 and key == RMAT_FIELDS[seen_rmat]:
            out[f"r{seen_rmat}"] = float(_value(key, raw, line_no))  # type: ignore[arg-type]
            seen_rmat += 1
            continue
        if key == "c" and seen_rmat == 9:
            key = "cog"
        value = _value(key, raw, line_no)
        if isinstance(value, list):
            out.update({f"goal_{a}": v for a, v in zip("xyz", value, strict=True)})
        else:
            out[key] = value
    if "T" not in out:
        raise LogFormatError("F2 line has no time field 'T'", line=line_no, column="T")
    if seen_rmat < 9:
        raise LogFormatError(
            f"F2 line has only {seen_rmat} of the 9 rmat fields a..i",
            line=line_no,
            column=RMAT_FIELDS[seen_rmat],
        )
    return out


def _time(
    tow_ms: FloatArray, lines: list[int], warnings: list[str]
) -> tuple[FloatArray, np.ndarray]:
    """Seconds and the mask of records kept (strictly increasing T)."""
    if np.all(tow_ms == 0):
        warnings.append(
            f"no GPS time (T = 0 throughout): time synthesized at {NOMINAL_RATE_HZ:g} Hz"
        )
        return np.arange(tow_ms.size) / NOMINAL_RATE_HZ, np.ones(tow_ms.size, bool)
    keep = np.zeros(tow_ms.size, bool)
    last = -np.inf
    for i, v in enumerate(tow_ms):
        if v > last:
            keep[i], last = True, v
    dropped = np.flatnonzero(~keep)
    if dropped.size:
        warnings.append(
            f"{dropped.size} F2 records with non-increasing time T dropped "
            f"(first at line {lines[int(dropped[0])]})"
        )
    return tow_ms[keep] / 1000.0, keep


def parse_text(text: str, *, name: str = "") -> ImuLog:
    """Parse an OpenLog capture of MatrixPilot telemetry (see the module docstring)."""
    records: list[dict[str, float]] = []
    lines: list[int] = []
    ignored = 0
    all_lines = text.splitlines()
    cut_short = bool(text) and not text.endswith(("\n", "\r"))
    warnings: list[str] = []
    for line_no, line in enumerate(all_lines, start=1):
        stripped = line.strip()
        if stripped.startswith("F2:"):
            try:
                records.append(parse_line(stripped, line_no))
            except LogFormatError:
                if not (cut_short and line_no == len(all_lines)):
                    raise
                warnings.append(f"the last line ({line_no}) is cut short (truncated file): dropped")
                continue
            lines.append(line_no)
        elif stripped:
            ignored += 1
    if not records:
        raise LogFormatError("no F2: telemetry lines in the file")
    if ignored:
        warnings.append(f"{ignored} non-F2 lines (F1:, F4: ... headers, banners) ignored")
    tow = np.array([r["T"] for r in records])
    t, keep = _time(tow, lines, warnings)
    recs = [r for r, k in zip(records, keep, strict=True) if k]
    rmat = np.array([[r[f"r{i}"] for i in range(9)] for r in recs]) / RMAX
    keys = sorted({k for r in recs for k in r} - {"T", *(f"r{i}" for i in range(9))})
    extra: dict[str, FloatArray] = {}
    for key in keys:
        col, scale = NAMED.get(key, (key, 1.0))
        extra[col] = np.array([r.get(key, np.nan) for r in recs]) * scale
    meta: dict[str, Any] = {
        "format": "matrixpilot_f2",
        "frame": "udb (MatrixPilot rmat)",
        "source": "MatrixPilot SERIAL_UDB_EXTRA telemetry",
    }
    if name:
        meta["name"] = name
    return ImuLog(
        t=t, gyro=None, accel=None, onboard=rmat, extra=extra, meta=meta, warnings=warnings
    )


def read(
    source: str | Path | bytes | IO[bytes], *, mapping: dict[str, Any] | None = None
) -> ImuLog:
    """Read MatrixPilot F2 telemetry from a path, bytes or a binary file object.

    Returns:
        A non-replayable ``ImuLog`` (``gyro``/``accel`` None) with ``onboard`` rmat (N, 9).

    Raises:
        LogFormatError: binary data, no F2 lines, or a malformed field (line and field named).
    """
    del mapping  # fixed layout
    data, name = source_bytes(source)
    if not data.strip():
        raise LogFormatError("the file is empty")
    if b"\x00" in data:
        raise LogFormatError(
            "NUL byte: binary data, not telemetry text",
            line=data[: data.index(b"\x00")].count(b"\n") + 1,
        )
    # OpenLog captures are ASCII; latin-1 never fails, so a stray byte is named by its field
    return parse_text(data.decode("latin-1"), name=name)
