"""``create_app(settings)``: the whole HTTP product (API, OpenAPI at /docs, the built dashboard).

Every domain error type is mapped to one JSON answer here, ``{detail, line, column, field}``;
routers raise ``HTTPException`` only for unknown ids.
"""

import logging
from collections.abc import AsyncIterator
from contextlib import asynccontextmanager
from pathlib import Path

from fastapi import FastAPI, Request
from fastapi.concurrency import run_in_threadpool
from fastapi.encoders import jsonable_encoder
from fastapi.exceptions import RequestValidationError
from fastapi.responses import FileResponse, JSONResponse
from fastapi.routing import APIRoute
from fastapi.staticfiles import StaticFiles

import estimator
from estimator.errors import (
    DizzyError,
    LogFormatError,
    NotReplayableError,
    ParamError,
    UnknownFormatError,
)
from server import parse_worker, viewer_routes
from server.api.routes import health, logs, runs, series, variants, views
from server.config import Settings
from server.engine import Engine
from server.errors import RequestInputError
from server.samples import load_samples
from server.storage import LocalStore
from server.viewer3d import viewer_lifespan
from server.viewer_data import EngineViewerData

logger = logging.getLogger(__name__)


def operation_id(route: APIRoute) -> str:
    """``tag-name`` (``logs-create_log``): generated clients read ``LogsService.createLog``."""
    return f"{route.tags[0]}-{route.name}" if route.tags else route.name


def _error(status: int, detail: str, **where: object) -> JSONResponse:
    body = {"detail": detail, "line": None, "column": None, "field": None, **where}
    return JSONResponse(status_code=status, content=jsonable_encoder(body))


def add_error_handlers(app: FastAPI) -> None:
    """One handler per domain error type."""

    @app.exception_handler(LogFormatError)
    async def log_format(_: Request, exc: LogFormatError) -> JSONResponse:
        return _error(422, str(exc), line=exc.line, column=exc.column, field="file")

    @app.exception_handler(UnknownFormatError)
    async def unknown_format(_: Request, exc: UnknownFormatError) -> JSONResponse:
        return _error(415, str(exc), field="file")

    @app.exception_handler(NotReplayableError)
    async def not_replayable(_: Request, exc: NotReplayableError) -> JSONResponse:
        return _error(422, str(exc), field="log_id")

    @app.exception_handler(ParamError)
    async def param_error(_: Request, exc: ParamError) -> JSONResponse:
        return _error(422, str(exc), field=exc.field)

    @app.exception_handler(DizzyError)
    async def dizzy_error(_: Request, exc: DizzyError) -> JSONResponse:
        return _error(422, str(exc))

    @app.exception_handler(RequestInputError)
    async def request_input(_: Request, exc: RequestInputError) -> JSONResponse:
        return _error(exc.status_code, exc.detail, field=exc.field, line=exc.line)

    @app.exception_handler(RequestValidationError)
    async def validation(_: Request, exc: RequestValidationError) -> JSONResponse:
        errors = exc.errors()
        first = errors[0] if errors else {"loc": (), "msg": "invalid request"}
        loc = [str(p) for p in first.get("loc", ()) if p not in ("body", "query", "path")]
        field = ".".join(loc) or None
        detail = f"{field}: {first.get('msg', '')}" if field else str(first.get("msg", ""))
        body = {"detail": detail, "line": None, "column": None, "field": field, "errors": errors}
        return JSONResponse(status_code=422, content=jsonable_encoder(body))


def add_frontend(app: FastAPI, dist: Path | None) -> None:
    """Serve the built dashboard: index.html at / and /s/{slug}, files under /assets."""
    if dist is None or not (dist / "index.html").is_file():
        return
    index = dist / "index.html"

    @app.get("/", include_in_schema=False)
    def read_index() -> FileResponse:
        return FileResponse(index)

    @app.get("/s/{slug}", include_in_schema=False)
    def read_permalink_page(slug: str) -> FileResponse:
        del slug  # the dashboard reads it from the URL and calls GET /api/views/{slug}
        return FileResponse(index)

    if (dist / "assets").is_dir():  # the page names them relatively: ./assets from /s/{slug} too
        assets = StaticFiles(directory=dist / "assets")
        app.mount("/assets", assets, name="assets")
        app.mount("/s/assets", assets, name="permalink-assets")


def create_app(settings: Settings | None = None) -> FastAPI:
    """The FastAPI app on ``settings`` (storage is opened, and samples loaded, at startup)."""
    settings = settings or Settings()

    @asynccontextmanager
    async def lifespan(app: FastAPI) -> AsyncIterator[None]:
        store = await run_in_threadpool(LocalStore, settings.data_dir)
        engine = Engine(settings, store)
        app.state.settings, app.state.store, app.state.engine = settings, store, engine
        app.state.viewer_data = EngineViewerData(engine)
        await run_in_threadpool(load_samples, store, settings)
        if settings.warmup:
            await run_in_threadpool(engine.warm_up)
            await run_in_threadpool(parse_worker.warm_up)
        logger.info("dizzy server ready, data in %s", settings.data_dir)
        try:
            if settings.viewer:
                async with viewer_lifespan(app, port=settings.viewer_port):
                    yield
            else:
                yield
        finally:
            store.close()

    app = FastAPI(
        title="Dizzy",
        version=estimator.__version__,
        summary="Replay IMU logs through MatrixPilot DCM variants and compare them.",
        lifespan=lifespan,
        generate_unique_id_function=operation_id,
    )
    app.state.settings = settings
    for module in (health, variants, logs, series, runs, views, viewer_routes):
        app.include_router(module.router)
    add_error_handlers(app)
    add_frontend(app, settings.web_dist)
    return app
