"""Where logs, runs and permalinks are kept: one small interface, one embedded implementation.

``Store`` is the interface every router talks to (through ``server.api.deps.StoreDep``).
``LocalStore`` is the embedded default: SQLite (stdlib ``sqlite3``, WAL, one transaction per
write) for metadata, runs and views, and one Arrow IPC file per log for its arrays, under
``data_dir``::

    data_dir/dizzy.sqlite3      metadata, runs, views
    data_dir/logs/<id>.arrow    the log's columns (float64, memory-mapped when read)
    data_dir/tmp/               uploads being received (emptied at start)

Atomicity: a log file is written to a temp name, fsynced and renamed into place, and only
then is its row inserted (in a transaction). A crash before the commit leaves at most an
orphan file, which ``open`` deletes at the next start; a row never points to a missing or
partial file, and nothing stored before is touched. A shared database plus an object store
would implement the same ``Store`` protocol (see server/API.md, "Storage").
"""

from __future__ import annotations

import json
import logging
import os
import secrets
import sqlite3
import threading
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Protocol

import numpy as np
import numpy.typing as npt
import pyarrow as pa
import pyarrow.feather as feather
import pyarrow.ipc as ipc

from estimator.log import RMAT_NAMES, SENSOR_COLUMNS, TRUE_RMAT_NAMES, ImuLog

logger = logging.getLogger(__name__)

SCORE_MASK_COLUMN = "__score_mask"
_GROUPS = {**SENSOR_COLUMNS, "onboard": RMAT_NAMES, "truth": TRUE_RMAT_NAMES}


@dataclass
class LogRecord:
    """A stored log's metadata (one row)."""

    id: str
    name: str
    format: str
    n_samples: int
    duration_s: float
    rate_hz: float
    sensors: list[str]
    has_truth: bool
    replayable: bool
    warnings: list[str]
    columns: list[str]
    public: bool
    sample: bool
    created_at: str
    delete_token_hash: str
    meta: dict[str, Any] = field(default_factory=dict)


@dataclass
class RunRecord:
    """A replay's identity, full parameters and metrics (its series are recomputed on demand)."""

    run_id: str
    log_id: str
    preset: str
    overrides: dict[str, Any]
    params: dict[str, Any]
    version: str
    init: str
    metrics: dict[str, Any]
    created_at: str
    kind: str = "dcm"
    """The estimator: ``dcm`` or a peer (``vqf``, ``vqf_offline``, ``fusion``)."""
    series: list[str] = field(default_factory=list)
    """The names of the series the run has (they differ between kinds)."""


@dataclass
class ViewRecord:
    """A permalink: the dashboard's view state, pinned to a version and full parameter sets."""

    slug: str
    state: dict[str, Any]
    version: str
    params: list[dict[str, Any]]
    created_at: str


class Store(Protocol):
    """The storage interface of the server (embedded: ``LocalStore``)."""

    def temp_path(self, suffix: str = "") -> Path: ...
    def put_log(self, record: LogRecord, log: ImuLog) -> None: ...
    def put_log_file(self, record: LogRecord, arrow_file: Path) -> None: ...
    def get_log(self, log_id: str) -> LogRecord | None: ...
    def list_logs(self, *, include_public: bool) -> list[LogRecord]: ...
    def mark_sample(self, log_id: str) -> None: ...
    def delete_log(self, log_id: str) -> bool: ...
    def read_log(self, log_id: str) -> ImuLog: ...
    def read_columns(self, log_id: str, names: list[str]) -> dict[str, npt.NDArray[np.float64]]: ...
    def put_run(self, record: RunRecord) -> None: ...
    def get_run(self, run_id: str) -> RunRecord | None: ...
    def put_view(self, record: ViewRecord) -> None: ...
    def get_view(self, slug: str) -> ViewRecord | None: ...
    def close(self) -> None: ...


