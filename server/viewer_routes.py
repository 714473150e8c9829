"""The 3D viewer and the strobe view over HTTP: viser's page and websocket on the app's origin,
scene control, and the strobe numbers.

Routes (all relative, so the app works behind a reverse proxy at any path prefix):

* ``GET viser/<token>/`` viser's client page (served from the viser wheel, nothing fetched);
  ``GET viser/?token=<token>`` and ``GET viser/<token>`` redirect there (relative Location);
* ``WS viser/<token>`` relays, frame for frame and both ways, to viser on loopback, passing
  viser's ``viser-v<version>`` subprotocol through (viser rejects a mismatch with close 1002);
* ``POST /api/scenes`` ``{log_id, run_ids, labels?, colors?, truth?, turntable?, t?, camera?}``
  -> ``{token, url, bodies, t_range, t, clients, camera}``; ``GET|DELETE /api/scenes/{token}``;
  ``PUT /api/scenes/{token}/time`` ``{t}``;
* ``GET|PUT /api/scenes/{token}/camera`` ``{position, look_at, up_direction}`` (viser world
  = ENU, m): the view's camera (the last one a client reported) / move every client's camera;
* ``GET /api/scenes/{token}/clients``: what each live client shows (time, board quaternions,
  camera), read back from the server's scene handles (for tests and diagnostics);
* ``GET /api/strobe?run_ids=a,b&t0=&t1=&refs=0,90&reference=truth|mag|run:<id>``.

The app provides run data through :class:`ViewerData` (``app.state.viewer_data``) and the
:class:`~server.viewer3d.ViewerHub` through :func:`~server.viewer3d.viewer_lifespan`.
One uvicorn worker runs viser (see ``server.viewer3d``).
"""

from __future__ import annotations

import asyncio
import contextlib
import logging
from collections.abc import Mapping
from pathlib import Path
from typing import Annotated, Any, Protocol

import numpy.typing as npt
import viser
import websockets
from fastapi import APIRouter, Depends, HTTPException, Query, Request, WebSocket
from fastapi.responses import FileResponse, HTMLResponse, RedirectResponse, Response
from pydantic import BaseModel, ConfigDict, Field, model_validator
from starlette.websockets import WebSocketDisconnect
from websockets.typing import Subprotocol

from estimator.log import ImuLog
from estimator.replay3d import rmat_rows
from estimator.strobe import DEFAULT_MIN_RATE_DPS, strobe_runs
from server.scene import (
    PALETTE,
    TRUTH_COLOR,
    BodySpec,
    CameraPose,
    SceneSpec,
    default_camera,
    parse_color,
)
from server.viewer3d import EXPIRED, UnknownSceneError, ViewerHub

logger = logging.getLogger(__name__)

VISER_BUILD = Path(viser.__file__).resolve().parent / "client" / "build"
SUBPROTOCOL_PREFIX = "viser-v"
MAX_FRAME_BYTES = 50 * 1024 * 1024  # viser's own websocket limit


class ViewerData(Protocol):
    """What the viewer needs from the app's storage (unknown ids raise ``KeyError``)."""

    def get_log(self, log_id: str) -> ImuLog:
        """The log, in canonical form."""
        ...

    def get_run_series(self, run_id: str) -> Mapping[str, npt.NDArray[Any]]:
        """The run's series; at least ``r0..r8`` on its log's time base."""
        ...

    def get_run_log_id(self, run_id: str) -> str:
        """The id of the log the run replays."""
        ...

    def get_run_label(self, run_id: str) -> str:
        """A short name for the user (the variant's preset or custom name)."""
        ...


def get_viewer_data(request: Request) -> ViewerData:
    data = getattr(request.app.state, "viewer_data", None)
    if data is None:
        raise HTTPException(503, "the 3D viewer has no run storage configured")
    return data


def get_hub(request: Request) -> ViewerHub:
    hub = getattr(request.app.state, "viewer_hub", None)
    if hub is None:
        raise HTTPException(503, "the 3D viewer is not running")
    return hub


ViewerDataDep = Annotated[ViewerData, Depends(get_viewer_data)]
HubDep = Annotated[ViewerHub, Depends(get_hub)]

router = APIRouter(tags=["viewer"])


# --- schemas ----------------------------------------------------------------------------


Finite3 = tuple[float, float, float]


