"""BROAD HDF5 importer: frame conversion proven on the real trials, and bad input."""

from __future__ import annotations

from pathlib import Path

import h5py
import numpy as np
import pytest
from importer_checks import gravity_angle_deg, gyro_window_errors_deg, real_file, rest_mask

from estimator.errors import LogFormatError
from estimator.frames import C_UDB_FLU, C_WND_ENU, euler_deg, rot_z
from estimator.importers import broad, read_log
from estimator.importers.generic_csv import body_frame_matrix
from estimator.log import ImuLog

TRIALS = (
    "02_undisturbed_slow_rotation_B",
    "07_undisturbed_fast_rotation_B",
    "30_disturbed_stationary_magnet_C",
)


@pytest.fixture(scope="session")
def trials() -> dict[str, ImuLog]:
    return {name: broad.read(real_file("broad", f"{name}.hdf5")) for name in TRIALS}


def test_imu_axes_are_rfu() -> None:
    assert np.array_equal(broad.C_UDB_IMU, body_frame_matrix("rfu"))
    assert np.linalg.det(broad.C_UDB_IMU) == pytest.approx(1.0)


def test_known_rotation_imu_aligned_with_enu_is_level_nose_north() -> None:
    # IMU x=East, y=North, z=Up: the udb board is level, nose North: R = I.
    assert np.allclose(broad._truth(np.array([[1.0, 0, 0, 0]])).reshape(3, 3), np.eye(3))
    # IMU turned +90° about Up (counter-clockwise from above): nose points West, heading 270°.
    q = np.array([[np.cos(np.pi / 4), 0, 0, np.sin(np.pi / 4)]])
    R = broad._truth(q).reshape(1, 3, 3)
    assert euler_deg(R)[0] == pytest.approx([0.0, 0.0, 270.0], abs=1e-9)
    assert np.allclose(R[0], rot_z(-np.pi / 2))


def test_units_and_shapes(trials: dict[str, ImuLog]) -> None:
    log = trials["07_undisturbed_fast_rotation_B"]
    assert log.meta["rate_hz"] == pytest.approx(285.714, abs=1e-3)
    assert log.rate_hz == pytest.approx(285.714, abs=1e-3)
    assert np.max(np.degrees(np.linalg.norm(log.gyro, axis=1))) == pytest.approx(1454, abs=10)
    assert log.truth is not None and log.score_mask is not None
    assert log.score_mask.mean() == pytest.approx(0.64, abs=0.01)
    assert np.array_equal(log.extra["movement"], log.score_mask.astype(float))
    occluded = np.isnan(log.truth).all(axis=1)
    assert 0 < occluded.sum() < 0.05 * log.n_samples  # NaN rows kept, not dropped
    R = log.truth[~occluded].reshape(-1, 3, 3)
    assert np.allclose(R @ R.transpose(0, 2, 1), np.eye(3), atol=1e-9)
    assert log.mag is not None and np.isnan(log.mag).all(axis=1).any()  # held samples blanked


@pytest.mark.parametrize("name", TRIALS)
def test_level_at_rest_reads_minus_one_g(trials: dict[str, ImuLog], name: str) -> None:
    log = trials[name]
    first = log.accel[:100].mean(axis=0)  # every trial starts lying flat
    assert first == pytest.approx([0.0, 0.0, -1.0], abs=0.03)


@pytest.mark.parametrize("name", TRIALS)
def test_truth_gravity_agrees_with_accelerometer_at_rest(
    trials: dict[str, ImuLog], name: str
) -> None:
    log = trials[name]
    mask = rest_mask(log, log.truth)
    assert mask.sum() > 5000
    angle = gravity_angle_deg(log, log.truth, mask)
    # measured: median 0.37-0.40°, 95th percentile 0.74-0.79° over the three trials
    assert np.median(angle) < 1.0
    assert np.percentile(angle, 95) < 2.0


@pytest.mark.parametrize("name", TRIALS)
def test_integrated_gyro_agrees_with_truth(trials: dict[str, ImuLog], name: str) -> None:
    log = trials[name]
    moving = np.flatnonzero(log.score_mask)[:-300]
    starts = np.random.default_rng(1).choice(moving, 60, replace=False)
    errs, rots = gyro_window_errors_deg(log, log.truth, starts, length=29)  # 0.1 s windows
    assert errs.size > 30
    # measured (0.1 s windows, 60 per trial): median error 0.18° / 1.23° / 0.63° (trials 02 / 07
    # / 30) while the windows turn by a median of 7° / 31° / 35°: 2-4 % of the rotation (gyro
    # scale and optical-sync limits). A wrong axis or sign errs by about the rotation itself.
    assert np.median(errs) < 2.5
    assert np.median(errs / rots) < 0.08


