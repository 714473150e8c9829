"""``openlog_csv`` is an alias of the canonical dizzy CSV (DESIGN.md: what the OpenLog holds)."""

from __future__ import annotations

import numpy as np

from estimator.importers import dizzy_csv, openlog_csv

DATA = (
    b"# source: UDB4 + OpenLog\nt,gx,gy,gz,ax,ay,az,mx,my,mz\n"
    b"0,0,0,1,0,0,-1,1,0,0\n0.025,0,0,1,0,0,-1,,,\n"
)


def test_alias_reads_like_dizzy_csv() -> None:
    a, b = openlog_csv.read(DATA), dizzy_csv.read(DATA)
    assert a.meta["format"] == "openlog_csv"
    assert np.array_equal(a.gyro, b.gyro) and np.array_equal(np.isnan(a.mag), np.isnan(b.mag))


def test_alias_never_claims_files_by_sniffing() -> None:
    assert not openlog_csv.sniff(DATA) and dizzy_csv.sniff(DATA)
