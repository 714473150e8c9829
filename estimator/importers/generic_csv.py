"""Generic IMU CSV tables, with header auto-detection or an explicit column mapping.

Recognised layouts (case-insensitive; units in parentheses or brackets, or as a name suffix):

* x-io (Fusion's ``sensor_data.csv``): ``Time (s), Gyroscope X (deg/s), ..., Accelerometer X (g),
  ..., Magnetometer X (uT), ...``;
* common variants: ``gyro_x``/``gyr_x``/``gx``/``wx``/``gyroscope x``, ``acc_x``/``accel_x``/``ax``,
  ``mag_x``/``mx``, time as ``t``/``time``/``timestamp``/``time_s``/``time_ms``/``time_us``/
  ``time_ns``; units ``deg/s``, ``dps``, ``rad/s``, ``g``, ``mg``, ``m/s^2``, ``m/s²``, ``mps2``,
  ``uT``, ``µT``, ``Gauss``.

An explicit ``mapping`` overrides detection key by key::

    {"t": "col", "t_unit": "s|ms|us|ns", "gyro": ["c1", "c2", "c3"], "gyro_unit": "rad/s|deg/s",
     "accel": [...], "accel_unit": "g|m/s^2", "mag": [...], "frame": "udb|frd|flu|rfu|ned|nwu|enu"}

Choices (documented behaviour):

* ``frame`` is the body frame of the sensor axes. Default: ``flu`` for the x-io layout (x-io's
  sensor frame: at Fusion's identity orientation in its default NWU convention, x points North,
  y West, z Up, i.e. x forward, y left, z up; its accelerometer reads +1 g on z when level),
  ``udb`` for any other file. Any right-handed three-letter code of F/B/L/R/U/D works (``frd``,
  ``rfu`` ...).
* A last line without a line end and with too few fields (a file cut short) is dropped with a
  warning.
* Time must strictly increase; a duplicate or decreasing timestamp is an error naming its line
  (nothing is silently dropped). Gaps and jitter are fine.
* Magnetometer: empty cells mean "no new reading"; a row that exactly repeats the previous row's
  three values is a held reading (x-io holds its ~20 Hz magnetometer at 100 Hz) and becomes a NaN
  row; the count goes into ``log.warnings``.
* Units not stated anywhere are guessed (accelerometer from |a| at rest, gyro rad/s unless the
  peaks exceed 35 rad/s, time from the median step) and the guess is reported in ``log.warnings``.
"""

from __future__ import annotations

import math
import re
from pathlib import Path
from typing import IO, Any

import numpy as np
import numpy.typing as npt
import pandas as pd

from estimator.errors import LogFormatError, UnknownFormatError
from estimator.importers._source import decode_text, read_string_table, source_bytes
from estimator.log import ImuLog, check_time

FloatArray = npt.NDArray[np.float64]

G0 = 9.80665  # m/s^2 per g
GYRO_SCALE = {"rad/s": 1.0, "deg/s": math.pi / 180.0, "dps": math.pi / 180.0}
ACCEL_SCALE = {"g": 1.0, "mg": 1e-3, "m/s^2": 1.0 / G0, "m/s2": 1.0 / G0, "mps2": 1.0 / G0}
TIME_SCALE = {"s": 1.0, "ms": 1e-3, "us": 1e-6, "ns": 1e-9}
MAPPING_KEYS = ("t", "t_unit", "gyro", "gyro_unit", "accel", "accel_unit", "mag", "frame")
FRAME_ALIASES = {"udb": "lfd", "ned": "frd", "nwu": "flu", "enu": "rfu"}
_AXIS_IN_UDB = {
    "f": (0.0, 1.0, 0.0),
    "b": (0.0, -1.0, 0.0),
    "l": (1.0, 0.0, 0.0),
    "r": (-1.0, 0.0, 0.0),
    "d": (0.0, 0.0, 1.0),
    "u": (0.0, 0.0, -1.0),
}
_UNIT_ALIASES = {
    "deg/s": "deg/s",
    "°/s": "deg/s",
    "dps": "deg/s",
    "degs": "deg/s",
    "deg_s": "deg/s",
    "rad/s": "rad/s",
    "rads": "rad/s",
    "rad_s": "rad/s",
    "rps": "rad/s",
    "g": "g",
    "mg": "mg",
    "m/s^2": "m/s^2",
    "m/s²": "m/s^2",
    "m/s2": "m/s^2",
    "mps2": "m/s^2",
    "m_s2": "m/s^2",
    "ut": "uT",
    "µt": "uT",
    "μt": "uT",
    "gauss": "Gauss",
    "ga": "Gauss",
    "mgauss": "mGauss",
    "nt": "nT",
    "s": "s",
    "sec": "s",
    "ms": "ms",
    "us": "us",
    "µs": "us",
    "μs": "us",
    "ns": "ns",
}
_GROUP_PREFIXES = {
    "gyro": ("gyroscope", "gyro", "gyr", "g", "w", "omega", "angular_velocity", "angvel", "rate"),
    "accel": ("accelerometer", "accel", "acc", "a", "acceleration", "linear_acceleration"),
    "mag": ("magnetometer", "mag", "m", "magnetic_field", "compass"),
}
_TIME_NAMES = ("t", "time", "timestamp", "times", "time_stamp", "stamp", "sec", "seconds")


