"""Atomic storage: a failure between file and row stores nothing; leftovers are swept at start."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
import pytest
from canonical_logs import canonical_csv
from fastapi.testclient import TestClient
from server_helpers import make_settings, upload

from estimator.importers import read_log
from server.app import create_app
from server.storage import LocalStore, log_to_table, table_to_log


def test_failure_between_file_and_commit_stores_nothing_and_keeps_the_rest(
    client: TestClient, spin_log: dict[str, Any], data_dir: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    def crash(self: LocalStore, record: object) -> None:
        raise OSError("disk full (simulated, after the file was renamed into place)")

    monkeypatch.setattr(LocalStore, "_insert_log_row", crash)
    with pytest.raises(OSError, match="simulated"):
        upload(client, canonical_csv(800), "second.csv")
    monkeypatch.undo()
    assert sorted(p.name for p in (data_dir / "logs").iterdir()) == [f"{spin_log['id']}.arrow"]
    assert list((data_dir / "tmp").iterdir()) == []
    assert client.get(f"/api/logs/{spin_log['id']}").status_code == 200
    r = upload(client, canonical_csv(800), "second.csv")  # and the same upload works afterwards
    assert r.status_code == 201


def test_leftovers_of_a_crash_are_removed_at_start(data_dir: Path, spin_csv: bytes) -> None:
    with TestClient(create_app(make_settings(data_dir))) as c:
        log = upload(c, spin_csv).json()
    (data_dir / "tmp" / "abc.upload").write_bytes(b"half an upload")
    (data_dir / "logs" / ".deadbeef.1234.tmp").write_bytes(b"half a file")
    (data_dir / "logs" / "0123456789abcdef0123456789abcdef.arrow").write_bytes(b"no row")
    with TestClient(create_app(make_settings(data_dir))) as c:
        assert c.get(f"/api/logs/{log['id']}").status_code == 200
        r = c.get(f"/api/logs/{log['id']}/series", params={"names": "gx", "max_points": 10})
        assert r.status_code == 200
    assert [p.name for p in (data_dir / "logs").iterdir()] == [f"{log['id']}.arrow"]
    assert list((data_dir / "tmp").iterdir()) == []


def test_log_round_trips_through_the_arrow_file() -> None:
    log = read_log(canonical_csv(500), filename="a.csv")
    back = table_to_log(log_to_table(log))
    assert list(back.columns()) == list(log.columns())
    for name, col in log.columns().items():
        np.testing.assert_array_equal(back.columns()[name], col)  # NaN gaps included
    assert back.sensors == log.sensors and back.meta["format"] == "dizzy_csv"


def test_wal_mode(tmp_path: Path) -> None:
    store = LocalStore(tmp_path)
    assert store._db.execute("PRAGMA journal_mode").fetchone()[0] == "wal"
    store.close()


def test_a_database_of_an_earlier_version_gains_the_new_run_columns(tmp_path: Path) -> None:
    import sqlite3

    from server.storage import RunRecord

    tmp_path.mkdir(exist_ok=True)
    db = sqlite3.connect(tmp_path / "dizzy.sqlite3")
    db.execute(
        "CREATE TABLE runs (run_id TEXT PRIMARY KEY, log_id TEXT NOT NULL, preset TEXT NOT NULL,"
        " overrides TEXT NOT NULL, params TEXT NOT NULL, version TEXT NOT NULL,"
        " init TEXT NOT NULL, metrics TEXT NOT NULL, created_at TEXT NOT NULL)"
    )
    db.execute(
        "INSERT INTO runs VALUES ('old', 'l', 'full', '{}', '{}', '0', 'sensors', '{}', 'x')"
    )
    db.commit()
    db.close()
    store = LocalStore(tmp_path)
    try:
        old = store.get_run("old")
        assert old is not None and (old.kind, old.series) == ("dcm", [])
        new = RunRecord(
            run_id="new", log_id="l", preset="vqf", overrides={}, params={"tau_acc_s": 3.0},
            version="1", init="sensors", metrics={}, created_at="y", kind="vqf", series=["r0"],
        )  # fmt: skip
        store.put_run(new)
        assert store.get_run("new") == new
    finally:
        store.close()
