"""Importers: one module per log format, one signature, one dispatcher (STYLE.md rule 7).

Each module exposes ``sniff(head: bytes) -> bool`` and ``read(source, *, mapping=None) -> ImuLog``
and converts into the canonical frame and units (DESIGN.md "Frames and units").

:func:`read_log` picks the format from the file name's extension first, then by sniffing the
first bytes, and raises ``UnknownFormatError`` listing what it tried. A recognised but broken file
raises ``LogFormatError`` (``reason``, ``line``, ``column``); no raw parser exception escapes.
"""

from __future__ import annotations

import logging
from pathlib import Path
from types import ModuleType
from typing import IO, Any

from estimator.errors import DizzyError, LogFormatError, UnknownFormatError
from estimator.importers import (
    broad,
    dizzy_csv,
    generic_csv,
    matrixpilot_f2,
    npz,
    openlog_csv,
    ulog,
)
from estimator.importers._source import source_bytes
from estimator.log import ImuLog

logger = logging.getLogger(__name__)

FORMATS: dict[str, ModuleType] = {
    "dizzy_csv": dizzy_csv,
    "openlog_csv": openlog_csv,
    "generic_csv": generic_csv,
    "ulog": ulog,
    "broad": broad,
    "matrixpilot_f2": matrixpilot_f2,
    "npz": npz,
}
"""Format name -> importer module, in sniffing order (most specific first)."""

EXTENSIONS: dict[str, tuple[str, ...]] = {
    ".csv": ("dizzy_csv", "generic_csv"),
    ".txt": ("matrixpilot_f2", "dizzy_csv", "generic_csv"),
    ".log": ("matrixpilot_f2", "dizzy_csv", "generic_csv"),
    ".ulg": ("ulog",),
    ".hdf5": ("broad",),
    ".h5": ("broad",),
    ".npz": ("npz",),
}
"""Extension -> candidate formats tried first. A single binary candidate is used even when its
sniff fails, so a broken ``.ulg``/``.hdf5`` gets that reader's precise error."""

HEAD_BYTES = 4096


def _describe(head: bytes) -> str:
    """A short description of what the file looks like, for UnknownFormatError."""
    if not head:
        return "the file is empty"
    text_like = sum(32 <= b < 127 or b in (9, 10, 13) for b in head) / len(head)
    if text_like < 0.9 or b"\x00" in head:
        return f"binary data starting {head[:8]!r}"
    first = next(
        (ln for ln in head.decode("latin-1").splitlines() if ln.strip() and not ln.startswith("#")),
        "",
    )
    if "," in first or ";" in first or "\t" in first:
        sep = max((",", ";", "\t"), key=first.count)
        cols = [c.strip() for c in first.split(sep)][:30]
        return (
            f"a text table with columns {cols}; give a mapping (t, gyro, accel, units, frame) "
            "to read it as generic_csv"
        )
    return f"text starting {first[:60]!r}"


def detect_format(head: bytes, filename: str | None = None) -> str:
    """Name of the format of a file whose first bytes are ``head``.

    Args:
        head: the file's first bytes (4 kB is plenty).
        filename: optional name; its extension is tried first.

    Raises:
        UnknownFormatError: nothing recognised the file; the message lists what was tried.
    """
    ext = Path(filename).suffix.lower() if filename else ""
    by_ext = EXTENSIONS.get(ext, ())
    tried: list[str] = []
    for name in (*by_ext, *(n for n in FORMATS if n not in by_ext)):
        tried.append(name)
        try:
            if FORMATS[name].sniff(head):
                return name
        except Exception:  # a sniffer must never break detection
            logger.exception("sniffer of %s failed", name)
    if len(by_ext) == 1:
        return by_ext[0]
    where = f"extension {ext!r} (candidates: {', '.join(by_ext) or 'none'}), then " if ext else ""
    raise UnknownFormatError(
        f"unrecognised log format: tried {where}sniffing {', '.join(tried)}; "
        f"found {_describe(head)}"
    )


def _bytes_of(source: str | Path | bytes | IO[bytes]) -> tuple[bytes, str | None]:
    data, name = source_bytes(source)
    return data, name or None


def read_log(
    source: str | Path | bytes | IO[bytes],
    *,
    filename: str | None = None,
    mapping: dict[str, Any] | None = None,
    format: str | None = None,
) -> ImuLog:
    """Read any supported log into the canonical ``ImuLog``.

    Args:
        source: a path, the file's bytes, or a binary file object.
        filename: the original file name when ``source`` is bytes (its extension guides detection).
        mapping: column mapping for CSV tables (see :mod:`estimator.importers.generic_csv`); a
            text table nothing recognises is read as ``generic_csv`` when a mapping is given.
        format: skip detection and use this format (a key of ``FORMATS``).

    Returns:
        The log, with ``log.meta["format"]`` set to the format's name.

    Raises:
        UnknownFormatError: no importer recognised the file (the message lists what was tried).
        LogFormatError: the file was recognised but is broken (line/column/reason).
    """
    data, name = _bytes_of(source)
    filename = filename or name
    if not data:
        raise LogFormatError("the file is empty")
    if format is not None:
        if format not in FORMATS:
            raise UnknownFormatError(f"unknown format {format!r}; known: {', '.join(FORMATS)}")
        fmt = format
    else:
        try:
            fmt = detect_format(data[:HEAD_BYTES], filename)
        except UnknownFormatError:
            if mapping is None or b"\x00" in data[:HEAD_BYTES]:
                raise
            fmt = "generic_csv"
    try:
        log = FORMATS[fmt].read(data, mapping=mapping)
    except DizzyError:
        raise
    except Exception as exc:  # the last guard: no raw parser exception escapes
        logger.exception("importer %s failed", fmt)
        reason = str(exc).replace("\n", " ")[:300]
        raise LogFormatError(
            f"{fmt}: could not parse the file ({type(exc).__name__}: {reason})"
        ) from None
    log.meta["format"] = fmt
    if filename:
        log.meta.setdefault("name", Path(filename).name)
    return log


__all__ = ["EXTENSIONS", "FORMATS", "detect_format", "read_log"]
