"""Peers: frame conversion with known rotations, tracking on simulated logs, parameters."""

from __future__ import annotations

import numpy as np
import pytest

from estimator.errors import ParamError
from estimator.frames import euler_deg, from_euler_deg
from estimator.log import ImuLog
from estimator.peers import (
    C_RFU_UDB,
    FusionParams,
    VqfParams,
    held_mag,
    rmat_from_enu_quat,
    rmat_from_nwu_quat,
    run_fusion,
    run_vqf,
)
from estimator.scenarios import simulate

DIP = np.radians(60.0)
FIELD_WND = np.array([0.0, np.cos(DIP), np.sin(DIP)])  # north and down


def static_log(roll: float, pitch: float, heading: float, n: int = 2000) -> ImuLog:
    """A board at rest at the given MatrixPilot Euler angles (degrees), 100 Hz, with truth."""
    R = from_euler_deg(roll, pitch, heading)
    return ImuLog(
        t=np.arange(n) / 100.0,
        gyro=np.zeros((n, 3)),
        accel=np.tile(-R[2, :], (n, 1)),
        mag=np.tile(R.T @ FIELD_WND, (n, 1)),
        truth=np.tile(R.reshape(9), (n, 1)),
    )


RUNNERS = {
    "vqf": lambda log: run_vqf(log),
    "vqf_offline": lambda log: run_vqf(log, offline=True),
    "fusion": lambda log: run_fusion(log),
}


def heading_diff(a: float, b: float) -> float:
    return (a - b + 180.0) % 360.0 - 180.0


@pytest.mark.parametrize("peer", list(RUNNERS))
@pytest.mark.parametrize(
    "euler",
    [(0, 0, 0), (0, 0, 90), (30, 0, 0), (0, 20, 0), (20, -10, 200)],
    ids=["level-north", "nose-east", "roll-30", "pitch-20", "mixed"],
)
def test_known_rotations(peer: str, euler: tuple[float, float, float]) -> None:
    result = RUNNERS[peer](static_log(*euler))
    roll, pitch, heading = euler_deg(result.rmat[-1])
    assert roll == pytest.approx(euler[0], abs=0.2)
    assert pitch == pytest.approx(euler[1], abs=0.2)
    assert heading_diff(heading, euler[2]) == pytest.approx(0.0, abs=0.5)
    assert result.series["tilt_err_deg"][-1] < 0.2


def test_level_nose_north_is_identity() -> None:
    for runner in RUNNERS.values():
        np.testing.assert_allclose(runner(static_log(0, 0, 0)).rmat[-1], np.eye(3), atol=5e-3)


def test_quaternion_conversions() -> None:
    """Identity quaternion: rfu aligned with ENU (nose north) / NWU (nose west)."""
    q = np.array([[1.0, 0, 0, 0]])
    np.testing.assert_allclose(rmat_from_enu_quat(q)[0], np.eye(3), atol=1e-12)
    _, _, heading = euler_deg(rmat_from_nwu_quat(q)[0])
    assert heading == pytest.approx(270.0)  # rfu y (nose) = NWU y = West
    # A quarter turn about ENU Up (counter-clockwise from above) turns the nose to the West.
    c = np.cos(np.pi / 4)
    _, _, heading = euler_deg(rmat_from_enu_quat(np.array([[c, 0, 0, c]]))[0])
    assert heading == pytest.approx(270.0)
    np.testing.assert_allclose(C_RFU_UDB @ C_RFU_UDB, np.eye(3))


@pytest.fixture(scope="module")
def strobe_log() -> ImuLog:
    """Slow revolutions then 78 RPM; the UDB's 4 Hz magnetometer, without latency."""
    return simulate("strobe", overrides={"mag_latency_s": 0.0})


@pytest.fixture(scope="module")
def strobe_log_fast_mag() -> ImuLog:
    """The same with a magnetometer reading at every sample (40 Hz), as the peers expect."""
    return simulate("strobe", overrides={"mag_latency_s": 0.0, "mag_rate_hz": 40.0})


