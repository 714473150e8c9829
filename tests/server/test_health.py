"""GET /healthz."""

from __future__ import annotations

from fastapi.testclient import TestClient

import estimator


def test_healthz_reports_ok_and_the_estimator_version(client: TestClient) -> None:
    r = client.get("/healthz")
    assert r.status_code == 200
    assert r.json() == {"status": "ok", "version": estimator.__version__}


def test_openapi_operation_ids_are_tag_name(client: TestClient) -> None:
    ops = {
        op["operationId"]
        for path in client.get("/openapi.json").json()["paths"].values()
        for op in path.values()
    }
    assert {
        "logs-create_log",
        "runs-create_run",
        "series-read_run_series",
        "views-read_view",
    } <= ops


def test_docs_page_is_served(client: TestClient) -> None:
    r = client.get("/docs")
    assert r.status_code == 200
    assert "swagger" in r.text.lower()