def body_frame_matrix(code: str) -> FloatArray:
    """C_UDB_SRC for a body frame named by three axis letters (or an alias).

    Args:
        code: e.g. ``"frd"`` (x forward, y right, z down), ``"flu"``, ``"rfu"``, ``"udb"``;
            aliases ``ned`` = frd, ``nwu`` = flu, ``enu`` = rfu, ``udb`` = lfd.

    Returns:
        (3, 3) matrix with v_udb = C @ v_src (column j is source axis j in udb axes).

    Raises:
        ValueError: unknown letters, a repeated axis, or a left-handed frame.
    """
    key = FRAME_ALIASES.get(code.strip().lower(), code.strip().lower())
    if len(key) != 3 or any(c not in _AXIS_IN_UDB for c in key):
        raise ValueError(
            f"unknown frame {code!r}: use udb, frd, flu, rfu, ned, nwu, enu or three of F/B/L/R/U/D"
        )
    C = np.array([_AXIS_IN_UDB[c] for c in key]).T
    det = float(np.linalg.det(C))
    if abs(det) < 0.5:
        raise ValueError(f"frame {code!r} names the same axis twice")
    if det < 0:
        raise ValueError(f"frame {code!r} is left-handed")
    return C


def _parse_name(raw: str) -> tuple[str, str | None]:
    """Split ``"Gyroscope X (deg/s)"`` into (``"gyroscope x"``, ``"deg/s"``)."""
    name = raw.strip().lower()
    unit = None
    found = re.search(r"[\(\[]\s*([^\)\]]*?)\s*[\)\]]\s*$", name)
    if found:
        unit = _UNIT_ALIASES.get(found.group(1).replace(" ", ""), found.group(1))
        name = name[: found.start()].strip()
    return name, unit


def _axis_of(name: str, group: str) -> tuple[int, str | None] | None:
    """Return (axis index, unit-from-suffix) if ``name`` is an axis of ``group``."""
    for prefix in _GROUP_PREFIXES[group]:
        pat = rf"^{re.escape(prefix)}[\s_.\-]?(?:meas[\s_.\-]?)?([xyz])(?:[\s_.\-]+(.+))?$"
        found = re.match(pat, name)
        if found:
            suffix = found.group(2)
            unit = _UNIT_ALIASES.get(suffix) if suffix else None
            if suffix and unit is None:
                continue
            return "xyz".index(found.group(1)), unit
    return None


def _time_of(name: str) -> tuple[bool, str | None]:
    found = re.match(r"^(.*?)(?:[\s_.\-]+(s|sec|ms|us|µs|μs|ns))?$", name)
    base, suffix = (found.group(1), found.group(2)) if found else (name, None)
    if base in _TIME_NAMES:
        return True, _UNIT_ALIASES.get(suffix) if suffix else None
    return False, None


