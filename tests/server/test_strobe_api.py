"""``GET /api/strobe``: the note's figs 13–14 on the ``strobe`` sample log, through the API."""

from __future__ import annotations

from collections.abc import Iterator

import httpx
import pytest
from fastapi.testclient import TestClient

from tests.server.viewer_fakes import fake_data, viewer_app

OMEGA_LATENCY_DEG = 468.0 * 0.085  # 39.8°: 78 RPM, 85 ms
FAST = {"t0": 33.0, "t1": 39.5}


@pytest.fixture(scope="module")
def client() -> Iterator[TestClient]:
    with TestClient(viewer_app(fake_data(), with_viser=False)) as c:
        yield c


def strobe(client: TestClient, run_ids: str, **params: object) -> httpx.Response:
    return client.get("/api/strobe", params={"run_ids": run_ids, **params})


def test_uncompensated_variants_lag_by_omega_latency_and_full_lines_up(client: TestClient) -> None:
    r = strobe(client, "strobe:baseline,strobe:tan_boost,strobe:full", refs="0,90,180,270", **FAST)
    assert r.status_code == 200, r.text
    body = r.json()
    assert body["reference_label"] == "truth" and body["refs_deg"] == [0, 90, 180, 270]
    runs = body["runs"]
    for run_id in ("strobe:baseline", "strobe:tan_boost"):
        assert runs[run_id]["mean_lag_deg"] == pytest.approx(OMEGA_LATENCY_DEG, rel=0.10)
        assert runs[run_id]["mean_lag_ms"] == pytest.approx(85.0, rel=0.10)
    full = runs["strobe:full"]
    assert abs(full["mean_lag_deg"]) < 2.0 and full["spread_deg"] < 2.0
    assert full["label"] == "full"
    assert full["n_flashes"] == len(full["flashes"]) >= 30
    flash = full["flashes"][0]
    assert FAST["t0"] <= flash["t"] <= FAST["t1"]
    assert flash["target_deg"] in (0, 90, 180, 270)


def test_reference_can_be_another_variant_or_the_magnetometer(client: TestClient) -> None:
    r = strobe(client, "strobe:baseline,strobe:full", reference="run:strobe:full", **FAST)
    assert r.status_code == 200, r.text
    assert r.json()["reference_label"] == "variant strobe:full"
    assert r.json()["runs"]["strobe:baseline"]["mean_lag_deg"] == pytest.approx(
        OMEGA_LATENCY_DEG, rel=0.10
    )
    r = strobe(client, "strobe:full", reference="mag", **FAST)
    assert r.status_code == 200, r.text
    assert "magnetometer" in r.json()["reference_label"]


def test_no_magnetometer_is_nothing_to_strobe(client: TestClient) -> None:
    r = strobe(client, "nomag:full")
    assert r.status_code == 422
    assert "nothing to strobe" in r.json()["detail"]
    assert "no magnetometer" in r.json()["detail"]


def test_a_window_at_rest_is_nothing_to_strobe(client: TestClient) -> None:
    r = strobe(client, "strobe:full", t0=0, t1=9)
    assert r.status_code == 422 and "nothing to strobe" in r.json()["detail"]


@pytest.mark.parametrize(
    ("params", "status", "words"),
    [
        ({"run_ids": "strobe:full", "reference": "sun"}, 422, "unknown strobe reference"),
        (
            {"run_ids": "strobe:full", "reference": "run:strobe:exact"},
            422,
            "unknown strobe reference",
        ),
        ({"run_ids": "strobe:full", "refs": "north"}, 422, "refs"),
        ({"run_ids": "strobe:full,nomag:full"}, 422, "different logs"),
        ({"run_ids": "strobe:nope"}, 404, "not found"),
        ({"run_ids": ","}, 422, "run_ids"),
    ],
)
def test_bad_requests_say_what_is_wrong(
    client: TestClient, params: dict[str, str], status: int, words: str
) -> None:
    r = client.get("/api/strobe", params=params)
    assert r.status_code == status, r.text
    assert words in r.json()["detail"]
