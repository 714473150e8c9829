"""NumPy .npz archives (VQF's test-data layout): real file, frames as BROAD, errors."""

from __future__ import annotations

import io

import numpy as np
import pytest
from importer_checks import real_file

from estimator.errors import LogFormatError
from estimator.importers import broad, detect_format, npz, read_log


def archive(**arrays: object) -> bytes:
    buf = io.BytesIO()
    np.savez(buf, **arrays)
    return buf.getvalue()


def test_vqf_test_data_reads_level_at_rest_with_held_mag_readings() -> None:
    path = real_file("vqf", "imu_data.npz")
    assert detect_format(path.read_bytes()[:4096], path.name) == "npz"
    assert detect_format(path.read_bytes()[:4096]) == "npz"  # by sniffing alone
    log = read_log(path)
    assert log.n_samples == 13500 and log.rate_hz == pytest.approx(285.714, rel=1e-4)
    assert log.replayable and log.mag is not None
    # the first second is at rest, level: specific force (0, 0, -1) g in udb
    rest = log.accel[: int(log.rate_hz)]
    np.testing.assert_allclose(rest.mean(axis=0), [0.0, 0.0, -1.0], atol=0.02)
    held = np.isnan(log.mag[:, 0])
    assert 0.2 < held.mean() < 0.4 and "held samples" in log.warnings[0]


def test_frames_are_broads() -> None:
    """The same raw arrays give the same body-frame log through both readers (BROAD's frame
    conversion is checked against optical truth in test_broad)."""
    rng = np.random.default_rng(0)
    gyr, acc, mag = (rng.normal(size=(50, 3)) for _ in range(3))
    log = npz.read(archive(gyr=gyr, acc=acc, mag=mag, sampling_rate=100.0))
    np.testing.assert_allclose(log.gyro, gyr @ broad.C_UDB_IMU.T)
    np.testing.assert_allclose(log.accel, acc / broad.G0 @ broad.C_UDB_IMU.T)
    np.testing.assert_allclose(log.mag, mag @ broad.C_UDB_IMU.T)
    np.testing.assert_allclose(log.t, np.arange(50) / 100.0)


def test_a_turn_about_the_imu_up_axis_is_a_turn_about_udb_down() -> None:
    """+90 deg/s about IMU z (up, counter-clockwise from above) is -90 deg/s about udb z (down)."""
    n = 10
    gyr = np.tile([0.0, 0.0, np.radians(90.0)], (n, 1))
    acc = np.tile([0.0, 0.0, 9.80665], (n, 1))
    log = npz.read(archive(gyr=gyr, acc=acc, t=np.arange(n) * 0.01))
    np.testing.assert_allclose(log.gyro[0], [0.0, 0.0, -np.radians(90.0)])
    np.testing.assert_allclose(log.accel[0], [0.0, 0.0, -1.0])


@pytest.mark.parametrize(
    ("arrays", "fragment", "column"),
    [
        ({"acc": np.zeros((5, 3)), "sampling_rate": 10.0}, "'gyr' (gyro) is missing", "gyr"),
        ({"gyr": np.zeros((5, 2)), "acc": np.zeros((5, 3)), "Ts": 0.1}, "shape (5, 2)", "gyr"),
        ({"gyr": np.zeros((5, 3)), "acc": np.zeros((4, 3)), "Ts": 0.1}, "shape (4, 3)", "acc"),
        ({"gyr": np.zeros((5, 3)), "acc": np.zeros((5, 3))}, "no time base", None),
        ({"gyr": np.zeros((5, 3)), "acc": np.zeros((5, 3)), "Ts": -1.0}, "positive", "Ts"),
        (
            {"gyr": np.full((5, 3), np.nan), "acc": np.zeros((5, 3)), "Ts": 0.1},
            "sample 0 is not finite",
            "gyr",
        ),
        (
            {"gyr": np.zeros((3, 3)), "acc": np.zeros((3, 3)), "t": np.array([0.0, 0.2, 0.1])},
            "sample 2",
            "t",
        ),
    ],
)
def test_errors_name_the_array(arrays: dict, fragment: str, column: str | None) -> None:
    with pytest.raises(LogFormatError) as info:
        npz.read(archive(**arrays))
    assert fragment in str(info.value) and info.value.column == column


def test_object_arrays_are_refused_without_unpickling() -> None:
    data = archive(gyr=np.array([{"evil": 1}], dtype=object), acc=np.zeros((1, 3)), Ts=0.1)
    with pytest.raises(LogFormatError, match="pickle|not numeric"):
        npz.read(data)


def test_junk_and_truncation() -> None:
    good = archive(gyr=np.zeros((5, 3)), acc=np.zeros((5, 3)), Ts=0.1)
    with pytest.raises(LogFormatError, match="unreadable"):
        npz.read(good[: len(good) // 2])
    with pytest.raises(LogFormatError, match="empty"):
        npz.read(b"")
