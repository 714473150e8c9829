"""The 3D viewer through the app: page, websocket relay, per-view scenes, attitudes at a set time.

One real uvicorn (and its in-process viser) serves the module; clients are ``websockets``
connections speaking viser's wire format (zstd-compressed msgpack frames).
"""

from __future__ import annotations

import asyncio
import time
from collections.abc import Iterator
from typing import Any

import httpx
import msgspec
import numpy as np
import pytest
import viser
import websockets
import zstandard
from fastapi import FastAPI
from viser import _messages

from estimator.frames import log_so3, orthonormalize, quat_wxyz_to_matrix
from estimator.replay3d import WORLD_FROM_EARTH, rmat_rows
from server.viewer3d import ViewerHub
from tests.server.viewer_fakes import FakeViewerData, fake_data, serve, viewer_app

SUBPROTOCOL = f"viser-v{viser.__version__}"


@pytest.fixture(scope="module")
def data() -> FakeViewerData:
    return fake_data()


@pytest.fixture(scope="module")
def app(data: FakeViewerData) -> FastAPI:
    return viewer_app(data)


@pytest.fixture(scope="module")
def base(app: FastAPI) -> Iterator[str]:
    with serve(app) as port:
        yield f"127.0.0.1:{port}"


@pytest.fixture(scope="module")
def http(base: str) -> Iterator[httpx.Client]:
    with httpx.Client(base_url=f"http://{base}", timeout=10) as c:
        yield c


def hub_of(app: FastAPI) -> ViewerHub:
    return app.state.viewer_hub


def create(http: httpx.Client, *run_ids: str, **extra: Any) -> dict[str, Any]:
    r = http.post("/api/scenes", json={"log_id": "strobe", "run_ids": list(run_ids), **extra})
    assert r.status_code == 201, r.text
    return r.json()


def decode(frame: bytes) -> list[dict[str, Any]]:
    """One viser websocket frame -> its messages (see viser.infra._infra._message_producer)."""
    size, compressed = int.from_bytes(frame[:8], "little"), int.from_bytes(frame[8:16], "little")
    inner = zstandard.ZstdDecompressor().decompress(
        frame[16 : 16 + compressed], max_output_size=size
    )
    return msgspec.msgpack.decode(inner)["messages"]


CAMERA = _messages.ViewerCameraMessage(
    wxyz=(1.0, 0.0, 0.0, 0.0), position=(0.0, -4.0, 2.0), fov=1.0, near=0.01, far=100.0,
    image_height=480, image_width=640, look_at=(0.0, 0.0, 0.0), up_direction=(0.0, 0.0, 1.0),
)  # fmt: skip


class ViewerClient:
    """A minimal viser client: connects through the relay, says where its camera is, reads."""

    def __init__(self, ws: Any) -> None:
        self.ws = ws
        self.messages: list[dict[str, Any]] = []

    async def read_until(self, pred: Any, timeout: float = 5.0) -> list[dict[str, Any]]:
        """Read frames until one holds a message matching ``pred``; return that frame's messages."""
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            try:
                frame = await asyncio.wait_for(self.ws.recv(), deadline - time.monotonic())
            except TimeoutError:
                break
            msgs = decode(frame)
            self.messages.extend(msgs)
            if any(pred(m) for m in msgs):
                return msgs
        raise AssertionError("expected message did not arrive")

    def labels(self) -> set[str]:
        return {m["props"]["text"] for m in self.messages if m["type"] == "LabelMessage"}


async def open_view(base: str, token: str) -> ViewerClient:
    ws = await websockets.connect(f"ws://{base}/viser/{token}", subprotocols=[SUBPROTOCOL])
    await ws.send(msgspec.msgpack.encode(CAMERA.as_serializable_dict()))
    client = ViewerClient(ws)
    await client.read_until(lambda m: m.get("name") == "/time")
    posed = ("SetOrientationMessage", "/body0")
    if not any((m["type"], m.get("name")) == posed for m in client.messages):
        await client.read_until(lambda m: (m["type"], m.get("name")) == posed)
    return client


