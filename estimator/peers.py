"""Modern peer estimators, replayed on the same logs as the DCM: VQF and x-io Fusion.

* **VQF** (D. Laidig and T. Seel, "VQF: Highly Accurate IMU Orientation Estimation with Bias
  Estimation and Magnetic Disturbance Rejection", Information Fusion 91, 2023; the ``vqf``
  package): ``vqf`` runs ``VQF(Ts).updateBatch`` (causal, C++), ``vqf_offline`` runs
  ``offlineVQF`` (acausal: it uses future samples, a reference rather than a rival).
* **Fusion** (x-io Technologies' revised Madgwick AHRS, the ``imufusion`` package):
  ``Ahrs.update`` per sample from Python (no batch call exists).

Each peer has a frozen parameter dataclass in the style of ``DcmParams`` (attribute
docstrings, validation that names the field, defaults from the library).

Frames. Both libraries want a right-handed body frame and an earth frame with z up; we feed
the body in "rfu" axes (x right wing, y nose, z up; ``v_rfu = C_RFU_UDB v_udb``) and read
their earth frame as ENU for VQF (its 9D heading puts the horizontal field along +y) and as
NWU for Fusion (its native ``CONVENTION_NWU``; with ``CONVENTION_ENU`` imufusion 1.3.3 still
puts magnetic north on earth x, a quarter turn off). The accelerometer is our specific force
(a level board at rest reads +1 g on the up axis in rfu), in m/s² for VQF and in g for
Fusion. The output quaternion q (rfu -> ENU or NWU) becomes
``R_wnd_udb = C_WND_ENU · R(q) · C_RFU_UDB`` (``C_WND_NWU`` for Fusion), so a board level
with its nose north is the identity for both.

Sample rate. VQF's filter coefficients assume one fixed sample time: it gets the log's
median dt (a jittery log is replayed as if uniform; a warning is logged when the spread of
dt exceeds 5 %). Fusion is given each sample's own dt when the log is not uniform.

Magnetometer. VQF skips an all-zero magnetometer sample, so for ``vqf`` rows without a new
reading (NaN) become zeros and VQF is told the readings' own sample time (the median
interval between them), so ``tau_mag_s`` keeps its meaning for a 4 Hz magnetometer on a
40 Hz log. ``offlineVQF`` and Fusion use a reading at every sample (Fusion's magnetic
rejection misfires on a mostly-zero stream), so for them the last reading is held
(zero-order hold, as x-io's own example data does); while turning fast a held reading is
stale by up to one reading interval, which costs them heading accuracy on slow magnetometers.
"""

from __future__ import annotations

import logging
from dataclasses import asdict, dataclass
from typing import Any

import numpy as np
import numpy.typing as npt
from pydantic import ConfigDict, with_config

from estimator.frames import C_WND_ENU, quat_wxyz_to_matrix
from estimator.log import ImuLog
from estimator.params import check_flag, check_number
from estimator.run import truth_errors

logger = logging.getLogger(__name__)

FloatArray = npt.NDArray[np.float64]
G0_M_S2 = 9.80665
C_RFU_UDB = np.diag([-1.0, 1.0, -1.0])
"""udb (x left, y nose, z down) -> rfu (x right, y nose, z up): a half turn about the nose.
Its own inverse."""
C_WND_NWU = np.array([[0.0, 1, 0], [1, 0, 0], [0, 0, -1]])
"""NWU (x North, y West, z Up) -> WND (x West, y North, z Down)."""
_CONFIG = ConfigDict(use_attribute_docstrings=True, extra="forbid", allow_inf_nan=False)

#: name -> (unit, meaning) of the series a peer adds to r0..r8 and the truth errors.
PEER_SERIES_DOCS: dict[str, tuple[str, str]] = {
    **{f"bias_{a}": ("rad/s", f"VQF gyro bias estimate, body {a}") for a in "xyz"},
    "bias_sigma_dps": ("deg/s", "VQF uncertainty of the gyro bias estimate"),
    "rest": ("", "VQF rest detected (1) or not (0)"),
    "mag_dist": ("", "VQF magnetic disturbance detected (1) or not (0); 9D only"),
    "mag_delta_deg": ("deg", "VQF heading correction between its 6D and 9D estimates"),
    "acc_error_deg": ("deg", "Fusion angle between accelerometer and estimated gravity"),
    "mag_error_deg": ("deg", "Fusion angle between magnetometer and estimated heading"),
    "acc_ignored": ("", "Fusion accelerometer rejected (1) at this sample"),
    "mag_ignored": ("", "Fusion magnetometer rejected (1) at this sample"),
}


