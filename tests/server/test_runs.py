"""POST/GET /api/runs, metrics and the CSV export."""

from __future__ import annotations

import csv
import io
from typing import Any

import pytest
from fastapi.testclient import TestClient
from server_helpers import upload

from estimator.presets import PRESETS
from estimator.setup import OUT_NAMES

F2_FIXTURE = "tests/estimator/importers/fixtures/matrixpilot_f2_spin.txt"


@pytest.mark.parametrize("preset", list(PRESETS))
def test_every_preset_runs(
    shared_client: TestClient, shared_log: dict[str, Any], preset: str
) -> None:
    r = shared_client.post("/api/runs", json={"log_id": shared_log["id"], "variant": preset})
    assert r.status_code == 201, r.text
    body = r.json()
    assert body["preset"] == preset
    assert body["params"] == PRESETS[preset].to_dict()
    assert body["init"] == "sensors" and body["log_id"] == shared_log["id"]


@pytest.mark.parametrize("peer", ["vqf", "vqf_offline", "fusion"])
def test_peers_run_like_presets(
    shared_client: TestClient, shared_log: dict[str, Any], peer: str
) -> None:
    r = shared_client.post("/api/runs", json={"log_id": shared_log["id"], "variant": peer})
    assert r.status_code == 201, r.text
    run = r.json()
    assert run["kind"] == peer and run["preset"] == peer
    assert {"r0", "r8", "tilt_err_deg", "heading_err_deg"} <= set(run["series"])
    assert "wI_x" not in run["series"] and "boost" not in run["series"]
    metrics = shared_client.get(f"/api/runs/{run['run_id']}/metrics").json()
    assert metrics["tilt_rmse_deg"] is not None and metrics["tilt_rmse_deg"] < 5.0
    series = shared_client.get(f"/api/runs/{run['run_id']}/series", params={"names": "r8"})
    assert series.status_code == 200 and len(series.json()["series"]["r8"]) > 100
    dcm_only = shared_client.get(f"/api/runs/{run['run_id']}/series", params={"names": "wI_x"})
    assert dcm_only.status_code == 422 and "wI_x" in dcm_only.json()["detail"]
    export = shared_client.get(f"/api/runs/{run['run_id']}/export.csv")
    assert export.status_code == 200 and export.text.startswith("t,r0,")


def test_peer_overrides_are_checked_against_the_peers_schema(
    shared_client: TestClient, shared_log: dict[str, Any]
) -> None:
    ok = {"log_id": shared_log["id"], "variant": {"preset": "vqf", "overrides": {"tau_acc_s": 1.5}}}
    r = shared_client.post("/api/runs", json=ok)
    assert r.status_code == 201 and r.json()["params"]["tau_acc_s"] == 1.5
    bad = {"log_id": shared_log["id"], "variant": {"preset": "vqf", "overrides": {"kp_rp": 1}}}
    r = shared_client.post("/api/runs", json=bad)
    assert r.status_code == 422 and r.json()["field"] == "kp_rp"


def test_second_request_is_cached_with_the_same_id(
    shared_client: TestClient, shared_log: dict[str, Any]
) -> None:
    req = {
        "log_id": shared_log["id"],
        "variant": {"preset": "boosted", "overrides": {"kp_rp": 0.2}},
    }
    first = shared_client.post("/api/runs", json=req).json()
    second = shared_client.post("/api/runs", json=req)
    assert second.status_code == 201
    assert second.json()["cached"] is True and first["cached"] is False
    assert second.json()["run_id"] == first["run_id"]
    assert second.json()["params"]["kp_rp"] == 0.2


def test_same_params_by_another_route_is_the_same_run(
    shared_client: TestClient, shared_log: dict[str, Any]
) -> None:
    a = shared_client.post("/api/runs", json={"log_id": shared_log["id"], "variant": "boosted"})
    spec = {"preset": "dizzy_proof", "overrides": {"gain_boost": True}}
    b = shared_client.post("/api/runs", json={"log_id": shared_log["id"], "variant": spec})
    assert a.json()["run_id"] == b.json()["run_id"]


def test_init_is_part_of_the_identity(
    shared_client: TestClient, shared_log: dict[str, Any]
) -> None:
    a = shared_client.post("/api/runs", json={"log_id": shared_log["id"], "init": "identity"})
    b = shared_client.post("/api/runs", json={"log_id": shared_log["id"], "init": "sensors"})
    assert a.json()["run_id"] != b.json()["run_id"]


