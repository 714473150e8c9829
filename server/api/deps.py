"""Typed dependencies of the routers: settings, store, engine, and path ids resolved once."""

from typing import Annotated

from fastapi import Depends, HTTPException, Path, Request

from server.config import Settings
from server.engine import Engine
from server.storage import LogRecord, RunRecord, Store


def get_settings(request: Request) -> Settings:
    return request.app.state.settings


def get_store(request: Request) -> Store:
    return request.app.state.store


def get_engine(request: Request) -> Engine:
    return request.app.state.engine


SettingsDep = Annotated[Settings, Depends(get_settings)]
StoreDep = Annotated[Store, Depends(get_store)]
EngineDep = Annotated[Engine, Depends(get_engine)]


def get_log(store: StoreDep, log_id: Annotated[str, Path(max_length=64)]) -> LogRecord:
    record = store.get_log(log_id)
    if record is None:
        raise HTTPException(status_code=404, detail=f"no log with id {log_id!r}")
    return record


def get_run(store: StoreDep, run_id: Annotated[str, Path(max_length=64)]) -> RunRecord:
    record = store.get_run(run_id)
    if record is None:
        raise HTTPException(status_code=404, detail=f"no run with id {run_id!r}")
    return record


LogDep = Annotated[LogRecord, Depends(get_log)]
RunDep = Annotated[RunRecord, Depends(get_run)]
