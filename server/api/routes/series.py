"""Min/max-decimated series of a log's columns and of a run's outputs (JSON or binary)."""

from typing import Annotated, Any

from fastapi import APIRouter, Header, Query, Response

from server.api.deps import EngineDep, LogDep, RunDep, SettingsDep
from server.schemas import ErrorBody, SeriesResponse
from server.series import BINARY_TYPE, JSON_TYPE, check_window, encode, parse_names

router = APIRouter(tags=["series"])

RESPONSES: dict[int | str, dict[str, Any]] = {
    200: {
        "content": {BINARY_TYPE: {"schema": {"type": "string", "format": "binary"}}},
        "description": "JSON (SeriesResponse), or the binary layout of server/API.md when "
        "the request sends Accept: application/octet-stream.",
    },
    404: {"model": ErrorBody},
    422: {"model": ErrorBody},
}
Names = Annotated[
    str | None,
    Query(max_length=4000, description="Comma-separated series names; all when omitted."),
]
T0 = Annotated[float | None, Query(allow_inf_nan=False, description="Window start, s.")]
T1 = Annotated[float | None, Query(allow_inf_nan=False, description="Window end, s.")]
MaxPoints = Annotated[int, Query(ge=2, description="Most points per series.")]
Accept = Annotated[str | None, Header(max_length=500)]


def _respond(body: bytes, binary: bool) -> Response:
    return Response(
        content=body,
        media_type=BINARY_TYPE if binary else JSON_TYPE,
        headers={"Cache-Control": "private, max-age=3600"},
    )


@router.get("/api/logs/{log_id}/series", response_model=SeriesResponse, responses=RESPONSES)
def read_log_series(
    log: LogDep, engine: EngineDep, settings: SettingsDep, names: Names = None,
    t0: T0 = None, t1: T1 = None, max_points: MaxPoints = 4000, accept: Accept = None,
) -> Response:  # fmt: skip
    """The log's raw columns (``columns`` of the log), min/max-decimated to ``max_points``."""
    binary = BINARY_TYPE in (accept or "")
    key = ("log", log.id, names, t0, t1, max_points, binary)
    body = engine.responses.get(key)
    if body is None:
        check_window(t0, t1, max_points, settings.max_series_points)
        wanted = parse_names(names, log.columns)
        cols = engine.store.read_columns(log.id, ["t", *wanted])
        body = encode(
            cols["t"], lambda ns: [cols[n] for n in ns], wanted,
            t0=t0, t1=t1, max_points=max_points, binary=binary,
        )  # fmt: skip
        engine.responses.put(key, body)
    return _respond(body, binary)


@router.get("/api/runs/{run_id}/series", response_model=SeriesResponse, responses=RESPONSES)
def read_run_series(
    run: RunDep, engine: EngineDep, settings: SettingsDep, names: Names = None,
    t0: T0 = None, t1: T1 = None, max_points: MaxPoints = 4000, accept: Accept = None,
) -> Response:  # fmt: skip
    """The run's outputs (names of ``series`` in GET /api/variants), min/max-decimated."""
    binary = BINARY_TYPE in (accept or "")
    key = ("run", run.run_id, run.log_id, names, t0, t1, max_points, binary)
    body = engine.responses.get(key)
    if body is None:
        check_window(t0, t1, max_points, settings.max_series_points)
        wanted = parse_names(names, engine.series_names(run))
        series = engine.run_series(run, wanted)
        t = engine.store.read_columns(run.log_id, ["t"])["t"]
        body = encode(
            t, lambda ns: [series[n] for n in ns], wanted,
            t0=t0, t1=t1, max_points=max_points, binary=binary,
        )  # fmt: skip
        engine.responses.put(key, body)
    return _respond(body, binary)