class CameraPublic(BaseModel):
    """A camera in the viewer's world frame (ENU: x = East, y = North, z = Up; m)."""

    model_config = ConfigDict(allow_inf_nan=False)

    position: Finite3
    look_at: Finite3
    """The orbit point the camera looks at (must differ from ``position``)."""
    up_direction: Finite3 = (0.0, 0.0, 1.0)

    @model_validator(mode="after")
    def _not_degenerate(self) -> CameraPublic:
        if self.position == self.look_at:
            raise ValueError("camera look_at must differ from position")
        if not any(self.up_direction):
            raise ValueError("camera up_direction must be nonzero")
        return self

    def pose(self) -> CameraPose:
        return CameraPose(self.position, self.look_at, self.up_direction)

    @classmethod
    def of(cls, pose: CameraPose | None) -> CameraPublic | None:
        if pose is None:
            return None
        return cls(position=pose.position, look_at=pose.look_at, up_direction=pose.up_direction)


class SceneCreate(BaseModel):
    """A 3D view of some runs of one log."""

    log_id: str
    run_ids: list[str] = Field(min_length=1, max_length=16)
    truth: bool = True
    """Add the true board (translucent) and truth ghosts, when the log has truth."""
    labels: list[str] | None = None
    """Board labels, one per run (default: the run's label)."""
    colors: list[str] | None = None
    """``#rrggbb`` per run, as in the plots (default: the dashboard's palette)."""
    turntable: bool | None = None
    """Draw a turntable platter; default: for the simulator's bench logs."""
    t: float | None = None
    """Initial time, s (default: the log's start)."""
    camera: CameraPublic | None = None
    """Initial camera of new clients (default: south of the boards, every board in view;
    ``ScenePublic.camera`` of the new scene says which)."""
    dark: bool = False
    """viser's dark theme for this view's clients (the dashboard passes its own theme)."""


class BodyPublic(BaseModel):
    key: str
    label: str
    color: str
    kind: str


class ScenePublic(BaseModel):
    token: str
    url: str
    """The iframe's ``src``, relative to the app's root: ``viser/<token>/``."""
    log_id: str
    bodies: list[BodyPublic]
    t_range: tuple[float, float]
    t: float
    clients: int
    camera: CameraPublic | None
    """The view's camera: the last one a client reported, else the requested one."""


class ClientView(BaseModel):
    client_id: int
    t: float | None
    """The time this client's boards show, s."""
    wxyz: dict[str, list[float] | None]
    """Body key -> the board's world quaternion as sent to the client (``None``: hidden)."""
    camera: CameraPublic | None


class SceneTime(BaseModel):
    t: float
    """Replay time, s (clamped to the runs' span)."""


class SceneTimeSet(BaseModel):
    t: float
    frame_ms: float | None
    """Time to pose every board (compute and queue, all clients of the view), ms."""


# --- scene control ------------------------------------------------------------------------


def _lookup(what: str, fn: Any, key: str) -> Any:
    try:
        return fn(key)
    except KeyError:
        raise HTTPException(404, f"{what} {key!r} not found") from None


def _public(hub: ViewerHub, token: str) -> ScenePublic:
    spec = hub.scene(token)
    return ScenePublic(
        token=token, url=f"viser/{token}/", log_id=spec.log_id,
        bodies=[BodyPublic(key=b.key, label=b.label, color=b.color, kind=b.kind)
                for b in spec.bodies],
        t_range=spec.t_range, t=spec.time_s, clients=len(hub.client_scenes(token)),
        camera=CameraPublic.of(hub.camera(token)),
    )  # fmt: skip


def _is_bench_log(log: ImuLog) -> bool:
    return str(log.meta.get("source", "")).startswith("dizzy simulate")


def build_scene_spec(body: SceneCreate, data: ViewerData) -> SceneSpec:
    """The view's boards from the app's storage (404 for unknown ids, 422 for a foreign run)."""
    log = _lookup("log", data.get_log, body.log_id)
    bodies: list[BodySpec] = []
    if body.truth and log.truth is not None:
        bodies.append(BodySpec("truth", "truth", TRUTH_COLOR, log.t, log.truth, kind="truth"))
    for i, run_id in enumerate(body.run_ids):
        if _lookup("run", data.get_run_log_id, run_id) != body.log_id:
            raise HTTPException(422, f"run {run_id!r} does not replay log {body.log_id!r}")
        series = _lookup("run", data.get_run_series, run_id)
        label = body.labels[i] if body.labels and i < len(body.labels) else None
        color = body.colors[i] if body.colors and i < len(body.colors) else None
        try:
            parse_color(color or PALETTE[0])
        except ValueError as exc:
            raise HTTPException(422, f"colors[{i}]: {exc}") from None
        bodies.append(BodySpec(
            f"run:{run_id}", label or data.get_run_label(run_id),
            color or PALETTE[i % len(PALETTE)], log.t, rmat_rows(series),
        ))  # fmt: skip
    turntable = _is_bench_log(log) if body.turntable is None else body.turntable
    camera = body.camera.pose() if body.camera else default_camera(len(bodies))
    spec = SceneSpec(
        log_id=body.log_id, bodies=bodies, turntable=turntable, camera=camera, dark=body.dark
    )
    lo, hi = spec.t_range
    spec.time_s = lo if body.t is None else min(max(body.t, lo), hi)
    return spec


