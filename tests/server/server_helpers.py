"""Helpers shared by the server tests (a module of its own, not ``conftest``, so that
``from server_helpers import ...`` resolves the same whichever test folders are collected)."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import httpx
from fastapi.testclient import TestClient

from server.config import Settings

SHARED_DATA = Path(__file__).resolve().parents[3] / "shared" / "data"
SPIKE_AT = 12_345  # sample index of the one-sample gx spike in ``spin_csv``


def make_settings(data_dir: Path, **overrides: Any) -> Settings:
    """Test settings: no sample logs, no dashboard build, no viser (unless overridden)."""
    base: dict[str, Any] = {
        "data_dir": data_dir, "sample_logs_dir": None, "web_dist": None, "viewer": False,
    }  # fmt: skip
    return Settings(**{**base, **overrides})


def upload(
    client: TestClient, data: bytes, filename: str = "spin.csv", **fields: str
) -> httpx.Response:
    return client.post("/api/logs", files={"file": (filename, data)}, data=fields)
