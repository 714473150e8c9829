"""BROAD-style scoring, on real BROAD data with synthetic, known errors."""

from __future__ import annotations

import numpy as np
import pytest

from estimator.frames import exp_so3, rot_x, rot_z
from estimator.importers import read_log
from estimator.log import ImuLog
from estimator.scoring import (
    Score,
    circular_mean_deg,
    combine_scores,
    score_series,
    wrap_deg,
)
from estimator.variants import resolve_variant, run_spec
from tests.conftest import SHARED_DATA

BROAD = SHARED_DATA / "broad"
TRIAL_07 = BROAD / "07_undisturbed_fast_rotation_B.hdf5"
needs_broad = pytest.mark.skipif(not TRIAL_07.exists(), reason="BROAD data not available")


@pytest.fixture(scope="module")
def trial07() -> ImuLog:
    return read_log(TRIAL_07)


def estimate_series(R_est: np.ndarray) -> dict[str, np.ndarray]:
    flat = R_est.reshape(-1, 9)
    return {f"r{i}": flat[:, i] for i in range(9)}


def known_truth(log: ImuLog) -> tuple[np.ndarray, np.ndarray]:
    known = np.isfinite(log.truth).all(axis=1)
    R_true = np.where(known[:, None], log.truth, np.eye(3).reshape(9)).reshape(-1, 3, 3)
    return R_true, known


@needs_broad
@pytest.mark.parametrize("offset_deg", [37.0, -150.0, 179.5])
def test_constant_heading_offset_is_removed(trial07: ImuLog, offset_deg: float) -> None:
    """The truth turned by a constant heading about earth Down: inclination 0, heading 0 after
    removing the offset (also across ±180°), offset recovered."""
    R_true, _ = known_truth(trial07)
    score = score_series(trial07, estimate_series(rot_z(np.radians(offset_deg)) @ R_true))
    assert score.heading_offset_deg == pytest.approx(offset_deg, abs=1e-6)
    assert score.heading_rmse_deg < 1e-6 and score.incl_rmse_deg < 1e-6


@needs_broad
def test_known_inclination_and_heading_noise(trial07: ImuLog) -> None:
    """Offset 60° + a 2° tilt about earth West + ±3° heading wobble: incl = 2°, heading RMSE
    = wobble's RMS, offset = 60°."""
    R_true, known = known_truth(trial07)
    n = trial07.n_samples
    wobble = 3.0 * np.sin(np.arange(n) * 0.01)
    E = rot_z(np.radians(60.0 + wobble)) @ rot_x(np.radians(2.0))
    score = score_series(trial07, estimate_series(E @ R_true))
    mask = trial07.score_mask & known
    assert score.n_scored == int(mask.sum())
    assert score.incl_rmse_deg == pytest.approx(2.0, abs=1e-6)
    assert score.incl_max_deg == pytest.approx(2.0, abs=1e-6)
    w = wobble[mask] - wobble[mask].mean()
    assert score.heading_offset_deg == pytest.approx(60.0 + wobble[mask].mean(), abs=0.02)
    assert score.heading_rmse_deg == pytest.approx(np.sqrt(np.mean(w**2)), abs=0.05)


@needs_broad
def test_mask_and_missing_truth(trial07: ImuLog) -> None:
    """Only `movement` samples with truth are scored: errors outside them do not count."""
    R_true, known = known_truth(trial07)
    R_est = R_true.copy()
    outside = ~trial07.score_mask
    R_est[outside] = exp_so3(np.array([0.5, 0.0, 0.0])) @ R_true[outside]
    score = score_series(trial07, estimate_series(R_est))
    assert score.incl_max_deg < 1e-6
    assert score.n_scored == int((trial07.score_mask & known).sum()) < trial07.n_samples
    assert (~known).sum() > 0  # the trial has occluded samples


@needs_broad
def test_vqf_on_trial_07_as_published(trial07: ImuLog) -> None:
    """VQF scores about 1° inclination RMSE on the fast-rotation trial (the issue's figure)."""
    score = score_series(trial07, run_spec(trial07, resolve_variant("vqf")).series)
    assert 0.5 < score.incl_rmse_deg < 1.5
    assert score.heading_rmse_deg < 3.0


def test_circular_mean_and_wrap() -> None:
    assert circular_mean_deg(np.array([179.0, -179.0])) == pytest.approx(180.0)
    assert circular_mean_deg(np.array([10.0, 20.0])) == pytest.approx(15.0)
    np.testing.assert_allclose(wrap_deg(np.array([190.0, -180.0, 540.0, 0.0])), [-170, 180, 180, 0])


def test_log_without_truth_scores_nothing(small_log) -> None:
    small_log.truth = None
    assert score_series(small_log, {}).n_scored == 0


def test_combine_scores() -> None:
    a = Score(1.0, 3.0, 2.0, 5.0, 10.0, 100)
    b = Score(3.0, 4.0, 4.0, 6.0, -5.0, 300)
    c = combine_scores([a, b])
    assert (c.incl_rmse_deg, c.incl_max_deg, c.heading_rmse_deg, c.heading_max_deg) == (
        2.0,
        4.0,
        3.0,
        6.0,
    )
    assert c.heading_offset_deg is None and c.n_scored == 400


@needs_broad
def test_tuned_within_1_5x_of_vqf_on_fast_rotation(trial07: ImuLog) -> None:
    """The `tuned` preset's target (issue 6): inclination RMSE on the fast-rotation trial
    within 1.5× of VQF's; the 2011 `full` preset is not (about 3.7×)."""
    score = {
        name: score_series(trial07, run_spec(trial07, resolve_variant(name)).series).incl_rmse_deg
        for name in ("tuned", "full", "vqf")
    }
    assert score["tuned"] < 1.5 * score["vqf"]
    assert score["full"] > 3.0 * score["vqf"]
