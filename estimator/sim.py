"""Truth simulator: a turntable rig carrying the board, and the board's sensor model.

The rig (DESIGN.md, "Simulator") is a record-player turntable:

* the platter spins at a programmable rate (RPM; positive = clockwise seen from above, as a
  record player, which is a positive rotation about the earth Down axis);
* the turntable's axis is tilted from vertical by a (possibly time-varying) angle about the
  base's x axis (the hinge; West when the base is not turned);
* the whole turntable may be turned about the vertical (earth Down);
* the board sits on the platter with a mounting attitude and, optionally, off centre at a
  radius along the platter's x axis.

So, with ``Rz``/``Rx`` right-handed rotations about z/x (frames.py),

    R_earth_body(t) = Rz(yaw(t)) · Rx(tilt(t)) · Rz(spin(t)) · R_platter_body

Every channel (spin rate, tilt, yaw) is a piecewise-linear function of time built from a list
of :class:`Step` s, so the whole timeline of a scenario is one short list.

Sensors are derived from the *sampled* truth so that a perfect integrator reproduces it:
``gyro_k = log_so3(R_{k-1}ᵀ R_k) / dt_k`` (the average body rate over the interval ending at
sample k; ``gyro_0 = gyro_1``), i.e. the exact update ``R_k = R_{k-1} exp([gyro_k dt_k]×)``.
The sensor model then adds the power-up misalignment of the gyro triad, per-axis gain errors
and biases, white noise and quantization. The accelerometer reads the specific force
``f_body = Rᵀ (a_earth − g_earth)`` in g (``g_earth = (0, 0, +1)``, Down), with the
centripetal/tangential acceleration of an off-centre board from a numerical second
derivative of its position. The magnetometer sees a fixed earth field in body axes at its
own update rate (NaN rows between readings), each reading reporting the attitude of
``t − latency``.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
import numpy.typing as npt

from estimator.errors import ParamError
from estimator.frames import exp_so3, from_euler_deg, log_so3, rot_x, rot_z
from estimator.log import ImuLog

FloatArray = npt.NDArray[np.float64]

G0_M_S2 = 9.80665
"""Standard gravity, m/s² per g."""
G_EARTH = np.array([0.0, 0.0, 1.0])
"""Gravity in the earth frame (W, N, D), in g: straight down."""
RPM_TO_RAD_S = 2.0 * math.pi / 60.0
ACCEL_STEP_S = 1e-3
"""Half-width of the central difference that turns position into acceleration, s."""
MAX_STEP_RAD = 0.9 * math.pi
"""Largest rotation allowed between two samples (log_so3 aliases at π)."""


@dataclass(frozen=True)
class Profile:
    """A piecewise-linear function of time, held constant outside its knots.

    Attributes:
        times: (K,) knot times, s, non-decreasing (a repeated time is a step).
        values: (K,) values at the knots, in the channel's unit (RPM, degrees...).
    """

    times: tuple[float, ...]
    values: tuple[float, ...]

    def value(self, t: FloatArray) -> FloatArray:
        """Value at times ``t`` (any shape, s)."""
        return np.interp(t, self.times, self.values)

    def integral(self, t: FloatArray) -> FloatArray:
        """Exact integral from ``times[0]`` to ``t`` (any shape, s); unit × s.

        Before the first knot the first value is extrapolated, after the last the last one.
        """
        T = np.asarray(self.times, dtype=np.float64)
        V = np.asarray(self.values, dtype=np.float64)
        t = np.asarray(t, dtype=np.float64)
        if T.size == 1:
            return V[0] * (t - T[0])
        dT = np.diff(T)
        slope = np.divide(np.diff(V), dT, out=np.zeros_like(dT), where=dT > 0)
        cum = np.concatenate([[0.0], np.cumsum(0.5 * (V[:-1] + V[1:]) * dT)])
        i = np.clip(np.searchsorted(T, t, side="right") - 1, 0, T.size - 2)
        u = np.clip(t - T[i], 0.0, dT[i])
        inside = cum[i] + V[i] * u + 0.5 * slope[i] * u**2
        before = V[0] * np.minimum(t - T[0], 0.0)
        after = V[-1] * np.maximum(t - T[-1], 0.0)
        return inside + before + after


@dataclass(frozen=True)
class Step:
    """One step of a rig timeline: every given channel ramps linearly to its target.

    A channel left at ``None`` holds its value, so a hold is a step with no targets and a
    ramp is a step whose target differs from the current value.

    Attributes:
        label: what happens ("rest", "spin-up", "spin 78 RPM"...), for logs and plots.
        duration_s: length of the step, s (>= 0; 0 makes an instantaneous step).
        rpm: platter rate at the end of the step, RPM (+ = clockwise seen from above).
        tilt_deg: turntable axis tilt from vertical at the end of the step, degrees.
        yaw_deg: turn of the whole turntable about the vertical at the end of the step, deg.
    """

    label: str
    duration_s: float
    rpm: float | None = None
    tilt_deg: float | None = None
    yaw_deg: float | None = None


def steps_to_profiles(
    steps: Sequence[Step], start: dict[str, float] | None = None
) -> dict[str, Profile]:
    """Turn a timeline into one :class:`Profile` per channel (``rpm``, ``tilt_deg``, ``yaw_deg``).

    Args:
        steps: the timeline, starting at t = 0.
        start: value of a channel at t = 0 (every channel not named starts at 0).

    Raises:
        ValueError: for a negative duration.
    """
    channels = ("rpm", "tilt_deg", "yaw_deg")
    times = [0.0]
    values: dict[str, list[float]] = {c: [float((start or {}).get(c, 0.0))] for c in channels}
    for step in steps:
        if not step.duration_s >= 0.0:
            raise ValueError(f"step {step.label!r}: duration must be >= 0, got {step.duration_s}")
        times.append(times[-1] + step.duration_s)
        for c in channels:
            target = getattr(step, c)
            values[c].append(values[c][-1] if target is None else float(target))
    return {c: Profile(tuple(times), tuple(values[c])) for c in channels}


def step_spans(steps: Sequence[Step]) -> list[tuple[str, float, float]]:
    """(label, start s, end s) of every step, in order."""
    spans = []
    t = 0.0
    for step in steps:
        spans.append((step.label, t, t + step.duration_s))
        t += step.duration_s
    return spans


@dataclass(frozen=True)
class Rig:
    """The turntable rig: attitude and position of the board as functions of time.

    Attributes:
        spin_rpm: platter rate, RPM, + = clockwise seen from above.
        tilt_deg: turntable axis tilt from vertical, degrees, about the base's x axis.
        yaw_deg: turn of the whole turntable about the vertical (earth Down), degrees.
        mount_deg: (roll, pitch, heading) of the board on the platter, degrees, as
            ``frames.from_euler_deg`` (the platter frame plays the role of earth).
        radius_m: distance of the board from the platter's centre along the platter's x
            axis, m (0 = on the axis).
    """

    spin_rpm: Profile
    tilt_deg: Profile
    yaw_deg: Profile
    mount_deg: tuple[float, float, float] = (0.0, 0.0, 0.0)
    radius_m: float = 0.0

    @classmethod
    def from_steps(
        cls, steps: Sequence[Step], *, start: dict[str, float] | None = None, **kwargs: Any
    ) -> Rig:
        """A rig following the timeline ``steps`` (see :func:`steps_to_profiles`)."""
        p = steps_to_profiles(steps, start)
        return cls(spin_rpm=p["rpm"], tilt_deg=p["tilt_deg"], yaw_deg=p["yaw_deg"], **kwargs)

    def platter_to_earth(self, t: FloatArray) -> FloatArray:
        """R_earth_platter at times ``t`` (N,) s -> (N, 3, 3)."""
        spin = self.spin_rpm.integral(t) * RPM_TO_RAD_S
        spin = np.mod(spin, 2.0 * math.pi)  # keep Rodrigues' argument small after long spins
        tilt = np.radians(self.tilt_deg.value(t))
        yaw = np.radians(self.yaw_deg.value(t))
        return rot_z(yaw) @ rot_x(tilt) @ rot_z(spin)

    def attitude(self, t: FloatArray) -> FloatArray:
        """R_earth_body at times ``t`` (N,) s -> (N, 3, 3), exactly orthonormal."""
        t = np.atleast_1d(np.asarray(t, dtype=np.float64))
        mount = from_euler_deg(*self.mount_deg)
        return self.platter_to_earth(t) @ mount

    def position_m(self, t: FloatArray) -> FloatArray:
        """Board position in earth axes (W, N, D), m, platter centre at the origin. (N, 3)."""
        t = np.atleast_1d(np.asarray(t, dtype=np.float64))
        return self.platter_to_earth(t)[..., :, 0] * self.radius_m

    def accel_earth_g(self, t: FloatArray) -> FloatArray:
        """Kinematic acceleration of the board in earth axes, in g, (N, 3).

        Central second difference of :meth:`position_m` with half-width ``ACCEL_STEP_S``
        (relative error ≈ (ω h)²/12, 6e-6 at 78 RPM). Exactly zero for a board on the axis.
        """
        t = np.atleast_1d(np.asarray(t, dtype=np.float64))
        if self.radius_m == 0.0:
            return np.zeros((t.size, 3))
        h = ACCEL_STEP_S
        p = self.position_m
        return (p(t + h) - 2.0 * p(t) + p(t - h)) / (h * h * G0_M_S2)


@dataclass(frozen=True)
class SensorModel:
    """Sensor errors and rates of the simulated board (all zero/off = perfect sensors).

    Attributes:
        rate_hz: IMU sample rate, Hz (40 on the 2011 UDB4).
        jitter_s: standard deviation of the sample-time jitter, s (clipped to ±0.45/rate_hz).
        misalign_rotvec_rad: (3,) rotation vector of the gyro triad against the body
            (accelerometer) frame, rad: R_body_gyro = exp([v]×). A tilt α about a horizontal
            axis makes a level board spinning at ω_z read ω_x, ω_y of magnitude ≈ ω_z·α.
        gyro_gain_err: (3,) per-axis scale factor error of the gyro, fraction (0.03 = +3 %).
        gyro_bias_rad_s: (3,) per-axis gyro bias, rad/s.
        gyro_noise_rad_s: white-noise standard deviation per gyro sample, rad/s.
        gyro_lsb_rad_s: gyro quantization step, rad/s; ``None`` = not quantized.
        accel_noise_g: white-noise standard deviation per accelerometer sample, g.
        accel_lsb_g: accelerometer quantization step, g; ``None`` = not quantized.
        mag_field_earth: (3,) earth magnetic field (W, N, D), any unit; ``None`` = no
            magnetometer.
        mag_rate_hz: magnetometer update rate, Hz (4 on the UDB4).
        mag_latency_s: a reading at time t reports the field at the attitude of t − latency, s.
        mag_noise: white-noise standard deviation per reading, in the field's unit.
    """

    rate_hz: float = 40.0
    jitter_s: float = 0.0
    misalign_rotvec_rad: tuple[float, float, float] = (0.0, 0.0, 0.0)
    gyro_gain_err: tuple[float, float, float] = (0.0, 0.0, 0.0)
    gyro_bias_rad_s: tuple[float, float, float] = (0.0, 0.0, 0.0)
    gyro_noise_rad_s: float = 0.0
    gyro_lsb_rad_s: float | None = None
    accel_noise_g: float = 0.0
    accel_lsb_g: float | None = None
    mag_field_earth: tuple[float, float, float] | None = (
        0.0,
        math.cos(math.radians(60.0)),
        math.sin(math.radians(60.0)),
    )
    mag_rate_hz: float = 4.0
    mag_latency_s: float = 0.0
    mag_noise: float = 0.0


def time_grid(
    duration_s: float, rate_hz: float, jitter_s: float, rng: np.random.Generator
) -> FloatArray:
    """Sample times 0, 1/rate, ... up to ``duration_s`` (inclusive), with optional jitter.

    Returns:
        (N,) s, strictly increasing, N = round(duration·rate) + 1 >= 2; t[0] = 0.
    """
    n = max(int(round(duration_s * rate_hz)) + 1, 2)
    t = np.arange(n, dtype=np.float64) / rate_hz
    if jitter_s > 0.0:
        limit = 0.45 / rate_hz
        jitter = np.clip(rng.normal(0.0, jitter_s, n), -limit, limit)
        jitter[0] = 0.0
        t = t + jitter
    return t


def body_rates(R_earth_body: FloatArray, t: FloatArray) -> FloatArray:
    """Average body rate over each interval ending at sample k, rad/s, (N, 3).

    ``w_k = log_so3(R_{k-1}ᵀ R_k) / (t_k − t_{k-1})``; ``w_0 = w_1``.

    Args:
        R_earth_body: (N, 3, 3) truth attitude, N >= 2.
        t: (N,) sample times, s.

    The board must turn by less than π between samples (see :func:`check_sampling`).
    """
    delta = np.swapaxes(R_earth_body[:-1], -1, -2) @ R_earth_body[1:]
    w = log_so3(delta) / np.diff(t)[:, None]
    return np.concatenate([w[:1], w])


def check_sampling(rig: Rig, t: FloatArray) -> None:
    """Refuse a time grid too coarse for the rig's motion (a gyro sample would alias).

    The angle turned between two samples is bounded by the sum of the changes of the spin,
    tilt and yaw angles; it must stay below 0.9 π.

    Raises:
        ParamError: (field ``rate_hz``) naming the worst interval.
    """
    spin = rig.spin_rpm.integral(t) * RPM_TO_RAD_S
    tilt, yaw = (np.radians(p.value(t)) for p in (rig.tilt_deg, rig.yaw_deg))
    bound = sum(np.abs(np.diff(angle)) for angle in (spin, tilt, yaw))
    if np.any(bound > MAX_STEP_RAD):
        k = int(np.argmax(bound))
        raise ParamError(
            f"the board turns up to {math.degrees(float(bound[k])):.0f}° between the samples "
            f"at t = {float(t[k]):.3f} s and {float(t[k + 1]):.3f} s (at most "
            f"{math.degrees(MAX_STEP_RAD):.0f}°): raise rate_hz",
            field="rate_hz",
        )


def _quantize(x: FloatArray, lsb: float | None) -> FloatArray:
    return x if lsb is None else np.round(x / lsb) * lsb


def measure_gyro(w_body: FloatArray, sensors: SensorModel, rng: np.random.Generator) -> FloatArray:
    """Gyro readings from true body rates: misalignment, gain, bias, noise, quantization.

    Args:
        w_body: (N, 3) true body rates, rad/s.

    Returns:
        (N, 3) rad/s in the gyro's axes (which the estimator takes for body axes).
    """
    R_body_gyro = exp_so3(np.asarray(sensors.misalign_rotvec_rad, dtype=np.float64))
    w_gyro = w_body @ R_body_gyro  # row-wise R_body_gyroᵀ w
    gain = 1.0 + np.asarray(sensors.gyro_gain_err, dtype=np.float64)
    w_gyro = w_gyro * gain + np.asarray(sensors.gyro_bias_rad_s, dtype=np.float64)
    if sensors.gyro_noise_rad_s > 0.0:
        w_gyro = w_gyro + rng.normal(0.0, sensors.gyro_noise_rad_s, w_gyro.shape)
    return _quantize(w_gyro, sensors.gyro_lsb_rad_s)


def measure_accel(
    R_earth_body: FloatArray,
    accel_earth_g: FloatArray,
    sensors: SensorModel,
    rng: np.random.Generator,
) -> FloatArray:
    """Specific force in body axes, g: ``f = Rᵀ (a − g_earth)`` plus noise and quantization.

    Args:
        R_earth_body: (N, 3, 3) truth attitude.
        accel_earth_g: (N, 3) kinematic acceleration in earth axes, g.

    Returns:
        (N, 3) g; a level board at rest reads (0, 0, −1).
    """
    f_earth = accel_earth_g - G_EARTH
    f_body = np.einsum("nji,nj->ni", R_earth_body, f_earth)
    if sensors.accel_noise_g > 0.0:
        f_body = f_body + rng.normal(0.0, sensors.accel_noise_g, f_body.shape)
    return _quantize(f_body, sensors.accel_lsb_g)


def mag_update_mask(t: FloatArray, mag_rate_hz: float) -> npt.NDArray[np.bool_]:
    """(N,) True at the first sample of each magnetometer period (k/mag_rate_hz), incl. t[0]."""
    period_index = np.floor(t * mag_rate_hz + 1e-9)
    return np.diff(period_index, prepend=-np.inf) > 0


def measure_mag(
    rig: Rig, t: FloatArray, sensors: SensorModel, rng: np.random.Generator
) -> FloatArray:
    """Magnetometer rows: the earth field in body axes at t − latency, NaN between readings.

    The attitude at t − latency is evaluated from the rig itself (exact, rather than
    interpolated between samples).

    Returns:
        (N, 3) in the field's unit; rows of NaN where there is no new reading.
    """
    assert sensors.mag_field_earth is not None
    new = mag_update_mask(t, sensors.mag_rate_hz)
    R_seen = rig.attitude(t[new] - sensors.mag_latency_s)
    m = np.asarray(sensors.mag_field_earth, dtype=np.float64) @ R_seen  # row-wise Rᵀ B
    if sensors.mag_noise > 0.0:
        m = m + rng.normal(0.0, sensors.mag_noise, m.shape)
    out = np.full((t.size, 3), np.nan)
    out[new] = m
    return out


def simulate_rig(
    rig: Rig,
    sensors: SensorModel,
    *,
    duration_s: float,
    seed: int = 0,
    meta: dict[str, Any] | None = None,
) -> ImuLog:
    """Sample the rig and its sensors into a canonical log with truth.

    Random draws, in order: time jitter, gyro noise, accelerometer noise, magnetometer noise,
    all from ``numpy.random.default_rng(seed)``, so a seed fixes the log.

    Args:
        rig: the turntable and its timeline.
        sensors: the board's sensor model.
        duration_s: length of the log, s (the last sample is at ≈ duration_s).
        seed: random seed.
        meta: header metadata for the log.

    Returns:
        ImuLog with t, gyro (rad/s), accel (g), mag (if any) and truth (r0..r8).

    Raises:
        ParamError: (field ``rate_hz``) when the rate is too low for the motion.
    """
    rng = np.random.default_rng(seed)
    t = time_grid(duration_s, sensors.rate_hz, sensors.jitter_s, rng)
    check_sampling(rig, t)
    R_true = rig.attitude(t)
    gyro = measure_gyro(body_rates(R_true, t), sensors, rng)
    accel = measure_accel(R_true, rig.accel_earth_g(t), sensors, rng)
    mag = None if sensors.mag_field_earth is None else measure_mag(rig, t, sensors, rng)
    return ImuLog(
        t=t, gyro=gyro, accel=accel, mag=mag, truth=R_true.reshape(-1, 9), meta=dict(meta or {})
    )