@pytest.mark.parametrize(
    ("overrides", "field", "words"),
    [
        ({"kp_rp": -1}, "kp_rp", "kp_rp must be >= 0"),
        ({"kp_rpp": 0.2}, "kp_rpp", "unknown parameter 'kp_rpp'"),
        ({"update": "quadratic"}, "update", "update"),
        ({"gain_clamp": "lots"}, "gain_clamp", "gain_clamp"),
    ],
)
def test_bad_params_are_422_naming_the_field(
    shared_client: TestClient, shared_log: dict[str, Any], overrides: dict, field: str, words: str
) -> None:
    spec = {"preset": "baseline", "overrides": overrides}
    r = shared_client.post("/api/runs", json={"log_id": shared_log["id"], "variant": spec})
    assert r.status_code == 422
    assert r.json()["field"] == field
    assert words in r.json()["detail"]


def test_unknown_preset_is_422(shared_client: TestClient, shared_log: dict[str, Any]) -> None:
    r = shared_client.post("/api/runs", json={"log_id": shared_log["id"], "variant": "turbo"})
    assert r.status_code == 422
    assert r.json()["field"] == "variant"
    assert "known:" in r.json()["detail"]


def test_unknown_log_is_422_naming_log_id(shared_client: TestClient) -> None:
    r = shared_client.post("/api/runs", json={"log_id": "nope", "variant": "baseline"})
    assert r.status_code == 422
    assert r.json() == {
        "detail": "no log with id 'nope'",
        "line": None,
        "column": None,
        "field": "log_id",
    }


def test_body_typo_is_422_naming_it(shared_client: TestClient, shared_log: dict[str, Any]) -> None:
    r = shared_client.post("/api/runs", json={"log_id": shared_log["id"], "variantt": "x"})
    assert r.status_code == 422
    assert r.json()["field"] == "variantt"


def test_non_replayable_log_is_422_saying_so(shared_client: TestClient) -> None:
    with open(F2_FIXTURE, "rb") as fh:
        log = upload(shared_client, fh.read(), "telemetry.txt").json()
    assert log["replayable"] is False
    r = shared_client.post("/api/runs", json={"log_id": log["id"], "variant": "full"})
    assert r.status_code == 422
    assert "can be plotted but not replayed" in r.json()["detail"]


def test_read_run(shared_client: TestClient, shared_run: dict[str, Any]) -> None:
    r = shared_client.get(f"/api/runs/{shared_run['run_id']}")
    assert r.status_code == 200
    assert r.json() == {**shared_run, "cached": True}


def test_unknown_run_is_404(shared_client: TestClient) -> None:
    r = shared_client.get("/api/runs/nope/metrics")
    assert r.status_code == 404
    assert r.json()["detail"] == "no run with id 'nope'"


def test_metrics_against_truth(shared_client: TestClient, shared_run: dict[str, Any]) -> None:
    r = shared_client.get(f"/api/runs/{shared_run['run_id']}/metrics")
    assert r.status_code == 200
    m = r.json()
    assert {"tilt_rmse_deg", "tilt_max_deg", "heading_rmse_deg", "recover_s"} <= set(m)
    assert 0 <= m["tilt_rmse_deg"] < 5


def test_export_csv_is_full_resolution(
    shared_client: TestClient, shared_log: dict[str, Any], shared_run: dict[str, Any]
) -> None:
    r = shared_client.get(f"/api/runs/{shared_run['run_id']}/export.csv")
    assert r.status_code == 200
    assert r.headers["content-type"].startswith("text/csv")
    assert r.headers["content-disposition"].startswith('attachment; filename="spin.csv-full-')
    rows = list(csv.reader(io.StringIO(r.text)))
    assert rows[0] == ["t", *OUT_NAMES, "tilt_err_deg", "heading_err_deg"]
    assert len(rows) == 1 + shared_log["n_samples"]
    assert float(rows[1][0]) == 0.0 and float(rows[-1][0]) == pytest.approx(119.995)


def test_export_filename_and_cells_cannot_inject(
    shared_client: TestClient, spin_csv: bytes
) -> None:
    from server.api.routes.runs import csv_cell, safe_filename

    assert csv_cell("=HYPERLINK(1)") == "'=HYPERLINK(1)"
    assert csv_cell("@SUM(A1)") == "'@SUM(A1)"
    assert csv_cell('a,"b"') == '"a,""b"""'
    assert safe_filename('=evil"; rm -rf /.csv') == "evil_rm_-rf_.csv"
