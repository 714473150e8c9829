"""``python -m estimator.convert`` and the converted BROAD sample log."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from importer_checks import FIXTURES, real_file

from estimator.convert import main, round_significant
from estimator.importers import read_log

REPO = Path(__file__).resolve().parents[3]
SAMPLE = REPO / "sample_logs" / "broad_07_fast_rotation.csv"


def test_round_significant() -> None:
    values = np.array([123456789.0, 0.000123456789, -1.23456789, 0.0, np.nan])
    out = round_significant(values, 7)
    assert out[:3] == pytest.approx([123456800.0, 0.0001234568, -1.234568], rel=1e-12)
    assert out[3] == 0.0 and np.isnan(out[4])


def test_convert_xio_round_trip(tmp_path: Path) -> None:
    src = real_file("fusion", "sensor_data.csv")
    dst = tmp_path / "xio.csv"
    assert main([str(src), str(dst)]) == 0
    a, b = read_log(src), read_log(dst)
    assert b.meta["format"] == "dizzy_csv"
    assert np.allclose(a.t, b.t) and np.allclose(a.gyro, b.gyro, rtol=1e-8)
    assert np.allclose(a.accel, b.accel, rtol=1e-8)
    assert np.array_equal(np.isnan(a.mag), np.isnan(b.mag))


def test_convert_telemetry_and_bad_input(tmp_path: Path) -> None:
    dst = tmp_path / "f2.csv"
    # a non-replayable log cannot become a dizzy CSV (which requires gyro/accel)
    assert main([str(FIXTURES / "matrixpilot_f2_spin.txt"), str(dst)]) == 2
    assert not dst.exists()
    junk = tmp_path / "junk.bin"
    junk.write_bytes(bytes(range(256)))
    assert main([str(junk), str(tmp_path / "out.csv")]) == 2


def test_broad_sample_log() -> None:
    if not SAMPLE.is_file():
        pytest.skip("sample_logs/broad_07_fast_rotation.csv not generated")
    assert SAMPLE.stat().st_size < 15e6
    assert (REPO / "sample_logs" / "LICENSE-BROAD.txt").read_text().count("Attribution 4.0") >= 1
    log = read_log(SAMPLE)
    assert log.meta["format"] == "dizzy_csv" and log.has_truth
    assert log.n_samples == 52518
    assert set(np.unique(log.extra["movement"])) == {0.0, 1.0}
    original = read_log(real_file("broad", "07_undisturbed_fast_rotation_B.hdf5"))
    assert np.allclose(log.gyro, original.gyro, rtol=1e-7, atol=1e-12)
    assert np.array_equal(np.isnan(log.truth), np.isnan(original.truth))
