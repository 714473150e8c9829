"""The note's predictions (DESIGN.md, "What the note predicts"), held on simulated logs.

Noise-free scenario variants isolate each mechanism; tolerances are the issue's.
"""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest

from estimator import theory
from estimator.metrics import spin_end
from estimator.presets import PRESETS
from estimator.run import run_variant
from estimator.scenarios import simulate

QUIET = {"gyro_noise_dps": 0.0, "accel_noise_g": 0.0, "mag_noise": 0.0}
DEG = math.pi / 180.0


def window(log, t0: float, t1: float) -> np.ndarray:
    return (log.t > t0) & (log.t < t1)


@pytest.mark.parametrize("rpm", [0.5, 1.0, 2.0, 33.3, 78.0])
@pytest.mark.parametrize("update", ["exact", "linear"])
def test_steady_roll_pitch_offset_eq_2_3(rpm: float, update: str) -> None:
    """R∞ = tilt·|ω_z|/√(Kp² + ω_z²) within 2 %, proportional feedback only; at 0.5 RPM R∞ is
    a third of the tilt. Components follow the DESIGN.md update's own sign convention."""
    log = simulate("dizzy_spin", overrides={**QUIET, "mag": False, "rpm": rpm, "spin_s": 80,
                                            "rest_before_s": 2, "rest_after_s": 5})  # fmt: skip
    params = replace(PRESETS["baseline"], ki_rp=0.0, ki_yaw=0.0, update=update)
    series = run_variant(log, params).series
    sel = window(log, 62, 80)
    gx, gy, gz = log.gyro[sel].mean(axis=0)
    tilt = math.hypot(gx, gy) / abs(gz)
    X, Y = series["r6"][sel].mean(), series["r7"][sel].mean()
    predicted = theory.steady_tilt_radius(params.kp_rp, tilt, gz)
    assert math.hypot(X, Y) == pytest.approx(predicted, rel=0.02)
    px, py = theory.steady_tilt_offset(params.kp_rp, gx, gy, gz)
    assert (X, Y) == pytest.approx((px, py), abs=0.02 * predicted)
    if rpm == 0.5:
        assert predicted < 0.4 * tilt


def test_integrator_precession_rate() -> None:
    """With the integrators on at 78 RPM, (ω_I + gyro error) precesses at K_I/ω_z (within 5 %)."""
    log = simulate("dizzy_spin", overrides={**QUIET, "mag": False, "rest_after_s": 10})
    params = replace(PRESETS["baseline"], update="exact")
    series = run_variant(log, params).series
    sel = window(log, 40, 600)
    u = np.stack([series["wI_x"][sel], series["wI_y"][sel]], -1) + log.gyro[sel][:, :2]
    angle = np.unwrap(np.arctan2(u[:, 1], u[:, 0]))
    rate = abs(np.polyfit(log.t[sel], angle, 1)[0])
    omega_z = log.gyro[sel][:, 2].mean()
    assert rate == pytest.approx(params.ki_rp / abs(omega_z), rel=0.05)
    assert rate == pytest.approx(
        theory.integrator_precession_rate(params.ki_rp, params.kp_rp, omega_z), rel=0.01
    )


def test_dizzy_after_the_spin_stops(dizzy_spin_log) -> None:
    """The note's headline: baseline gets dizzy (> 10° tilt error) after 10 min at 78 RPM, the
    dizzy-proof integrators keep it under 2°."""
    spin_dps = np.degrees(np.linalg.norm(dizzy_spin_log.gyro, axis=1))
    stop, _ = spin_end(dizzy_spin_log.t, spin_dps)
    assert dizzy_spin_log.t[stop] == pytest.approx(612.0, abs=1.0)  # 10 s rest, 600 s spin, ramps
    after = dizzy_spin_log.t >= dizzy_spin_log.t[stop]
    tilt = {
        n: run_variant(dizzy_spin_log, PRESETS[n]).series["tilt_err_deg"][after]
        for n in ("baseline", "dizzy_proof")
    }
    assert np.nanmax(tilt["baseline"]) > 10.0
    assert np.nanmax(tilt["dizzy_proof"]) < 2.0


@pytest.fixture(scope="module")
def dizzy_spin_log():
    return simulate("dizzy_spin")


@pytest.fixture(scope="module")
def dive_log():
    return simulate("spinning_dive", overrides=QUIET)


def test_spinning_dive_boosted_heading_error(dive_log) -> None:
    """5 % yaw gain error at 500 °/s, Kp_yaw = 0.15, ×10 boost, exact update: asin(ω_err/(10 Kp))."""
    params = replace(PRESETS["boosted"], kp_yaw=0.15, update="exact")
    heading = run_variant(dive_log, params).series["heading_err_deg"][window(dive_log, 40, 70)]
    predicted = math.degrees(theory.yaw_steady_error(0.05, 500 * DEG, 0.15, boost=10.0))
    assert predicted == pytest.approx(16.9, abs=0.1)  # the note's "≈ 16.7°" is ω_err/(10 Kp)
    assert abs(heading.mean()) == pytest.approx(predicted, abs=0.3)
    assert heading.std() < 0.2