def detect_columns(columns: list[str]) -> dict[str, Any]:
    """Guess a mapping from header names (see the module docstring).

    Returns:
        Partial mapping with the keys found (``t``, ``gyro``, ``accel``, ``mag`` and their units).
    """
    found: dict[str, Any] = {}
    axes: dict[str, dict[int, str]] = {"gyro": {}, "accel": {}, "mag": {}}
    units: dict[str, str | None] = {}
    for col in columns:
        name, unit = _parse_name(col)
        is_time, t_unit = _time_of(name)
        if is_time and "t" not in found:
            found["t"] = col
            if unit or t_unit:
                found["t_unit"] = unit or t_unit
            continue
        for group in axes:
            hit = _axis_of(name, group)
            if hit and hit[0] not in axes[group]:
                axes[group][hit[0]] = col
                units.setdefault(group, unit or hit[1])
                break
    for group, got in axes.items():
        if len(got) == 3:
            found[group] = [got[0], got[1], got[2]]
            if units.get(group):
                found[f"{group}_unit"] = units[group]
    if "gyro" in found and "accel" in found:
        first_gyro, first_accel = str(found["gyro"][0]).lower(), str(found["accel"][0]).lower()
        if first_gyro.startswith("gyroscope ") and first_accel.startswith("accelerometer "):
            found["_layout"] = "x-io"
    return found


def _split_lines(text: str) -> tuple[int, str]:
    """Index of the header line (after ``#`` comments/blank lines) and the delimiter."""
    lines = text.splitlines()
    for i, line in enumerate(lines):
        if line.strip() and not line.lstrip().startswith("#"):
            counts = {d: line.count(d) for d in (",", ";", "\t")}
            delim = max(counts, key=lambda d: counts[d])
            return i, delim if counts[delim] else ","
    raise LogFormatError("the file has no header row")


def sniff(head: bytes) -> bool:
    """True if the first line that is not a comment names a time column, gyro and accelerometer."""
    text = head.decode("utf-8", errors="ignore")
    if "\x00" in text:
        return False
    try:
        i, delim = _split_lines(text)
    except LogFormatError:
        return False
    cols = [c.strip() for c in text.splitlines()[i].split(delim)]
    found = detect_columns(cols)
    return all(k in found for k in ("t", "gyro", "accel"))


def _resolve_mapping(columns: list[str], mapping: dict[str, Any] | None) -> dict[str, Any]:
    """Merge the detected mapping with the user's, checking every key and column."""
    user = dict(mapping or {})
    unknown = [k for k in user if k not in MAPPING_KEYS]
    if unknown:
        raise LogFormatError(
            f"unknown mapping key(s) {', '.join(map(repr, unknown))}; "
            f"allowed: {', '.join(MAPPING_KEYS)}"
        )
    detected = detect_columns(columns)
    out = {**detected, **user}
    missing = [k for k in ("t", "gyro", "accel") if k not in out]
    if missing:
        shown = ", ".join(repr(c) for c in columns[:30])
        raise UnknownFormatError(
            f"no {' / '.join(missing)} column(s) recognised in the CSV header; found columns: "
            f"{shown}. Give a mapping, e.g. {{'t': 'time', 'gyro': ['wx', 'wy', 'wz'], "
            f"'gyro_unit': 'rad/s', 'accel': ['ax', 'ay', 'az'], 'accel_unit': 'g'}}"
        )
    for key in ("t", "gyro", "accel", "mag"):
        if key not in out:
            continue
        cols = [out[key]] if key == "t" else out[key]
        if key != "t" and (not isinstance(cols, (list, tuple)) or len(cols) != 3):
            raise LogFormatError(f"mapping key {key!r} must be a list of three column names")
        for col in cols:
            if col not in columns:
                raise LogFormatError(
                    f"mapping key {key!r}: column {col!r} is not in the header "
                    f"(found: {', '.join(map(repr, columns[:30]))})",
                    column=str(col),
                )
    for key, table in (
        ("t_unit", TIME_SCALE),
        ("gyro_unit", GYRO_SCALE),
        ("accel_unit", ACCEL_SCALE),
    ):
        if key in out and out[key] not in table:
            raise LogFormatError(
                f"mapping key {key!r}: unknown unit {out[key]!r}; use one of {', '.join(table)}"
            )
    frame = out.get("frame") or ("flu" if out.get("_layout") == "x-io" else "udb")
    try:
        out["_C"] = body_frame_matrix(str(frame))
    except ValueError as exc:
        raise LogFormatError(f"mapping key 'frame': {exc}") from None
    out["frame"] = frame
    return out