@with_config(_CONFIG)
@dataclass(frozen=True)
class VqfParams:
    """Parameters of VQF (``vqf.VQF`` / ``vqf.offlineVQF``). Defaults: the library's own (VQFParams)."""

    tau_acc_s: float = 3.0
    """Time constant of the accelerometer low-pass and inclination correction, s. VQF default 3 s."""
    tau_mag_s: float = 9.0
    """Time constant of the magnetometer heading correction, s. VQF default 9 s."""
    use_mag: bool = True
    """Fuse the magnetometer (9D) when the log has one; false = 6D (gyro + accel only)."""
    motion_bias_est: bool = True
    """Estimate the gyro bias during motion (motionBiasEstEnabled). VQF default on."""
    rest_bias_est: bool = True
    """Estimate the gyro bias at rest (restBiasEstEnabled). VQF default on."""
    mag_dist_rejection: bool = True
    """Detect and reject magnetic disturbances (magDistRejectionEnabled). VQF default on."""
    bias_sigma_init_dps: float = 0.5
    """Initial standard deviation of the bias estimate, °/s. VQF default 0.5."""
    bias_forgetting_time_s: float = 100.0
    """Time in which the bias uncertainty grows back to 0.1 °/s, s. VQF default 100 s."""
    bias_clip_dps: float = 2.0
    """Largest bias the estimator may learn, °/s. VQF default 2 °/s."""
    rest_th_gyr_dps: float = 2.0
    """Gyro threshold of the rest detection, °/s. VQF default 2 °/s."""
    rest_th_acc_ms2: float = 0.5
    """Accelerometer threshold of the rest detection, m/s². VQF default 0.5."""
    rest_min_t_s: float = 1.5
    """Time the thresholds must hold before rest is detected, s. VQF default 1.5 s."""

    def __post_init__(self) -> None:
        for name in ("tau_acc_s", "tau_mag_s", "bias_forgetting_time_s", "rest_min_t_s"):
            check_number(name, getattr(self, name), lo=0.0, lo_open=True)
        for name in ("bias_sigma_init_dps", "bias_clip_dps", "rest_th_gyr_dps", "rest_th_acc_ms2"):
            check_number(name, getattr(self, name), lo=0.0)
        for name in ("use_mag", "motion_bias_est", "rest_bias_est", "mag_dist_rejection"):
            check_flag(name, getattr(self, name))

    def to_dict(self) -> dict[str, Any]:
        return asdict(self)

    def library_params(self) -> dict[str, Any]:
        """The same parameters under VQF's own (camelCase) names, as ``VQF(**kw)`` takes them."""
        return {
            "tauAcc": self.tau_acc_s,
            "tauMag": self.tau_mag_s,
            "motionBiasEstEnabled": self.motion_bias_est,
            "restBiasEstEnabled": self.rest_bias_est,
            "magDistRejectionEnabled": self.mag_dist_rejection,
            "biasSigmaInit": self.bias_sigma_init_dps,
            "biasForgettingTime": self.bias_forgetting_time_s,
            "biasClip": self.bias_clip_dps,
            "restThGyr": self.rest_th_gyr_dps,
            "restThAcc": self.rest_th_acc_ms2,
            "restMinT": self.rest_min_t_s,
        }


@with_config(_CONFIG)
@dataclass(frozen=True)
class FusionParams:
    """Parameters of x-io Fusion's AHRS (``imufusion.AhrsSettings``). Defaults: the values of
    x-io's own "advanced" example (the library's struct defaults turn every rejection off)."""

    gain: float = 0.5
    """Weight of the accelerometer/magnetometer feedback (the Madgwick β), dimensionless. Fusion default 0.5."""
    gyroscope_range_dps: float = 2000.0
    """Gyro full-scale range, °/s: readings near it trigger Fusion's overrange recovery; 0 disables. x-io example: 2000."""
    acceleration_rejection_deg: float = 10.0
    """Accelerometer readings further than this from the estimated gravity are ignored, degrees; 0 disables. x-io example: 10."""
    magnetic_rejection_deg: float = 10.0
    """Magnetometer readings further than this from the estimated heading are ignored, degrees; 0 disables. x-io example: 10."""
    rejection_timeout_s: float = 5.0
    """After this long of rejected readings Fusion recovers (re-initialises the correction), s; 0 disables. x-io example: 5 s."""
    use_mag: bool = True
    """Fuse the magnetometer when the log has one; false = ``update_no_magnetometer``."""

    def __post_init__(self) -> None:
        check_number("gain", self.gain, lo=0.0)
        for name in (
            "gyroscope_range_dps", "acceleration_rejection_deg", "magnetic_rejection_deg",
            "rejection_timeout_s",
        ):  # fmt: skip
            check_number(name, getattr(self, name), lo=0.0)
        check_flag("use_mag", self.use_mag)

    def to_dict(self) -> dict[str, Any]:
        return asdict(self)