def test_wrong_frame_would_be_caught(trials: dict[str, ImuLog]) -> None:
    """The integration check discriminates: reading the IMU as FLU instead breaks it."""
    log = trials["07_undisturbed_fast_rotation_B"]
    swap = C_UDB_FLU @ broad.C_UDB_IMU.T  # re-express udb data as if the IMU had been FLU
    wrong = ImuLog(t=log.t, gyro=log.gyro @ swap.T, accel=log.accel @ swap.T)
    starts = np.random.default_rng(1).choice(np.flatnonzero(log.score_mask)[:-300], 40)
    errs_ok, _ = gyro_window_errors_deg(log, log.truth, starts, 29)
    errs_bad, _ = gyro_window_errors_deg(wrong, log.truth, starts, 29)
    assert np.median(errs_bad) > 5 * np.median(errs_ok)
    assert C_WND_ENU.shape == (3, 3)


def test_dispatcher_reads_broad_by_extension_and_sniff(tmp_path: Path) -> None:
    src = real_file("broad", f"{TRIALS[0]}.hdf5")
    data = src.read_bytes()
    assert read_log(src).meta["format"] == "broad"
    assert read_log(data).meta["format"] == "broad"  # sniffed, no name


# ---------------------------------------------------------------- bad input


def _write_h5(path: Path, n: int = 50, **overrides: object) -> Path:
    with h5py.File(path, "w") as f:
        f.attrs["sampling_rate"] = overrides.pop("sampling_rate", 100.0)
        sets = {
            "imu_gyr": np.zeros((n, 3)),
            "imu_acc": np.tile([0.0, 0.0, 9.81], (n, 1)),
            "imu_mag": np.ones((n, 3)),
            "opt_quat": np.tile([1.0, 0, 0, 0], (n, 1)),
            "movement": np.ones(n, bool),
        }
        sets.update(overrides)  # type: ignore[arg-type]
        for key, value in sets.items():
            if value is not None:
                f[key] = value
    return path


def test_minimal_file_reads(tmp_path: Path) -> None:
    log = broad.read(_write_h5(tmp_path / "ok.hdf5"))
    assert log.accel[0] == pytest.approx([0, 0, -9.81 / 9.80665])
    assert np.allclose(log.truth[0].reshape(3, 3), np.eye(3))


def test_truncated_hdf5(tmp_path: Path) -> None:
    data = _write_h5(tmp_path / "ok.hdf5", n=2000).read_bytes()
    with pytest.raises(LogFormatError, match="truncated|unreadable"):
        read_log(data[: len(data) // 2], filename="cut.hdf5")


def test_junk_with_hdf5_extension(tmp_path: Path) -> None:
    with pytest.raises(LogFormatError, match="not an HDF5 file"):
        read_log(b"\x01\x02junk" * 100, filename="x.hdf5")


def test_missing_dataset_is_named(tmp_path: Path) -> None:
    path = _write_h5(tmp_path / "m.hdf5", imu_acc=None)
    with pytest.raises(LogFormatError, match="imu_acc") as err:
        read_log(path)
    assert err.value.column == "imu_acc"


def test_wrong_shape_is_named(tmp_path: Path) -> None:
    with pytest.raises(LogFormatError, match="imu_gyr.*shape"):
        read_log(_write_h5(tmp_path / "s.hdf5", imu_gyr=np.zeros((50, 2))))


def test_nan_in_gyro_is_named(tmp_path: Path) -> None:
    gyr = np.zeros((50, 3))
    gyr[7, 1] = np.nan
    with pytest.raises(LogFormatError, match="imu_gyr.*sample 7"):
        read_log(_write_h5(tmp_path / "n.hdf5", imu_gyr=gyr))


def test_bad_sampling_rate(tmp_path: Path) -> None:
    with pytest.raises(LogFormatError, match="sampling_rate"):
        read_log(_write_h5(tmp_path / "r.hdf5", sampling_rate=-5.0))
