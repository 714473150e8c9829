"""The truth simulator: rig kinematics, the sensors derived from it, and the sensor model."""

from __future__ import annotations

import math

import numpy as np
import pytest

from estimator.errors import ParamError
from estimator.frames import exp_so3
from estimator.sim import (
    G0_M_S2,
    RPM_TO_RAD_S,
    Profile,
    Rig,
    SensorModel,
    Step,
    mag_update_mask,
    simulate_rig,
    step_spans,
)

PERFECT = SensorModel(mag_field_earth=(0.0, 0.5, math.sqrt(3) / 2))
"""No errors, no noise, 40 Hz, 4 Hz magnetometer without latency."""

BUSY_STEPS = [
    Step("rest", 1.0),
    Step("spin-up", 2.0, rpm=78.0),
    Step("tilt while spinning", 4.0, tilt_deg=90.0),
    Step("turn about the vertical", 5.0, yaw_deg=-270.0),
    Step("slow down and tilt back", 3.0, rpm=-20.0, tilt_deg=30.0),
    Step("hold", 1.0),
]
"""A timeline exercising every channel at once (spin, tilt, yaw, reversal)."""


def busy_rig(**kwargs: object) -> Rig:
    return Rig.from_steps(BUSY_STEPS, mount_deg=(7.0, -12.0, 33.0), **kwargs)  # type: ignore[arg-type]


def steady_rig(rpm: float = 78.0, duration_s: float = 10.0, **kwargs: object) -> Rig:
    """Spinning at ``rpm`` from t = 0 (no ramp)."""
    return Rig.from_steps(
        [Step("spin", duration_s)],
        start={"rpm": rpm},
        **kwargs,  # type: ignore[arg-type]
    )


def duration(steps: list[Step]) -> float:
    return step_spans(steps)[-1][2]


def test_profile_integral_matches_numeric_integration() -> None:
    p = Profile((0.0, 1.0, 1.0, 3.0, 4.0), (2.0, 2.0, -1.0, 5.0, 5.0))
    t = np.linspace(-1.0, 6.0, 70001)
    trapezoids = 0.5 * (p.value(t[1:]) + p.value(t[:-1])) * np.diff(t)
    numeric = np.concatenate([[0.0], np.cumsum(trapezoids)]) + p.integral(t[:1])
    np.testing.assert_allclose(p.integral(t), numeric, atol=1e-3)
    # 2 g·1 s, a step to −1, a ramp to 5 over 2 s, 5 for 1 s: 2 + 4 + 5.
    assert p.integral(np.array(4.0)) == pytest.approx(11.0)
    assert p.integral(np.array(-1.0)) == pytest.approx(-2.0)
    assert p.integral(np.array(6.0)) == pytest.approx(21.0)


def test_truth_is_orthonormal() -> None:
    log = simulate_rig(busy_rig(), PERFECT, duration_s=duration(BUSY_STEPS))
    R = log.truth.reshape(-1, 3, 3)
    np.testing.assert_allclose(
        R @ np.swapaxes(R, 1, 2), np.broadcast_to(np.eye(3), R.shape), atol=1e-12
    )
    np.testing.assert_allclose(np.linalg.det(R), 1.0, atol=1e-12)


@pytest.mark.parametrize("jitter_s", [0.0, 0.004])
def test_exact_integration_of_the_gyro_reproduces_the_truth(jitter_s: float) -> None:
    sensors = SensorModel(jitter_s=jitter_s, mag_field_earth=None)
    log = simulate_rig(busy_rig(), sensors, duration_s=duration(BUSY_STEPS), seed=3)
    truth = log.truth.reshape(-1, 3, 3)
    dt = np.diff(log.t)
    R = truth[0].copy()
    worst = 0.0
    for k in range(1, log.n_samples):
        R = R @ exp_so3(log.gyro[k] * dt[k - 1])
        worst = max(worst, float(np.abs(R - truth[k]).max()))
    assert worst < 1e-9
    np.testing.assert_array_equal(log.gyro[0], log.gyro[1])


def test_level_board_at_rest_reads_minus_one_g_and_no_rate() -> None:
    rig = Rig.from_steps([Step("rest", 5.0)], radius_m=0.1)
    log = simulate_rig(rig, PERFECT, duration_s=5.0)
    np.testing.assert_allclose(log.accel, np.tile([0.0, 0.0, -1.0], (log.n_samples, 1)), atol=1e-15)
    np.testing.assert_allclose(log.gyro, 0.0, atol=1e-15)
    np.testing.assert_allclose(log.truth, np.tile(np.eye(3).ravel(), (log.n_samples, 1)))


