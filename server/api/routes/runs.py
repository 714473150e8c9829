"""Replays of a log through an estimator variant: create (cached by content id), read, export."""

import re
from collections.abc import Iterator
from typing import Any

import numpy as np
from fastapi import APIRouter
from fastapi.responses import StreamingResponse

from estimator.variants import resolve_variant
from server.api.deps import EngineDep, RunDep, SettingsDep, StoreDep
from server.engine import Engine, RunRequest
from server.errors import RequestInputError
from server.schemas import ErrorBody, RunCreate, RunPublic
from server.storage import RunRecord

router = APIRouter(prefix="/api/runs", tags=["runs"])

ERRORS: dict[int | str, dict[str, Any]] = {code: {"model": ErrorBody} for code in (404, 422)}
CSV_CHUNK_ROWS = 20_000
FORMULA_START = ("=", "+", "-", "@", "\t", "\r")


def run_public(run: RunRecord, engine: Engine, *, cached: bool) -> RunPublic:
    fields = set(RunPublic.model_fields) - {"cached", "series"}
    values = {k: v for k, v in run.__dict__.items() if k in fields}
    return RunPublic(**values, series=engine.series_names(run), cached=cached)


@router.post("", status_code=201, response_model=RunPublic, responses=ERRORS)
def create_run(
    body: RunCreate, store: StoreDep, engine: EngineDep, settings: SettingsDep
) -> RunPublic:
    """Replay a log through a variant (DCM preset, peer or custom, plus overrides); ``cached``
    tells whether the run existed already."""
    log = store.get_log(body.log_id)
    if log is None:
        raise RequestInputError(f"no log with id {body.log_id!r}", field="log_id")
    if isinstance(body.variant, str):
        preset, overrides = body.variant, {}
    else:
        preset, overrides = body.variant.preset, body.variant.overrides
    spec = resolve_variant(preset, overrides, variants_file=settings.variants_file)
    run, cached = engine.create_run(RunRequest(log, preset, overrides, spec, body.init))
    return run_public(run, engine, cached=cached)


@router.get("/{run_id}", response_model=RunPublic, responses=ERRORS)
def read_run(run: RunDep, engine: EngineDep) -> RunPublic:
    return run_public(run, engine, cached=True)


@router.get("/{run_id}/metrics", response_model=dict[str, float | None], responses=ERRORS)
def read_metrics(run: RunDep) -> dict[str, Any]:
    """Scores against the log's truth (None where they do not apply), as ``dizzy metrics``."""
    return run.metrics


def csv_cell(text: str) -> str:
    """A text cell a spreadsheet will not evaluate as a formula (OWASP CSV injection)."""
    text = text.replace('"', '""')
    if text.startswith(FORMULA_START):
        text = "'" + text
    return f'"{text}"' if any(c in text for c in ',"\n') else text


def safe_filename(text: str) -> str:
    return re.sub(r"[^A-Za-z0-9._-]+", "_", text).strip("._")[:80] or "run"


@router.get(
    "/{run_id}/export.csv",
    response_class=StreamingResponse,
    responses={200: {"content": {"text/csv": {}}}} | ERRORS,
)
def export_run_csv(run: RunDep, store: StoreDep, engine: EngineDep) -> StreamingResponse:
    """The replay at full resolution and precision: ``t`` and every series, one row per sample."""
    result = engine.full_run(run)
    names = list(result.series)
    block = np.column_stack([result.t, *(result.series[n] for n in names)])
    del result

    def rows() -> Iterator[bytes]:
        import pandas as pd  # only exports need it

        yield (",".join(csv_cell(c) for c in ["t", *names]) + "\n").encode()
        for start in range(0, block.shape[0], CSV_CHUNK_ROWS):
            chunk = pd.DataFrame(block[start : start + CSV_CHUNK_ROWS])
            yield chunk.to_csv(header=False, index=False, na_rep="", lineterminator="\n").encode()

    log = store.get_log(run.log_id)
    stem = safe_filename(f"{log.name if log else run.log_id}-{run.preset}-{run.run_id[:8]}")
    return StreamingResponse(
        rows(),
        media_type="text/csv; charset=utf-8",
        headers={"Content-Disposition": f'attachment; filename="{stem}.csv"'},
    )