def wait_for_clients(hub: ViewerHub, token: str, n: int = 1) -> None:
    deadline = time.monotonic() + 5
    while len(hub.client_scenes(token)) < n:
        assert time.monotonic() < deadline, "the view's scene was not built"
        time.sleep(0.01)


def test_the_page_loads_through_the_app(http: httpx.Client) -> None:
    scene = create(http, "strobe:full")
    assert scene["url"] == f"viser/{scene['token']}/"
    page = http.get(f"/{scene['url']}")
    assert page.status_code == 200
    assert page.headers["content-type"].startswith("text/html")
    assert "<title>Viser</title>" in page.text
    # the ?token= form and the missing slash redirect with a relative Location (prefix-safe)
    r = http.get(f"/viser/?token={scene['token']}")
    assert r.status_code == 307 and r.headers["location"] == f"{scene['token']}/"
    r = http.get(f"/viser/{scene['token']}")
    assert r.status_code == 307 and r.headers["location"] == f"{scene['token']}/"
    assert http.get("/viser/nosuchtoken/").status_code == 404
    assert http.get(f"/viser/{scene['token']}/../../etc/passwd").status_code == 404


def test_the_relay_passes_the_subprotocol_and_the_scene_arrives(
    http: httpx.Client, base: str, app: FastAPI
) -> None:
    scene = create(http, "strobe:baseline", "strobe:full")

    async def go() -> ViewerClient:
        client = await open_view(base, scene["token"])
        assert client.ws.subprotocol == SUBPROTOCOL
        await client.ws.close()
        return client

    client = asyncio.run(go())
    names = {m.get("name") for m in client.messages}
    assert {"/body0", "/body1", "/body2", "/earth", "/ghost1", "/ghost2"} <= names
    assert {"baseline", "full", "truth", "W (x)", "N (y)", "D (z)"} <= client.labels()
    assert any(m["type"] == "BoxMessage" and m["name"] == "/body1/board" for m in client.messages)
    # the disconnect went through the relay: the view has no client left
    deadline = time.monotonic() + 5
    while hub_of(app).client_scenes(scene["token"]):
        assert time.monotonic() < deadline
        time.sleep(0.01)


def test_a_version_mismatch_is_refused_with_visers_close_code(
    http: httpx.Client, base: str
) -> None:
    scene = create(http, "strobe:full")

    async def go() -> int | None:
        ws = await websockets.connect(
            f"ws://{base}/viser/{scene['token']}", subprotocols=["viser-v0.0.0"]
        )
        with pytest.raises(websockets.ConnectionClosed):
            await asyncio.wait_for(ws.recv(), 5)
        return ws.close_code

    assert asyncio.run(go()) == 1002


def test_an_unknown_view_is_refused(base: str) -> None:
    async def go() -> None:
        with pytest.raises(websockets.InvalidStatus):
            await websockets.connect(f"ws://{base}/viser/nosuch", subprotocols=[SUBPROTOCOL])

    asyncio.run(go())


def test_each_view_sees_only_its_own_boards(http: httpx.Client, base: str, app: FastAPI) -> None:
    a = create(http, "strobe:baseline", labels=["only-in-A"])
    b = create(http, "strobe:full", "strobe:exact", labels=["only-in-B", "also-B"])
    hub = hub_of(app)

    async def go() -> tuple[ViewerClient, ViewerClient]:
        ca, cb = await asyncio.gather(open_view(base, a["token"]), open_view(base, b["token"]))
        # server side: each view has exactly its own client, holding exactly its own boards
        wait_for_clients(hub, a["token"])
        wait_for_clients(hub, b["token"])
        (va,), (vb,) = hub.client_scenes(a["token"]), hub.client_scenes(b["token"])
        assert va.client.client_id != vb.client.client_id
        assert set(va.frames) == {"truth", "run:strobe:baseline"}
        assert set(vb.frames) == {"truth", "run:strobe:full", "run:strobe:exact"}
        # moving A's time moves only A's client
        http.put(f"/api/scenes/{a['token']}/time", json={"t": 20.0}).raise_for_status()
        await ca.read_until(lambda m: m["type"] == "SetOrientationMessage")
        with pytest.raises(AssertionError):
            await cb.read_until(lambda m: m["type"] == "SetOrientationMessage", timeout=0.5)
        await ca.ws.close()
        await cb.ws.close()
        return ca, cb

    ca, cb = asyncio.run(go())
    assert "only-in-A" in ca.labels() and not ({"only-in-B", "also-B"} & ca.labels())
    assert {"only-in-B", "also-B"} <= cb.labels() and "only-in-A" not in cb.labels()


