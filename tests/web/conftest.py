"""Browser-test fixtures: the real Dizzy server (in a thread, free loopback port, temp data dir,
the repo's sample logs, the built dashboard) and Debian's chromium driven by Playwright.

Each test module gets its own server (module scope), so pytest-xdist workers never share one.
"""

from __future__ import annotations

import os
import shutil
import socket
import subprocess
import threading
import time
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]
WEB = REPO / "web"
SAMPLE_LOGS = REPO / "sample_logs"
ARTIFACTS = REPO / "test-artifacts"
CHROMIUM = os.environ.get("DIZZY_CHROMIUM", "/usr/bin/chromium")
CHROMIUM_ARGS = [
    "--no-sandbox",
    "--disable-gpu",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
    "--no-first-run",
]

_build_lock = threading.Lock()


def ensure_web_dist() -> Path:
    """web/dist, built once with npm if it is missing (scripts/install.sh normally builds it)."""
    dist = WEB / "dist"
    with _build_lock:
        if not (dist / "index.html").is_file():
            npm = shutil.which("npm")
            if npm is None:
                pytest.skip("web/dist is not built and npm is not installed")
            if not (WEB / "node_modules").is_dir():
                subprocess.run([npm, "ci", "--no-audit", "--no-fund"], cwd=WEB, check=True)
            subprocess.run([npm, "run", "build"], cwd=WEB, check=True)
    return dist


def behind_prefix(app, prefix: str):  # noqa: ANN001, ANN201 - ASGI apps
    """``app`` served under ``prefix`` (e.g. ``/dizzy``), the prefix stripped before the app
    sees the path, as a reverse proxy does; anything else is a 404 (nothing at the root)."""
    from contextlib import asynccontextmanager

    from starlette.applications import Starlette
    from starlette.routing import Mount

    @asynccontextmanager
    async def lifespan(_):  # noqa: ANN001, ANN202 - the mounted app's own lifespan
        async with app.router.lifespan_context(app):
            yield

    return Starlette(routes=[Mount(prefix, app=app)], lifespan=lifespan)


class LiveServer:
    """uvicorn serving ``create_app(settings)`` on an already-bound loopback socket."""

    def __init__(self, data_dir: Path, dist: Path, *, prefix: str = "") -> None:
        import uvicorn

        from server.app import create_app
        from server.config import Settings

        settings = Settings(data_dir=data_dir, sample_logs_dir=SAMPLE_LOGS, web_dist=dist)
        app = create_app(settings)
        if prefix:  # as a reverse proxy serving the app under a path prefix would
            app = behind_prefix(app, prefix)
        self.sock = socket.socket(socket.AF_INET, socket.SOCK_STREAM)
        self.sock.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
        self.sock.bind(("127.0.0.1", 0))
        self.port = self.sock.getsockname()[1]
        self.url = f"http://127.0.0.1:{self.port}"
        config = uvicorn.Config(app, log_level="warning", lifespan="on")
        self.server = uvicorn.Server(config)
        self.thread = threading.Thread(
            target=self.server.run, kwargs={"sockets": [self.sock]}, daemon=True
        )

    def start(self, timeout_s: float = 120.0) -> None:
        self.thread.start()
        deadline = time.monotonic() + timeout_s
        while not self.server.started:
            if not self.thread.is_alive() or time.monotonic() > deadline:
                raise RuntimeError("the Dizzy server did not start")
            time.sleep(0.05)

    def stop(self) -> None:
        self.server.should_exit = True
        self.thread.join(timeout=10)
        self.sock.close()


@pytest.fixture(scope="module")
def live_server(tmp_path_factory: pytest.TempPathFactory) -> Iterator[LiveServer]:
    dist = ensure_web_dist()
    server = LiveServer(tmp_path_factory.mktemp("dizzy-data"), dist)
    server.start()
    yield server
    server.stop()


@pytest.fixture(scope="module")
def browser() -> Iterator[object]:
    if not Path(CHROMIUM).exists():
        pytest.skip(f"{CHROMIUM} not found: apt-get install chromium")
    from playwright.sync_api import sync_playwright

    with sync_playwright() as p:
        b = p.chromium.launch(executable_path=CHROMIUM, args=CHROMIUM_ARGS, headless=True)
        yield b
        b.close()


@pytest.fixture
def page(browser, live_server):  # noqa: ANN001 - playwright types
    """A fresh context (empty localStorage) at 1280x720; console errors fail the test."""
    ctx = browser.new_context(viewport={"width": 1280, "height": 720}, accept_downloads=True)
    pg = ctx.new_page()
    errors: list[str] = []
    pg.on("pageerror", lambda exc: errors.append(str(exc)))
    pg.set_default_timeout(20_000)
    yield pg
    ctx.close()
    assert not errors, f"uncaught errors in the page: {errors}"


@pytest.fixture
def shot():  # noqa: ANN201
    """shot(page, name): save a screenshot to test-artifacts/<name>.png."""

    def save(pg, name: str) -> None:  # noqa: ANN001
        ARTIFACTS.mkdir(exist_ok=True)
        pg.screenshot(path=str(ARTIFACTS / f"{name}.png"))

    return save


def wait_ready(pg, timeout_ms: int = 30_000) -> None:  # noqa: ANN001
    """Until every visible panel has data (the page's own flag)."""
    pg.wait_for_function("document.documentElement.dataset.plotsReady === '1'", timeout=timeout_ms)


@pytest.fixture
def ready():  # noqa: ANN201
    return wait_ready


def share(pg) -> str:  # noqa: ANN001
    """Press Share and return the link the page offers."""
    pg.get_by_test_id("share").click()
    link = pg.get_by_test_id("share-url")
    link.wait_for(state="visible")
    return link.input_value()


@contextmanager
def fresh_page(browser, url: str) -> Iterator[object]:  # noqa: ANN001
    """``url`` opened in a new browser context (a colleague's browser) once its plots are drawn."""
    ctx = browser.new_context(viewport={"width": 1280, "height": 720})
    try:
        pg = ctx.new_page()
        pg.goto(url)
        wait_ready(pg)
        yield pg
    finally:
        ctx.close()
