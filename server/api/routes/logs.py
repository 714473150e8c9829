"""Upload, list, read and delete logs."""

import hmac
from pathlib import Path
from typing import Annotated, Any

from fastapi import APIRouter, Header, Request, Response
from fastapi.concurrency import run_in_threadpool

from server.api.deps import EngineDep, LogDep, SettingsDep, StoreDep
from server.config import Settings
from server.errors import PermissionDeniedError
from server.ingest import (
    IngestResult,
    content_from_sink,
    hash_token,
    ingest,
    parse_bool,
    parse_mapping,
)
from server.schemas import ErrorBody, LogCreated, LogList, LogPublic
from server.storage import LogRecord, Store
from server.upload import Upload, receive_upload

router = APIRouter(prefix="/api/logs", tags=["logs"])

UPLOAD_BODY: dict[str, Any] = {
    "requestBody": {
        "required": True,
        "content": {
            "multipart/form-data": {
                "schema": {
                    "type": "object",
                    "required": ["file"],
                    "properties": {
                        "file": {"type": "string", "format": "binary",
                                 "description": "The log file (may be gzip-compressed)."},
                        "name": {"type": "string", "description": "Display name."},
                        "public": {"type": "boolean",
                                   "description": "List the log in GET /api/logs."},
                        "mapping": {"type": "string",
                                    "description": "JSON object: column/unit/frame mapping "
                                                   "for generic CSV files."},
                    },
                }
            }
        },
    }
}  # fmt: skip
ERRORS: dict[int | str, dict[str, Any]] = {
    code: {"model": ErrorBody} for code in (403, 404, 413, 415, 422)
}


def log_public(record: LogRecord) -> LogPublic:
    fields = set(LogPublic.model_fields)
    return LogPublic(**{k: v for k, v in record.__dict__.items() if k in fields})


def _ingest_upload(store: Store, settings: Settings, upload: Upload) -> IngestResult:
    """The blocking part of an upload (decompress, parse, store), for a worker thread."""
    assert upload.sink is not None
    name = upload.fields.get("name")
    public = parse_bool(upload.fields.get("public"), name="public")
    mapping = parse_mapping(upload.fields.get("mapping"))
    content = content_from_sink(
        upload.sink, upload.filename, tmp=upload.sink.path.with_suffix(".gunzip"),
        limit=settings.max_upload_bytes, max_line=settings.max_line_kb * 1024,
    )  # fmt: skip
    return ingest(
        store, content, name=name, public=public, sample=False, mapping=mapping,
        max_line=settings.max_line_kb * 1024, parse_timeout_s=settings.parse_timeout_s,
    )  # fmt: skip


@router.post(
    "",
    status_code=201,
    response_model=LogCreated,
    openapi_extra=UPLOAD_BODY,
    responses={200: {"model": LogCreated, "description": "This content is stored already."}}
    | ERRORS,
)
async def create_log(
    request: Request, response: Response, settings: SettingsDep, store: StoreDep
) -> LogCreated:
    """Upload a log (multipart ``file``; optional ``name``, ``public``, ``mapping``).

    201 when stored now (with the ``delete_token``), 200 with the same body and no token
    when the same content was stored before (the id is the content hash).
    """
    tmp = store.temp_path(".upload")
    try:
        upload = await receive_upload(
            request, tmp_path=tmp, limit=settings.max_upload_bytes,
            max_line=settings.max_line_kb * 1024,
        )  # fmt: skip
        result = await run_in_threadpool(_ingest_upload, store, settings, upload)
    finally:
        for path in (tmp, tmp.with_suffix(".gunzip")):
            Path(path).unlink(missing_ok=True)
    if not result.created:
        response.status_code = 200
    return LogCreated(**log_public(result.record).model_dump(), delete_token=result.delete_token)


@router.get("", response_model=LogList)
def read_logs(store: StoreDep, settings: SettingsDep) -> LogList:
    """Sample logs and the logs their owners made public (never private ones)."""
    records = store.list_logs(include_public=settings.public_listing)
    return LogList(logs=[log_public(r) for r in records])


@router.get("/{log_id}", response_model=LogPublic, responses=ERRORS)
def read_log(log: LogDep) -> LogPublic:
    """Any log whose id you know (ids are unguessable content hashes)."""
    return log_public(log)


@router.delete("/{log_id}", status_code=204, response_class=Response, responses=ERRORS)
def delete_log(
    log: LogDep,
    store: StoreDep,
    engine: EngineDep,
    x_delete_token: Annotated[str | None, Header(max_length=200)] = None,
) -> Response:
    """Delete a log and its runs; needs the ``X-Delete-Token`` its upload returned."""
    if log.sample:
        raise PermissionDeniedError("sample logs cannot be deleted")
    if not x_delete_token or not hmac.compare_digest(
        hash_token(x_delete_token), log.delete_token_hash
    ):
        raise PermissionDeniedError("wrong or missing X-Delete-Token", field="X-Delete-Token")
    store.delete_log(log.id)
    engine.forget_log(log.id)
    return Response(status_code=204)
