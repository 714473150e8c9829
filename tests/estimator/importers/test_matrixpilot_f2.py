"""MatrixPilot SERIAL_UDB_EXTRA (F2) telemetry importer, on the hand-made fixture and bad lines.

The fixture ``fixtures/matrixpilot_f2_spin.txt`` is written by ``fixtures/make_matrixpilot_f2.py``.
"""

from __future__ import annotations

import numpy as np
import pytest
from importer_checks import FIXTURES

from estimator.errors import LogFormatError, NotReplayableError
from estimator.frames import euler_deg, rows_to_matrices
from estimator.importers import matrixpilot_f2, read_log
from estimator.log import ImuLog

FIXTURE = FIXTURES / "matrixpilot_f2_spin.txt"


@pytest.fixture(scope="session")
def telemetry() -> ImuLog:
    return read_log(FIXTURE)


def test_fixture_is_detected_and_not_replayable(telemetry: ImuLog) -> None:
    assert telemetry.meta["format"] == "matrixpilot_f2"
    assert telemetry.gyro is None and telemetry.accel is None
    assert not telemetry.replayable
    with pytest.raises(NotReplayableError, match="no raw gyro"):
        telemetry.require_replayable()


def test_time_and_rmat(telemetry: ImuLog) -> None:
    assert telemetry.n_samples == 24
    assert np.diff(telemetry.t) == pytest.approx(np.full(23, 0.25))
    R = rows_to_matrices(telemetry.onboard)
    assert np.allclose(R @ R.transpose(0, 2, 1), np.eye(3), atol=2e-4)  # 1/16384 quantization
    roll, pitch, heading = euler_deg(R).T
    assert roll == pytest.approx(np.full(24, 3.0), abs=0.01)
    assert pitch == pytest.approx(np.zeros(24), abs=0.01)
    assert heading == pytest.approx((50.0 * np.arange(24)) % 360, abs=0.01)


def test_gps_and_extras(telemetry: ImuLog) -> None:
    x = telemetry.extra
    assert x["gps_lat_deg"][0] == pytest.approx(42.3712345)
    assert x["gps_lon_deg"][0] == pytest.approx(-71.1234567)
    assert x["gps_alt_m"][0] == pytest.approx(15.2)
    assert x["cog_deg"][:3] == pytest.approx([0.0, 50.0, 100.0])  # the second 'c' field
    assert x["sog_mps"][:3] == pytest.approx([0.12, 0.13, 0.14])
    assert x["mag_earth_x"][0] == 200 and x["gps_sats"][0] == 9 and x["hdop"][0] == 1.2
    assert x["pwm_in_2"][0] == 3020 and x["pwm_out_4"][0] == 3080
    assert x["fgs"][0] == 0x1A3F and x["goal_z"][0] == 100
    assert any("8 non-F2 lines" in w for w in telemetry.warnings)


def test_older_firmware_subset() -> None:
    line = b"F2:T1000:S000:N0:E0:A0:W0:a16384:b0:c0:d0:e16384:f0:g0:h0:i16384:c0:s0:cpu10:bmv0:"
    log = matrixpilot_f2.read(line + b"\r\n" + line.replace(b"T1000", b"T1250") + b"\r\n")
    assert np.allclose(log.onboard[0], np.eye(3).reshape(9))
    assert "mag_earth_x" not in log.extra


def test_no_gps_time_is_synthesized() -> None:
    line = "F2:T0:S000:N0:E0:A0:W0:a16384:b0:c0:d0:e16384:f0:g0:h0:i16384:c0:s0:\n"
    log = matrixpilot_f2.read((line * 5).encode())
    assert log.t == pytest.approx([0, 0.25, 0.5, 0.75, 1.0])
    assert any("synthesized" in w for w in log.warnings)


def test_repeated_time_is_dropped_with_warning() -> None:
    lines = [
        f"F2:T{t}:S000:N0:E0:A0:W0:a16384:b0:c0:d0:e16384:f0:g0:h0:i16384:"
        for t in (1000, 1250, 1250, 1500)
    ]
    log = matrixpilot_f2.read("\n".join(lines).encode())
    assert log.n_samples == 3
    assert any("non-increasing" in w and "line 3" in w for w in log.warnings)


def _corrupt(old: str, new: str) -> bytes:
    lines = FIXTURE.read_text().splitlines()
    lines[12] = lines[12].replace(old, new, 1)
    return "\n".join(lines).encode()


@pytest.mark.parametrize(
    ("old", "new", "column"),
    [
        (":d", ":dX7", "d"),
        (":N", ":N4x2", "N"),
        (":S111", ":S1a1", "S"),
        (":fgs", ":fgsZZ", "fgs"),
        (":G0,0,100", ":G0,0", "G"),
    ],
)
def test_corrupt_field_names_line_and_field(old: str, new: str, column: str) -> None:
    with pytest.raises(LogFormatError) as err:
        read_log(_corrupt(old, new), filename="f2.txt")
    assert (err.value.line, err.value.column) == (13, column)
    assert "line 13" in str(err.value) and f"column {column}" in str(err.value)


def test_missing_rmat_field_is_named() -> None:
    data = b"F2:T1000:S000:N0:E0:A0:W0:a16384:b0:c0:d0:e16384:f0:\n"
    with pytest.raises(LogFormatError, match="6 of the 9 rmat") as err:
        matrixpilot_f2.read(data)
    assert (err.value.line, err.value.column) == (1, "g")


def test_no_f2_lines_binary_and_empty() -> None:
    with pytest.raises(LogFormatError, match="no F2"):
        matrixpilot_f2.read(b"F14:WIND_EST=1:\nhello\n")
    with pytest.raises(LogFormatError, match="binary"):
        matrixpilot_f2.read(b"F2:T1\x00\x00")
    with pytest.raises(LogFormatError, match="empty"):
        matrixpilot_f2.read(b"")


def test_truncated_last_line_is_dropped_with_warning() -> None:
    data = FIXTURE.read_bytes()
    cut = data[: data.rindex(b":d") + 3]  # the last F2 line ends mid-field, no newline
    log = read_log(cut, filename="LOG00001.TXT")
    assert log.n_samples == 23
    assert any("cut short" in w for w in log.warnings)
