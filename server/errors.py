"""Errors the server itself raises about a request (the estimator's own are in estimator.errors).

Each type is mapped to one JSON response in ``server.app`` (``{detail, line, column, field}``).
"""

from __future__ import annotations


class RequestInputError(Exception):
    """A request is unusable as sent (bad form field, unknown series name, ...): 422.

    Attributes:
        detail: the message for the user.
        field: the request field (form field, query parameter, body key) concerned.
        line: 1-based line of the uploaded file concerned, if any.
    """

    status_code = 422

    def __init__(self, detail: str, *, field: str | None = None, line: int | None = None) -> None:
        super().__init__(detail)
        self.detail = detail
        self.field = field
        self.line = line


class UploadTooLargeError(RequestInputError):
    """The upload (or its decompressed content) is over ``max_upload_mb``: 413."""

    status_code = 413


class PermissionDeniedError(RequestInputError):
    """The request is understood but not allowed (wrong delete token, sample log): 403."""

    status_code = 403