@router.post("/api/scenes", status_code=201)
def create_scene(body: SceneCreate, data: ViewerDataDep, hub: HubDep) -> ScenePublic:
    """Create a 3D view; load ``url`` in an iframe (relative to the app's root)."""
    token = hub.create_scene(build_scene_spec(body, data))
    return _public(hub, token)


@router.get("/api/scenes/{token}")
def read_scene(token: str, hub: HubDep) -> ScenePublic:
    try:
        return _public(hub, token)
    except UnknownSceneError:
        raise HTTPException(404, "scene not found") from None


@router.put("/api/scenes/{token}/time")
def update_scene_time(token: str, body: SceneTime, hub: HubDep) -> SceneTimeSet:
    """Move the view's boards to time ``t`` (one atomic update per client)."""
    try:
        shown = hub.set_time(token, body.t)
    except UnknownSceneError:
        raise HTTPException(404, "scene not found") from None
    ms = None if hub.last_frame_s is None else hub.last_frame_s * 1000.0
    return SceneTimeSet(t=shown, frame_ms=ms)


@router.get("/api/scenes/{token}/camera")
def read_scene_camera(token: str, hub: HubDep) -> CameraPublic:
    """The view's camera (404 before any is known: no camera asked for and no client yet)."""
    try:
        camera = hub.camera(token)
    except UnknownSceneError:
        raise HTTPException(404, "scene not found") from None
    if camera is None:
        raise HTTPException(404, "no camera yet: no client has shown this view")
    return CameraPublic.of(camera)  # type: ignore[return-value]


@router.put("/api/scenes/{token}/camera")
def update_scene_camera(token: str, body: CameraPublic, hub: HubDep) -> ScenePublic:
    """Move the camera of every client of the view, and of its clients to come."""
    try:
        hub.set_camera(token, body.pose())
        return _public(hub, token)
    except UnknownSceneError:
        raise HTTPException(404, "scene not found") from None


@router.get("/api/scenes/{token}/clients")
def read_scene_clients(token: str, hub: HubDep) -> list[ClientView]:
    """What each live client of the view shows, read back from the server's scene handles."""
    if not hub.has_scene(token):
        raise HTTPException(404, "scene not found")
    out = []
    for view in hub.client_scenes(token):
        try:
            camera = CameraPublic.of(CameraPose.of_client(view.client.camera))
        except (AssertionError, ValueError):  # no camera message from this client yet
            camera = None
        out.append(ClientView(client_id=view.client.client_id, t=view.shown_s,
                              wxyz=view.shown_wxyz(), camera=camera))  # fmt: skip
    return out


@router.delete("/api/scenes/{token}", status_code=204)
def delete_scene(token: str, hub: HubDep) -> Response:
    if not hub.delete_scene(token):
        raise HTTPException(404, "scene not found")
    return Response(status_code=204)


# --- strobe -------------------------------------------------------------------------------


def _floats(text: str | None, name: str) -> list[float]:
    if not text:
        return []
    try:
        return [float(x) for x in text.split(",") if x.strip()]
    except ValueError:
        raise HTTPException(
            422, f"{name}: comma-separated numbers expected, got {text!r}"
        ) from None


