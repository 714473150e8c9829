"""Replaying a log through one or several DCM variants.

``run_variant`` prepares the log's arrays once (read-only views, no copy per variant), sets up
the kernel from the ``DcmParams`` and returns a :class:`RunResult` whose ``series`` are named
as in ``setup.SERIES_DOCS``. ``run_variants`` runs several variants over the same arrays on a
thread pool (the kernel releases the GIL).
"""

from __future__ import annotations

import os
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field

import numpy as np
import numpy.typing as npt

from estimator.attitude_init import initial_attitude
from estimator.dcm import dcm_kernel
from estimator.log import ImuLog
from estimator.params import DcmParams
from estimator.setup import OUT_NAMES, DcmState, initial_state, setup
from estimator.truth_errors import truth_errors_deg

FloatArray = npt.NDArray[np.float64]


@dataclass(frozen=True)
class KernelInputs:
    """The log's arrays as the kernel reads them (shared by every variant of a log)."""

    t: FloatArray
    gyro: FloatArray
    accel: FloatArray
    mag: FloatArray
    mag_new: npt.NDArray[np.uint8]

    @classmethod
    def from_log(cls, log: ImuLog) -> KernelInputs:
        log.require_replayable()
        assert log.gyro is not None and log.accel is not None
        n = log.n_samples
        if log.mag is None:
            mag = np.zeros((n, 3))
            mag_new = np.zeros(n, dtype=np.uint8)
        else:
            mag_new = np.isfinite(log.mag).all(axis=1).astype(np.uint8)
            mag = np.where(mag_new[:, None] != 0, log.mag, 0.0)
        return cls(log.t, log.gyro, log.accel, mag, mag_new)

    def slice(self, start: int, stop: int) -> KernelInputs:
        return KernelInputs(
            *(a[start:stop] for a in (self.t, self.gyro, self.accel, self.mag, self.mag_new))
        )


@dataclass
class RunResult:
    """One variant's replay of one log.

    Attributes:
        t: (N,) s, the log's time.
        series: name -> (N,) float64, names and units in ``setup.SERIES_DOCS``.
        params: the full parameter set that produced it.
        state: the kernel state after the last sample (to resume a run).
    """

    t: FloatArray
    series: dict[str, FloatArray]
    params: DcmParams
    state: DcmState
    out: FloatArray = field(repr=False)  # (26, N): the storage behind ``series``

    @property
    def rmat(self) -> FloatArray:
        """(N, 3, 3) R_earth_body as the estimator holds it (not re-normalized)."""
        return np.ascontiguousarray(self.out[:9].T).reshape(-1, 3, 3)


def run_kernel(
    inputs: KernelInputs, params: DcmParams, state: DcmState, *, dtype: type = np.float64
) -> FloatArray:
    """Advance ``state`` over ``inputs`` in place; return the (26, N) outputs.

    The state is float64 whatever ``dtype``: ``float32`` only rounds what is written out
    (half the memory and memory traffic, for plotting), never the computation.
    """
    coeffs = setup(params)
    out = np.empty((len(OUT_NAMES), inputs.t.shape[0]), dtype=dtype)
    if inputs.t.shape[0]:
        dcm_kernel(
            inputs.t, inputs.gyro, inputs.accel, inputs.mag, inputs.mag_new,
            coeffs.consts, coeffs.flags, state.R, state.omega_I, state.omega_P,
            state.gain, state.e_yaw, state.misc, state.hist_t, state.hist_R, out,
        )  # fmt: skip
    return out


def truth_errors(rmat: FloatArray, truth: FloatArray) -> dict[str, FloatArray]:
    """Tilt and heading error (deg) of (N, 3, 3) estimates against (N, 9) truth (NaN where unknown)."""
    tilt, heading = truth_errors_deg(rmat.reshape(-1, 9).T, truth)
    return {"tilt_err_deg": tilt, "heading_err_deg": heading}


def run_variant(
    log: ImuLog,
    params: DcmParams,
    *,
    init: str = "sensors",
    inputs: KernelInputs | None = None,
    dtype: type = np.float64,
) -> RunResult:
    """Replay ``log`` through the DCM with ``params``.

    Args:
        log: a replayable log (raises ``NotReplayableError`` otherwise).
        params: the full parameter set.
        init: initial attitude, ``sensors`` or ``identity`` (see ``attitude_init``).
        inputs: the log's prepared arrays, to share them between variants.
        dtype: of the output series: ``float64``, or ``float32`` for plotting (the
            computation is float64 either way; the truth errors are float64).
    """
    inputs = inputs or KernelInputs.from_log(log)
    state = initial_state(initial_attitude(log, init), params, inputs.t)
    out = run_kernel(inputs, params, state, dtype=dtype)
    series = {name: out[i] for i, name in enumerate(OUT_NAMES)}
    result = RunResult(t=inputs.t, series=series, params=params, state=state, out=out)
    if log.truth is not None:
        tilt, heading = truth_errors_deg(out[:9], log.truth)
        series.update(tilt_err_deg=tilt, heading_err_deg=heading)
    return result


def run_variants(
    log: ImuLog,
    variants: dict[str, DcmParams],
    *,
    init: str = "sensors",
    workers: int | None = None,
) -> dict[str, RunResult]:
    """Replay ``log`` through every variant (name -> params), sharing the log's arrays."""
    inputs = KernelInputs.from_log(log)
    workers = workers or min(len(variants), os.cpu_count() or 1)
    with ThreadPoolExecutor(max_workers=max(1, workers)) as pool:
        futures = {
            name: pool.submit(run_variant, log, params, init=init, inputs=inputs)
            for name, params in variants.items()
        }
        return {name: fut.result() for name, fut in futures.items()}
