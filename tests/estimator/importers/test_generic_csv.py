"""Generic IMU CSV importer: x-io's real file, header variants, mappings, frames and bad input."""

from __future__ import annotations

import math

import numpy as np
import pytest
from importer_checks import real_file

from estimator.errors import LogFormatError, UnknownFormatError
from estimator.frames import C_UDB_FLU, C_UDB_FRD, C_WND_ENU, C_WND_NED, euler_deg, rot_z
from estimator.importers import generic_csv, read_log
from estimator.importers.generic_csv import body_frame_matrix, detect_columns
from estimator.log import ImuLog


@pytest.fixture(scope="session")
def xio() -> ImuLog:
    return read_log(real_file("fusion", "sensor_data.csv"))


# ---------------------------------------------------------------- frames


def test_frame_matrices_match_frames_constants() -> None:
    assert np.array_equal(body_frame_matrix("frd"), C_UDB_FRD)
    assert np.array_equal(body_frame_matrix("ned"), C_UDB_FRD)
    assert np.array_equal(body_frame_matrix("flu"), C_UDB_FLU)
    assert np.array_equal(body_frame_matrix("nwu"), C_UDB_FLU)
    assert np.array_equal(body_frame_matrix("udb"), np.eye(3))
    # the earth-frame constants, built the same way (W,N,D from E,N,U / N,E,D)
    assert np.array_equal(body_frame_matrix("rfu"), C_WND_ENU)
    assert np.array_equal(body_frame_matrix("frd"), C_WND_NED)
    for C in (C_UDB_FLU, C_UDB_FRD, C_WND_ENU, C_WND_NED):
        assert np.allclose(C @ C.T, np.eye(3)) and np.linalg.det(C) == pytest.approx(1.0)


def test_known_rotation_flu_enu() -> None:
    # R_enu_flu = I: the FLU nose (x) points East, left (y) North, up Up -> level, heading 90°.
    R_enu_flu = np.eye(3)
    R = C_WND_ENU @ R_enu_flu @ C_UDB_FLU.T
    assert euler_deg(R) == pytest.approx([0.0, 0.0, 90.0], abs=1e-9)
    assert np.allclose(R, rot_z(np.pi / 2))


@pytest.mark.parametrize("code", ["lfu", "frx", "ffd", ""])
def test_bad_frames(code: str) -> None:
    with pytest.raises(ValueError, match="left-handed|unknown frame|same axis"):
        body_frame_matrix(code)


# ---------------------------------------------------------------- the real x-io file


def test_xio_detected_units_and_frame(xio: ImuLog) -> None:
    assert xio.meta["format"] == "generic_csv"
    assert xio.meta["frame"] == "flu"
    assert (xio.meta["gyro_units_in"], xio.meta["accel_units_in"]) == ("deg/s", "g")
    assert xio.n_samples == 13514
    assert xio.rate_hz == pytest.approx(100, rel=0.02)
    peak = math.degrees(np.max(np.linalg.norm(xio.gyro, axis=1)))
    assert peak == pytest.approx(368, abs=2)  # PROVENANCE: gyro peaks 368 °/s


def test_xio_level_at_rest_reads_minus_one_g(xio: ImuLog) -> None:
    # x-io reads +1 g on its z (up) at rest; in udb that is z = -1 g
    assert xio.accel[:50].mean(axis=0) == pytest.approx([0.0, 0.0, -1.0], abs=0.03)


def test_xio_mag_hold_becomes_nan_rows(xio: ImuLog) -> None:
    new = np.isfinite(xio.mag).all(axis=1)
    assert 0.15 < new.mean() < 0.25  # ~20 Hz readings on a ~100 Hz time base
    assert any("held" in w for w in xio.warnings)


# ---------------------------------------------------------------- header variants


def _csv(header: str, rows: list[str]) -> bytes:
    return ("\n".join([header, *rows]) + "\n").encode()


ROWS = ["0.00,0.1,0.2,0.3,0.0,0.0,9.80665", "0.01,0.1,0.2,0.3,0.0,0.0,9.80665"]


