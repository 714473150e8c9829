"""Strobe views: crossing detection, lag sign, and the note's figs 13–14 on the ``strobe`` log."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from estimator.importers import read_log
from estimator.log import ImuLog
from estimator.presets import PRESETS
from estimator.replay3d import rmat_rows
from estimator.run import run_variant
from estimator.strobe import (
    HeadingTrack,
    NothingToStrobeError,
    circular_mean_std_deg,
    crossings,
    strobe,
    strobe_runs,
    wrap180,
)
from tests.conftest import SAMPLE_LOGS

FAST = (33.0, 39.5)  # the steady 78 RPM phase of the strobe scenario (32–39.69 s)
OMEGA_DPS = 78 * 6.0  # 468 °/s
LATENCY_S = 0.085


@pytest.fixture(scope="module")
def strobe_log() -> ImuLog:
    return read_log(SAMPLE_LOGS / "strobe.csv")


@pytest.fixture(scope="module")
def strobe_rows(strobe_log: ImuLog) -> dict[str, np.ndarray]:
    names = ("baseline", "tan_boost", "full")
    return {n: rmat_rows(run_variant(strobe_log, PRESETS[n]).series) for n in names}


def spin_track(rate_dps: float, delay_s: float = 0.0, rate_hz: float = 40.0) -> HeadingTrack:
    t = np.arange(0.0, 4.0, 1.0 / rate_hz)
    return HeadingTrack("spin", t, np.mod(rate_dps * (t - delay_s) + 7.0, 360.0))


def test_wrap180() -> None:
    np.testing.assert_allclose(
        wrap180([0, 180, -180, 190, -190, 360, 540]), [0, 180, 180, -170, 170, 0, 180]
    )


@pytest.mark.parametrize("rate_dps", [468.0, -468.0, 36.0, -36.0])
def test_crossings_are_interpolated_either_way_round(rate_dps: float) -> None:
    track = spin_track(rate_dps)
    tc, target, rate = crossings(track.t, track.heading_deg, [0.0, 90.0])
    # heading = rate (t) + 7 crosses r at t = (r - 7 + 360 k) / rate
    for when, ref in zip(tc, target, strict=True):
        assert wrap180(rate_dps * when + 7.0 - ref) == pytest.approx(0.0, abs=1e-9)
    revs = abs(rate_dps) * (track.t[-1] - track.t[0]) / 360.0
    assert len(tc) == pytest.approx(2 * revs, abs=2)
    assert np.all(np.diff(tc) > 0)
    np.testing.assert_allclose(rate, rate_dps)


def test_no_double_flash_when_a_sample_lands_on_the_reference() -> None:
    t = np.arange(5.0)
    tc, _, _ = crossings(t, np.array([350.0, 0.0, 10.0, 20.0, 30.0]), [0.0])
    np.testing.assert_allclose(tc, [1.0])


def test_slow_dither_is_ignored() -> None:
    t = np.arange(0.0, 2.0, 0.025)
    dither = 0.2 * np.sin(40 * t)  # at rest, around north
    assert crossings(t, np.mod(dither, 360.0), [0.0], min_rate_dps=10.0)[0].size == 0


@pytest.mark.parametrize("rate_dps", [468.0, -468.0])
def test_a_lagging_estimate_reads_positive_lag(rate_dps: float) -> None:
    truth = spin_track(rate_dps)
    late = spin_track(rate_dps, delay_s=LATENCY_S)
    result = strobe(late, truth, refs_deg=(0, 90, 180, 270))
    assert result.mean_lag_deg == pytest.approx(abs(rate_dps) * LATENCY_S, rel=1e-6)
    assert result.mean_lag_ms == pytest.approx(LATENCY_S * 1000, rel=1e-6)
    assert result.spread_deg == pytest.approx(0.0, abs=1e-5)
    # the flashes land past the crossed heading, in the direction of the spin
    np.testing.assert_allclose(
        wrap180(result.angle_deg - result.target_deg),
        np.sign(rate_dps) * abs(rate_dps) * LATENCY_S,
        atol=1e-6,
    )


def test_circular_mean_across_north() -> None:
    mean, spread = circular_mean_std_deg(np.array([350.0, 10.0]))
    assert mean == pytest.approx(0.0, abs=1e-9)
    assert spread == pytest.approx(10.0, rel=0.01)


@pytest.mark.parametrize("refs", [(0.0,), (0.0, 90.0, 180.0, 270.0)])
def test_uncompensated_variants_lag_by_omega_latency(
    strobe_log: ImuLog, strobe_rows: dict[str, np.ndarray], refs: tuple[float, ...]
) -> None:
    out = strobe_runs(
        strobe_log, strobe_rows, reference="truth", refs_deg=refs, t0=FAST[0], t1=FAST[1]
    )
    expected = OMEGA_DPS * LATENCY_S  # 39.8°
    for name in ("baseline", "tan_boost"):
        r = out[name]
        assert r.n_flashes >= 8 * len(refs)
        assert r.mean_lag_deg == pytest.approx(expected, rel=0.10), name
        assert r.mean_lag_ms == pytest.approx(LATENCY_S * 1000, rel=0.10), name
        assert r.mean_rate_dps == pytest.approx(OMEGA_DPS, rel=0.01)
    full = out["full"]
    assert abs(full.mean_lag_deg) < 2.0
    assert full.spread_deg < 2.0
    assert full.reference_label == "truth"


def test_magnetometer_reference_is_the_delayed_picture(
    strobe_log: ImuLog, strobe_rows: dict[str, np.ndarray]
) -> None:
    """Against the (late) magnetometer heading, the compensated estimate reads −ω·latency."""
    out = strobe_runs(strobe_log, strobe_rows, reference="mag", t0=FAST[0], t1=FAST[1])
    assert out["full"].mean_lag_deg == pytest.approx(-OMEGA_DPS * LATENCY_S, rel=0.10)
    assert "magnetometer" in out["full"].reference_label


def test_another_variant_as_reference(
    strobe_log: ImuLog, strobe_rows: dict[str, np.ndarray]
) -> None:
    out = strobe_runs(strobe_log, strobe_rows, reference="run:full", t0=FAST[0], t1=FAST[1])
    assert out["baseline"].mean_lag_deg == pytest.approx(OMEGA_DPS * LATENCY_S, rel=0.10)
    assert out["full"].mean_lag_deg == pytest.approx(0.0, abs=1e-9)
    assert out["baseline"].reference_label == "variant full"


def test_no_magnetometer_means_nothing_to_strobe(
    strobe_log: ImuLog, strobe_rows: dict[str, np.ndarray]
) -> None:
    no_mag = replace(strobe_log, mag=None)
    with pytest.raises(NothingToStrobeError, match="no magnetometer"):
        strobe_runs(no_mag, strobe_rows, reference="truth")


def test_a_window_at_rest_has_nothing_to_strobe(
    strobe_log: ImuLog, strobe_rows: dict[str, np.ndarray]
) -> None:
    with pytest.raises(NothingToStrobeError, match="nothing to strobe"):
        strobe_runs(strobe_log, strobe_rows, reference="truth", t0=0.0, t1=9.0)


def test_to_dict_is_json_ready(strobe_log: ImuLog, strobe_rows: dict[str, np.ndarray]) -> None:
    import json

    out = strobe_runs(strobe_log, strobe_rows, reference="truth", t0=FAST[0], t1=FAST[1])
    body = json.loads(json.dumps(out["full"].to_dict()))
    assert body["n_flashes"] == len(body["flashes"]) > 0
    assert set(body["flashes"][0]) == {"t", "angle_deg", "target_deg", "lag_deg"}