_SCHEMA = """
CREATE TABLE IF NOT EXISTS logs (
    id TEXT PRIMARY KEY, name TEXT NOT NULL, format TEXT NOT NULL, n_samples INTEGER NOT NULL,
    duration_s REAL NOT NULL, rate_hz REAL NOT NULL, sensors TEXT NOT NULL,
    has_truth INTEGER NOT NULL, replayable INTEGER NOT NULL, warnings TEXT NOT NULL,
    columns TEXT NOT NULL, public INTEGER NOT NULL, sample INTEGER NOT NULL,
    created_at TEXT NOT NULL, delete_token_hash TEXT NOT NULL, meta TEXT NOT NULL
);
CREATE TABLE IF NOT EXISTS runs (
    run_id TEXT PRIMARY KEY, log_id TEXT NOT NULL, preset TEXT NOT NULL, overrides TEXT NOT NULL,
    params TEXT NOT NULL, version TEXT NOT NULL, init TEXT NOT NULL, metrics TEXT NOT NULL,
    created_at TEXT NOT NULL, kind TEXT NOT NULL DEFAULT 'dcm', series TEXT NOT NULL DEFAULT '[]'
);
CREATE INDEX IF NOT EXISTS runs_log ON runs(log_id);
CREATE TABLE IF NOT EXISTS views (
    slug TEXT PRIMARY KEY, state TEXT NOT NULL, version TEXT NOT NULL, params TEXT NOT NULL,
    created_at TEXT NOT NULL
);
"""
_RUN_COLUMNS_ADDED = {"kind": "TEXT NOT NULL DEFAULT 'dcm'", "series": "TEXT NOT NULL DEFAULT '[]'"}
_JSON_LOG = ("sensors", "warnings", "columns", "meta")
_BOOL_LOG = ("has_truth", "replayable", "public", "sample")


def fsync_dir(path: Path) -> None:
    """fsync a directory so a rename inside it survives a power cut (no-op where unsupported)."""
    try:
        fd = os.open(path, os.O_RDONLY)
    except OSError:
        return
    try:
        os.fsync(fd)
    except OSError:
        pass  # e.g. some network file systems; the rename itself is still atomic
    finally:
        os.close(fd)


def log_to_table(log: ImuLog) -> pa.Table:
    """The log's columns as an Arrow table; the extras' names and the meta in schema metadata."""
    cols = log.columns()
    arrays = {name: pa.array(np.asarray(v, dtype=np.float64)) for name, v in cols.items()}
    if log.score_mask is not None:
        arrays[SCORE_MASK_COLUMN] = pa.array(np.asarray(log.score_mask, dtype=bool))
    info = {"extras": list(log.extra), "meta": log.meta, "warnings": log.warnings}
    return pa.table(arrays, metadata={"dizzy": json.dumps(info, default=str)})


def write_log_file(log: ImuLog, path: Path) -> None:
    """Write the log's Arrow IPC file at ``path`` and fsync it (not yet visible to anyone)."""
    table = log_to_table(log)
    with open(path, "wb") as fh:
        with ipc.new_file(fh, table.schema) as writer:
            writer.write_table(table)
        fh.flush()
        os.fsync(fh.fileno())


def table_to_log(table: pa.Table) -> ImuLog:
    """Inverse of :func:`log_to_table` (float64 arrays, copied out of the table)."""
    return read_log_file(lambda cols: table.select(cols), table.schema)


def read_log_file(read: Callable[[list[str]], pa.Table], schema: pa.Schema) -> ImuLog:
    """Build the ``ImuLog`` one column group at a time (``read`` returns those columns), so
    only one group's Arrow buffers are alive next to the log's own (writeable) arrays."""
    info = json.loads((schema.metadata or {}).get(b"dizzy", b"{}"))
    names = set(schema.names)

    def block(cols: list[str]) -> list[npt.NDArray[Any]]:
        table = read(cols)
        return [np.array(table.column(c).to_numpy()) for c in cols]

    groups: dict[str, Any] = {}
    for group, cols in _GROUPS.items():
        groups[group] = np.column_stack(block(list(cols))) if cols[0] in names else None
    mask = block([SCORE_MASK_COLUMN])[0].astype(bool) if SCORE_MASK_COLUMN in names else None
    extras = info.get("extras", [])
    extra = dict(zip(extras, block(extras), strict=True)) if extras else {}
    return ImuLog(
        t=block(["t"])[0], score_mask=mask, extra=extra, meta=info.get("meta", {}),
        warnings=info.get("warnings", []), **groups,
    )  # fmt: skip