@router.get("/api/strobe")
def read_strobe(
    data: ViewerDataDep,
    run_ids: Annotated[str, Query(description="comma-separated run ids, all of one log")],
    t0: float | None = None,
    t1: float | None = None,
    refs: Annotated[str, Query(description="reference headings, deg")] = "0",
    reference: Annotated[
        str, Query(description="truth | mag | run:<id> (one of run_ids)")
    ] = "truth",
    min_rate_dps: float = DEFAULT_MIN_RATE_DPS,
) -> dict[str, Any]:
    """Each run's virtual long exposure: flashes, mean lag (° and ms) and spread.

    422 when the log has no magnetometer, or nothing crosses in the window ("nothing to
    strobe"), or the reference is unknown.
    """
    ids = [r for r in (x.strip() for x in run_ids.split(",")) if r]
    if not ids:
        raise HTTPException(422, "run_ids: at least one run id")
    log_ids = {_lookup("run", data.get_run_log_id, r) for r in ids}
    if len(log_ids) != 1:
        raise HTTPException(422, "run_ids: the runs replay different logs")
    log_id = log_ids.pop()
    log = _lookup("log", data.get_log, log_id)
    rows = {r: rmat_rows(_lookup("run", data.get_run_series, r)) for r in ids}
    ref_deg = _floats(refs, "refs") or [0.0]
    # NothingToStrobeError and ParamError are domain errors: the app maps them to 422.
    results = strobe_runs(
        log, rows, reference=reference, refs_deg=ref_deg, t0=t0, t1=t1, min_rate_dps=min_rate_dps
    )
    runs = {r: {**res.to_dict(), "label": data.get_run_label(r)} for r, res in results.items()}
    first = next(iter(results.values()))
    return {
        "log_id": log_id, "reference": reference, "reference_label": first.reference_label,
        "refs_deg": first.refs_deg, "t0": t0, "t1": t1, "runs": runs,
    }  # fmt: skip


# --- viser's page and websocket -------------------------------------------------------------


@router.get("/viser/", include_in_schema=False)
def read_viser_root(token: str | None = None) -> Response:
    """``viser/?token=X`` -> ``viser/X/`` (relative, so a path prefix survives)."""
    if not token:
        return HTMLResponse("a 3D view needs a token: create one with POST /api/scenes", 404)
    return RedirectResponse(f"{token}/", status_code=307)


@router.get("/viser/{token}", include_in_schema=False)
def read_viser_no_slash(token: str) -> Response:
    return RedirectResponse(f"{token}/", status_code=307)


@router.get("/viser/{token}/{path:path}", include_in_schema=False)
def read_viser_page(token: str, path: str, hub: HubDep) -> Response:
    """viser's client (one self-contained ``index.html`` in the wheel) and any asset beside it."""
    if not hub.has_scene(token):
        return HTMLResponse(EXPIRED, 404)
    parts = [p for p in path.split("/") if p and p != "."]
    if any(p == ".." for p in parts):
        raise HTTPException(404, "not found")
    file = VISER_BUILD.joinpath(*parts) if parts else VISER_BUILD / "index.html"
    if not file.is_file():
        raise HTTPException(404, "not found")
    return FileResponse(file, headers={"Cache-Control": "no-cache"})


@router.websocket("/viser/{token}")
async def relay_viser(websocket: WebSocket, token: str) -> None:
    """Relay the browser's viser websocket to viser on loopback, both ways, frame for frame."""
    hub: ViewerHub | None = getattr(websocket.app.state, "viewer_hub", None)
    if hub is None or not hub.has_scene(token):
        await websocket.close(code=4404, reason="unknown 3D view")
        return
    offered = [p for p in websocket.scope.get("subprotocols", [])
               if p.startswith(SUBPROTOCOL_PREFIX)]  # fmt: skip
    try:
        upstream = await websockets.connect(
            hub.upstream_url(token), subprotocols=[Subprotocol(p) for p in offered] or None,
            max_size=MAX_FRAME_BYTES, compression=None, open_timeout=5,
        )  # fmt: skip
    except (OSError, websockets.InvalidHandshake, TimeoutError) as exc:
        logger.warning("viser relay: upstream connect failed: %s", exc)
        await websocket.close(code=1011, reason="3D viewer unavailable")
        return
    await websocket.accept(subprotocol=upstream.subprotocol)
    await _pump_both_ways(websocket, upstream)


async def _pump_both_ways(websocket: WebSocket, upstream: Any) -> None:
    async def down() -> None:  # viser -> browser
        async for frame in upstream:
            if isinstance(frame, bytes):
                await websocket.send_bytes(frame)
            else:
                await websocket.send_text(frame)

    async def up() -> None:  # browser -> viser
        while True:
            msg = await websocket.receive()
            if msg["type"] == "websocket.disconnect":
                return
            if msg.get("bytes") is not None:
                await upstream.send(msg["bytes"])
            elif msg.get("text") is not None:
                await upstream.send(msg["text"])

    tasks = [asyncio.create_task(down()), asyncio.create_task(up())]
    try:
        await asyncio.wait(tasks, return_when=asyncio.FIRST_COMPLETED)
    finally:
        for task in tasks:
            task.cancel()
        for task in tasks:
            with contextlib.suppress(asyncio.CancelledError, Exception):
                await task
        await upstream.close()
        code = upstream.close_code or 1000
        reason = upstream.close_reason or ""
        with contextlib.suppress(RuntimeError, WebSocketDisconnect):
            await websocket.close(code=code if code != 1006 else 1011, reason=reason)