def _numeric_block(df: pd.DataFrame, cols: list[str], lines: npt.NDArray[np.int64]) -> FloatArray:
    """Columns as float64; a non-numeric cell raises naming its line and column."""
    out = np.empty((len(df), len(cols)))
    for j, col in enumerate(cols):
        raw = df[col]
        values = pd.to_numeric(raw, errors="coerce")
        bad = values.isna() & raw.notna() & (raw.astype(str).str.strip() != "")
        if bad.any():
            i = int(np.flatnonzero(bad.to_numpy())[0])
            raise LogFormatError(
                f"not a number: {str(raw.iloc[i])[:40]!r}", line=int(lines[i]), column=col
            )
        out[:, j] = values.to_numpy(dtype=np.float64)
    return out


def _require_finite(block: FloatArray, cols: list[str], lines: npt.NDArray[np.int64]) -> None:
    bad = ~np.isfinite(block)
    if bad.any():
        row, c = (int(x[0]) for x in np.nonzero(bad))
        what = (
            "missing value" if np.isnan(block[row, c]) else f"value {block[row, c]} is not finite"
        )
        raise LogFormatError(what, line=int(lines[row]), column=cols[c])


def _guess_units(
    m: dict[str, Any], t: FloatArray, gyro: FloatArray, accel: FloatArray, warnings: list[str]
) -> None:
    """Fill in ``t_unit``, ``gyro_unit``, ``accel_unit`` not given, reporting each guess."""
    if "t_unit" not in m:
        step = float(np.median(np.diff(t))) if t.size > 1 else 0.0
        m["t_unit"] = "s" if step <= 1 else "ms" if step <= 1e3 else "us" if step <= 1e6 else "ns"
        warnings.append(f"time unit not stated: assumed {m['t_unit']} (median step {step:g})")
    if "accel_unit" not in m:
        norm = float(np.median(np.linalg.norm(accel, axis=1)))
        if 0.5 <= norm <= 2.0:
            m["accel_unit"] = "g"
        elif 5.0 <= norm <= 20.0:
            m["accel_unit"] = "m/s^2"
        else:
            raise LogFormatError(
                f"accelerometer unit not stated and median |a| = {norm:g} fits neither g nor "
                "m/s^2; give mapping['accel_unit']",
                column=m["accel"][0],
            )
        warnings.append(
            f"accelerometer unit not stated: assumed {m['accel_unit']} (median |a| {norm:.3g})"
        )
    if "gyro_unit" not in m:
        peak = float(np.max(np.abs(gyro))) if gyro.size else 0.0
        m["gyro_unit"] = "deg/s" if peak > 35.0 else "rad/s"
        warnings.append(f"gyro unit not stated: assumed {m['gyro_unit']} (peak {peak:.3g})")


def _hold_to_nan(mag: FloatArray, warnings: list[str]) -> FloatArray:
    """Rows repeating the previous reading exactly become NaN (no new reading)."""
    mag = mag.copy()
    prev = np.vstack([np.full((1, 3), np.nan), mag[:-1]])
    held = np.all(mag == prev, axis=1)
    if held.any():
        mag[held] = np.nan
        warnings.append(
            f"magnetometer: {int(held.sum())} rows repeat the previous reading (held value) and "
            f"were marked as no new reading; {int(np.isfinite(mag[:, 0]).sum())} readings kept"
        )
    return mag


def _read_table(text: str, warnings: list[str]) -> tuple[pd.DataFrame, npt.NDArray[np.int64]]:
    """The table as strings (blank rows removed) and each row's 1-based file line."""
    if not text.strip():
        raise LogFormatError("the file is empty")
    header_idx, delim = _split_lines(text)
    text = _drop_cut_last_line(text, header_idx, delim, warnings)
    try:
        df = read_string_table(text, skiprows=header_idx, sep=delim, skip_blank_lines=False)
    except pd.errors.EmptyDataError:
        raise LogFormatError("the file has no header row", line=header_idx + 1) from None
    df.columns = [str(c).strip() for c in df.columns]
    lines = np.arange(len(df)) + header_idx + 2
    keep = ~df.isna().all(axis=1).to_numpy()
    df, lines = df[keep].reset_index(drop=True), lines[keep]
    if len(df) == 0:
        raise LogFormatError("the log has no data rows", line=header_idx + 2)
    return df, lines


