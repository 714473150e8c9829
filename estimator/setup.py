"""From ``DcmParams`` to what the kernel consumes: coefficients, state and output layout.

Kept apart (as in VQF): ``DcmParams`` is what a user tunes; ``DcmCoefficients`` is derived
from it in :func:`setup`; ``DcmState`` is the plain arrays the kernel updates in place, so a
run can stop after sample k and resume from its state with identical results.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from estimator.params import DcmParams

FloatArray = npt.NDArray[np.float64]

DEG = math.pi / 180.0
UPDATE_CODES = {"linear": 0, "tan_boost": 1, "exact": 2}

#: Rows of the kernel's ``out`` array: the names of a run's per-sample series.
OUT_NAMES: tuple[str, ...] = (
    *(f"r{i}" for i in range(9)),
    "wI_x", "wI_y", "wI_z",
    "wP_x", "wP_y", "wP_z",
    "gain_x", "gain_y", "gain_z",
    "spin_dps", "boost",
    "erp_x", "erp_y", "erp_z",
    "eyaw_x", "eyaw_y", "eyaw_z",
)  # fmt: skip

#: name -> (unit, meaning) for every series a run produces (OUT_NAMES plus truth errors).
SERIES_DOCS: dict[str, tuple[str, str]] = {
    **{f"r{i}": ("", f"rmat[{i}], body->earth, row-major (row {i // 3} = earth axis in body)") for i in range(9)},
    **{f"wI_{a}": ("rad/s", f"drift integrator omega_I, body {a}") for a in "xyz"},
    **{f"wP_{a}": ("rad/s", f"proportional feedback omega_P, body {a}") for a in "xyz"},
    **{f"gain_{a}": ("", f"gyro gain, body {a} (1 = uncalibrated)") for a in "xyz"},
    "spin_dps": ("deg/s", "raw gyro magnitude |omega_gyro|"),
    "boost": ("", "feedback boost factor f"),
    **{f"erp_{a}": ("", f"roll-pitch error g_b x R[2,:], body {a}") for a in "xyz"},
    **{f"eyaw_{a}": ("", f"yaw (magnetometer) error, body {a}, held between readings") for a in "xyz"},
    "tilt_err_deg": ("deg", "angle between estimated and true earth vertical"),
    "heading_err_deg": ("deg", "heading error against truth, signed, (-180, 180]"),
}  # fmt: skip


@dataclass(frozen=True)
class DcmCoefficients:
    """Kernel inputs derived from ``DcmParams`` (rates in rad/s, flags as integers)."""

    consts: FloatArray  # (13,) kp_rp ki_rp kp_yaw ki_yaw cutoff lo hi 1/tau cal_min clamp lat nx ny
    flags: npt.NDArray[np.int64]  # (5,) dizzy_proof gain_boost autocal update mag_comp


@dataclass
class DcmState:
    """Everything the kernel carries from one sample to the next (updated in place).

    Attributes:
        R: (9,) row-major R_earth_body.
        omega_I, omega_P: (3,) rad/s, integrator and proportional feedback.
        gain: (3,) gyro gains.
        e_yaw: (3,) held magnetometer yaw error (body axes).
        misc: (4,) last sample time (s), started flag, ring head, ring count.
        hist_t, hist_R: (M,), (M, 6) ring of recent attitudes (rows X and Y) for latency
            compensation.
    """

    R: FloatArray
    omega_I: FloatArray
    omega_P: FloatArray
    gain: FloatArray
    e_yaw: FloatArray
    misc: FloatArray
    hist_t: FloatArray
    hist_R: FloatArray

    def copy(self) -> DcmState:
        return DcmState(*(np.array(getattr(self, f)) for f in self.__dataclass_fields__))


def setup(params: DcmParams) -> DcmCoefficients:
    """Derive the kernel's coefficients from ``params`` (nothing here depends on the rate)."""
    consts = np.array(
        [
            params.kp_rp, params.ki_rp, params.kp_yaw, params.ki_yaw,
            params.spin_cutoff_dps * DEG, params.boost_lo_dps * DEG, params.boost_hi_dps * DEG,
            1.0 / params.autocal_tau_s, params.autocal_min_dps * DEG, params.gain_clamp,
            params.mag_latency_s, 0.0, 1.0,  # north reference (West, North) in earth axes
        ],
        dtype=np.float64,
    )  # fmt: skip
    flags = np.array(
        [
            params.dizzy_proof, params.gain_boost, params.autocal,
            UPDATE_CODES[params.update], params.mag_latency_comp,
        ],
        dtype=np.int64,
    )  # fmt: skip
    return DcmCoefficients(consts=consts, flags=flags)


def history_size(params: DcmParams, t: FloatArray) -> int:
    """Ring length covering ``mag_latency_s`` at the log's fastest sample spacing (+ margin)."""
    if not params.mag_latency_comp or t.shape[0] < 2:
        return 2
    min_dt = float(np.min(np.diff(t)))
    return int(min(math.ceil(params.mag_latency_s / max(min_dt, 1e-6)) + 3, 1_000_000))


def initial_state(R0: FloatArray, params: DcmParams, t: FloatArray) -> DcmState:
    """A fresh state at attitude ``R0`` (3, 3), zero feedback, unit gains."""
    m = history_size(params, t)
    return DcmState(
        R=np.ascontiguousarray(R0, dtype=np.float64).reshape(9).copy(),
        omega_I=np.zeros(3),
        omega_P=np.zeros(3),
        gain=np.ones(3),
        e_yaw=np.zeros(3),
        misc=np.zeros(4),
        hist_t=np.full(m, -np.inf),
        hist_R=np.tile(np.ascontiguousarray(R0, dtype=np.float64).reshape(9)[:6], (m, 1)),
    )
