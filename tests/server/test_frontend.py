"""The built dashboard is served from the app: / and /s/{slug} give index.html, /assets files."""

from __future__ import annotations

from pathlib import Path

from fastapi.testclient import TestClient
from server_helpers import make_settings

from server.app import create_app


def test_index_permalink_page_and_assets(tmp_path: Path) -> None:
    dist = tmp_path / "dist"
    (dist / "assets").mkdir(parents=True)
    (dist / "index.html").write_text("<!doctype html><title>Dizzy</title>")
    (dist / "assets" / "app.js").write_text("console.log(1)")
    with TestClient(create_app(make_settings(tmp_path / "data", web_dist=dist))) as c:
        assert "Dizzy" in c.get("/").text
        assert "Dizzy" in c.get("/s/abcdefghijkl").text
        assert c.get("/assets/app.js").text == "console.log(1)"
        assert c.get("/api/logs").status_code == 200


def test_no_dist_no_pages(tmp_path: Path) -> None:
    with TestClient(create_app(make_settings(tmp_path / "data"))) as c:
        assert c.get("/").status_code == 404
        assert c.get("/healthz").status_code == 200
