"""The note's scenarios: registry, overrides, timelines, and the CSV round trip."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from estimator.errors import ParamError
from estimator.importers import dizzy_csv
from estimator.log import ImuLog
from estimator.sample_logs import main as sample_logs_main
from estimator.scenarios import SCENARIOS, scenario_docs, simulate

RPM = 2.0 * math.pi / 60.0
QUIET = {"gyro_noise_dps": 0.0, "accel_noise_g": 0.0, "mag_noise": 0.0}
EXPECTED = {"dizzy_spin", "autocal", "strobe", "tilted_turntable", "spinning_dive"}


def between(log: ImuLog, t0: float, t1: float) -> np.ndarray:
    return (log.t > t0) & (log.t < t1)


def test_registry_holds_the_five_scenarios() -> None:
    assert set(SCENARIOS) == EXPECTED
    for name, scenario in SCENARIOS.items():
        assert scenario.name == name


@pytest.mark.parametrize("name", sorted(EXPECTED))
def test_every_scenario_round_trips_through_the_csv(name: str, tmp_path: Path) -> None:
    log = simulate(name)
    path = tmp_path / f"{name}.csv"
    dizzy_csv.write(log, path, meta=log.meta)
    back = dizzy_csv.read(path)
    np.testing.assert_allclose(back.t, log.t, rtol=1e-9, atol=1e-9)
    for group in ("gyro", "accel", "mag", "truth"):
        np.testing.assert_allclose(
            getattr(back, group), getattr(log, group), rtol=1e-8, atol=1e-12, err_msg=group
        )
    assert back.meta["source"] == f"dizzy simulate {name} seed=0"
    assert back.meta["scenario"] == name
    assert float(back.meta["rate_hz"]) == 40.0
    assert back.rate_hz == pytest.approx(40.0)
    assert path.stat().st_size < 8e6


@pytest.mark.parametrize("name", sorted(EXPECTED))
def test_timeline_adds_up_and_the_log_covers_it(name: str) -> None:
    scenario = SCENARIOS[name]
    phases = scenario.phases()
    assert phases[0][1] == 0.0
    assert all(a[2] == b[1] for a, b in zip(phases, phases[1:], strict=False))
    log = simulate(name, overrides={"rate_hz": 20})
    assert log.t[-1] == pytest.approx(scenario.duration_s(), abs=0.05)


def test_dizzy_spin_spins_600_s_then_rests() -> None:
    log = simulate("dizzy_spin", overrides=QUIET)
    spin = np.linalg.norm(log.gyro, axis=1)
    np.testing.assert_allclose(spin[between(log, 11.0, 611.0)], 78.0 * RPM, rtol=1e-9)
    np.testing.assert_allclose(spin[between(log, 612.0, 793.0)], 0.0, atol=1e-12)
    np.testing.assert_allclose(spin[log.t < 10.0], 0.0, atol=1e-12)
    assert log.t[-1] == pytest.approx(792.0)
    # The 1.5° power-up tilt shows as the cross-axis rates ω_z·tilt.
    cross = np.hypot(log.gyro[:, 0], log.gyro[:, 1])[between(log, 11.0, 611.0)]
    np.testing.assert_allclose(cross, 78.0 * RPM * math.sin(math.radians(1.5)), rtol=1e-9)
    assert log.mag is not None


def test_autocal_has_both_speeds_and_the_yaw_gain_error() -> None:
    log = simulate("autocal", overrides=QUIET)
    gz = log.gyro[:, 2]
    np.testing.assert_allclose(gz[between(log, 21.0, 141.0)], 1.03 * (100 / 3) * RPM, rtol=1e-9)
    np.testing.assert_allclose(gz[between(log, 142.0, 322.0)], 1.03 * 78.0 * RPM, rtol=1e-9)
    coast = gz[between(log, 322.0, 382.0)]
    assert np.all(np.diff(coast) < 0) and coast[-1] < 0.05
    np.testing.assert_allclose(np.diff(log.truth[:, 8]), 0.0, atol=1e-12)  # stays level


def test_strobe_turns_slowly_then_ten_times_at_78_rpm_with_mag_latency() -> None:
    log = simulate("strobe", overrides=QUIET)
    spin = np.linalg.norm(log.gyro, axis=1)
    np.testing.assert_allclose(spin[between(log, 11.0, 31.0)], 6.0 * RPM, rtol=1e-9)
    fast_s = 600.0 / 78.0
    np.testing.assert_allclose(spin[between(log, 32.0, 32.0 + fast_s)], 78.0 * RPM, rtol=1e-9)
    # Ten whole turns in the fast phase: the nose points the same way at its two ends.
    rig = SCENARIOS["strobe"].rig()
    assert rig.spin_rpm.integral(np.array(32.0 + fast_s)) - rig.spin_rpm.integral(
        np.array(32.0)
    ) == pytest.approx(10.0 * 60.0)
    assert SCENARIOS["strobe"].mag_latency_s == 0.085
    rows = np.flatnonzero(~np.isnan(log.mag[:, 0]))
    seen = SCENARIOS["strobe"].rig().attitude(log.t[rows] - 0.085)
    field = np.array([0.0, 0.5, math.sqrt(3) / 2])
    np.testing.assert_allclose(log.mag[rows], np.einsum("nij,i->nj", seen, field), atol=1e-9)


def test_tilted_turntable_ends_up_on_its_side_and_turns_about_the_vertical() -> None:
    log = simulate("tilted_turntable", overrides=QUIET)
    r8 = log.truth[:, 8]  # earth vertical · body z = cos(turntable tilt)
    np.testing.assert_allclose(r8[log.t < 77.0], 1.0, atol=1e-12)
    np.testing.assert_allclose(r8[log.t > 82.0], 0.0, atol=1e-12)
    spin = np.linalg.norm(log.gyro, axis=1)
    np.testing.assert_allclose(spin[between(log, 88.0, 148.0)], 78.0 * RPM, rtol=1e-9)
    # While turning about the vertical the body also sees 6 °/s about earth Down.
    truth = log.truth.reshape(-1, 3, 3)
    w_earth = np.einsum("nij,nj->ni", truth, log.gyro)
    turning = between(log, 149.0, 207.0)
    # (R_k · gyro_k mixes the end attitude with the interval's mean rate: ~0.3 % off.)
    np.testing.assert_allclose(w_earth[turning, 2], math.radians(6.0), rtol=5e-3)
    np.testing.assert_allclose(w_earth[between(log, 89.0, 147.0), 2], 0.0, atol=1e-9)
    assert np.isfinite(log.mag[::10]).all()


def test_spinning_dive_is_500_dps_with_a_5_percent_yaw_gain_error() -> None:
    log = simulate("spinning_dive", overrides=QUIET)
    gz_dps = np.degrees(log.gyro[between(log, 12.0, 72.0), 2])
    np.testing.assert_allclose(gz_dps, 525.0, rtol=1e-9)
    assert SCENARIOS["spinning_dive"].mag_latency_s == 0.0


def test_overrides_from_a_command_line_are_converted() -> None:
    log = simulate(
        "dizzy_spin",
        overrides={
            "rpm": "45",
            "spin_s": "20",
            "rest_after_s": "5",
            "mag": "false",
            "gyro_lsb_dps": "none",
            "rate_hz": 50,
            **QUIET,
        },
    )
    assert log.mag is None
    assert log.rate_hz == pytest.approx(50.0)
    assert log.t[-1] == pytest.approx(10 + 1 + 20 + 1 + 5)
    assert np.linalg.norm(log.gyro[between(log, 12, 30)], axis=1) == pytest.approx(45 * RPM)
    assert log.meta["source"].startswith("dizzy simulate dizzy_spin seed=0 rpm=45.0")


@pytest.mark.parametrize(
    ("overrides", "field"),
    [
        ({"rpmm": 45}, "rpmm"),
        ({"rpm": "fast"}, "rpm"),
        ({"spin_s": -1}, "spin_s"),
        ({"mag": "maybe"}, "mag"),
        ({"rate_hz": 0}, "rate_hz"),
        ({"rate_hz": "nan"}, "rate_hz"),
        ({"mag_rate_hz": 100}, "mag_rate_hz"),
        ({"gain_err_z": -1.5}, "gain_err_z"),
        ({"gyro_lsb_dps": 0}, "gyro_lsb_dps"),
        ({"jitter_s": 0.1}, "jitter_s"),
        ({"seed": "x"}, "seed"),
        ({"seed": -3}, "seed"),
        ({"rate_hz": 2, "mag_rate_hz": 1}, "rate_hz"),  # 78 RPM aliases at 2 Hz
        ({"slow_revs": 3}, "slow_revs"),  # a field of another scenario
    ],
)
def test_bad_overrides_name_the_field(overrides: dict[str, object], field: str) -> None:
    with pytest.raises(ParamError) as info:
        simulate("dizzy_spin", overrides=overrides)
    assert info.value.field == field
    assert field in str(info.value)


def test_unknown_scenario_is_refused() -> None:
    with pytest.raises(ParamError) as info:
        simulate("barrel_roll")
    assert info.value.field == "scenario"
    assert "dizzy_spin" in str(info.value)


def test_same_seed_same_log_other_seed_other_log() -> None:
    short = {"spin_s": 5.0, "rest_after_s": 2.0}
    a = simulate("dizzy_spin", seed=4, overrides=short)
    b = simulate("dizzy_spin", seed=4, overrides=short)
    c = simulate("dizzy_spin", seed=5, overrides=short)
    d = simulate("dizzy_spin", seed=4, overrides={**short, "seed": "5"})
    for name in ("t", "gyro", "accel", "mag", "truth"):
        np.testing.assert_array_equal(getattr(a, name), getattr(b, name))
    assert not np.array_equal(a.gyro, c.gyro)
    np.testing.assert_array_equal(c.gyro, d.gyro)
    assert d.meta["source"].startswith("dizzy simulate dizzy_spin seed=5")


def test_scenario_docs_document_every_parameter() -> None:
    docs = scenario_docs()
    assert set(docs) == EXPECTED
    for name, doc in docs.items():
        assert doc["description"] and doc["figures"]
        assert doc["duration_s"] == pytest.approx(SCENARIOS[name].duration_s())
        for param, entry in doc["params"].items():
            assert entry["description"], f"{name}.{param} has no docstring"
            assert entry["default"] == getattr(SCENARIOS[name], param)
    assert docs["dizzy_spin"]["params"]["tilt_deg"]["default"] == 1.5
    assert "1.5°" in docs["dizzy_spin"]["params"]["tilt_deg"]["description"]


def test_sample_logs_command_is_deterministic(tmp_path: Path) -> None:
    args = ["--only", "strobe", "spinning_dive"]
    assert sample_logs_main([*args, "--out", str(tmp_path / "a")]) == 0
    assert sample_logs_main([*args, "--out", str(tmp_path / "b")]) == 0
    for name in ("strobe", "spinning_dive"):
        a = (tmp_path / "a" / f"{name}.csv").read_bytes()
        assert a == (tmp_path / "b" / f"{name}.csv").read_bytes()
        assert a.startswith(b"# gyro_units: rad/s\n")
        assert f"# source: dizzy simulate {name} seed=0\n".encode() in a
