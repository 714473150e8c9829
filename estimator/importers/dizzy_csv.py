"""Canonical "dizzy CSV" logs (DESIGN.md), as the OpenLog would hold them.

Optional ``# key: value`` lines, then a header row, then numeric rows. Columns: ``t`` (s,
strictly increasing), ``gx gy gz``, ``ax ay az``, optional ``mx my mz`` (empty cells where
there is no new reading), optional onboard estimate ``r0..r8``, optional truth
``true_r0..true_r8``. Unknown columns are kept in ``ImuLog.extra``.

Header keys understood: ``gyro_units`` (rad/s | deg/s), ``accel_units`` (g | m/s^2),
``frame``, ``source``, ``rate_hz``; every key is kept in ``ImuLog.meta``.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import IO

import numpy as np
import pandas as pd

from estimator.errors import LogFormatError
from estimator.importers._source import (
    decode_text,
    read_float_table,
    read_string_table,
    source_bytes,
)
from estimator.log import RMAT_NAMES, SENSOR_COLUMNS, TRUE_RMAT_NAMES, ImuLog, check_time

G0 = 9.80665  # m/s^2 per g
REQUIRED = ("t", *SENSOR_COLUMNS["gyro"], *SENSOR_COLUMNS["accel"])
KNOWN_GROUPS = (SENSOR_COLUMNS["mag"], RMAT_NAMES, TRUE_RMAT_NAMES)
GYRO_SCALE = {"rad/s": 1.0, "deg/s": math.pi / 180.0, "dps": math.pi / 180.0}
ACCEL_SCALE = {"g": 1.0, "m/s^2": 1.0 / G0, "m/s2": 1.0 / G0}


def sniff(head: bytes) -> bool:
    """True if ``head`` (the file's first bytes) looks like a dizzy CSV."""
    try:
        text = head.decode("utf-8")
    except UnicodeDecodeError:
        text = head[: max(0, len(head) - 4)].decode("utf-8", errors="strict") if head else ""
    for line in text.splitlines():
        if line.startswith("#") or not line.strip():
            continue
        cols = [c.strip() for c in line.split(",")]
        return all(c in cols for c in REQUIRED)
    return False


def _split_header(text: str) -> tuple[dict[str, str], int]:
    """Return the ``# key: value`` metadata and the number of leading comment/blank lines."""
    meta: dict[str, str] = {}
    n = 0
    start = 0
    while start < len(text):  # line by line, without splitting the whole (large) text
        end = text.find("\n", start)
        end = len(text) if end < 0 else end
        stripped = text[start:end].strip()
        if stripped.startswith("#"):
            key, sep, value = stripped.lstrip("#").partition(":")
            if sep:
                meta[key.strip()] = value.strip()
            n += 1
        elif not stripped:
            n += 1
        else:
            break
        start = end + 1
    return meta, n


def _numeric(df: pd.DataFrame, header_line: int) -> dict[str, np.ndarray]:
    """Convert every column to float64, naming the first non-numeric cell on failure."""
    out: dict[str, np.ndarray] = {}
    for col in df.columns:
        raw = df[col]
        if raw.dtype.kind in "fiu":
            out[col] = raw.to_numpy(dtype=np.float64)
            continue
        values = pd.to_numeric(raw, errors="coerce")
        bad = values.isna() & raw.notna() & (raw.astype(str).str.strip() != "")
        if bad.any():
            i = int(np.flatnonzero(bad.to_numpy())[0])
            cell = str(raw.iloc[i]).strip()
            reason = (
                "value NaN is not finite"
                if cell.lower().lstrip("+-") == "nan"
                else f"not a number: {cell[:40]!r}"
            )
            raise LogFormatError(reason, line=header_line + 1 + i, column=col)
        out[col] = np.asarray(values, dtype=np.float64)
    return out


def _check_finite(
    cols: dict[str, np.ndarray], names: list[str], header_line: int, *, allow_empty: bool
) -> None:
    for name in names:
        values = cols[name]
        bad = np.isinf(values) if allow_empty else ~np.isfinite(values)
        if bad.any():
            row = int(np.flatnonzero(bad)[0])
            value = values[row]
            what = "missing value" if np.isnan(value) else f"value {float(value)} is not finite"
            raise LogFormatError(what, line=header_line + 1 + row, column=name)


def _read_strings(text: str, n_comment: int) -> pd.DataFrame:
    """The careful path's table: every cell a string (empty cells NaN), names stripped."""
    header_line = n_comment + 1
    try:
        df = read_string_table(text, skiprows=n_comment)
    except pd.errors.EmptyDataError:
        raise LogFormatError("the file has no header row", line=header_line) from None
    df.columns = [str(c).strip() for c in df.columns]
    dupes = df.columns[df.columns.duplicated()].tolist()
    if dupes:
        raise LogFormatError(f"duplicate column(s) {', '.join(dupes)}", line=header_line)
    return df


def parse_text(text: str, *, name: str = "") -> ImuLog:
    """Parse the text of a dizzy CSV into an ``ImuLog`` (see :func:`parse_bytes`).

    Raises:
        LogFormatError: naming the line and column of the first problem.
    """
    return parse_bytes(text.encode("utf-8"), name=name)


def parse_bytes(data: bytes, *, name: str = "") -> ImuLog:
    """Parse a dizzy CSV's bytes into an ``ImuLog``.

    A well-formed file takes Arrow's multi-threaded float reader, straight from the bytes;
    any other falls back to reading strings, which names the line and column of the first
    problem (so both paths refuse the same files with the same message).

    Raises:
        LogFormatError: naming the line and column of the first problem.
    """
    fast = _parse_fast(data, name)
    if fast is not None:
        return fast
    return _parse_strings(decode_text(data), name)


def _parse_fast(data: bytes, name: str) -> ImuLog | None:
    """The fast path, or ``None`` when the file is not plainly well formed."""
    start = 3 if data.startswith(b"\xef\xbb\xbf") else 0
    head_end = data.find(b"\n", start)
    lines_seen = 0
    while head_end >= 0:  # comment and blank lines, then the header row
        line = data[start:head_end].strip()
        if line and not line.startswith(b"#"):
            break
        lines_seen += 1
        start, head_end = head_end + 1, data.find(b"\n", head_end + 1)
    if head_end < 0:
        return None
    try:
        head = data[:start].decode("utf-8-sig")
        names = [c.strip() for c in data[start:head_end].decode("utf-8").split(",")]
    except UnicodeDecodeError:
        return None
    if "\x00" in head or any(c not in names for c in REQUIRED):
        return None
    meta, n_comment = _split_header(head)
    if n_comment != lines_seen:
        return None
    table = read_float_table(memoryview(data)[head_end + 1 :], names)
    if table is None:
        return None
    return _build(table, names, meta, n_comment, name)


def _parse_strings(text: str, name: str) -> ImuLog:
    """The careful path: read as strings, then name the first bad row, name or cell."""
    if not text or text.isspace():
        raise LogFormatError("the file is empty")
    meta, n_comment = _split_header(text)
    header_line = n_comment + 1
    strings = _read_strings(text, n_comment)
    names = list(strings.columns)
    missing = [c for c in REQUIRED if c not in names]
    if missing:
        raise LogFormatError(
            f"missing required column(s) {', '.join(missing)}; header has: {', '.join(names[:20])}",
            line=header_line,
        )
    return _build(_numeric(strings, header_line), names, meta, n_comment, name)


def _build(
    cols: dict[str, np.ndarray], names: list[str], meta: dict[str, str], n_comment: int, name: str
) -> ImuLog:
    """Check the float columns and assemble the log."""
    header_line = n_comment + 1
    _check_finite(cols, list(REQUIRED), header_line, allow_empty=False)
    t = cols["t"]
    check_time(t, first_line=header_line + 1)

    gyro_units = meta.get("gyro_units", "rad/s")
    accel_units = meta.get("accel_units", "g")
    if gyro_units not in GYRO_SCALE:
        raise LogFormatError(f"unknown gyro_units {gyro_units!r}; use rad/s or deg/s", line=1)
    if accel_units not in ACCEL_SCALE:
        raise LogFormatError(f"unknown accel_units {accel_units!r}; use g or m/s^2", line=1)

    def group(group_names: tuple[str, ...], *, optional_cells: bool) -> np.ndarray | None:
        present = [c for c in group_names if c in cols]
        if not present:
            return None
        if len(present) != len(group_names):
            absent = [c for c in group_names if c not in cols]
            raise LogFormatError(
                f"incomplete column group: missing {', '.join(absent)}", line=header_line
            )
        _check_finite(cols, list(group_names), header_line, allow_empty=optional_cells)
        return np.column_stack([cols[c] for c in group_names])

    gyro = group(SENSOR_COLUMNS["gyro"], optional_cells=False) * GYRO_SCALE[gyro_units]
    accel = group(SENSOR_COLUMNS["accel"], optional_cells=False) * ACCEL_SCALE[accel_units]
    mag = group(SENSOR_COLUMNS["mag"], optional_cells=True)
    warnings: list[str] = []
    if mag is not None:
        empty = np.isnan(mag)
        partial = empty.any(axis=1) & ~empty.all(axis=1)
        if partial.any():
            row = int(np.flatnonzero(partial)[0])
            raise LogFormatError(
                "magnetometer row is partly empty (mx, my, mz must all be set or all empty)",
                line=header_line + 1 + row,
            )
        if empty.all():
            mag = None
            warnings.append("the magnetometer columns are all empty: treated as no magnetometer")
    onboard = group(RMAT_NAMES, optional_cells=True)
    truth = group(TRUE_RMAT_NAMES, optional_cells=True)
    known = set(REQUIRED).union(*KNOWN_GROUPS)
    extra = {c: cols[c] for c in names if c not in known}
    score_mask = None
    if "movement" in extra:  # BROAD's scoring mask, kept as a 0/1 column by the converter
        score_mask = np.nan_to_num(extra["movement"]) > 0.5
    meta_out: dict[str, object] = {**meta, "format": "dizzy_csv"}
    if name:
        meta_out["name"] = name
    return ImuLog(
        t=t,
        gyro=gyro,
        accel=accel,
        mag=mag,
        onboard=onboard,
        truth=truth,
        extra=extra,
        meta=meta_out,
        warnings=warnings,
        score_mask=score_mask,
    )


def read(source: str | Path | bytes | IO[bytes], *, mapping: dict | None = None) -> ImuLog:
    """Read a dizzy CSV from a path, bytes or a binary file object."""
    del mapping  # the canonical format needs none
    data, name = source_bytes(source)
    return parse_bytes(data, name=name)


def _fmt(values: np.ndarray) -> list[str]:
    return ["" if np.isnan(v) else repr(float(v)) for v in values]


def write(log: ImuLog, path: str | Path, *, meta: dict[str, object] | None = None) -> None:
    """Write ``log`` as a dizzy CSV (rad/s, g), atomically (temp file + rename)."""
    path = Path(path)
    cols = log.columns()
    header = list(cols)
    lines = [
        f"# {k}: {v}"
        for k, v in {"gyro_units": "rad/s", "accel_units": "g", **(meta or {})}.items()
    ]
    lines.append(",".join(header))
    block = np.column_stack([cols[c] for c in header])
    body = pd.DataFrame(block).to_csv(header=False, index=False, float_format="%.9g", na_rep="")
    tmp = path.with_name(path.name + ".tmp")
    tmp.write_text("\n".join(lines) + "\n" + body)
    tmp.replace(path)
