"""POST/GET/DELETE /api/logs: upload (real files and generated ones), identity, listing, deletion."""

from __future__ import annotations

import gzip
import shutil
from pathlib import Path
from typing import Any

import pytest
from canonical_logs import canonical_csv
from fastapi.testclient import TestClient
from server_helpers import SHARED_DATA, make_settings, upload

from server.app import create_app

REAL_FILES = sorted(
    p
    for p in SHARED_DATA.glob("*/*")
    if p.suffix.lower() in (".csv", ".hdf5", ".ulg", ".npz", ".txt")
    and not p.name.upper().startswith("LICENSE")
)


def test_upload_returns_the_log_metadata_and_a_delete_token(spin_log: dict[str, Any]) -> None:
    assert spin_log["format"] == "dizzy_csv"
    assert spin_log["n_samples"] == 24_000
    assert spin_log["rate_hz"] == pytest.approx(200.0)
    assert spin_log["duration_s"] == pytest.approx(119.995)
    assert spin_log["sensors"] == ["gyro", "accel", "mag", "truth"]
    assert spin_log["has_truth"] and spin_log["replayable"]
    assert spin_log["public"] is False and spin_log["sample"] is False
    assert {"t", "gx", "mz", "true_r8"} <= set(spin_log["columns"])
    assert len(spin_log["delete_token"]) >= 20
    assert len(spin_log["id"]) == 32


def test_same_content_twice_is_one_log_and_only_the_first_upload_gets_the_token(
    client: TestClient, spin_csv: bytes, spin_log: dict[str, Any]
) -> None:
    r = upload(client, spin_csv, "renamed.csv", name="other", public="true")
    assert r.status_code == 200
    assert r.json()["id"] == spin_log["id"]
    assert r.json()["delete_token"] is None
    assert r.json()["name"] == spin_log["name"] and r.json()["public"] is False


def test_gzip_upload_is_the_same_log_as_the_plain_file(
    client: TestClient, spin_csv: bytes, spin_log: dict[str, Any]
) -> None:
    r = upload(client, gzip.compress(spin_csv), "spin.csv.gz")
    assert r.status_code == 200
    assert r.json()["id"] == spin_log["id"]


@pytest.mark.parametrize("path", REAL_FILES, ids=lambda p: p.name)
def test_upload_every_real_file(client: TestClient, path: Path) -> None:
    r = upload(client, path.read_bytes(), path.name)
    assert r.status_code == 201, r.text
    body = r.json()
    assert body["n_samples"] > 100 and body["replayable"]
    assert isinstance(body["warnings"], list)
    assert client.get(f"/api/logs/{body['id']}").json()["format"] == body["format"]


def test_name_defaults_to_the_file_name_and_can_be_given(
    client: TestClient, spin_csv: bytes
) -> None:
    assert upload(client, canonical_csv(500), "a.csv").json()["name"] == "a.csv"
    assert upload(client, canonical_csv(600), "b.csv", name="my spin").json()["name"] == "my spin"


def test_bad_public_flag_is_422_naming_the_field(client: TestClient, spin_csv: bytes) -> None:
    r = upload(client, spin_csv, public="maybe")
    assert r.status_code == 422
    assert r.json()["field"] == "public"


def test_bad_mapping_json_is_422_naming_the_field(client: TestClient, spin_csv: bytes) -> None:
    r = upload(client, spin_csv, mapping="{not json")
    assert r.status_code == 422
    assert r.json()["field"] == "mapping"


def test_mapping_reads_a_table_nothing_recognises(client: TestClient) -> None:
    text = "time_s;wx;wy;wz;fx;fy;fz\n" + "".join(
        f"{k * 0.01:.2f};0;0;0.1;0;0;-1\n" for k in range(300)
    )
    mapping = (
        '{"t": "time_s", "gyro": ["wx", "wy", "wz"], "accel": ["fx", "fy", "fz"], '
        '"gyro_unit": "rad/s", "accel_unit": "g"}'
    )
    r = upload(client, text.encode(), "table.csv", mapping=mapping)
    assert r.status_code == 201, r.text
    assert r.json()["format"] == "generic_csv"