class LocalStore:
    """SQLite + Arrow IPC files under one directory (the embedded default ``Store``)."""

    def __init__(self, data_dir: Path) -> None:
        self.data_dir = Path(data_dir)
        self.logs_dir = self.data_dir / "logs"
        self.tmp_dir = self.data_dir / "tmp"
        for d in (self.data_dir, self.logs_dir, self.tmp_dir):
            d.mkdir(parents=True, exist_ok=True)
        self._lock = threading.RLock()
        self._db = sqlite3.connect(
            self.data_dir / "dizzy.sqlite3", check_same_thread=False, isolation_level=None
        )
        self._db.row_factory = sqlite3.Row
        self._db.execute("PRAGMA journal_mode=WAL")
        self._db.execute("PRAGMA synchronous=FULL")
        self._db.executescript(_SCHEMA)
        self._migrate()
        self.recover()

    # -- housekeeping -----------------------------------------------------------------------

    def _migrate(self) -> None:
        """Add the columns later versions introduced to a database an earlier one created."""
        have = {row["name"] for row in self._db.execute("PRAGMA table_info(runs)")}
        with self._tx() as db:
            for name, decl in _RUN_COLUMNS_ADDED.items():
                if name not in have:
                    db.execute(f"ALTER TABLE runs ADD COLUMN {name} {decl}")

    def recover(self) -> None:
        """Delete what an interrupted write may have left: temp files and row-less log files."""
        for path in self.tmp_dir.iterdir():
            _unlink(path)
        known = {row["id"] for row in self._db.execute("SELECT id FROM logs")}
        for path in self.logs_dir.iterdir():
            if path.name.startswith(".") or (path.suffix == ".arrow" and path.stem not in known):
                logger.warning("removing leftover %s from an interrupted write", path.name)
                _unlink(path)

    def close(self) -> None:
        with self._lock:
            self._db.close()

    @contextmanager
    def _tx(self) -> Iterator[sqlite3.Connection]:
        with self._lock:
            self._db.execute("BEGIN IMMEDIATE")
            try:
                yield self._db
            except BaseException:
                self._db.execute("ROLLBACK")
                raise
            self._db.execute("COMMIT")

    def temp_path(self, suffix: str = "") -> Path:
        """A fresh path under ``data_dir/tmp`` (same file system as the final files)."""
        return self.tmp_dir / f"{secrets.token_hex(8)}{suffix}"

    # -- logs -------------------------------------------------------------------------------

    def _log_path(self, log_id: str) -> Path:
        return self.logs_dir / f"{log_id}.arrow"

    def put_log(self, record: LogRecord, log: ImuLog) -> None:
        """Store the arrays atomically, then insert the row; on failure nothing remains."""
        tmp = self.temp_path(".arrow")
        try:
            write_log_file(log, tmp)
        except BaseException:
            _unlink(tmp)
            raise
        self.put_log_file(record, tmp)

    def put_log_file(self, record: LogRecord, arrow_file: Path) -> None:
        """Move a complete, fsynced Arrow file (from :func:`write_log_file`) into place, then
        insert the row; on failure the file is removed and nothing is stored."""
        final = self._log_path(record.id)
        try:
            os.replace(arrow_file, final)
            fsync_dir(self.logs_dir)
            self._insert_log_row(record)
        except BaseException:
            _unlink(arrow_file)
            if self.get_log(record.id) is None:
                _unlink(final)
            raise

    def _insert_log_row(self, record: LogRecord) -> None:
        values = {
            k: json.dumps(v, default=str) if k in _JSON_LOG else int(v) if k in _BOOL_LOG else v
            for k, v in record.__dict__.items()
        }
        with self._tx() as db:
            db.execute(
                f"INSERT INTO logs ({', '.join(values)}) VALUES ({', '.join('?' * len(values))})",
                list(values.values()),
            )

    @staticmethod
    def _log_from_row(row: sqlite3.Row) -> LogRecord:
        data = dict(row)
        for k in _JSON_LOG:
            data[k] = json.loads(data[k])
        for k in _BOOL_LOG:
            data[k] = bool(data[k])
        return LogRecord(**data)

    def get_log(self, log_id: str) -> LogRecord | None:
        with self._lock:
            row = self._db.execute("SELECT * FROM logs WHERE id = ?", (log_id,)).fetchone()
        return self._log_from_row(row) if row else None

    def list_logs(self, *, include_public: bool) -> list[LogRecord]:
        """Sample logs, plus logs marked public when ``include_public`` (newest first)."""
        where = "sample = 1 OR public = 1" if include_public else "sample = 1"
        with self._lock:
            rows = self._db.execute(
                f"SELECT * FROM logs WHERE {where} ORDER BY sample DESC, created_at DESC, name"
            ).fetchall()
        return [self._log_from_row(r) for r in rows]

    def mark_sample(self, log_id: str) -> None:
        with self._tx() as db:
            db.execute("UPDATE logs SET sample = 1 WHERE id = ?", (log_id,))

    def delete_log(self, log_id: str) -> bool:
        """Delete the row (and the log's runs) in one transaction, then the file."""
        with self._tx() as db:
            gone = db.execute("DELETE FROM logs WHERE id = ?", (log_id,)).rowcount
            db.execute("DELETE FROM runs WHERE log_id = ?", (log_id,))
        _unlink(self._log_path(log_id))  # an unlink failure leaves an orphan, removed at start
        return bool(gone)

    def _open_table(self, log_id: str) -> pa.Table:
        source = pa.memory_map(str(self._log_path(log_id)), "r")
        return ipc.open_file(source).read_all()

    def read_log(self, log_id: str) -> ImuLog:
        path = str(self._log_path(log_id))
        schema = ipc.open_file(pa.memory_map(path, "r")).schema
        return read_log_file(lambda cols: feather.read_table(path, columns=cols), schema)

    def read_columns(self, log_id: str, names: list[str]) -> dict[str, npt.NDArray[np.float64]]:
        """The named columns, zero-copy views into the memory-mapped file."""
        table = self._open_table(log_id)
        return {n: table.column(n).to_numpy() for n in names}

    # -- runs and views ---------------------------------------------------------------------

    def put_run(self, record: RunRecord) -> None:
        with self._tx() as db:
            db.execute(
                "INSERT OR IGNORE INTO runs (run_id, log_id, preset, overrides, params, version,"
                " init, metrics, created_at, kind, series) VALUES (?,?,?,?,?,?,?,?,?,?,?)",
                (
                    record.run_id, record.log_id, record.preset, json.dumps(record.overrides),
                    json.dumps(record.params), record.version, record.init,
                    json.dumps(record.metrics), record.created_at, record.kind,
                    json.dumps(record.series),
                ),
            )  # fmt: skip

    def get_run(self, run_id: str) -> RunRecord | None:
        with self._lock:
            row = self._db.execute("SELECT * FROM runs WHERE run_id = ?", (run_id,)).fetchone()
        if row is None:
            return None
        data = dict(row)
        for k in ("overrides", "params", "metrics", "series"):
            data[k] = json.loads(data[k])
        return RunRecord(**data)

    def put_view(self, record: ViewRecord) -> None:
        with self._tx() as db:
            db.execute(
                "INSERT INTO views VALUES (?, ?, ?, ?, ?)",
                (
                    record.slug, json.dumps(record.state), record.version,
                    json.dumps(record.params), record.created_at,
                ),
            )  # fmt: skip

    def get_view(self, slug: str) -> ViewRecord | None:
        with self._lock:
            row = self._db.execute("SELECT * FROM views WHERE slug = ?", (slug,)).fetchone()
        if row is None:
            return None
        return ViewRecord(
            slug=row["slug"], state=json.loads(row["state"]), version=row["version"],
            params=json.loads(row["params"]), created_at=row["created_at"],
        )  # fmt: skip


def _unlink(path: Path) -> None:
    try:
        if path.is_dir():
            return
        path.unlink(missing_ok=True)
    except OSError as exc:
        logger.warning("could not remove %s: %s", path, exc)