def expected_world_R(data: FakeViewerData, key: str, k: int) -> np.ndarray:
    if key == "truth":
        rows = data.logs["strobe"].truth
    else:
        rows = rmat_rows(data.get_run_series(key.removeprefix("run:")))
    return WORLD_FROM_EARTH @ orthonormalize(np.asarray(rows[k], dtype=np.float64).reshape(3, 3))


def angle_deg(Ra: np.ndarray, Rb: np.ndarray) -> float:
    return float(np.degrees(np.linalg.norm(log_so3(Ra.T @ Rb))))


def test_boards_match_the_runs_attitudes_at_a_set_time(
    http: httpx.Client, base: str, app: FastAPI, data: FakeViewerData
) -> None:
    presets = ("baseline", "dizzy_proof", "boosted", "autocal", "tan_boost", "full", "exact")
    scene = create(http, *(f"strobe:{p}" for p in presets))
    token, hub = scene["token"], hub_of(app)
    log = data.logs["strobe"]
    k = 1400  # 35.0 s: spinning at 78 RPM, the variants disagree by tens of degrees

    async def go() -> tuple[list[dict[str, Any]], dict[str, np.ndarray]]:
        client = await open_view(base, token)
        wait_for_clients(hub, token)
        r = http.put(f"/api/scenes/{token}/time", json={"t": float(log.t[k])})
        assert r.status_code == 200 and r.json()["t"] == pytest.approx(log.t[k])
        frame = await client.read_until(lambda m: m["type"] == "SetOrientationMessage")
        # read back through the server's scene handles of this client
        (view,) = hub.client_scenes(token)
        shown = {key: np.asarray(h.wxyz, dtype=np.float64) for key, h in view.frames.items()}
        await client.ws.close()
        return frame, shown

    frame, wxyz = asyncio.run(go())
    # one atomic update: every board's and ghost's orientation in the same websocket frame
    oriented = {m["name"] for m in frame if m["type"] == "SetOrientationMessage"}
    assert oriented == {f"/body{i}" for i in range(8)} | {f"/ghost{i}" for i in range(1, 8)}
    assert hub.scene(token).time_s == pytest.approx(log.t[k])
    assert set(wxyz) == {"truth"} | {f"run:strobe:{p}" for p in presets}
    spread = []
    for key, q in wxyz.items():
        R_shown = quat_wxyz_to_matrix(np.asarray(q))
        assert angle_deg(R_shown, expected_world_R(data, key, k)) < 1e-3, key
        spread.append(R_shown)
    assert max(angle_deg(spread[0], R) for R in spread) > 10.0  # the boards really differ
    # and the wire carried the same quaternion for the full board
    full_slot = 1 + presets.index("full")
    sent = next(m for m in frame if m["name"] == f"/body{full_slot}")
    R_sent = quat_wxyz_to_matrix(np.asarray(sent["wxyz"], dtype=np.float64))
    assert angle_deg(R_sent, expected_world_R(data, "run:strobe:full", k)) < 1e-3


def test_between_samples_the_board_is_between_them(
    http: httpx.Client, data: FakeViewerData, app: FastAPI
) -> None:
    scene = create(http, "strobe:full", truth=False)
    spec = hub_of(app).scene(scene["token"])
    t = data.logs["strobe"].t
    k = 1400
    q = spec.bodies[0].wxyz_at(float(0.25 * t[k] + 0.75 * t[k + 1]))
    R = quat_wxyz_to_matrix(q)
    a, b = (
        expected_world_R(data, "run:strobe:full", k),
        expected_world_R(data, "run:strobe:full", k + 1),
    )
    step = angle_deg(a, b)
    assert angle_deg(a, R) == pytest.approx(0.75 * step, rel=1e-3)
    assert angle_deg(R, b) == pytest.approx(0.25 * step, rel=1e-3)