def test_off_centre_board_feels_the_centripetal_acceleration() -> None:
    radius_m, rpm = 0.12, 78.0
    log = simulate_rig(steady_rig(rpm, radius_m=radius_m), PERFECT, duration_s=10.0)
    w = rpm * RPM_TO_RAD_S
    expected_g = w * w * radius_m / G0_M_S2
    # The board sits on the platter's x axis, so the centre is along body −x.
    np.testing.assert_allclose(log.accel[:, 0], -expected_g, rtol=1e-5)  # 0.82 g
    np.testing.assert_allclose(
        log.accel[:, 1:], np.tile([0.0, -1.0], (log.n_samples, 1)), atol=1e-9
    )
    # In earth axes the kinematic part points from the board to the centre.
    R = log.truth.reshape(-1, 3, 3)
    a_earth = np.einsum("nij,nj->ni", R, log.accel) + np.array([0.0, 0.0, 1.0])
    position = steady_rig(rpm, radius_m=radius_m).position_m(log.t)
    np.testing.assert_allclose(a_earth, -position / radius_m * expected_g, atol=1e-5 * expected_g)


def test_spin_up_adds_the_tangential_acceleration() -> None:
    radius_m, ramp_s, rpm = 0.1, 2.0, 60.0
    rig = Rig.from_steps([Step("spin-up", ramp_s, rpm=rpm), Step("hold", 1.0)], radius_m=radius_m)
    log = simulate_rig(rig, PERFECT, duration_s=3.0)
    alpha = rpm * RPM_TO_RAD_S / ramp_s  # rad/s²
    mid = (log.t > 0.2) & (log.t < 1.8)
    # The platter turns clockwise (about +z down): the board is pushed along body +y.
    # (The central difference's error grows as (ω h)²/2 here: 2e-5 at the end of the ramp.)
    np.testing.assert_allclose(log.accel[mid, 1], alpha * radius_m / G0_M_S2, rtol=5e-5)


@pytest.mark.parametrize("azimuth_deg", [0.0, 40.0, 90.0])
def test_misalignment_gives_cross_axis_rates_of_spin_times_tilt(azimuth_deg: float) -> None:
    tilt = math.radians(1.5)
    az = math.radians(azimuth_deg)
    sensors = SensorModel(
        misalign_rotvec_rad=(tilt * math.cos(az), tilt * math.sin(az), 0.0), mag_field_earth=None
    )
    log = simulate_rig(steady_rig(78.0), sensors, duration_s=10.0)
    w = 78.0 * RPM_TO_RAD_S
    np.testing.assert_allclose(np.hypot(log.gyro[:, 0], log.gyro[:, 1]), w * tilt, rtol=1e-3)
    np.testing.assert_allclose(log.gyro[:, 0], -w * tilt * math.sin(az), atol=1e-3 * w * tilt)
    np.testing.assert_allclose(log.gyro[:, 1], w * tilt * math.cos(az), atol=1e-3 * w * tilt)
    np.testing.assert_allclose(log.gyro[:, 2], w * math.cos(tilt), rtol=1e-9)


def test_gain_error_scales_the_yaw_axis_only() -> None:
    sensors = SensorModel(gyro_gain_err=(0.0, 0.0, 0.05), mag_field_earth=None)
    log = simulate_rig(steady_rig(78.0), sensors, duration_s=5.0)
    np.testing.assert_allclose(log.gyro[:, 2], 1.05 * 78.0 * RPM_TO_RAD_S, rtol=1e-9)
    np.testing.assert_allclose(log.gyro[:, :2], 0.0, atol=1e-9)


def test_gain_error_scales_the_roll_axis_only() -> None:
    # Rolled 90° on the platter, the board's x (left wing) axis is the spin axis.
    rig = steady_rig(30.0, mount_deg=(90.0, 0.0, 0.0))
    sensors = SensorModel(gyro_gain_err=(0.02, -0.04, 0.07), mag_field_earth=None)
    log = simulate_rig(rig, sensors, duration_s=5.0)
    w = 30.0 * RPM_TO_RAD_S
    np.testing.assert_allclose(np.abs(log.gyro[:, 0]), 1.02 * w, rtol=1e-9)
    np.testing.assert_allclose(log.gyro[:, 1:], 0.0, atol=1e-9)


