"""From received bytes to a stored log: checks, the importer call, identity, storage.

Runs in a worker thread (never on the event loop). The log id is the content hash (plus the
column mapping, when one is given), so the same file uploaded twice is one log.
"""

from __future__ import annotations

import hashlib
import json
import logging
import secrets
import sqlite3
from dataclasses import dataclass
from datetime import UTC, datetime
from pathlib import Path
from typing import Any

from estimator.errors import DizzyError, LogFormatError
from estimator.log import ImuLog
from server.errors import RequestInputError
from server.parse_worker import parse_in_child
from server.storage import LogRecord, Store
from server.upload import GZIP_MAGIC, ContentSink, gunzip

logger = logging.getLogger(__name__)

MIN_RATE_HZ = 0.1
MAX_RATE_HZ = 100_000.0
MAX_NAME_CHARS = 200


def parse_log(path: Path, *, filename: str | None, mapping: dict[str, Any] | None) -> ImuLog:
    """The server's one call into the importers (the dispatcher picks the format).

    Imported here, not at module level: parsing happens in the parser child, so the server
    process never loads pandas/h5py/pyulog (a smaller resident set).
    """
    from estimator.importers import read_log

    return read_log(path, filename=filename, mapping=mapping)


def read_checked(path: Path, *, filename: str | None, mapping: dict[str, Any] | None) -> ImuLog:
    """Parse with the importers and check what the server needs (at least 2 samples, sane rate).

    Raises:
        LogFormatError: naming line/column where the importer could; an importer's unexpected
            exception is logged with its traceback and reported as a LogFormatError (a broken
            file must never become a 500).
        UnknownFormatError, NotReplayableError: passed through.
    """
    try:
        log = parse_log(path, filename=filename, mapping=mapping)
    except DizzyError:
        raise
    except Exception as exc:
        logger.exception("importer failed on upload %r", filename)
        raise LogFormatError(f"could not read this file: {type(exc).__name__}: {exc}") from exc
    if log.n_samples < 2:
        raise LogFormatError("the log needs at least 2 samples", column="t")
    rate = log.rate_hz
    if not MIN_RATE_HZ <= rate <= MAX_RATE_HZ:
        raise LogFormatError(
            f"median sample rate {rate:.6g} Hz is outside {MIN_RATE_HZ:g}..{MAX_RATE_HZ:g} Hz "
            "(is the time column in seconds?)",
            column="t",
        )
    return log


@dataclass
class Content:
    """The bytes to import, on disk, with what the sink learned while they were written."""

    path: Path
    sha256: str
    filename: str | None
    looks_binary: bool
    first_long_line: int | None
    size: int


def content_from_sink(
    sink: ContentSink, filename: str | None, *, tmp: Path, limit: int, max_line: int
) -> Content:
    """Decompress a gzip upload (bounded) and describe the content to import."""
    if sink.head.startswith(GZIP_MAGIC):
        sink = gunzip(sink.path, tmp, limit=limit, max_line=max_line)
        if filename and filename.lower().endswith(".gz"):
            filename = filename[:-3]
    return Content(
        path=sink.path, sha256=sink.sha.hexdigest(), filename=filename,
        looks_binary=sink.looks_binary, first_long_line=sink.lines.first_long_line, size=sink.size,
    )  # fmt: skip


def parse_mapping(raw: str | None) -> dict[str, Any] | None:
    if raw is None or not raw.strip():
        return None
    try:
        mapping = json.loads(raw)
    except json.JSONDecodeError as exc:
        raise RequestInputError(f"mapping is not valid JSON: {exc}", field="mapping") from None
    if not isinstance(mapping, dict):
        raise RequestInputError("mapping must be a JSON object", field="mapping")
    return mapping


def parse_bool(raw: str | None, *, name: str) -> bool:
    if raw is None or raw.strip() == "":
        return False
    value = raw.strip().lower()
    if value in ("1", "true", "yes", "on"):
        return True
    if value in ("0", "false", "no", "off"):
        return False
    raise RequestInputError(f"{name} must be true or false, got {raw[:40]!r}", field=name)


def clean_name(raw: str | None, fallback: str) -> str:
    text = "".join(ch for ch in (raw or "") if ch.isprintable()).strip()[:MAX_NAME_CHARS]
    return text or fallback


def log_id_for(content_sha: str, mapping: dict[str, Any] | None) -> str:
    if not mapping:
        return content_sha[:32]
    keyed = content_sha + "\n" + json.dumps(mapping, sort_keys=True, default=str)
    return hashlib.sha256(keyed.encode()).hexdigest()[:32]


def hash_token(token: str) -> str:
    return hashlib.sha256(token.encode()).hexdigest()


@dataclass
class IngestResult:
    record: LogRecord
    created: bool
    delete_token: str | None


def ingest(
    store: Store, content: Content, *, name: str | None, public: bool, sample: bool,
    mapping: dict[str, Any] | None, max_line: int, parse_timeout_s: float,
) -> IngestResult:  # fmt: skip
    """Import ``content`` unless a log with its identity is stored already.

    Raises:
        RequestInputError: a text file with a line longer than ``max_line`` bytes.
        LogFormatError, UnknownFormatError, NotReplayableError: from the importers.
    """
    log_id = log_id_for(content.sha256, mapping)
    existing = store.get_log(log_id)
    if existing is not None:
        return IngestResult(existing, created=False, delete_token=None)
    if content.size == 0:
        raise LogFormatError("the file is empty")
    if not content.looks_binary and content.first_long_line is not None:
        raise RequestInputError(
            f"line {content.first_long_line} is longer than {max_line // 1024} kB: "
            "not a log this server reads",
            field="file", line=content.first_long_line,
        )  # fmt: skip
    out = store.temp_path(".arrow")
    try:
        parsed = parse_in_child(
            content.path, filename=content.filename, mapping=mapping, out=out,
            timeout_s=parse_timeout_s,
        )  # fmt: skip
        token = secrets.token_urlsafe(24)
        record = LogRecord(
            id=log_id, name=clean_name(name, content.filename or f"log-{log_id[:8]}"),
            format=parsed.format, n_samples=parsed.n_samples, duration_s=parsed.duration_s,
            rate_hz=parsed.rate_hz, sensors=parsed.sensors, has_truth=parsed.has_truth,
            replayable=parsed.replayable, warnings=parsed.warnings, columns=parsed.columns,
            public=public, sample=sample, created_at=datetime.now(UTC).isoformat(timespec="seconds"),
            delete_token_hash=hash_token(token), meta=parsed.meta,
        )  # fmt: skip
        store.put_log_file(record, parsed.arrow_path)
    except sqlite3.IntegrityError:  # the same content, stored concurrently by another request
        again = store.get_log(log_id)
        if again is None:
            raise
        return IngestResult(again, created=False, delete_token=None)
    finally:
        out.unlink(missing_ok=True)
    logger.info("stored log %s (%s, %d samples)", log_id, record.format, record.n_samples)
    return IngestResult(record, created=True, delete_token=token)