@pytest.mark.parametrize("peer", list(RUNNERS))
def test_peers_track_the_simulated_turntable(peer: str, strobe_log_fast_mag: ImuLog) -> None:
    """Tilt within 2° and heading within 5° after settling, through the 78 RPM spin (Fusion,
    measured: 8.3° at 78 RPM, under 1° at 6 RPM and at rest)."""
    series = RUNNERS[peer](strobe_log_fast_mag).series
    t = strobe_log_fast_mag.t
    settled, slow = t > 10.0, ((t > 12.0) & (t < 31.0)) | (t > 46.0)
    heading = np.abs(series["heading_err_deg"])
    assert np.nanmax(series["tilt_err_deg"][settled]) < 2.0
    assert np.nanmax(heading[slow]) < 2.0
    assert np.nanmax(heading[settled]) < (10.0 if peer == "fusion" else 5.0)


def test_vqf_with_a_slow_magnetometer(strobe_log: ImuLog) -> None:
    """Online VQF takes only the new 4 Hz readings (at their own sample time): it still
    tracks heading within 5°. (Offline VQF and Fusion hold the last reading instead.)"""
    series = run_vqf(strobe_log).series
    settled = strobe_log.t > 10.0
    assert np.nanmax(series["tilt_err_deg"][settled]) < 2.0
    assert np.nanmax(np.abs(series["heading_err_deg"][settled])) < 5.0


def test_vqf_series_and_6d(strobe_log: ImuLog) -> None:
    r9 = run_vqf(strobe_log)
    assert {"bias_x", "bias_y", "bias_z", "rest", "mag_dist", "mag_delta_deg"} <= set(r9.series)
    r6 = run_vqf(strobe_log, VqfParams(use_mag=False))
    assert "mag_dist" not in r6.series
    assert np.nanmax(r6.series["tilt_err_deg"][strobe_log.t > 10]) < 2.0
    for series in (r9.series, r6.series):
        assert all(v.shape == strobe_log.t.shape for v in series.values())


def test_fusion_without_magnetometer(strobe_log: ImuLog) -> None:
    result = run_fusion(strobe_log, FusionParams(use_mag=False))
    assert np.nanmax(result.series["tilt_err_deg"][strobe_log.t > 10]) < 2.0
    assert {"acc_error_deg", "mag_error_deg", "acc_ignored", "mag_ignored"} <= set(result.series)


def test_held_mag() -> None:
    mag = np.full((6, 3), np.nan)
    mag[2] = [1, 2, 3]
    mag[4] = [4, 5, 6]
    held = held_mag(mag, 6)
    assert held is not None
    np.testing.assert_array_equal(held[:, 0], [1, 1, 1, 1, 4, 4])
    assert held_mag(np.full((3, 3), np.nan), 3) is None
    assert held_mag(None, 3) is None


@pytest.mark.parametrize(
    ("cls", "kwargs", "field"),
    [
        (VqfParams, {"tau_acc_s": 0.0}, "tau_acc_s"),
        (VqfParams, {"bias_clip_dps": -1.0}, "bias_clip_dps"),
        (VqfParams, {"use_mag": "yes"}, "use_mag"),
        (FusionParams, {"gain": -0.1}, "gain"),
        (FusionParams, {"rejection_timeout_s": float("nan")}, "rejection_timeout_s"),
    ],
)
def test_bad_peer_params_name_the_field(cls: type, kwargs: dict, field: str) -> None:
    with pytest.raises(ParamError) as info:
        cls(**kwargs)
    assert info.value.field == field and field in str(info.value)


def test_vqf_defaults_are_the_library_defaults() -> None:
    import vqf

    lib = vqf.VQF(0.01).params
    for name, value in VqfParams().library_params().items():
        assert lib[name] == value, name