@pytest.mark.parametrize(
    ("header", "gyro_scale"),
    [
        ("timestamp,gyro_x,gyro_y,gyro_z,acc_x,acc_y,acc_z", 1.0),
        ("time [s],gyr_x [rad/s],gyr_y [rad/s],gyr_z [rad/s],ax [m/s²],ay [m/s²],az [m/s²]", 1.0),
        (
            "t,wx (dps),wy (dps),wz (dps),accel_x (m/s^2),accel_y (m/s^2),accel_z (m/s^2)",
            math.pi / 180,
        ),
        (
            "Time (s),Gyroscope X (deg/s),Gyroscope Y (deg/s),Gyroscope Z (deg/s),"
            "Accelerometer X (m/s^2),Accelerometer Y (m/s^2),Accelerometer Z (m/s^2)",
            math.pi / 180,
        ),
    ],
)
def test_header_variants(header: str, gyro_scale: float) -> None:
    log = read_log(_csv(header, ROWS), filename="x.csv", mapping=None)
    assert log.meta["format"] == "generic_csv"
    C = C_UDB_FLU if header.startswith("Time (s),Gyroscope") else np.eye(3)
    assert log.gyro[0] == pytest.approx(C @ np.array([0.1, 0.2, 0.3]) * gyro_scale)
    assert np.linalg.norm(log.accel[0]) == pytest.approx(1.0)


def test_time_in_ms_and_mag_in_ut() -> None:
    header = "time_ms,gx,gy,gz,ax (g),ay (g),az (g),mag_x (µT),mag_y (µT),mag_z (µT)"
    rows = ["1000,0,0,0,0,0,-1,20,0,40", "1010,0,0,0,0,0,-1,20,0,40", "1020,0,0,0,0,0,-1,21,0,40"]
    log = read_log(_csv(header, rows))
    assert log.t == pytest.approx([1.0, 1.01, 1.02])
    assert np.isnan(log.mag[1]).all() and log.mag[2] == pytest.approx([21, 0, 40])
    assert any("gyro unit not stated" in w for w in log.warnings)


def test_semicolons_and_comments_and_blank_lines() -> None:
    text = (
        b"# exported by a phone app\ntime_us;gyro_x;gyro_y;gyro_z;acc_x;acc_y;acc_z\n\n"
        b"0;0;0;0;0;0;-9.8\n5000;0;0;0;0;0;-9.8\n"
    )
    log = read_log(text, filename="phone.csv")
    assert log.t == pytest.approx([0.0, 0.005])
    assert log.accel[0, 2] == pytest.approx(-9.8 / 9.80665)


def test_mapping_overrides_detection_and_sets_frame() -> None:
    header = "clock,p,q,r,f1,f2,f3,extra"
    rows = ["0,1,0,0,0,0,-9.81,5", "2,1,0,0,0,0,-9.81,6"]
    mapping = {
        "t": "clock",
        "t_unit": "ms",
        "gyro": ["p", "q", "r"],
        "gyro_unit": "rad/s",
        "accel": ["f1", "f2", "f3"],
        "accel_unit": "m/s^2",
        "frame": "frd",
    }
    log = read_log(_csv(header, rows), filename="custom.csv", mapping=mapping)
    assert log.t == pytest.approx([0.0, 0.002])
    assert log.gyro[0] == pytest.approx(C_UDB_FRD @ [1.0, 0, 0])  # roll rate about the nose
    assert log.gyro[0] == pytest.approx([0.0, 1.0, 0.0])
    assert log.accel[0] == pytest.approx([0.0, 0.0, -9.81 / 9.80665])
    assert log.extra["extra"] == pytest.approx([5.0, 6.0])


def test_detect_columns_names_groups() -> None:
    found = detect_columns(
        [
            "Time (s)",
            "Gyroscope X (deg/s)",
            "Gyroscope Y (deg/s)",
            "Gyroscope Z (deg/s)",
            "Accelerometer X (g)",
            "Accelerometer Y (g)",
            "Accelerometer Z (g)",
        ]
    )
    assert found["t"] == "Time (s)" and found["gyro_unit"] == "deg/s" and found["_layout"] == "x-io"


# ---------------------------------------------------------------- bad input


def test_unrecognised_columns_list_them_and_suggest_mapping() -> None:
    data = _csv("when,alpha,beta,gamma", ["0,1,2,3", "1,1,2,3"])
    with pytest.raises(UnknownFormatError) as err:
        read_log(data, filename="mystery.csv")
    assert "'alpha'" in str(err.value) and "mapping" in str(err.value)


def test_partial_mapping_error_lists_columns() -> None:
    data = _csv("when,alpha,beta,gamma", ["0,1,2,3", "1,1,2,3"])
    with pytest.raises(UnknownFormatError, match="gyro / accel.*'alpha'.*mapping"):
        generic_csv.read(data, mapping={"t": "when"})


