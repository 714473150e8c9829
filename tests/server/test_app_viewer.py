"""The product's own app (``create_app``) runs viser and serves the 3D and strobe views on its
one port: real uvicorn, a real upload, real runs, the relay and the strobe numbers."""

from __future__ import annotations

import asyncio
from collections.abc import Iterator
from pathlib import Path

import httpx
import pytest
from server_helpers import make_settings

from server.app import create_app
from tests.server.test_viewer3d import SUBPROTOCOL, open_view
from tests.server.viewer_fakes import serve

SAMPLE = Path(__file__).resolve().parents[2] / "sample_logs" / "strobe.csv"


@pytest.fixture(scope="module")
def base(tmp_path_factory: pytest.TempPathFactory) -> Iterator[str]:
    settings = make_settings(tmp_path_factory.mktemp("data"), viewer=True, warmup=False)
    with serve(create_app(settings)) as port:
        yield f"127.0.0.1:{port}"


@pytest.fixture(scope="module")
def http(base: str) -> Iterator[httpx.Client]:
    with httpx.Client(base_url=f"http://{base}", timeout=60) as c:
        yield c


@pytest.fixture(scope="module")
def runs(http: httpx.Client) -> tuple[str, dict[str, str]]:
    with SAMPLE.open("rb") as f:
        r = http.post("/api/logs", files={"file": ("strobe.csv", f, "text/csv")})
    assert r.status_code == 201, r.text
    log_id = r.json()["id"]
    ids = {}
    for preset in ("baseline", "full"):
        r = http.post("/api/runs", json={"log_id": log_id, "variant": preset})
        assert r.status_code == 201, r.text
        ids[preset] = r.json()["run_id"]
    return log_id, ids


def test_the_3d_view_of_real_runs_is_served_and_relayed(
    http: httpx.Client, base: str, runs: tuple[str, dict[str, str]]
) -> None:
    log_id, ids = runs
    r = http.post("/api/scenes", json={"log_id": log_id, "run_ids": list(ids.values())})
    assert r.status_code == 201, r.text
    scene = r.json()
    assert [b["label"] for b in scene["bodies"] if b["kind"] != "truth"] == ["baseline", "full"]
    assert "<title>Viser</title>" in http.get(f"/{scene['url']}").text

    async def go() -> set[str]:
        client = await open_view(base, scene["token"])
        assert client.ws.subprotocol == SUBPROTOCOL
        await client.ws.close()
        return client.labels()

    assert {"baseline", "full"} <= asyncio.run(go())
    moved = http.put(f"/api/scenes/{scene['token']}/time", json={"t": 30.0})
    assert moved.status_code == 200 and moved.json()["t"] == pytest.approx(30.0)


def test_strobe_of_real_runs_shows_the_latency_lag(
    http: httpx.Client, runs: tuple[str, dict[str, str]]
) -> None:
    _, ids = runs
    r = http.get("/api/strobe", params={"run_ids": f"{ids['baseline']},{ids['full']}"})
    assert r.status_code == 200, r.text
    lag = {run_id: abs(v["mean_lag_deg"]) for run_id, v in r.json()["runs"].items()}
    # strobe.csv: 78 RPM (468 deg/s) with 0.085 s magnetometer latency -> ~40 deg uncompensated
    assert 30.0 < lag[ids["baseline"]] < 50.0
    assert lag[ids["full"]] < 3.0


def test_unknown_runs_are_a_clear_error(
    http: httpx.Client, runs: tuple[str, dict[str, str]]
) -> None:
    log_id, _ = runs
    r = http.post("/api/scenes", json={"log_id": log_id, "run_ids": ["nosuchrun"]})
    assert r.status_code in (404, 422) and "nosuchrun" in r.json()["detail"]