def test_bias_adds_to_every_sample() -> None:
    sensors = SensorModel(gyro_bias_rad_s=(0.01, -0.02, 0.03), mag_field_earth=None)
    log = simulate_rig(Rig.from_steps([Step("rest", 2.0)]), sensors, duration_s=2.0)
    np.testing.assert_allclose(log.gyro, np.tile([0.01, -0.02, 0.03], (log.n_samples, 1)))


def test_mag_reading_reports_the_attitude_of_t_minus_latency() -> None:
    latency_s = 0.1  # 4 samples at 40 Hz
    rig = busy_rig()
    sensors = SensorModel(mag_latency_s=latency_s)
    log = simulate_rig(rig, sensors, duration_s=duration(BUSY_STEPS))
    field = np.array(sensors.mag_field_earth)
    R = log.truth.reshape(-1, 3, 3)
    rows = np.flatnonzero(~np.isnan(log.mag[:, 0]))
    rows = rows[rows >= 4]
    np.testing.assert_allclose(
        log.mag[rows], np.einsum("nij,i->nj", R[rows - 4], field), atol=1e-12
    )
    spinning = rows[(log.t[rows] > 3.0) & (log.t[rows] < 7.0)]
    now = np.einsum("nij,i->nj", R[spinning], field)
    assert np.abs(log.mag[spinning] - now).max() > 0.1  # the latency is visible


def test_mag_rows_are_nan_between_updates() -> None:
    log = simulate_rig(busy_rig(), PERFECT, duration_s=duration(BUSY_STEPS))
    has = ~np.isnan(log.mag).any(axis=1)
    assert np.array_equal(np.flatnonzero(has), np.arange(0, log.n_samples, 10))
    assert np.isnan(log.mag[~has]).all()


def test_mag_update_mask_at_an_uneven_rate_ratio() -> None:
    t = np.arange(501) / 50.0  # 10 s at 50 Hz, magnetometer at 4 Hz
    new = mag_update_mask(t, 4.0)
    assert new.sum() == 41
    assert set(np.diff(np.flatnonzero(new))) <= {12, 13}


def test_no_magnetometer() -> None:
    log = simulate_rig(busy_rig(), SensorModel(mag_field_earth=None), duration_s=2.0)
    assert log.mag is None


def test_noise_quantization_and_jitter() -> None:
    lsb = 0.001
    sensors = SensorModel(
        gyro_noise_rad_s=0.01,
        gyro_lsb_rad_s=lsb,
        accel_noise_g=0.01,
        accel_lsb_g=0.004,
        jitter_s=0.003,
    )
    log = simulate_rig(busy_rig(), sensors, duration_s=duration(BUSY_STEPS), seed=5)
    np.testing.assert_allclose(log.gyro / lsb, np.round(log.gyro / lsb), atol=1e-6)
    np.testing.assert_allclose(log.accel / 0.004, np.round(log.accel / 0.004), atol=1e-6)
    step = np.diff(log.t)
    assert (step > 0).all() and step.std() > 1e-3


def test_same_seed_same_log_other_seed_other_noise() -> None:
    sensors = SensorModel(gyro_noise_rad_s=0.01, accel_noise_g=0.01, mag_noise=0.01, jitter_s=0.001)

    def run(seed: int):
        return simulate_rig(busy_rig(), sensors, duration_s=duration(BUSY_STEPS), seed=seed)

    a, b, c = run(1), run(1), run(2)
    for name in ("t", "gyro", "accel", "mag", "truth"):
        np.testing.assert_array_equal(getattr(a, name), getattr(b, name))
    assert not np.array_equal(a.gyro, c.gyro)
    assert not np.array_equal(a.t, c.t)


def test_too_fast_for_the_sample_rate_is_refused() -> None:
    with pytest.raises(ParamError) as info:
        simulate_rig(steady_rig(1000.0), SensorModel(rate_hz=10.0), duration_s=2.0)
    assert info.value.field == "rate_hz"


def test_negative_step_duration_is_refused() -> None:
    with pytest.raises(ValueError, match="duration"):
        Rig.from_steps([Step("oops", -1.0)])
