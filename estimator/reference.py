"""A readable per-sample Python DCM: the oracle the numba kernel is tested against.

It follows DESIGN.md step by step with numpy vectors and matrices, and is far too slow for
real logs (a few thousand samples/s). Only tests and curious readers use it.
"""

from __future__ import annotations

import math

import numpy as np
import numpy.typing as npt

from estimator.frames import exp_so3, skew
from estimator.params import DcmParams
from estimator.setup import OUT_NAMES

FloatArray = npt.NDArray[np.float64]
DEG = math.pi / 180.0
NORTH_REF = np.array([0.0, 1.0])  # north in earth (West, North) axes


def rotate(R: FloatArray, theta: FloatArray, update: str) -> FloatArray:
    """Step 3: R <- R(I + [θ]×) (linear / tan boost) or R exp([θ]×) (exact)."""
    if update == "exact":
        return R @ exp_so3(theta)
    if update == "tan_boost":
        theta = theta * (1.0 + theta @ theta / 3.0)
    return R @ (np.eye(3) + skew(theta))


def renormalize(R: FloatArray) -> FloatArray:
    """Step 4 (paper eq. 18-21): share the X·Y error, Z = X × Y, Taylor-normalize each row."""
    X, Y = R[0], R[1]
    e = X @ Y
    X, Y = X - e / 2 * Y, Y - e / 2 * X
    Z = np.cross(X, Y)
    return np.stack([r * (3.0 - r @ r) / 2.0 for r in (X, Y, Z)])


def lagged_attitude(history: list[tuple[float, FloatArray]], tau: float) -> FloatArray:
    """The attitude at time ``tau``, linearly interpolated between stored ones."""
    for (t_lo, R_lo), (t_hi, R_hi) in zip(history[-2::-1], history[::-1], strict=False):
        if t_lo <= tau:
            w = min((tau - t_lo) / (t_hi - t_lo), 1.0) if t_hi > t_lo else 1.0
            return R_lo + w * (R_hi - R_lo)
    return history[0][1]


def boost_factor(spin: float, p: DcmParams) -> float:
    """Step 7's f: 1 below boost_lo, spin/boost_lo up to boost_hi, then boost_hi/boost_lo."""
    if not p.gain_boost or spin <= p.boost_lo_dps * DEG:
        return 1.0
    return min(spin, p.boost_hi_dps * DEG) / (p.boost_lo_dps * DEG)


def run_reference(
    t: FloatArray, gyro: FloatArray, accel: FloatArray, mag: FloatArray | None,
    p: DcmParams, R0: FloatArray,
) -> dict[str, FloatArray]:  # fmt: skip
    """Replay the samples; return series named as ``setup.OUT_NAMES``."""
    R = np.array(R0, dtype=np.float64)
    w_i, w_p, gain, e_yaw = np.zeros(3), np.zeros(3), np.ones(3), np.zeros(3)
    history: list[tuple[float, FloatArray]] = []
    rows = []
    for k in range(t.shape[0]):
        dt = t[k] - t[k - 1] if k else 0.0
        spin = float(np.linalg.norm(gyro[k]))  # 1.
        omega = gain * gyro[k] + w_i + w_p  # 2.
        R = renormalize(rotate(R, omega * dt, p.update))  # 3., 4.
        history = (history + [(float(t[k]), R.copy())])[-4096:]
        e_rp = np.cross(-accel[k], R[2])  # 5.
        if mag is not None and np.isfinite(mag[k]).all():  # 6.
            R_m = lagged_attitude(history, t[k] - p.mag_latency_s) if p.mag_latency_comp else R
            b = (R_m @ mag[k])[:2]
            if np.linalg.norm(b) > 0:
                b = b / np.linalg.norm(b)
                e_yaw = (b[0] * NORTH_REF[1] - b[1] * NORTH_REF[0]) * R[2]
        f = boost_factor(spin, p)  # 7.
        w_p = f * (p.kp_rp * e_rp + p.kp_yaw * e_yaw)
        if not (p.dizzy_proof and spin >= p.spin_cutoff_dps * DEG):
            w_i = w_i + dt * (p.ki_rp * e_rp + p.ki_yaw * e_yaw)
        if p.autocal and spin > p.autocal_min_dps * DEG:  # 8.
            n = gyro[k] / spin
            gain = np.clip(
                gain + dt / p.autocal_tau_s * n * w_p / spin, 1 - p.gain_clamp, 1 + p.gain_clamp
            )
        rows.append(np.concatenate([R.reshape(9), w_i, w_p, gain, [spin / DEG, f], e_rp, e_yaw]))
    block = np.array(rows).T
    return {name: block[i] for i, name in enumerate(OUT_NAMES)}
