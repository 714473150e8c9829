"""PX4 ULog importer (pyulog): FRD/NED conversion proven on the pyulog sample logs, bad input."""

from __future__ import annotations

import numpy as np
import pytest
from importer_checks import gravity_angle_deg, gyro_window_errors_deg, real_file, rest_mask

from estimator.errors import LogFormatError, UnknownFormatError
from estimator.frames import C_UDB_FRD, C_WND_NED, euler_deg, quat_wxyz_to_matrix
from estimator.importers import read_log, ulog
from estimator.log import ImuLog


@pytest.fixture(scope="session")
def sample() -> ImuLog:
    return ulog.read(real_file("pyulog", "sample.ulg"))


@pytest.fixture(scope="session")
def small() -> ImuLog:
    return ulog.read(real_file("pyulog", "sample_log_small.ulg"))


def test_known_rotations_frd_ned() -> None:
    # FRD body level, nose East (yaw +90° about NED Down): heading 90°, udb nose = East = -West.
    q = np.array([np.cos(np.pi / 4), 0, 0, np.sin(np.pi / 4)])
    R = C_WND_NED @ quat_wxyz_to_matrix(q) @ C_UDB_FRD.T
    assert euler_deg(R) == pytest.approx([0.0, 0.0, 90.0], abs=1e-9)
    assert R @ np.array([0.0, 1.0, 0.0]) == pytest.approx([-1.0, 0.0, 0.0])
    # right wing down 30° (FRD roll +30° about x forward): MatrixPilot roll = +30°.
    q = np.array([np.cos(np.pi / 12), np.sin(np.pi / 12), 0, 0])
    R = C_WND_NED @ quat_wxyz_to_matrix(q) @ C_UDB_FRD.T
    roll, pitch, heading = euler_deg(R)
    assert (roll, pitch) == pytest.approx((30.0, 0.0), abs=1e-9)
    # identity FRD->NED is udb level, nose North
    assert np.allclose(C_WND_NED @ C_UDB_FRD.T, np.eye(3))


def test_sample_shapes_and_sources(sample: ImuLog) -> None:
    assert sample.meta["format"] == "ulog"
    assert sample.rate_hz == pytest.approx(250, rel=0.02)
    assert sample.meta["mag_source"] == "sensor_combined.magnetometer_ga"
    assert sample.onboard is not None and np.isfinite(sample.onboard).all(axis=1).mean() > 0.99
    new = np.isfinite(sample.mag).all(axis=1)
    assert 0.2 < new.mean() < 0.6  # ~100 Hz readings on a 250 Hz time base, NaN in between
    assert np.array_equal(np.isnan(sample.mag).any(axis=1), np.isnan(sample.mag).all(axis=1))


def test_small_uses_vehicle_magnetometer(small: ImuLog) -> None:
    assert small.meta["mag_source"] == "vehicle_magnetometer"
    assert int(np.isfinite(small.mag[:, 0]).sum()) == pytest.approx(319, abs=3)


def test_stationary_accel_is_minus_one_g_in_udb(small: ImuLog) -> None:
    mean = small.accel.mean(axis=0)
    # measured: (0.017, -0.001, -0.981) g — level within 1°, z down reads -1 g
    assert mean == pytest.approx([0.0, 0.0, -1.0], abs=0.03)
    assert np.degrees(np.arccos(-mean[2] / np.linalg.norm(mean))) < 2.0


@pytest.mark.parametrize("which", ["sample", "small"])
def test_onboard_gravity_agrees_with_accelerometer(
    which: str, request: pytest.FixtureRequest
) -> None:
    log: ImuLog = request.getfixturevalue(which)
    mask = rest_mask(log, log.onboard, max_rate_dps=3.0, max_norm_dev_g=0.03)
    assert mask.sum() > 1000
    angle = gravity_angle_deg(log, log.onboard, mask)
    # measured: median 0.08° (sample.ulg), 0.19° (sample_log_small.ulg)
    assert np.median(angle) < 1.0
    assert np.percentile(angle, 95) < 2.0


def test_integrated_gyro_agrees_with_onboard(sample: ImuLog) -> None:
    n = 125  # 0.5 s windows
    starts = np.arange(0, sample.n_samples - n - 1, n // 2)
    errs, rots = gyro_window_errors_deg(sample, sample.onboard, starts, n)
    moving = rots > 5.0
    assert moving.sum() >= 5
    # measured: 12 moving windows (5-49° turns) agree within 1.8° (median 1.0°)
    assert np.max(errs[moving]) < 3.0
    assert np.median(errs[moving] / rots[moving]) < 0.1


def test_dispatch_by_sniff_without_name() -> None:
    data = real_file("pyulog", "sample_log_small.ulg").read_bytes()
    assert read_log(data).meta["format"] == "ulog"


def test_truncated_ulog_reads_the_readable_part_or_fails_clearly() -> None:
    data = real_file("pyulog", "sample_log_small.ulg").read_bytes()
    cut = data[: len(data) // 2]
    log = read_log(cut, filename="cut.ulg")
    assert 0 < log.n_samples < 1298
    assert np.all(np.diff(log.t) > 0)
    header_only = data[:20]
    with pytest.raises(LogFormatError, match="ULog"):
        read_log(header_only, filename="cut.ulg")


def test_junk_with_ulg_extension() -> None:
    with pytest.raises(LogFormatError, match="not a ULog file"):
        read_log(b"\xff\xfe" * 500, filename="x.ulg")


def test_junk_without_name_is_unknown() -> None:
    with pytest.raises(UnknownFormatError, match="ulog"):
        read_log(b"\xff\xfe\x00\x01" * 500)


def test_ulog_without_sensor_combined(monkeypatch: pytest.MonkeyPatch) -> None:
    data = real_file("pyulog", "sample_log_small.ulg").read_bytes()
    monkeypatch.setattr(ulog, "TOPICS", ["vehicle_attitude"])
    with pytest.raises(LogFormatError, match="sensor_combined") as err:
        ulog.read(data)
    assert err.value.column == "sensor_combined"