@pytest.mark.parametrize(
    ("mapping", "match"),
    [
        ({"gyros": ["a"]}, "unknown mapping key.*'gyros'"),
        ({"gyro": ["gx", "gy", "nope"]}, "'gyro'.*column 'nope'"),
        ({"gyro": ["gx", "gy"]}, "'gyro' must be a list of three"),
        ({"gyro_unit": "rpm"}, "'gyro_unit'.*'rpm'"),
        ({"t_unit": "min"}, "'t_unit'"),
        ({"frame": "xyz"}, "'frame'.*unknown frame"),
    ],
)
def test_mapping_errors_name_the_key(mapping: dict, match: str) -> None:
    data = _csv("t,gx,gy,gz,ax,ay,az", ["0,0,0,0,0,0,-1", "1,0,0,0,0,0,-1"])
    with pytest.raises(LogFormatError, match=match) as err:
        generic_csv.read(data, mapping=mapping)
    if "nope" in match:
        assert err.value.column == "nope"


def test_nan_cell_names_line_and_column() -> None:
    data = _csv(
        "time,gyro_x,gyro_y,gyro_z,acc_x,acc_y,acc_z",
        ["0,0,0,0,0,0,-1", "1,0,,0,0,0,-1", "2,0,0,0,0,0,-1"],
    )
    with pytest.raises(LogFormatError) as err:
        read_log(data, filename="a.csv")
    assert (err.value.line, err.value.column) == (3, "gyro_y")
    assert "line 3" in str(err.value) and "missing value" in str(err.value)


def test_text_cell_and_inf_name_line_and_column() -> None:
    data = _csv(
        "time,gyro_x,gyro_y,gyro_z,acc_x,acc_y,acc_z", ["0,0,0,0,0,0,-1", "1,0,0,0,abc,0,-1"]
    )
    with pytest.raises(LogFormatError, match="not a number") as err:
        read_log(data, filename="a.csv")
    assert (err.value.line, err.value.column) == (3, "acc_x")
    data = _csv(
        "time,gyro_x,gyro_y,gyro_z,acc_x,acc_y,acc_z", ["0,0,0,0,0,0,-1", "1,inf,0,0,0,0,-1"]
    )
    with pytest.raises(LogFormatError, match="not finite") as err:
        read_log(data, filename="a.csv")
    assert (err.value.line, err.value.column) == (3, "gyro_x")


@pytest.mark.parametrize(("t2", "kind"), [("0.01", "duplicate"), ("0.005", "decreasing")])
def test_non_monotonic_time_names_line(t2: str, kind: str) -> None:
    rows = ["0,0,0,0,0,0,-1", "0.01,0,0,0,0,0,-1", f"{t2},0,0,0,0,0,-1"]
    data = b"# note\n\n" + _csv("time,gyro_x,gyro_y,gyro_z,acc_x,acc_y,acc_z", rows)
    with pytest.raises(LogFormatError, match=kind) as err:
        read_log(data, filename="a.csv")
    assert (err.value.line, err.value.column) == (6, "t")


def test_ragged_row_and_binary_and_empty() -> None:
    data = _csv(
        "time,gyro_x,gyro_y,gyro_z,acc_x,acc_y,acc_z", ["0,0,0,0,0,0,-1", "1,0,0,0,0,0,-1,9"]
    )
    with pytest.raises(LogFormatError, match="fields") as err:
        read_log(data, filename="a.csv")
    assert err.value.line == 3
    with pytest.raises(LogFormatError, match="UTF-8|binary"):
        generic_csv.read(b"time,gx\n\xff\xfe\x00")
    with pytest.raises(LogFormatError, match="empty"):
        generic_csv.read(b"  \n")
    with pytest.raises(LogFormatError, match="no data rows"):
        read_log(b"time,gyro_x,gyro_y,gyro_z,acc_x,acc_y,acc_z\n", filename="a.csv")


def test_cut_short_last_line_is_dropped_with_warning() -> None:
    data = _csv("time,gyro_x,gyro_y,gyro_z,acc_x,acc_y,acc_z", ["0,0,0,0,0,0,-1", "1,0,0,0,0,0,-1"])
    log = read_log(data + b"2,0,0", filename="cut.csv")
    assert log.n_samples == 2 and any("cut short" in w for w in log.warnings)
