"""OpenLog captures of the canonical log: an alias of :mod:`estimator.importers.dizzy_csv`.

DESIGN.md defines the dizzy CSV as "what the OpenLog would hold": a UDB logging raw sensors
through an OpenLog writes exactly that format, so there is no separate OpenLog sensor-line
format to parse. This module exists so that ``read_log(..., )`` and the format list name
the OpenLog explicitly; it reads with ``dizzy_csv`` and only sets ``meta["format"]``.
MatrixPilot *telemetry* captured by an OpenLog (``F2:`` lines) is
:mod:`estimator.importers.matrixpilot_f2`.

``sniff`` is False: the dispatcher detects such files as ``dizzy_csv``; ask for
``openlog_csv`` by name (``read_log(..., format="openlog_csv")``) to label them so.
"""

from __future__ import annotations

from pathlib import Path
from typing import IO, Any

from estimator.importers import dizzy_csv
from estimator.log import ImuLog


def sniff(head: bytes) -> bool:
    """Always False: the same bytes are detected as ``dizzy_csv`` (see the module docstring)."""
    del head
    return False


def read(
    source: str | Path | bytes | IO[bytes], *, mapping: dict[str, Any] | None = None
) -> ImuLog:
    """Read an OpenLog capture of a dizzy CSV (see :func:`estimator.importers.dizzy_csv.read`)."""
    log = dizzy_csv.read(source, mapping=mapping)
    log.meta["format"] = "openlog_csv"
    return log
