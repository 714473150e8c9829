"""Receiving an upload: a streaming multipart parser that writes the file to disk while hashing.

The request body is never held in memory: each chunk of the ``file`` part goes to a temp
file under ``data_dir/tmp`` and into a SHA-256, and reading stops as soon as the size limit
is passed (413). Line lengths are tracked on the way, so a text file with a monstrous line is
refused before any parser sees it. Gzip uploads are decompressed the same way (bounded
chunks, the same size limit on the output), which defeats decompression bombs.
"""

from __future__ import annotations

import hashlib
import logging
import zlib
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import BinaryIO

import numpy as np
from python_multipart.exceptions import MultipartParseError
from python_multipart.multipart import MultipartParser, parse_options_header
from starlette.requests import ClientDisconnect, Request

from server.errors import RequestInputError, UploadTooLargeError

logger = logging.getLogger(__name__)

MAX_FIELD_BYTES = 64 * 1024  # non-file form fields (name, public, mapping)
GZIP_MAGIC = b"\x1f\x8b"
BINARY_MAGICS = (b"\x89HDF\r\n\x1a\n", b"ULog", b"PK\x03\x04", b"\x93NUMPY")
CHUNK = 1 << 20


class LineTracker:
    """Follows line lengths over a byte stream fed in chunks; remembers the first long line."""

    def __init__(self, max_line: int) -> None:
        self.max_line = max_line
        self.line = 1  # the line the next byte belongs to
        self.current = 0  # bytes of that line seen so far
        self.first_long_line: int | None = None

    def feed(self, data: bytes | memoryview) -> None:
        nl = np.flatnonzero(np.frombuffer(data, dtype=np.uint8) == 10)
        if self.first_long_line is None:
            if nl.size == 0:
                lengths = np.array([self.current + len(data)])
            else:
                inner = np.diff(nl) - 1
                lengths = np.concatenate([[self.current + nl[0]], inner, [len(data) - nl[-1] - 1]])
            long = np.flatnonzero(lengths > self.max_line)
            if long.size:
                self.first_long_line = self.line + int(long[0])
        if nl.size == 0:
            self.current += len(data)
        else:
            self.line += int(nl.size)
            self.current = len(data) - int(nl[-1]) - 1


class ContentSink:
    """Writes bytes to a file, hashing them and tracking lines, up to ``limit`` bytes."""

    def __init__(self, path: Path, *, limit: int, max_line: int, what: str = "the upload") -> None:
        self.path = path
        self.limit = limit
        self.what = what
        self.size = 0
        self.sha = hashlib.sha256()
        self.lines = LineTracker(max_line)
        self.head = b""
        self._fh: BinaryIO = open(path, "wb")  # noqa: SIM115 (closed in close())

    def write(self, data: bytes | memoryview) -> None:
        self.size += len(data)
        if self.size > self.limit:
            raise UploadTooLargeError(
                f"{self.what} is larger than the limit of {self.limit / 2**20:g} MB", field="file"
            )
        if len(self.head) < 4096:
            self.head += bytes(data[: 4096 - len(self.head)])
        self.sha.update(data)
        self.lines.feed(data)
        self._fh.write(data)

    def close(self) -> None:
        if not self._fh.closed:
            self._fh.close()

    @property
    def looks_binary(self) -> bool:
        return self.head.startswith(BINARY_MAGICS) or b"\x00" in self.head


@dataclass
class Upload:
    """A received multipart upload: the file on disk and the small form fields."""

    sink: ContentSink | None = None
    filename: str | None = None
    fields: dict[str, str] = field(default_factory=dict)


