"""Helpers for the importer tests: the real data folder and rotation checks shared by formats.

(A plain module, not a conftest: imported by the test files of this folder.)
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import numpy.typing as npt
import pytest

from estimator.frames import exp_so3, log_so3, rows_to_matrices
from estimator.log import ImuLog

DATA = Path(__file__).resolve().parents[3].parent / "shared" / "data"
FIXTURES = Path(__file__).resolve().parent / "fixtures"


def real_file(*parts: str) -> Path:
    """Path of a file in /work/shared/data, or skip the test with the reason."""
    path = DATA.joinpath(*parts)
    if not path.is_file():
        pytest.skip(f"real data file {path} is missing (see shared/data/PROVENANCE.md)")
    return path


def rest_mask(
    log: ImuLog,
    attitude: npt.NDArray[np.float64],
    *,
    max_rate_dps: float = 2.0,
    max_norm_dev_g: float = 0.02,
) -> npt.NDArray[np.bool_]:
    """Samples at rest (small gyro, |accel| near 1 g) where ``attitude`` (N, 9) is known."""
    assert log.gyro is not None and log.accel is not None
    slow = np.linalg.norm(log.gyro, axis=1) < np.radians(max_rate_dps)
    one_g = np.abs(np.linalg.norm(log.accel, axis=1) - 1.0) < max_norm_dev_g
    return slow & one_g & np.isfinite(attitude).all(axis=1)


def gravity_angle_deg(
    log: ImuLog, attitude: npt.NDArray[np.float64], mask: npt.NDArray[np.bool_]
) -> npt.NDArray[np.float64]:
    """Angle between earth Down from the accelerometer (−f/|f|) and the attitude's row 2."""
    assert log.accel is not None
    down_acc = -log.accel[mask] / np.linalg.norm(log.accel[mask], axis=1, keepdims=True)
    down_att = rows_to_matrices(attitude[mask])[:, 2, :]
    cos = np.clip(np.einsum("ij,ij->i", down_acc, down_att), -1.0, 1.0)
    return np.degrees(np.arccos(cos))


def gyro_window_errors_deg(
    log: ImuLog, attitude: npt.NDArray[np.float64], starts: npt.NDArray[np.int64], length: int
) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.float64]]:
    """For windows [s, s + length]: (angle between the integrated gyro and the attitude's relative
    rotation R_sᵀ R_e, the relative rotation's angle), degrees, windows with known ends only.

    The gyro of sample k acts over (t[k-1], t[k]] (R_k = R_{k-1} exp([ω_k dt]×)).
    """
    assert log.gyro is not None
    R = rows_to_matrices(attitude)
    errs, rots = [], []
    for s in starts:
        e = int(s) + length
        if e >= log.n_samples or not (np.isfinite(R[s]).all() and np.isfinite(R[e]).all()):
            continue
        steps = exp_so3(log.gyro[s + 1 : e + 1] * np.diff(log.t[s : e + 1])[:, None])
        G = np.eye(3)
        for step in steps:
            G = G @ step
        rel = R[s].T @ R[e]
        errs.append(np.linalg.norm(log_so3(G.T @ rel)))
        rots.append(np.linalg.norm(log_so3(rel)))
    return np.degrees(np.array(errs)), np.degrees(np.array(rots))
