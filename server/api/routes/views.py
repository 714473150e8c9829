"""Permalinks: a validated view state, pinned to the estimator version and full parameter sets."""

import json
import secrets
from datetime import UTC, datetime
from typing import Annotated, Any

from fastapi import APIRouter, HTTPException, Path

import estimator
from estimator.errors import ParamError
from estimator.variants import resolve_variant
from server.api.deps import SettingsDep, StoreDep
from server.errors import RequestInputError
from server.schemas import ErrorBody, PermalinkCreate, PermalinkCreated, PermalinkPublic
from server.storage import ViewRecord

router = APIRouter(prefix="/api/views", tags=["views"])

ERRORS: dict[int | str, dict[str, Any]] = {code: {"model": ErrorBody} for code in (404, 422)}
SLUG_BYTES = 9  # 12 URL-safe characters, 72 random bits


@router.post("", status_code=201, response_model=PermalinkCreated, responses=ERRORS)
def create_view(body: PermalinkCreate, store: StoreDep, settings: SettingsDep) -> PermalinkCreated:
    """Save a view; every variant's parameters are validated as for a run and pinned in full."""
    state = body.state
    if store.get_log(state.log_id) is None:
        raise RequestInputError(f"no log with id {state.log_id!r}", field="log_id")
    try:
        ui_bytes = len(json.dumps(state.ui, allow_nan=False))
    except ValueError:
        raise RequestInputError("ui state must be plain JSON (no NaN)", field="ui") from None
    if ui_bytes > settings.max_ui_state_kb * 1024:
        raise RequestInputError(
            f"ui state is {ui_bytes} bytes; the limit is {settings.max_ui_state_kb} kB", field="ui"
        )
    params = []
    for i, variant in enumerate(state.variants):
        try:
            spec = resolve_variant(
                variant.preset, variant.overrides, variants_file=settings.variants_file
            )
            params.append(spec.to_dict())
        except ParamError as exc:
            raise ParamError(f"variants[{i}]: {exc}", field=exc.field) from None
    record = ViewRecord(
        slug=secrets.token_urlsafe(SLUG_BYTES), state=state.model_dump(mode="json"),
        version=estimator.__version__, params=params,
        created_at=datetime.now(UTC).isoformat(timespec="seconds"),
    )  # fmt: skip
    store.put_view(record)
    return PermalinkCreated(slug=record.slug, url=f"/s/{record.slug}")


@router.get("/{slug}", response_model=PermalinkPublic, responses=ERRORS)
def read_view(slug: Annotated[str, Path(max_length=64)], store: StoreDep) -> PermalinkPublic:
    record = store.get_view(slug)
    if record is None:
        raise HTTPException(status_code=404, detail=f"no view {slug!r}")
    current = estimator.__version__
    return PermalinkPublic(
        slug=record.slug, state=record.state, version=record.version, current_version=current,
        version_changed=record.version != current, params=record.params,
    )  # fmt: skip
