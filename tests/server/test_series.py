"""GET /api/logs/{id}/series and /api/runs/{id}/series: bounded, spike-keeping, zoomable."""

from __future__ import annotations

import json
import struct
from typing import Any

import numpy as np
import pytest
from fastapi.testclient import TestClient
from server_helpers import SPIKE_AT

SPIKE_T = SPIKE_AT / 200.0


def log_series(c: TestClient, log: dict[str, Any], **params: Any) -> Any:
    return c.get(f"/api/logs/{log['id']}/series", params=params)


def test_log_series_is_bounded_and_decimated(
    shared_client: TestClient, shared_log: dict[str, Any]
) -> None:
    r = log_series(shared_client, shared_log, names="gx,gz", max_points=500)
    assert r.status_code == 200
    body = r.json()
    assert set(body) == {"t", "series", "t0", "t1", "n_total", "decimated"}
    assert body["decimated"] is True and body["n_total"] == 24_000
    assert len(body["t"]) <= 500
    assert all(len(v) == len(body["t"]) for v in body["series"].values())
    assert body["t0"] == 0.0 and body["t1"] == pytest.approx(119.995)


def test_min_max_keeps_the_spike(shared_client: TestClient, shared_log: dict[str, Any]) -> None:
    body = log_series(shared_client, shared_log, names="gx", max_points=200).json()
    assert max(body["series"]["gx"]) == 5.0


def test_narrower_window_is_finer(shared_client: TestClient, shared_log: dict[str, Any]) -> None:
    wide = log_series(shared_client, shared_log, names="gx", max_points=400).json()
    narrow = log_series(shared_client, shared_log, names="gx", max_points=400, t0=60, t1=70).json()
    step = lambda b: np.median(np.diff(b["t"]))  # noqa: E731
    assert narrow["n_total"] == 2001
    assert step(narrow) < step(wide) / 5
    assert narrow["t"][0] >= 60 and narrow["t"][-1] <= 70


def test_narrow_window_returns_every_sample(
    shared_client: TestClient, shared_log: dict[str, Any]
) -> None:
    body = log_series(
        shared_client, shared_log, names="gx", t0=SPIKE_T - 0.5, t1=SPIKE_T + 0.5
    ).json()
    assert body["decimated"] is False
    assert body["n_total"] == len(body["t"]) == 201
    assert body["series"]["gx"][100] == 5.0


def test_mag_gaps_are_null(shared_client: TestClient, shared_log: dict[str, Any]) -> None:
    body = log_series(shared_client, shared_log, names="mx", t0=0, t1=1).json()
    assert body["series"]["mx"][1] is None and body["series"]["mx"][0] is not None


def test_unknown_series_name_is_422_naming_it(
    shared_client: TestClient, shared_log: dict[str, Any]
) -> None:
    r = log_series(shared_client, shared_log, names="gx,bogus")
    assert r.status_code == 422
    assert r.json()["field"] == "names"
    assert r.json()["detail"].startswith("unknown series 'bogus'")


def test_reversed_window_is_422(shared_client: TestClient, shared_log: dict[str, Any]) -> None:
    r = log_series(shared_client, shared_log, names="gx", t0=5, t1=1)
    assert r.status_code == 422
    assert r.json()["field"] == "t1"


def test_max_points_cap(shared_client: TestClient, shared_log: dict[str, Any]) -> None:
    assert log_series(shared_client, shared_log, max_points=1).status_code == 422
    r = log_series(shared_client, shared_log, max_points=10**6)
    assert r.status_code == 422
    assert r.json()["field"] == "max_points"


def test_empty_window(shared_client: TestClient, shared_log: dict[str, Any]) -> None:
    body = log_series(shared_client, shared_log, names="gx", t0=500, t1=600).json()
    assert body["n_total"] == 0 and body["t"] == [] and body["series"] == {"gx": []}


def test_run_series(shared_client: TestClient, shared_run: dict[str, Any]) -> None:
    r = shared_client.get(
        f"/api/runs/{shared_run['run_id']}/series",
        params={"names": "r0,r8,tilt_err_deg,spin_dps", "max_points": 1000},
    )
    assert r.status_code == 200
    body = r.json()
    assert len(body["t"]) <= 1000 and body["decimated"]
    assert np.median(body["series"]["spin_dps"][-100:]) == pytest.approx(468, rel=0.01)  # 78 RPM
    assert min(body["series"]["r8"]) > 0.99


def test_run_series_unknown_name_is_422(
    shared_client: TestClient, shared_run: dict[str, Any]
) -> None:
    r = shared_client.get(f"/api/runs/{shared_run['run_id']}/series", params={"names": "gx"})
    assert r.status_code == 422
    assert r.json()["detail"].startswith("unknown series 'gx'")


def test_run_series_is_recomputed_after_eviction(
    shared_client: TestClient, shared_run: dict[str, Any]
) -> None:
    engine = shared_client.app.state.engine  # type: ignore[attr-defined]
    url = f"/api/runs/{shared_run['run_id']}/series"
    before = shared_client.get(url, params={"names": "r6", "max_points": 300}).json()
    engine.runs.drop(lambda _: True)
    engine.responses.drop(lambda _: True)
    after = shared_client.get(url, params={"names": "r6", "max_points": 300}).json()
    assert after == before


def test_binary_format(shared_client: TestClient, shared_log: dict[str, Any]) -> None:
    r = shared_client.get(
        f"/api/logs/{shared_log['id']}/series",
        params={"names": "gx,mx", "max_points": 100},
        headers={"Accept": "application/octet-stream"},
    )
    assert r.status_code == 200
    assert r.headers["content-type"] == "application/octet-stream"
    data = r.content
    assert data[:4] == b"DZS1"
    (h,) = struct.unpack("<I", data[4:8])
    assert (8 + h) % 8 == 0
    header = json.loads(data[8 : 8 + h])
    n = header["n"]
    t = np.frombuffer(data, "<f8", n, 8 + h)
    gx = np.frombuffer(data, "<f4", n, 8 + h + 8 * n)
    assert header["names"] == ["gx", "mx"] and header["decimated"] and n <= 100
    assert len(data) == 8 + h + 8 * n + 2 * 4 * n
    assert gx.max() == 5.0 and np.all(np.diff(t) >= 0)
