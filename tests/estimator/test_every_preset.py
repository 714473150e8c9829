"""Every preset runs on every sample log; R stays orthonormal where it must."""

from __future__ import annotations

import numpy as np
import pytest

from estimator.importers import read_log
from estimator.presets import PRESETS
from estimator.run import run_variant, run_variants
from estimator.scenarios import simulate
from tests.conftest import SAMPLE_LOGS

SAMPLES = sorted(p.name for p in SAMPLE_LOGS.glob("*.csv"))


@pytest.fixture(scope="module", params=SAMPLES)
def sample_log(request):
    return read_log(SAMPLE_LOGS / request.param)


def orthonormality_error(series: dict[str, np.ndarray]) -> np.ndarray:
    R = np.stack([series[f"r{i}"] for i in range(9)], -1).reshape(-1, 3, 3)
    return np.abs(R @ np.swapaxes(R, 1, 2) - np.eye(3)).max(axis=(1, 2))


def test_samples_exist() -> None:
    assert {
        "dizzy_spin.csv",
        "autocal.csv",
        "strobe.csv",
        "tilted_turntable.csv",
        "spinning_dive.csv",
    } <= set(SAMPLES)


def test_every_preset_on_every_sample_log(sample_log) -> None:
    results = run_variants(sample_log, PRESETS)
    for name, result in results.items():
        for key, values in result.series.items():
            if key not in ("tilt_err_deg", "heading_err_deg"):
                assert np.isfinite(values).all(), (name, key)
        assert orthonormality_error(result.series).max() < 2e-2, (
            name
        )  # linear update while spinning
        if sample_log.has_truth:
            assert np.nanmedian(result.series["tilt_err_deg"]) < 90, name


@pytest.mark.slow
def test_orthonormal_over_one_hour() -> None:
    """1 h at 40 Hz of spins and rests: `exact` stays orthonormal to 1e-9 throughout; with
    the linear update R is a little short while spinning fast (the algorithm, bounded, not
    growing) and back to orthonormal at rest: the Taylor renormalization leaves O(θ⁴) per step,
    so with the baseline's post-spin drift (a few °/s) it sits at ~1e-9, below 1e-8."""
    log = simulate("dizzy_spin", overrides={"spin_s": 3000, "rest_after_s": 600})
    results = run_variants(log, PRESETS)
    spin = np.degrees(np.linalg.norm(log.gyro, axis=1))
    rest = (spin < 1.0) & (log.t > log.t[-1] - 500)
    assert rest.sum() > 1000
    for name, result in results.items():
        err = orthonormality_error(result.series)
        assert err[rest].max() < (1e-9 if name == "exact" else 1e-8), name
        if name == "exact":
            assert err.max() < 1e-9
        else:
            spinning = spin > 400
            early, late = err[spinning][:1000].max(), err[spinning][-1000:].max()
            assert late < 1e-2 and late <= early * 1.01, name


def test_float32_outputs_round_only_what_is_written() -> None:
    """dtype=float32 halves the outputs for plotting; the computation stays float64."""
    log = simulate("strobe")
    for name in ("baseline", "full", "exact"):
        wide = run_variant(log, PRESETS[name])
        narrow = run_variant(log, PRESETS[name], dtype=np.float32)
        for key, values in wide.series.items():
            got = narrow.series[key]
            if key in ("tilt_err_deg", "heading_err_deg"):
                assert got.dtype == np.float64  # from the float32 attitude, in float64
                np.testing.assert_allclose(got, values, atol=1e-3)
            else:
                assert got.dtype == np.float32, key
                np.testing.assert_array_equal(got, values.astype(np.float32))
        np.testing.assert_array_equal(narrow.state.R, wide.state.R)