def test_time_is_clamped_to_the_log(http: httpx.Client) -> None:
    scene = create(http, "strobe:full")
    assert http.put(f"/api/scenes/{scene['token']}/time", json={"t": 1e6}).json()[
        "t"
    ] == pytest.approx(50.675, abs=0.05)
    assert http.put(f"/api/scenes/{scene['token']}/time", json={"t": -5}).json()["t"] == 0.0


def test_a_deleted_view_is_gone(http: httpx.Client) -> None:
    token = create(http, "strobe:full")["token"]
    assert http.delete(f"/api/scenes/{token}").status_code == 204
    assert http.get(f"/api/scenes/{token}").status_code == 404
    assert http.put(f"/api/scenes/{token}/time", json={"t": 1.0}).status_code == 404
    assert http.get(f"/viser/{token}/").status_code == 404
    assert http.delete(f"/api/scenes/{token}").status_code == 404


def test_scene_requests_are_checked(http: httpx.Client) -> None:
    r = http.post("/api/scenes", json={"log_id": "nope", "run_ids": ["strobe:full"]})
    assert r.status_code == 404 and "nope" in r.json()["detail"]
    r = http.post("/api/scenes", json={"log_id": "strobe", "run_ids": ["nomag:full"]})
    assert r.status_code == 422 and "does not replay" in r.json()["detail"]
    r = http.post("/api/scenes", json={"log_id": "strobe", "run_ids": ["strobe:zzz"]})
    assert r.status_code == 404
    r = http.post(
        "/api/scenes", json={"log_id": "strobe", "run_ids": ["strobe:full"], "colors": ["red"]}
    )
    assert r.status_code == 422 and "colors[0]" in r.json()["detail"]
    r = http.post("/api/scenes", json={"log_id": "strobe", "run_ids": []})
    assert r.status_code == 422


def test_scene_defaults(http: httpx.Client) -> None:
    scene = create(http, "strobe:baseline", "strobe:full", colors=["#00ff00"])
    assert [b["key"] for b in scene["bodies"]] == [
        "truth",
        "run:strobe:baseline",
        "run:strobe:full",
    ]
    assert [b["color"] for b in scene["bodies"]][1:] == ["#00ff00", "#d62728"]
    no_truth = create(http, "strobe:full", truth=False)
    assert [b["kind"] for b in no_truth["bodies"]] == ["variant"]


def moved_camera(position: tuple[float, float, float]) -> bytes:
    msg = _messages.ViewerCameraMessage(
        wxyz=(1.0, 0.0, 0.0, 0.0), position=position, fov=1.0, near=0.01, far=100.0,
        image_height=480, image_width=640, look_at=(0.5, 0.0, 0.0), up_direction=(0.0, 0.0, 1.0),
    )  # fmt: skip
    return msgspec.msgpack.encode(msg.as_serializable_dict())


