"""Typed domain errors of the estimator package.

The server maps each type to one HTTP status in one place; the CLI maps them to exit code 2.
Nothing here prints.
"""

from __future__ import annotations


class DizzyError(Exception):
    """Base class of every error the estimator raises on purpose."""


class ParamError(DizzyError, ValueError):
    """An estimator parameter (or preset name) is unknown, of the wrong type or out of range.

    Attributes:
        field: the parameter's name (``None`` when the problem is not one field).
    """

    def __init__(self, message: str, *, field: str | None = None) -> None:
        super().__init__(message)
        self.field = field


class LogFormatError(DizzyError, ValueError):
    """A log was recognised but is broken.

    Attributes:
        reason: what is wrong, in words.
        line: 1-based line number in the file (``None`` if not line-oriented).
        column: the column's name (or 1-based index) concerned, if any.
    """

    def __init__(
        self, reason: str, *, line: int | None = None, column: str | int | None = None
    ) -> None:
        self.reason = reason
        self.line = line
        self.column = column
        where = []
        if line is not None:
            where.append(f"line {line}")
        if column is not None:
            where.append(f"column {column!s}")
        super().__init__(f"{', '.join(where)}: {reason}" if where else reason)


class UnknownFormatError(DizzyError, ValueError):
    """No importer recognised the file; the message lists what was tried."""


class NotReplayableError(DizzyError, ValueError):
    """The log can be plotted but not replayed (e.g. MatrixPilot telemetry has no raw gyro)."""
