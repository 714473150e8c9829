"""Permalinks: validated, pinned to the version and full params, surviving a restart."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import pytest
from fastapi.testclient import TestClient
from server_helpers import make_settings, upload

import estimator
from estimator.presets import PRESETS
from server.app import create_app


def state(log_id: str, **extra: Any) -> dict[str, Any]:
    return {
        "log_id": log_id,
        "variants": [
            {"name": "before", "preset": "baseline", "color": "#c00"},
            {"preset": "boosted", "overrides": {"kp_rp": 0.2}},
        ],
        "t0": 10.0, "t1": 20.5, "cursor": 12.0,
        "panels": ["attitude", "spin"],
        "ui": {"theme": "dark", "rmax": True},
        **extra,
    }  # fmt: skip


def test_create_and_read(client: TestClient, spin_log: dict[str, Any]) -> None:
    r = client.post("/api/views", json={"state": state(spin_log["id"])})
    assert r.status_code == 201
    slug = r.json()["slug"]
    assert len(slug) >= 10 and r.json()["url"] == f"/s/{slug}"
    body = client.get(f"/api/views/{slug}").json()
    assert body["state"]["t1"] == 20.5 and body["state"]["ui"] == {"theme": "dark", "rmax": True}
    assert body["version"] == body["current_version"] == estimator.__version__
    assert body["version_changed"] is False
    assert body["params"][0] == {
        "kind": "dcm", "preset": "baseline", "params": PRESETS["baseline"].to_dict(),
    }  # fmt: skip
    second = body["params"][1]["params"]
    assert second["kp_rp"] == 0.2 and second["gain_boost"] is True


def test_slugs_are_unique(client: TestClient, spin_log: dict[str, Any]) -> None:
    slugs = {client.post("/api/views", json={"state": state(spin_log["id"])}).json()["slug"]
             for _ in range(20)}  # fmt: skip
    assert len(slugs) == 20


def test_survives_a_restart_and_reports_a_version_change(
    data_dir: Path, spin_csv: bytes, monkeypatch: pytest.MonkeyPatch
) -> None:
    with TestClient(create_app(make_settings(data_dir))) as c:
        log = upload(c, spin_csv).json()
        slug = c.post("/api/views", json={"state": state(log["id"])}).json()["slug"]
    monkeypatch.setattr(estimator, "__version__", "9.9.9")
    with TestClient(create_app(make_settings(data_dir))) as c:
        body = c.get(f"/api/views/{slug}").json()
        assert c.get(f"/api/logs/{log['id']}").status_code == 200
    assert body["state"]["log_id"] == log["id"]
    assert body["version"] != "9.9.9" and body["current_version"] == "9.9.9"
    assert body["version_changed"] is True


@pytest.mark.parametrize(
    ("patch", "status", "field"),
    [
        ({"log_id": "nope"}, 422, "log_id"),
        ({"variants": [{"preset": "baseline", "overrides": {"kp_rp": -1}}]}, 422, "kp_rp"),
        ({"variants": [{"preset": "warp"}]}, 422, "variant"),
        ({"t0": "soon"}, 422, "state.t0"),
        ({"panels": "attitude"}, 422, "state.panels"),
        ({"ui": {"blob": "x" * 20_000}}, 422, "ui"),
        ({"surprise": 1}, 422, "state.surprise"),
    ],
)
def test_invalid_state_is_422_naming_the_field(
    client: TestClient, spin_log: dict[str, Any], patch: dict, status: int, field: str
) -> None:
    r = client.post("/api/views", json={"state": {**state(spin_log["id"]), **patch}})
    assert r.status_code == status, r.text
    assert r.json()["field"] == field


def test_unknown_slug_is_404(client: TestClient) -> None:
    r = client.get("/api/views/doesnotexist")
    assert r.status_code == 404
    assert r.json()["detail"] == "no view 'doesnotexist'"
