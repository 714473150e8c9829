"""The note's closed-form predictions (DESIGN.md, "What the note predicts").

All rates in rad/s, gains in the estimator's real units, angles in radians unless the name
says otherwise. The tests hold the kernel to these on simulated logs.
"""

from __future__ import annotations

import math


def steady_tilt_offset(
    kp: float, omega_x: float, omega_y: float, omega_z: float
) -> tuple[float, float]:
    """(X∞, Y∞): steady rmat[6], rmat[7] of a level board spinning at ``omega_z`` whose gyro
    reports misalignment signals ``omega_x``, ``omega_y`` (proportional feedback only).

    Derived from DESIGN.md's update R <- R(I + [ω dt]×) with ω_P = Kp (g_b × R[2,:]):
    X' = Y ω_z − ω_y − Kp X and Y' = ω_x − X ω_z − Kp Y. The note prints
    X∞ = (Kp ω_y + ω_x ω_z)/(Kp² + ω_z²), Y∞ = (−Kp ω_x + ω_y ω_z)/(Kp² + ω_z²); with this
    update the Kp terms have the opposite sign (the spiral is mirrored), the magnitude is equal.
    """
    d = kp * kp + omega_z * omega_z
    return (omega_x * omega_z - kp * omega_y) / d, (kp * omega_x + omega_y * omega_z) / d


def steady_tilt_radius(kp: float, tilt: float, omega_z: float) -> float:
    """R∞ = tilt·|ω_z| / √(Kp² + ω_z²): the radius the roll-pitch error settles to."""
    return tilt * abs(omega_z) / math.sqrt(kp * kp + omega_z * omega_z)


def spiral_rate(kp: float) -> float:
    """The rate (1/s) at which the roll-pitch trajectory spirals in: Kp."""
    return kp


def integrator_precession_rate(ki: float, kp: float, omega_z: float) -> float:
    """Rate (rad/s) at which (ω_I + gyro error) precesses at high spin: K_I ω_z/(Kp² + ω_z²) ≈ K_I/ω_z."""
    return ki * abs(omega_z) / (kp * kp + omega_z * omega_z)


def yaw_steady_error(
    gain_error: float, spin: float, kp_yaw: float, boost: float = 1.0
) -> float | None:
    """Steady heading error (rad) for a yaw gyro gain error at ``spin`` rad/s: asin(ω_err/(f Kp)).

    ``None`` when ω_err > f·Kp: the feedback (at most f·Kp·1) cannot hold the heading and the
    estimator loses lock. The note's small-angle form is ω_err/(f Kp): 25 °/s / 0.15 ≈ 167°.
    """
    ratio = abs(gain_error * spin) / (boost * kp_yaw)
    return math.asin(ratio) if ratio <= 1.0 else None


def linear_update_rotation_deficit(theta: float) -> float:
    """Fractional under-rotation of the linear update + renormalization: 1 − atan(θ)/θ ≈ θ²/3."""
    return 1.0 - math.atan(theta) / theta if theta else 0.0


def linear_update_rate_error(true_rate: float, gain_error: float, dt: float) -> float:
    """Rate error (rad/s) the feedback must cancel with the ``linear`` update, which rotates by
    atan(θ) for a commanded θ: a gyro reading ``true_rate·(1 + gain_error)`` has to be
    brought to tan(true_rate·dt)/dt, so part of a positive gain error cancels out.
    """
    return (true_rate * (1.0 + gain_error) * dt - math.tan(true_rate * dt)) / dt


def tan_boost_factor(theta: float) -> float:
    """The tan boost's multiplier on θ: 1 + θ²/3 (≈ tan θ / θ)."""
    return 1.0 + theta * theta / 3.0


def mag_latency_lag(spin: float, latency_s: float) -> float:
    """Heading lag (rad) from uncompensated magnetometer latency: ω·latency."""
    return spin * latency_s
