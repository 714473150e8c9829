"""Every bad upload gets a 4xx JSON answer naming the line/column or field; the server goes on."""

from __future__ import annotations

import gzip
import os
from collections.abc import Iterator
from pathlib import Path

import numpy as np
import pytest
from canonical_logs import canonical_csv
from fastapi.testclient import TestClient
from server_helpers import SHARED_DATA, make_settings, upload

from server.app import create_app

GOOD = canonical_csv(300, truth=False).decode()
LINES = GOOD.splitlines()
HEADER = 4  # 1-based line of the header row (three "# key: value" lines first)
MINIMAL = "t,gx,gy,gz,ax,ay,az\n"
ANY = object()  # where the importer names a column we do not pin


def with_line(line_no: int, text: str) -> bytes:
    lines = list(LINES)
    lines[line_no - 1] = text
    return ("\n".join(lines) + "\n").encode()


def cell(line_no: int, col: int, value: str) -> bytes:
    cells = LINES[line_no - 1].split(",")
    cells[col] = value
    return with_line(line_no, ",".join(cells))


@pytest.fixture(scope="module")
def bad_client(tmp_path_factory: pytest.TempPathFactory) -> Iterator[TestClient]:
    data = tmp_path_factory.mktemp("bad") / "data"
    settings = make_settings(data, max_upload_mb=4, max_line_kb=64, parse_timeout_s=10)
    with TestClient(create_app(settings)) as c:
        yield c
        assert c.get("/healthz").status_code == 200  # still serving after all of it
        assert c.get("/api/logs").json() == {"logs": []}  # and nothing half-stored


CASES = {
    "empty file": ("a.csv", b"", 422, "empty", None, None),
    "binary junk": ("a.csv", os.urandom(4000), 415, "unrecognised", None, None),
    "binary junk, no extension": ("blob", os.urandom(4000), 415, "unrecognised", None, None),
    "truncated last line": (
        "a.csv", ("\n".join(LINES[:-1]) + "\n" + LINES[-1][:12]).encode(), 422, "missing value",
        len(LINES), ANY,
    ),
    "missing gyro columns": ("a.csv", b"t,ax,ay,az\n0,0,0,-1\n0.01,0,0,-1\n", 415, "mapping", None, None),
    "non-numeric cell": ("a.csv", cell(10, 2, "abc"), 422, "not a number", 10, "gy"),
    "NaN": ("a.csv", cell(10, 1, "nan"), 422, "not finite", 10, "gx"),
    "Inf": ("a.csv", cell(10, 3, "-inf"), 422, "not finite", 10, "gz"),
    "duplicate timestamp": ("a.csv", with_line(12, LINES[10]), 422, "duplicate", 12, "t"),
    "decreasing timestamp": ("a.csv", cell(12, 0, "0.001"), 422, "decreasing", 12, "t"),
    "rate above 100 kHz": (
        "a.csv", (MINIMAL + "".join(f"{k * 1e-7:.9g},0,0,0,0,0,-1\n" for k in range(50))).encode(),
        422, "sample rate", None, "t",
    ),
    "rate below 0.1 Hz": (
        "a.csv", (MINIMAL + "".join(f"{k * 100},0,0,0,0,0,-1\n" for k in range(50))).encode(),
        422, "sample rate", None, "t",
    ),
    "a single sample": ("a.csv", (MINIMAL + "0,0,0,0,0,0,-1\n").encode(), 422, "2 samples", None, "t"),
    "header only": ("a.csv", MINIMAL.encode(), 422, "no data rows", None, None),
    "one huge line": ("a.csv", b"t,gx," + b"7" * 200_000, 422, "longer than 64 kB", 1, None),
    "HDF5 magic then junk": ("a.hdf5", b"\x89HDF\r\n\x1a\n" + os.urandom(3000), 422, "HDF5", None, None),
    "truncated gzip": ("a.csv.gz", gzip.compress(GOOD.encode())[:400], 422, "truncated", None, None),
    "UTF-16 text": ("a.csv", GOOD.encode("utf-16"), 415, "unrecognised", None, None),
}  # fmt: skip


@pytest.mark.parametrize("case", list(CASES))
def test_bad_upload_is_a_4xx_naming_where(bad_client: TestClient, case: str) -> None:
    filename, data, status, words, line, column = CASES[case]
    r = upload(bad_client, data, filename)
    assert r.status_code == status, r.text
    body = r.json()
    assert words in body["detail"]
    assert body["line"] == line
    assert column is ANY or body["column"] == column


def test_truncated_ulog_is_422(bad_client: TestClient) -> None:
    data = (SHARED_DATA / "pyulog" / "sample_log_small.ulg").read_bytes()[:5000]
    r = upload(bad_client, data, "a.ulg")
    assert r.status_code == 422
    assert r.json()["detail"]


def test_upload_over_the_limit_is_413(bad_client: TestClient) -> None:
    r = upload(bad_client, b"0" * (5 * 2**20))
    assert r.status_code == 413
    assert r.json()["detail"] == "the upload is larger than the limit of 4 MB"


def test_gzip_bomb_is_413(bad_client: TestClient) -> None:
    r = upload(bad_client, gzip.compress(b"0" * (64 * 2**20)), "bomb.csv.gz")
    assert r.status_code == 413
    assert "decompressed content is larger than the limit of 4 MB" in r.json()["detail"]


def test_not_multipart_is_422(bad_client: TestClient) -> None:
    r = bad_client.post("/api/logs", json={"file": "x"})
    assert r.status_code == 422
    assert r.json()["field"] == "file"


def test_multipart_without_file_is_422(bad_client: TestClient) -> None:
    r = bad_client.post("/api/logs", files={"other": ("a.csv", b"x")})
    assert r.status_code == 422
    assert r.json()["detail"] == "missing multipart field 'file' (the log file)"


def test_two_files_are_422(bad_client: TestClient) -> None:
    r = bad_client.post("/api/logs", files=[("file", ("a", b"x")), ("file", ("b", b"y"))])
    assert r.status_code == 422
    assert r.json()["detail"] == "send exactly one file per upload"


def test_a_parser_that_never_ends_is_killed(data_dir: Path) -> None:
    """pyulog loops forever on these bytes; it costs one child process, not the server."""
    hostile = b"ULog\x01\x12\x35" + np.random.default_rng(0).bytes(3000)
    with TestClient(create_app(make_settings(data_dir, parse_timeout_s=1.0))) as c:
        r = upload(c, hostile, "hang.ulg")
        assert r.status_code == 422
        assert r.json()["detail"] == "parsing took longer than 1 s; is this a log?"
        assert c.get("/healthz").status_code == 200
