"""The real thing: ``dizzy serve`` (uvicorn) on a free loopback port, in a subprocess."""

from __future__ import annotations

import os
import socket
import subprocess
import sys
import time
from collections.abc import Iterator
from pathlib import Path

import httpx
import pytest
from canonical_logs import canonical_csv

REPO = Path(__file__).resolve().parents[2]


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


def peak_rss_mb(pid: int) -> float:
    for line in Path(f"/proc/{pid}/status").read_text().splitlines():
        if line.startswith("VmHWM:"):
            return int(line.split()[1]) / 1024
    return 0.0


@pytest.fixture
def server(tmp_path: Path) -> Iterator[tuple[str, subprocess.Popen[bytes]]]:
    port = free_port()
    (tmp_path / "samples").mkdir()
    env = {
        **os.environ, "DIZZY_SAMPLE_LOGS_DIR": str(tmp_path / "samples"),
        "DIZZY_WEB_DIST": str(tmp_path / "no-dist"), "DIZZY_MAX_UPLOAD_MB": "4",
    }  # fmt: skip
    cmd = [sys.executable, "-m", "server.cli", "serve", "--port", str(port),
           "--data-dir", str(tmp_path / "data")]  # fmt: skip
    proc = subprocess.Popen(cmd, cwd=REPO, env=env, stderr=subprocess.PIPE)
    base = f"http://127.0.0.1:{port}"
    try:
        deadline = time.monotonic() + 60
        while time.monotonic() < deadline:
            try:
                if httpx.get(f"{base}/healthz", timeout=1).status_code == 200:
                    break
            except httpx.TransportError:
                time.sleep(0.2)
        else:
            pytest.fail("the server did not come up in 60 s")
        yield base, proc
    finally:
        proc.terminate()
        proc.wait(timeout=20)
        if proc.stderr:
            proc.stderr.close()


def test_serve_answers_healthz_and_an_upload(server: tuple[str, subprocess.Popen[bytes]]) -> None:
    base, proc = server
    assert httpx.get(f"{base}/healthz").json()["status"] == "ok"
    r = httpx.post(f"{base}/api/logs", files={"file": ("a.csv", canonical_csv(2000))}, timeout=30)
    assert r.status_code == 201, r.text
    run = httpx.post(f"{base}/api/runs", json={"log_id": r.json()["id"], "variant": "full"})
    assert run.status_code == 201

    def endless_line() -> Iterator[bytes]:  # a "1 GB single line", streamed, never held anywhere
        yield b'--b\r\nContent-Disposition: form-data; name="file"; filename="x.csv"\r\n\r\nt,gx,'
        for _ in range(1024):
            yield b"9" * (1 << 20)

    headers = {"Content-Type": "multipart/form-data; boundary=b"}
    try:
        big = httpx.post(f"{base}/api/logs", content=endless_line(), headers=headers, timeout=30)
        assert big.status_code == 413
    except httpx.TransportError:
        pass  # the server answered 413 and closed while we were still sending: also fine
    assert httpx.get(f"{base}/healthz").status_code == 200
    assert peak_rss_mb(proc.pid) < 600
