"""Fixtures of the server tests: a fresh app on a temp data dir, and generated canonical logs."""

from __future__ import annotations

from collections.abc import Iterator
from pathlib import Path
from typing import Any

import pytest
from canonical_logs import canonical_csv
from fastapi.testclient import TestClient
from server_helpers import SPIKE_AT, make_settings, upload

from server.app import create_app


@pytest.fixture
def data_dir(tmp_path: Path) -> Path:
    return tmp_path / "data"


@pytest.fixture
def client(data_dir: Path) -> Iterator[TestClient]:
    with TestClient(create_app(make_settings(data_dir))) as c:
        yield c


@pytest.fixture(scope="module")
def shared_client(tmp_path_factory: pytest.TempPathFactory) -> Iterator[TestClient]:
    """One app per test module, for tests that only read what they upload."""
    data = tmp_path_factory.mktemp("shared") / "data"
    with TestClient(create_app(make_settings(data))) as c:
        yield c


@pytest.fixture(scope="module")
def shared_log(shared_client: TestClient, spin_csv: bytes) -> dict[str, Any]:
    """``spin_csv`` uploaded once per module (to ``shared_client``)."""
    r = upload(shared_client, spin_csv)
    assert r.status_code in (200, 201), r.text
    return r.json()


@pytest.fixture(scope="module")
def shared_run(shared_client: TestClient, shared_log: dict[str, Any]) -> dict[str, Any]:
    r = shared_client.post("/api/runs", json={"log_id": shared_log["id"], "variant": "full"})
    assert r.status_code == 201, r.text
    return r.json()


@pytest.fixture(scope="session")
def spin_csv() -> bytes:
    """Two minutes at 200 Hz (rest, then 78 RPM), with mag, truth and one gx spike."""
    return canonical_csv(24_000, spike_at=SPIKE_AT)


@pytest.fixture
def spin_log(client: TestClient, spin_csv: bytes) -> dict[str, Any]:
    r = upload(client, spin_csv)
    assert r.status_code == 201, r.text
    return r.json()


@pytest.fixture
def spin_run(client: TestClient, spin_log: dict[str, Any]) -> dict[str, Any]:
    r = client.post("/api/runs", json={"log_id": spin_log["id"], "variant": "full"})
    assert r.status_code == 201, r.text
    return r.json()
