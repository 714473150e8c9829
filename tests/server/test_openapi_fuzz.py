"""Schemathesis against the app's own OpenAPI document: no input may produce a 5xx."""

from __future__ import annotations

import tempfile
from collections.abc import Iterator
from pathlib import Path

import pytest
import schemathesis
from canonical_logs import canonical_csv
from fastapi.testclient import TestClient
from hypothesis import HealthCheck, settings
from schemathesis.checks import not_a_server_error
from server_helpers import make_settings

from server.app import create_app

# Building the app and reading its schema is cheap; storage opens in the fixture below.
APP = create_app(make_settings(Path(tempfile.mkdtemp(prefix="dizzy-fuzz-")) / "data",
                               max_upload_mb=2, parse_timeout_s=10, viewer=True))  # fmt: skip
KNOWN: dict[str, str] = {}
schema = schemathesis.openapi.from_asgi("/openapi.json", APP)


@pytest.fixture(scope="module", autouse=True)
def running_app() -> Iterator[None]:
    with TestClient(APP) as client:  # the lifespan: storage open, kernel warm
        log = client.post("/api/logs", files={"file": ("a.csv", canonical_csv(400))}).json()
        KNOWN["log_id"] = log["id"]
        KNOWN["run_id"] = client.post("/api/runs", json={"log_id": log["id"]}).json()["run_id"]
        yield


@schema.hook("map_path_parameters")
def known_ids(ctx: object, params: dict[str, str] | None) -> dict[str, str] | None:
    """Half of the time, use ids that exist, so the fuzzer gets past the 404s."""
    if params and hash(str(params)) % 2:
        params.update({k: v for k, v in KNOWN.items() if k in params})
    return params


@pytest.mark.slow
@schema.parametrize()
@settings(max_examples=40, deadline=None, suppress_health_check=list(HealthCheck))
def test_no_server_errors(case: schemathesis.Case) -> None:
    case.call_and_validate(checks=[not_a_server_error])
