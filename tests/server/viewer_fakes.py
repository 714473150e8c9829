"""A fake of the app's storage for the viewer tests: runs replayed on sample logs, in memory."""

from __future__ import annotations

import socket
import threading
import time
from collections.abc import AsyncIterator, Iterator, Mapping
from contextlib import asynccontextmanager, contextmanager
from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np
import numpy.typing as npt
import uvicorn
from fastapi import FastAPI, Request
from fastapi.responses import JSONResponse

from estimator.errors import DizzyError
from estimator.importers import read_log
from estimator.log import ImuLog
from estimator.presets import PRESETS
from estimator.run import run_variant
from server.viewer3d import viewer_lifespan
from server.viewer_routes import router
from tests.conftest import SAMPLE_LOGS


@dataclass
class FakeViewerData:
    """``ViewerData`` over in-memory logs and runs (run id = ``<log id>:<preset>``)."""

    logs: dict[str, ImuLog] = field(default_factory=dict)
    runs: dict[str, tuple[str, str, dict[str, npt.NDArray[Any]]]] = field(default_factory=dict)

    def add_log(self, log_id: str, log: ImuLog, presets: tuple[str, ...]) -> None:
        self.logs[log_id] = log
        for name in presets:
            series = run_variant(log, PRESETS[name]).series
            # the app's cache holds float32 series: use the same
            f32 = {k: v.astype(np.float32) for k, v in series.items()}
            self.runs[f"{log_id}:{name}"] = (log_id, name, f32)

    def get_log(self, log_id: str) -> ImuLog:
        return self.logs[log_id]

    def get_run_series(self, run_id: str) -> Mapping[str, npt.NDArray[Any]]:
        return self.runs[run_id][2]

    def get_run_log_id(self, run_id: str) -> str:
        return self.runs[run_id][0]

    def get_run_label(self, run_id: str) -> str:
        return self.runs[run_id][1]


def fake_data() -> FakeViewerData:
    """The strobe sample log with every preset, and the same log without magnetometer."""
    data = FakeViewerData()
    strobe = read_log(SAMPLE_LOGS / "strobe.csv")
    data.add_log("strobe", strobe, tuple(PRESETS))
    data.add_log("nomag", replace(strobe, mag=None), ("baseline", "full"))
    return data


def viewer_app(data: FakeViewerData, *, with_viser: bool = True) -> FastAPI:
    """An app with only the viewer's router, wired as ``server/app.py`` will wire it."""

    @asynccontextmanager
    async def lifespan(app: FastAPI) -> AsyncIterator[None]:
        async with viewer_lifespan(app):
            yield

    app = FastAPI(lifespan=lifespan if with_viser else None)
    app.state.viewer_data = data
    app.include_router(router)

    @app.exception_handler(DizzyError)
    async def dizzy_error(_: Request, exc: DizzyError) -> JSONResponse:
        # as server/app.py maps every DizzyError (NothingToStrobeError, ParamError ...)
        return JSONResponse(status_code=422, content={"detail": str(exc)})

    return app


@contextmanager
def serve(app: FastAPI) -> Iterator[int]:
    """Run ``app`` with uvicorn on a free loopback port in a thread; yield the port."""
    sock = socket.socket()
    sock.bind(("127.0.0.1", 0))
    port = sock.getsockname()[1]
    server = uvicorn.Server(uvicorn.Config(app, log_level="warning"))
    thread = threading.Thread(target=server.run, kwargs={"sockets": [sock]}, daemon=True)
    thread.start()
    deadline = time.monotonic() + 20
    while not server.started:
        if time.monotonic() > deadline or not thread.is_alive():
            raise RuntimeError("uvicorn did not start")
        time.sleep(0.02)
    try:
        yield port
    finally:
        server.should_exit = True
        thread.join(timeout=10)
        sock.close()
