"""Parsing untrusted files in a child process that can be killed.

An importer handed hostile bytes may loop forever (pyulog does on some junk after a valid ULog
magic) or balloon in memory; in a thread, neither can be stopped. Each parse therefore runs
in a child forked from a ``forkserver`` that has the importers already imported (a fork costs
~10 ms): the child parses, writes the log's Arrow file (fsynced) to a temp path the parent
chose, and sends back a summary; the parent kills it after ``parse_timeout_s``. Domain errors
cross the pipe as plain fields and are raised again in the parent, line and column intact.
"""

from __future__ import annotations

import logging
import multiprocessing
import os
from dataclasses import dataclass
from multiprocessing.connection import Connection
from pathlib import Path
from typing import Any

from estimator.errors import LogFormatError, NotReplayableError, UnknownFormatError

logger = logging.getLogger(__name__)

_CTX = multiprocessing.get_context("forkserver")
_CTX.set_forkserver_preload(["estimator.importers", "server.ingest", "server.storage"])
_ERRORS: dict[str, type[Exception]] = {
    "LogFormatError": LogFormatError,
    "UnknownFormatError": UnknownFormatError,
    "NotReplayableError": NotReplayableError,
}


@dataclass
class ParsedLog:
    """What the parent needs of a parsed log; its arrays are in ``arrow_path``."""

    format: str
    n_samples: int
    duration_s: float
    rate_hz: float
    sensors: list[str]
    has_truth: bool
    replayable: bool
    warnings: list[str]
    columns: list[str]
    meta: dict[str, Any]
    arrow_path: Path
    peak_rss_kb: int


def _peak_rss_kb() -> int:
    try:
        for line in Path("/proc/self/status").read_text().splitlines():
            if line.startswith("VmHWM:"):
                return int(line.split()[1])
    except OSError:
        pass
    return 0


def _child(conn: Connection, src: str, filename: str | None, mapping: Any, out: str) -> None:
    from server.ingest import read_checked
    from server.storage import write_log_file

    try:
        log = read_checked(Path(src), filename=filename, mapping=mapping)
        write_log_file(log, Path(out))
        conn.send(("ok", ParsedLog(
            format=str(log.meta.get("format", "unknown")), n_samples=log.n_samples,
            duration_s=log.duration_s, rate_hz=log.rate_hz, sensors=log.sensors,
            has_truth=log.has_truth, replayable=log.replayable, warnings=list(log.warnings),
            columns=list(log.columns()), meta={k: str(v) for k, v in log.meta.items()},
            arrow_path=Path(out), peak_rss_kb=_peak_rss_kb(),
        )))  # fmt: skip
    except (LogFormatError, UnknownFormatError, NotReplayableError) as exc:
        where = {"line": getattr(exc, "line", None), "column": getattr(exc, "column", None)}
        reason = getattr(exc, "reason", str(exc))
        conn.send(("error", (type(exc).__name__, reason, where)))
    except MemoryError:
        conn.send(("error", ("LogFormatError", "the file needs too much memory to parse", {})))
    finally:
        conn.close()


def _raise(kind: str, reason: str, where: dict[str, Any]) -> None:
    if kind == "LogFormatError":
        raise LogFormatError(reason, line=where.get("line"), column=where.get("column"))
    raise _ERRORS.get(kind, LogFormatError)(reason)


def parse_in_child(
    src: Path, *, filename: str | None, mapping: dict[str, Any] | None, out: Path,
    timeout_s: float,
) -> ParsedLog:  # fmt: skip
    """Parse ``src`` in a child process; its Arrow file is written to ``out``.

    Raises:
        LogFormatError: the file is broken, or parsing took longer than ``timeout_s``.
        UnknownFormatError, NotReplayableError: as the importers raise them.
    """
    parent, child = _CTX.Pipe(duplex=False)
    proc = _CTX.Process(target=_child, args=(child, str(src), filename, mapping, str(out)))
    proc.start()
    child.close()
    try:
        if not parent.poll(timeout_s):
            proc.kill()
            logger.warning("parse of %r killed after %g s", filename, timeout_s)
            raise LogFormatError(f"parsing took longer than {timeout_s:g} s; is this a log?")
        try:
            status, payload = parent.recv()
        except EOFError:
            proc.join(5)
            code = proc.exitcode
            logger.error("parser of %r died (exit code %s)", filename, code)
            raise LogFormatError("the parser crashed on this file") from None
    finally:
        parent.close()
        proc.join(5)
        if proc.is_alive():
            proc.kill()
    if status == "error":
        _raise(*payload)
    logger.info("parsed %r in a child, peak RSS %d MB", filename, payload.peak_rss_kb // 1024)
    return payload


def warm_up() -> None:
    """Start the forkserver (it imports the importers once) so the first upload is fast."""
    proc = _CTX.Process(target=os.getpid)
    proc.start()
    proc.join()