def test_spinning_dive_linear_update_cancels_part_of_the_gain_error(dive_log) -> None:
    """The linear update under-rotates (atan θ), which cancels part of a +5 % gain error."""
    params = replace(PRESETS["boosted"], kp_yaw=0.15)
    heading = run_variant(dive_log, params).series["heading_err_deg"][window(dive_log, 40, 70)]
    omega_err = theory.linear_update_rate_error(500 * DEG, 0.05, 1 / 40)
    predicted = math.degrees(math.asin(omega_err / (10 * 0.15)))
    assert abs(heading.mean()) == pytest.approx(predicted, rel=0.03)
    assert abs(heading.mean()) < 16.9 - 4.0


def test_spinning_dive_without_boost_loses_lock(dive_log) -> None:
    """ω_err (0.44 rad/s) > Kp_yaw (0.15): no equilibrium, the heading error runs round."""
    assert theory.yaw_steady_error(0.05, 500 * DEG, 0.15) is None
    params = replace(PRESETS["boosted"], kp_yaw=0.15, update="exact", gain_boost=False)
    heading = run_variant(dive_log, params).series["heading_err_deg"][window(dive_log, 40, 70)]
    assert heading.min() < -170 and heading.max() > 170


@pytest.mark.parametrize("rpm", [33.3, 78.0])
def test_tan_boost_stops_the_gain_drift(rpm: float) -> None:
    """Without tan boost, autocal raises the yaw gain by ≈ θ²/3 to make up for the linear
    update; with it the gain stays within 0.1 %."""
    log = simulate(
        "dizzy_spin",
        overrides={**QUIET, "tilt_deg": 0, "rpm": rpm, "spin_s": 200, "rest_after_s": 5},
    )
    sel = window(log, 150, 205)
    theta = rpm * 6 * DEG / 40
    drift = {
        n: run_variant(log, PRESETS[n]).series["gain_z"][sel].mean() - 1
        for n in ("autocal", "tan_boost")
    }
    assert drift["autocal"] == pytest.approx(theta**2 / 3, rel=0.05)
    assert abs(drift["tan_boost"]) < 0.001


def test_tan_boost_size_at_500_dps() -> None:
    theta = 500 * DEG / 40
    assert theory.tan_boost_factor(theta) - 1 == pytest.approx(0.0159, abs=0.0005)
    assert 0.015 <= math.tan(theta) / theta - 1 <= 0.0165


def test_mag_latency_lag_and_compensation() -> None:
    """Uncompensated 0.085 s latency at 78 RPM: heading lags by ω·latency; `full` lines up."""
    log = simulate("strobe", overrides=QUIET)
    sel = window(log, 36.5, 39.6)  # the last 4 of the 10 fast revolutions
    spin = log.gyro[sel][:, 2].mean()
    lag = math.degrees(theory.mag_latency_lag(abs(spin), 0.085))
    assert lag == pytest.approx(39.8, abs=0.2)
    plain = replace(PRESETS["boosted"], update="exact")  # no autocal: the mechanism alone
    uncompensated = run_variant(log, plain).series["heading_err_deg"][sel]
    compensated = run_variant(log, replace(plain, mag_latency_comp=True)).series["heading_err_deg"][
        sel
    ]
    assert -uncompensated.mean() == pytest.approx(lag, rel=0.01)  # negative: the estimate lags
    assert np.abs(compensated).max() < 1.0
    # The presets: autocal learns a little from the lag transient (a few degrees more), `full` lines up.
    assert -run_variant(log, PRESETS["tan_boost"]).series["heading_err_deg"][
        sel
    ].mean() == pytest.approx(lag, rel=0.1)
    assert np.abs(run_variant(log, PRESETS["full"]).series["heading_err_deg"][sel]).max() < 1.0


def test_mag_latency_lag_at_500_dps() -> None:
    assert math.degrees(theory.mag_latency_lag(500 * DEG, 0.085)) == pytest.approx(42.5)


@pytest.mark.parametrize("latency_s", [0.0625, 0.085, 0.2])
def test_latency_compensation_interpolates_any_latency(latency_s: float) -> None:
    """Sub-sample latencies (0.0625 s = 2.5 samples at 40 Hz), irregular sample times and
    4 Hz magnetometer rows: compensation still lines the heading up."""
    log = simulate("strobe", overrides={**QUIET, "mag_latency_s": latency_s, "jitter_s": 0.004})
    assert np.ptp(np.diff(log.t)) > 0.01  # really irregular
    sel = window(log, 36.5, 39.6)
    plain = replace(PRESETS["boosted"], update="exact", mag_latency_s=latency_s)
    lagging = run_variant(log, plain).series["heading_err_deg"][sel]
    aligned = run_variant(log, replace(plain, mag_latency_comp=True)).series["heading_err_deg"][sel]
    spin = abs(log.gyro[sel][:, 2].mean())
    assert -lagging.mean() == pytest.approx(math.degrees(spin * latency_s), rel=0.03)
    assert np.abs(aligned).max() < 1.0