def test_a_view_asks_for_its_camera_and_remembers_where_a_client_moved_it(
    http: httpx.Client, base: str, app: FastAPI
) -> None:
    asked = {"position": [1.0, -6.0, 3.0], "look_at": [0.5, 0.0, 0.0], "up_direction": [0, 0, 1]}
    scene = create(http, "strobe:baseline", "strobe:full", camera=asked)
    token, hub = scene["token"], hub_of(app)
    assert scene["camera"] == asked

    async def go() -> list[dict[str, Any]]:
        client = await open_view(base, token)
        wait_for_clients(hub, token)
        # the new client is told the view's camera
        got = [m for m in client.messages if m["type"].startswith("SetCamera")]
        if not any(m["type"] == "SetCameraLookAtMessage" for m in got):
            await client.read_until(lambda m: m["type"] == "SetCameraLookAtMessage")
        # a message the client sent before it applied the view's camera (its own default
        # again) does not become the view's camera
        await client.ws.send(msgspec.msgpack.encode(CAMERA.as_serializable_dict()))
        deadline = time.monotonic() + 5
        while http.get(f"/api/scenes/{token}/clients").json()[0]["camera"]["position"] != [
            0.0, -4.0, 2.0,
        ]:  # fmt: skip
            assert time.monotonic() < deadline, "the client's camera message was not read"
            await asyncio.sleep(0.02)
        assert http.get(f"/api/scenes/{token}/camera").json()["position"] == asked["position"]
        # the user orbits: the client reports its camera, which becomes the view's
        await client.ws.send(moved_camera((2.0, -5.0, 4.0)))
        deadline = time.monotonic() + 5
        while http.get(f"/api/scenes/{token}/camera").json()["position"] != [2.0, -5.0, 4.0]:
            assert time.monotonic() < deadline, "the moved camera was not recorded"
            await asyncio.sleep(0.02)
        clients = http.get(f"/api/scenes/{token}/clients").json()
        await client.ws.close()
        return [*client.messages, {"clients": clients}]

    messages = asyncio.run(go())
    look = next(m for m in messages if m.get("type") == "SetCameraLookAtMessage")
    assert list(look["look_at"]) == pytest.approx([0.5, 0.0, 0.0])
    pos = next(m for m in messages if m.get("type") == "SetCameraPositionMessage")
    assert list(pos["position"]) == pytest.approx([1.0, -6.0, 3.0])
    (client,) = messages[-1]["clients"]
    assert client["camera"]["position"] == [2.0, -5.0, 4.0]
    assert set(client["wxyz"]) == {"truth", "run:strobe:baseline", "run:strobe:full"}
    assert http.get(f"/api/scenes/{token}").json()["camera"]["position"] == [2.0, -5.0, 4.0]


def test_the_clients_endpoint_reads_back_the_boards_at_the_set_time(
    http: httpx.Client, base: str, app: FastAPI, data: FakeViewerData
) -> None:
    scene = create(http, "strobe:full", truth=False)
    token, hub = scene["token"], hub_of(app)
    log = data.logs["strobe"]

    async def go() -> list[dict[str, Any]]:
        client = await open_view(base, token)
        wait_for_clients(hub, token)
        http.put(f"/api/scenes/{token}/time", json={"t": float(log.t[1400])}).raise_for_status()
        clients = http.get(f"/api/scenes/{token}/clients").json()
        await client.ws.close()
        return clients

    (shown,) = asyncio.run(go())
    assert shown["t"] == pytest.approx(log.t[1400])
    R = quat_wxyz_to_matrix(np.asarray(shown["wxyz"]["run:strobe:full"]))
    assert angle_deg(R, expected_world_R(data, "run:strobe:full", 1400)) < 1e-3


def test_camera_requests_are_checked(http: httpx.Client) -> None:
    token = create(http, "strobe:full")["token"]
    same = {"position": [1, 1, 1], "look_at": [1, 1, 1]}
    r = http.post(
        "/api/scenes", json={"log_id": "strobe", "run_ids": ["strobe:full"], "camera": same}
    )
    assert r.status_code == 422 and "look_at" in r.text
    r = http.put(
        f"/api/scenes/{token}/camera", json={"position": [0, 0, "x"], "look_at": [0, 0, 0]}
    )
    assert r.status_code == 422
    moved = http.put(
        f"/api/scenes/{token}/camera", json={"position": [0, -3, 1], "look_at": [0, 0, 0]}
    )
    assert moved.status_code == 200 and moved.json()["camera"]["position"] == [0, -3, 1]
    assert http.get("/api/scenes/nosuch/camera").status_code == 404
    assert http.get("/api/scenes/nosuch/clients").status_code == 404


def test_a_dark_view_gets_visers_dark_theme_on_its_clients_only(
    http: httpx.Client, base: str, app: FastAPI
) -> None:
    dark = create(http, "strobe:full", dark=True)
    light = create(http, "strobe:full")

    async def go() -> tuple[ViewerClient, ViewerClient]:
        cd, cl = await asyncio.gather(
            open_view(base, dark["token"]), open_view(base, light["token"])
        )
        await cd.ws.close()
        await cl.ws.close()
        return cd, cl

    cd, cl = asyncio.run(go())

    def themes(c: ViewerClient) -> list[bool]:
        return [m["dark_mode"] for m in c.messages if m["type"] == "ThemeConfigurationMessage"]

    assert themes(cd) and themes(cd)[-1] is True
    assert True not in themes(cl)