class _PartCollector:
    """python-multipart callbacks routing the ``file`` part to a sink, fields to memory."""

    def __init__(self, upload: Upload, new_sink: Callable[[], ContentSink]) -> None:
        self.upload = upload
        self.new_sink = new_sink
        self._header_field = b""
        self._header_value = b""
        self._headers: dict[bytes, bytes] = {}
        self._name: str | None = None
        self._buf = bytearray()

    def callbacks(self) -> dict[str, object]:
        return {
            "on_part_begin": self._part_begin, "on_header_field": self._h_field,
            "on_header_value": self._h_value, "on_header_end": self._h_end,
            "on_headers_finished": self._headers_done, "on_part_data": self._data,
            "on_part_end": self._part_end,
        }  # fmt: skip

    def _part_begin(self) -> None:
        self._headers, self._name, self._buf = {}, None, bytearray()

    def _h_field(self, data: bytes, start: int, end: int) -> None:
        self._header_field += data[start:end]

    def _h_value(self, data: bytes, start: int, end: int) -> None:
        self._header_value += data[start:end]

    def _h_end(self) -> None:
        self._headers[self._header_field.lower()] = self._header_value
        self._header_field, self._header_value = b"", b""

    def _headers_done(self) -> None:
        _, params = parse_options_header(self._headers.get(b"content-disposition", b""))
        self._name = params.get(b"name", b"").decode("utf-8", "replace")
        if self._name == "file":
            if self.upload.sink is not None:
                raise RequestInputError("send exactly one file per upload", field="file")
            raw = params.get(b"filename")
            self.upload.filename = raw.decode("utf-8", "replace") if raw is not None else None
            self.upload.sink = self.new_sink()

    def _data(self, data: bytes, start: int, end: int) -> None:
        if self._name == "file":
            assert self.upload.sink is not None
            self.upload.sink.write(memoryview(data)[start:end])
        else:
            self._buf += data[start:end]
            if len(self._buf) > MAX_FIELD_BYTES:
                raise RequestInputError(f"form field {self._name!r} is too long", field=self._name)

    def _part_end(self) -> None:
        if self._name and self._name != "file":
            self.upload.fields[self._name] = self._buf.decode("utf-8", "replace")


async def receive_upload(request: Request, *, tmp_path: Path, limit: int, max_line: int) -> Upload:
    """Stream a ``multipart/form-data`` request to ``tmp_path``.

    Raises:
        UploadTooLargeError: the body (by Content-Length, or as read) is over ``limit``.
        RequestInputError: not multipart, malformed, or without a ``file`` field.
    """
    declared = request.headers.get("content-length")
    if declared and declared.isdigit() and int(declared) > limit + MAX_FIELD_BYTES * 4:
        raise UploadTooLargeError(
            f"the upload is larger than the limit of {limit / 2**20:g} MB", field="file"
        )
    ctype, params = parse_options_header(request.headers.get("content-type", ""))
    boundary = params.get(b"boundary")
    if ctype != b"multipart/form-data" or not boundary:
        raise RequestInputError(
            "send the log as multipart/form-data with a 'file' field", field="file"
        )
    upload = Upload()
    collector = _PartCollector(
        upload, lambda: ContentSink(tmp_path, limit=limit, max_line=max_line)
    )
    parser = MultipartParser(boundary, collector.callbacks())  # type: ignore[arg-type]
    try:
        async for chunk in request.stream():
            parser.write(chunk)
        parser.finalize()
    except MultipartParseError as exc:
        raise RequestInputError(f"malformed multipart body: {exc}", field="file") from None
    except ClientDisconnect:
        raise RequestInputError("the client disconnected during the upload", field="file") from None
    finally:
        if upload.sink is not None:
            upload.sink.close()
    if upload.sink is None:
        raise RequestInputError("missing multipart field 'file' (the log file)", field="file")
    return upload


def gunzip(src: Path, dst: Path, *, limit: int, max_line: int) -> ContentSink:
    """Decompress gzip ``src`` into ``dst`` in bounded chunks, refusing more than ``limit`` bytes.

    Raises:
        UploadTooLargeError: the decompressed content is over ``limit`` (e.g. a gzip bomb).
        RequestInputError: the gzip stream is corrupt or truncated.
    """
    sink = ContentSink(dst, limit=limit, max_line=max_line, what="the decompressed content")
    inflater = zlib.decompressobj(wbits=16 + zlib.MAX_WBITS)
    try:
        with open(src, "rb") as fh:
            while chunk := fh.read(CHUNK):
                data = chunk
                while data:
                    sink.write(inflater.decompress(data, CHUNK))
                    data = inflater.unconsumed_tail
                if inflater.eof and inflater.unused_data:
                    break  # a second gzip member: concatenated streams are not supported
            if not inflater.eof:
                raise RequestInputError("the gzip stream is truncated", field="file")
    except zlib.error as exc:
        raise RequestInputError(f"corrupt gzip data: {exc}", field="file") from None
    finally:
        sink.close()
    return sink