@dataclass
class PeerResult:
    """One peer's replay of one log (the same ``t``/``series`` shape as ``run.RunResult``).

    Attributes:
        t: (N,) s, the log's time.
        series: name -> (N,) float64: ``r0..r8`` (R_wnd_udb, orthonormal), ``tilt_err_deg`` and
            ``heading_err_deg`` when the log has truth, and the peer's own (``PEER_SERIES_DOCS``).
        params: the peer's full parameter set.
        state: always ``None`` (a peer run cannot be resumed from a DCM state).
    """

    t: FloatArray
    series: dict[str, FloatArray]
    params: VqfParams | FusionParams
    state: None = None

    @property
    def rmat(self) -> FloatArray:
        """(N, 3, 3) R_earth_body."""
        return np.stack([self.series[f"r{i}"] for i in range(9)], -1).reshape(-1, 3, 3)


def rmat_from_enu_quat(q_wxyz: FloatArray) -> FloatArray:
    """(N, 4) quaternions rotating rfu body axes into ENU -> (N, 3, 3) R_wnd_udb."""
    return C_WND_ENU @ quat_wxyz_to_matrix(q_wxyz) @ C_RFU_UDB


def rmat_from_nwu_quat(q_wxyz: FloatArray) -> FloatArray:
    """(N, 4) quaternions rotating rfu body axes into NWU -> (N, 3, 3) R_wnd_udb."""
    return C_WND_NWU @ quat_wxyz_to_matrix(q_wxyz) @ C_RFU_UDB


def held_mag(mag: FloatArray | None, n: int) -> FloatArray | None:
    """(N, 3) magnetometer with NaN rows replaced by the last reading (the first before it).

    Returns ``None`` when there is no magnetometer or not a single reading.
    """
    if mag is None:
        return None
    new = np.isfinite(mag).all(axis=1)
    if not new.any():
        return None
    idx = np.where(new, np.arange(n), 0)
    np.maximum.accumulate(idx, out=idx)
    idx[: int(np.argmax(new))] = int(np.argmax(new))
    return np.ascontiguousarray(mag[idx])


def sample_time(t: FloatArray) -> float:
    """The median dt of ``t`` (s); warns (logging) when dt spreads more than 5 % around it."""
    if t.shape[0] < 2:
        return 0.01
    dt = np.diff(t)
    ts = float(np.median(dt))
    if np.max(np.abs(dt - ts)) > 0.05 * ts:
        logger.warning("non-uniform sample time (median %.6f s): peers assume it is uniform", ts)
    return ts


def zeroed_mag(mag: FloatArray | None) -> tuple[FloatArray | None, float | None]:
    """(N, 3) magnetometer with zeros where there is no new reading, and the median interval
    between readings (s as index steps: multiply by dt); ``(None, None)`` without readings."""
    if mag is None:
        return None, None
    new = np.isfinite(mag).all(axis=1) & (np.abs(np.nan_to_num(mag)).sum(axis=1) > 0)
    if not new.any():
        return None, None
    steps = np.diff(np.flatnonzero(new))
    return np.where(new[:, None], np.nan_to_num(mag), 0.0), float(
        np.median(steps)
    ) if steps.size else 1.0


def _body_inputs(
    log: ImuLog, use_mag: bool, *, hold: bool
) -> tuple[FloatArray, FloatArray, FloatArray | None, float]:
    """gyro (rad/s), accel (g) and mag in rfu axes, and the mag interval in samples."""
    log.require_replayable()
    assert log.gyro is not None and log.accel is not None
    gyr = np.ascontiguousarray(log.gyro @ C_RFU_UDB.T)
    acc = np.ascontiguousarray(log.accel @ C_RFU_UDB.T)  # specific force, g, +1 up at rest
    mag, steps = None, 1.0
    if use_mag and hold:
        mag = held_mag(log.mag, log.n_samples)
    elif use_mag:
        mag, mag_steps = zeroed_mag(log.mag)
        steps = mag_steps or 1.0
    return gyr, acc, None if mag is None else np.ascontiguousarray(mag @ C_RFU_UDB.T), steps