def test_private_logs_are_not_listed_public_ones_are(
    client: TestClient, spin_log: dict[str, Any]
) -> None:
    public = upload(client, canonical_csv(500), "pub.csv", public="true").json()
    ids = [log["id"] for log in client.get("/api/logs").json()["logs"]]
    assert public["id"] in ids
    assert spin_log["id"] not in ids
    assert all("delete_token" not in log for log in client.get("/api/logs").json()["logs"])


def test_public_listing_off_lists_only_samples(data_dir: Path) -> None:
    with TestClient(create_app(make_settings(data_dir, public_listing=False))) as c:
        upload(c, canonical_csv(500), public="true")
        assert c.get("/api/logs").json() == {"logs": []}


def test_get_unknown_log_is_404(client: TestClient) -> None:
    r = client.get("/api/logs/doesnotexist")
    assert r.status_code == 404
    assert "doesnotexist" in r.json()["detail"]


def test_delete_needs_the_token(client: TestClient, spin_log: dict[str, Any]) -> None:
    url = f"/api/logs/{spin_log['id']}"
    assert client.delete(url).status_code == 403
    r = client.delete(url, headers={"X-Delete-Token": "wrong"})
    assert r.status_code == 403
    assert r.json()["detail"] == "wrong or missing X-Delete-Token"
    assert (
        client.delete(url, headers={"X-Delete-Token": spin_log["delete_token"]}).status_code == 204
    )
    assert client.get(url).status_code == 404


def test_delete_removes_the_runs_and_the_file(
    client: TestClient, spin_log: dict[str, Any], spin_run: dict[str, Any], data_dir: Path
) -> None:
    client.delete(
        f"/api/logs/{spin_log['id']}", headers={"X-Delete-Token": spin_log["delete_token"]}
    )
    assert client.get(f"/api/runs/{spin_run['run_id']}").status_code == 404
    assert not list((data_dir / "logs").iterdir())


def test_delete_unknown_log_is_404(client: TestClient) -> None:
    assert client.delete("/api/logs/nope", headers={"X-Delete-Token": "x"}).status_code == 404


@pytest.fixture
def samples_dir(tmp_path: Path) -> Path:
    d = tmp_path / "samples"
    d.mkdir()
    (d / "one.csv").write_bytes(canonical_csv(400))
    (d / "two.csv.gz").write_bytes(gzip.compress(canonical_csv(500, truth=False)))
    (d / "LICENSE.txt").write_text("not a log")
    (d / "broken.csv").write_text("t,gx\n1,2\n")
    return d


def test_sample_logs_are_loaded_listed_and_idempotent(data_dir: Path, samples_dir: Path) -> None:
    settings = make_settings(data_dir, sample_logs_dir=samples_dir)
    for _ in range(2):  # the second start adds nothing
        with TestClient(create_app(settings)) as c:
            logs = c.get("/api/logs").json()["logs"]
            assert sorted(log["name"] for log in logs) == ["one.csv", "two.csv.gz"]
            assert all(log["sample"] and log["public"] for log in logs)
    assert len(list((data_dir / "logs").iterdir())) == 2


def test_sample_logs_cannot_be_deleted(data_dir: Path, samples_dir: Path) -> None:
    with TestClient(create_app(make_settings(data_dir, sample_logs_dir=samples_dir))) as c:
        log_id = c.get("/api/logs").json()["logs"][0]["id"]
        r = c.delete(f"/api/logs/{log_id}", headers={"X-Delete-Token": "x"})
        assert r.status_code == 403
        assert r.json()["detail"] == "sample logs cannot be deleted"


def test_repo_sample_logs_load(data_dir: Path, tmp_path: Path) -> None:
    repo_samples = Path(__file__).resolve().parents[2] / "sample_logs"
    if not any(repo_samples.glob("*.csv")):
        pytest.skip("no sample logs in the repository")
    copy = tmp_path / "repo_samples"
    shutil.copytree(repo_samples, copy)
    with TestClient(create_app(make_settings(data_dir, sample_logs_dir=copy))) as c:
        names = {log["name"] for log in c.get("/api/logs").json()["logs"]}
    assert {p.name for p in copy.glob("*.csv")} <= names
