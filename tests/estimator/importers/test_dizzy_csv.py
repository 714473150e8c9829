"""The canonical dizzy CSV: round trip, header keys, units, and errors naming line/column."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from estimator.errors import LogFormatError
from estimator.importers import dizzy_csv
from tests.conftest import synthetic_log

HEAD = "t,gx,gy,gz,ax,ay,az\n"


def test_round_trip_keeps_every_column(tmp_path: Path) -> None:
    log = synthetic_log(n=50)
    log.extra["temperature"] = np.linspace(20, 21, 50)
    path = tmp_path / "x.csv"
    dizzy_csv.write(log, path, meta={"source": "test"})
    back = dizzy_csv.read(path)
    np.testing.assert_allclose(back.gyro, log.gyro, rtol=1e-8)
    np.testing.assert_allclose(back.truth, log.truth, rtol=1e-8, atol=1e-12)
    assert np.isnan(back.mag[1]).all() and np.isfinite(back.mag[0]).all()
    np.testing.assert_allclose(back.extra["temperature"], log.extra["temperature"])
    assert back.meta["source"] == "test" and back.sensors == ["gyro", "accel", "mag", "truth"]
    assert not list(tmp_path.glob("*.tmp"))


def test_units_from_the_header() -> None:
    text = "# gyro_units: deg/s\n# accel_units: m/s^2\n" + HEAD + "0,180,0,0,0,0,-9.80665\n"
    log = dizzy_csv.parse_text(text)
    assert log.gyro[0, 0] == pytest.approx(math.pi)
    assert log.accel[0, 2] == pytest.approx(-1.0)


def test_movement_column_becomes_the_score_mask() -> None:
    log = dizzy_csv.parse_text("t,gx,gy,gz,ax,ay,az,movement\n0,0,0,0,0,0,-1,0\n1,0,0,0,0,0,-1,1\n")
    assert log.score_mask.tolist() == [False, True]


def test_sniff() -> None:
    assert dizzy_csv.sniff(b"# source: x\n" + HEAD.encode())
    assert not dizzy_csv.sniff(b"Time (s),Gyroscope X (deg/s)\n")


@pytest.mark.parametrize(
    ("text", "line", "column", "fragment"),
    [
        ("", None, None, "empty"),
        (HEAD + "0,0,0,0,0,0,-1\n0.1,0,x,0,0,0,-1\n", 3, "gy", "not a number"),
        (HEAD + "0,0,0,0,0,0,-1\n0.1,0,0,0,0,0\n", 3, "az", "missing value"),
        (HEAD + "0,0,0,0,0,0,-1\n0.1,0,0,0,0,0,-1,5\n", 3, None, "fields"),
        (HEAD + "0,0,0,0,0,0,-1\n0,0,0,0,0,0,-1\n", 3, "t", "duplicate"),
        (HEAD + "1,0,0,0,0,0,-1\n0.5,0,0,0,0,0,-1\n", 3, "t", "decreasing"),
        (HEAD + "0,0,0,nan,0,0,-1\n", 2, "gz", "NaN is not finite"),
        (HEAD + "0,0,0,inf,0,0,-1\n", 2, "gz", "not finite"),
        ("# c\nt;gx;gy;gz;ax;ay;az\n0;0;0;0;0;0;-1\n", 2, None, "missing required"),
        ("# gyro_units: furlongs\n" + HEAD + "0,0,0,0,0,0,-1\n", 1, None, "gyro_units"),
        (HEAD.replace("\n", ",mx,my\n") + "0,0,0,0,0,0,-1,1,1\n", 1, None, "mz"),
        (HEAD.replace("\n", ",mx,my,mz\n") + "0,0,0,0,0,0,-1,1,,1\n", 2, None, "partly empty"),
    ],
)
def test_errors_name_line_and_column(text: str, line, column, fragment: str) -> None:
    with pytest.raises(LogFormatError) as info:
        dizzy_csv.parse_text(text)
    assert (info.value.line, info.value.column) == (line, column)
    assert fragment in str(info.value)


def test_binary_junk_names_the_line() -> None:
    with pytest.raises(LogFormatError, match="binary"):
        dizzy_csv.read(HEAD.encode() + b"0,0,0,0,\x00\xff,0,-1\n")


def test_fast_and_careful_paths_read_the_same_log() -> None:
    rng = np.random.default_rng(3)
    n = 500
    rows = ["# gyro_units: deg/s", "", "t, gx,gy,gz,ax,ay,az,mx,my,mz,temp"]
    for i in range(n):
        g, a = rng.normal(size=3), rng.normal(size=3)
        mag = ",".join(f"{v:.6g}" for v in rng.normal(size=3)) if i % 7 == 0 else ",,"
        rows.append(f"{i * 0.01:.2f},{','.join(f'{v:.9g}' for v in (*g, *a))},{mag},{i % 5}")
    text = "\r\n".join(rows) + "\r\n"
    fast = dizzy_csv._parse_fast(text.encode(), "x")
    assert fast is not None  # this file takes the fast path
    careful = dizzy_csv._parse_strings(text, "x")
    for attr in ("t", "gyro", "accel", "mag"):
        np.testing.assert_array_equal(getattr(fast, attr), getattr(careful, attr))
    np.testing.assert_array_equal(fast.extra["temp"], careful.extra["temp"])
    assert fast.meta == careful.meta and fast.warnings == careful.warnings


@pytest.mark.parametrize(
    ("body", "line", "column", "fragment"),
    [
        ("0,0,0,0,0,0,-1,1,1,1\n0.1,0,0,0,0,0,-1,nan,1,1\n", 4, "mx", "NaN is not finite"),
        ('0,0,0,0,0,0,-1,1,1,1\n0.1,0,0,0,0,0,-1,"1",1,x\n', 4, "mz", "not a number"),
        ("0,0,0,0,0,0,-1,1,1,1\n0.1,0,0,0,0,0,-1,1,1\n", 4, None, "partly empty"),
        ("0,0,0,0,0,0,-1,,,\n0.1,0,0,0,0,0,-1,,,,\n", 4, None, "fields"),
    ],
)
def test_files_the_fast_path_refuses_get_the_careful_message(
    body: str, line: int, column: str | None, fragment: str
) -> None:
    text = "# c\nt,gx,gy,gz,ax,ay,az,mx,my,mz\n" + body
    assert dizzy_csv._parse_fast(text.encode(), "") is None or fragment == "partly empty"
    with pytest.raises(LogFormatError) as info:
        dizzy_csv.parse_text(text)
    assert (info.value.line, info.value.column) == (line, column)
    assert fragment in str(info.value)