def parse_text(text: str, *, mapping: dict[str, Any] | None = None, name: str = "") -> ImuLog:
    """Parse CSV text into an ``ImuLog`` (see the module docstring for the rules).

    Raises:
        UnknownFormatError: the header has no recognisable time/gyro/accel columns and no mapping.
        LogFormatError: a mapping problem or a bad cell, naming the key, line and column.
    """
    warnings: list[str] = []
    df, lines = _read_table(text, warnings)
    m = _resolve_mapping(list(df.columns), mapping)
    t_raw = _numeric_block(df, [m["t"]], lines)[:, 0]
    gyro = _numeric_block(df, list(m["gyro"]), lines)
    accel = _numeric_block(df, list(m["accel"]), lines)
    _require_finite(t_raw[:, None], [m["t"]], lines)
    _require_finite(gyro, list(m["gyro"]), lines)
    _require_finite(accel, list(m["accel"]), lines)
    _check_t(t_raw, lines)
    _guess_units(m, t_raw, gyro, accel, warnings)
    C = m["_C"]
    t = t_raw * TIME_SCALE[m["t_unit"]]
    gyro = gyro * GYRO_SCALE[m["gyro_unit"]] @ C.T
    accel = accel * ACCEL_SCALE[m["accel_unit"]] @ C.T
    mag = None
    if "mag" in m:
        raw_mag = _numeric_block(df, list(m["mag"]), lines)
        if np.isinf(raw_mag).any():
            _require_finite(np.where(np.isnan(raw_mag), 0.0, raw_mag), list(m["mag"]), lines)
        mag = _hold_to_nan(raw_mag, warnings) @ C.T
        if np.isnan(mag).all():
            mag = None
    used = {m["t"], *m["gyro"], *m["accel"], *(m.get("mag") or [])}
    extra = {
        c: pd.to_numeric(df[c], errors="coerce").to_numpy(dtype=np.float64)
        for c in df.columns
        if c not in used
    }
    meta: dict[str, Any] = {
        "format": "generic_csv",
        "frame": m["frame"],
        "gyro_units_in": m["gyro_unit"],
        "accel_units_in": m["accel_unit"],
        "time_unit_in": m["t_unit"],
        "columns": {k: m[k] for k in ("t", "gyro", "accel", "mag") if k in m},
    }
    if name:
        meta["name"] = name
    return ImuLog(t=t, gyro=gyro, accel=accel, mag=mag, extra=extra, meta=meta, warnings=warnings)


def _drop_cut_last_line(text: str, header_idx: int, delim: str, warnings: list[str]) -> str:
    """Drop a last line without line end and with fewer fields than the header (file cut short)."""
    if text.endswith(("\n", "\r")):
        return text
    head, _, last = text.rpartition("\n")
    lines = text.splitlines()
    if len(lines) <= header_idx + 2 or last.count(delim) >= lines[header_idx].count(delim):
        return text
    warnings.append(f"the last line ({len(lines)}) is cut short (truncated file): dropped")
    return head + "\n"


def _check_t(t: FloatArray, lines: npt.NDArray[np.int64]) -> None:
    """``check_time``, naming file lines (``lines[i]`` is row i's line; blank lines are skipped)."""
    try:
        check_time(t, first_line=0)
    except LogFormatError as exc:
        line = int(lines[exc.line]) if exc.line is not None else None
        raise LogFormatError(exc.reason, line=line, column=exc.column) from None


def read(
    source: str | Path | bytes | IO[bytes], *, mapping: dict[str, Any] | None = None
) -> ImuLog:
    """Read a generic IMU CSV from a path, bytes or a binary file object.

    Args:
        source: the file.
        mapping: optional column mapping (see the module docstring); overrides detection per key.

    Returns:
        ``ImuLog`` in the canonical frame and units (gyro rad/s, accel g, udb body axes).
    """
    data, name = source_bytes(source)
    return parse_text(decode_text(data), mapping=mapping, name=name)