def _result(
    log: ImuLog, R: FloatArray, params: VqfParams | FusionParams, extra: dict
) -> PeerResult:
    series = {f"r{i}": np.ascontiguousarray(R.reshape(-1, 9)[:, i]) for i in range(9)}
    if log.truth is not None:
        series.update(truth_errors(R, log.truth))
    series.update({k: np.asarray(v, dtype=np.float64) for k, v in extra.items()})
    return PeerResult(t=log.t, series=series, params=params)


def run_vqf(log: ImuLog, params: VqfParams | None = None, *, offline: bool = False) -> PeerResult:
    """Replay ``log`` through VQF (``offline``: ``vqf.offlineVQF``, else ``VQF.updateBatch``).

    Series: r0..r8 from ``quat9D`` (``quat6D`` without magnetometer), the truth errors, and
    ``bias_x/y/z`` (rad/s, body udb), ``bias_sigma_dps``, ``rest``, plus ``mag_dist`` and
    ``mag_delta_deg`` in 9D.
    """
    import vqf

    params = params or VqfParams()
    gyr, acc, mag, mag_steps = _body_inputs(log, params.use_mag, hold=offline)
    acc = np.ascontiguousarray(acc * G0_M_S2)
    ts = sample_time(log.t)
    if offline:
        out = vqf.offlineVQF(gyr, acc, mag, ts, params.library_params())
    else:
        vqf_filter = vqf.VQF(ts, -1.0, ts * mag_steps, **params.library_params())
        out = vqf_filter.updateBatch(gyr, acc, mag)
    quat = out["quat9D"] if mag is not None else out["quat6D"]
    extra: dict[str, Any] = {
        **{f"bias_{a}": out["bias"] @ C_RFU_UDB[i] for i, a in enumerate("xyz")},
        "bias_sigma_dps": np.degrees(out["biasSigma"]),
        "rest": out["restDetected"],
    }
    if mag is not None:
        extra.update(mag_dist=out["magDistDetected"], mag_delta_deg=np.degrees(out["delta"]))
    return _result(log, rmat_from_enu_quat(quat), params, extra)


def _fusion_settings(params: FusionParams, rate_hz: float) -> Any:
    import imufusion

    return imufusion.AhrsSettings(
        sample_rate=rate_hz,
        convention=imufusion.CONVENTION_NWU,
        gain=params.gain,
        gyroscope_range=params.gyroscope_range_dps,
        acceleration_rejection=params.acceleration_rejection_deg,
        magnetic_rejection=params.magnetic_rejection_deg,
        rejection_timeout=params.rejection_timeout_s,
    )


def run_fusion(log: ImuLog, params: FusionParams | None = None) -> PeerResult:
    """Replay ``log`` through x-io Fusion's AHRS, one ``Ahrs.update`` per sample.

    Series: r0..r8, the truth errors, ``acc_error_deg``, ``mag_error_deg``, ``acc_ignored``,
    ``mag_ignored`` (Fusion's internal states after each sample).
    """
    import imufusion

    params = params or FusionParams()
    gyr, acc, mag, _ = _body_inputs(log, params.use_mag, hold=True)
    gyr_dps = np.degrees(gyr)
    n = log.n_samples
    ts = sample_time(log.t)
    dts = np.diff(log.t, prepend=log.t[0] - ts)
    uniform = bool(np.all(np.abs(dts - ts) <= 1e-3 * ts))
    ahrs = imufusion.Ahrs()
    ahrs.set_settings(_fusion_settings(params, 1.0 / ts))
    ahrs.set_sample_period(ts)
    quat = np.empty((n, 4))
    states = np.empty((n, 4))
    for k in range(n):
        if not uniform:
            ahrs.set_sample_period(float(dts[k]))
        if mag is None:
            ahrs.update_no_magnetometer(gyr_dps[k], acc[k])
        else:
            ahrs.update(gyr_dps[k], acc[k], mag[k])
        quat[k] = ahrs.get_quaternion()
        s = ahrs.get_internal_states()
        states[k] = (
            s.acceleration_error,
            s.magnetic_error,
            s.accelerometer_ignored,
            s.magnetometer_ignored,
        )
    extra = {
        "acc_error_deg": states[:, 0],
        "mag_error_deg": states[:, 1],
        "acc_ignored": states[:, 2],
        "mag_ignored": states[:, 3],
    }
    return _result(log, rmat_from_nwu_quat(quat), params, extra)
