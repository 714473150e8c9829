"""Sweeps on a local Dask cluster: best = best in the table, resume, saved variant."""

from __future__ import annotations

import math

import pandas as pd
import pytest

from estimator.custom_variants import CustomVariant, save_custom_variant
from estimator.errors import ParamError
from estimator.scenarios import simulate
from estimator.sweep import (
    grid_points,
    make_client,
    parse_grid,
    parse_range,
    random_points,
    read_table,
    run_sweep,
)
from estimator.variants import resolve_variant

SHORT = {"rest_before_s": 2.0, "rest_after_s": 3.0}


@pytest.fixture(scope="module")
def client():
    c = make_client(workers=2, processes=False)
    yield c
    cluster = c.cluster
    c.close()
    cluster.close()


@pytest.fixture(scope="module")
def logs():
    return {
        "strobe": simulate("strobe"),
        "dive": simulate("spinning_dive", overrides={"gain_err_z": 0.02}),
    }


def test_parse_grid_and_range() -> None:
    assert parse_grid("kp_rp=0.1:1.0:4").values == (0.1, 0.4, 0.7, 1.0)
    assert parse_grid("ki_rp=0.001:0.1:3:log").values == pytest.approx((0.001, 0.01, 0.1))
    assert parse_grid("update=exact,tan_boost").values == ("exact", "tan_boost")
    r = parse_range("kp_rp=0.05:2:log")
    assert (r.lo, r.hi, r.log_scale) == (0.05, 2.0, True)
    for bad in ("kp_rp", "kp_rp=a:b:3", "kp_rp=1:2:0", "kp_rp=0:1:3:lin"):
        with pytest.raises(ParamError):
            parse_grid(bad)
    with pytest.raises(ParamError):
        parse_range("kp_rp=2:1")


def test_points() -> None:
    pts = grid_points([parse_grid("a=1,2"), parse_grid("b=3,4,5")])
    assert len(pts) == 6 and pts[0] == {"a": "1", "b": "3"}
    rnd = random_points([parse_range("kp_rp=0.1:1:log"), parse_grid("x=u,v")], 50, seed=3)
    assert len(rnd) == 50 and all(0.1 <= p["kp_rp"] <= 1 for p in rnd)
    assert rnd == random_points([parse_range("kp_rp=0.1:1:log"), parse_grid("x=u,v")], 50, seed=3)


def test_sweep_best_resume_and_save(tmp_path, client, logs) -> None:
    out = tmp_path / "results.csv"
    points = grid_points([parse_grid("kp_rp=0.05:0.6:3"), parse_grid("ki_rp=0,0.01")])
    first = run_sweep("full", points[:4], logs, out=out, client=client, progress=False,
                      metric="heading_rmse_deg")  # fmt: skip
    assert (first.ran, first.done_before) == (4, 0)
    assert len(read_table(out)) == 4
    calls = []
    second = run_sweep("full", points, logs, out=out, client=client, metric="heading_rmse_deg",
                       progress=lambda done, total: calls.append((done, total)))  # fmt: skip
    assert (second.ran, second.done_before) == (2, 4)  # only the new sets ran
    assert calls[-1] == (2, 2)
    table = second.table
    assert len(table) == 6 and table["key"].is_unique
    assert set(table.columns) >= {"kp_rp", "ki_rp", "objective", "incl_rmse_deg@strobe"}
    # the objective is the mean of the per-log metric; the best is the table's minimum
    per_log = table[["heading_rmse_deg@strobe", "heading_rmse_deg@dive"]].mean(axis=1)
    pd.testing.assert_series_equal(per_log, table["objective"], check_names=False)
    best_row = table.loc[table["objective"].idxmin()]
    assert second.best["key"] == best_row["key"]
    assert second.best_spec.params["kp_rp"] == pytest.approx(best_row["kp_rp"])
    assert second.best_spec.params["ki_rp"] == pytest.approx(best_row["ki_rp"])
    # re-running is a no-op
    assert run_sweep("full", points, logs, out=out, client=client, progress=False,
                     metric="heading_rmse_deg").ran == 0  # fmt: skip
    # the best set saved as a custom variant resolves to the same parameters
    vfile = tmp_path / "variants.json"
    spec = second.best_spec
    save_custom_variant(CustomVariant("swept", spec.kind, "full", spec.params), path=vfile)
    assert resolve_variant("swept", variants_file=vfile).key() == spec.key()


def test_invalid_points_are_recorded_and_typos_abort(tmp_path, client, logs) -> None:
    out = tmp_path / "r.csv"
    points = [{"boost_hi_dps": 10.0}, {"kp_rp": 0.2}]  # 10 < boost_lo_dps
    result = run_sweep("boosted", points, logs, out=out, client=client, progress=False)
    table = result.table
    assert len(table) == 2
    bad = table[table["boost_hi_dps"] == 10.0].iloc[0]
    assert "boost_hi_dps" in bad["error"] and math.isnan(bad["objective"])
    assert result.best["kp_rp"] == 0.2
    with pytest.raises(ParamError, match="kp_rpp"):
        run_sweep("boosted", [{"kp_rpp": 1}], logs, out=out, client=client, progress=False)
    with pytest.raises(ParamError, match="metric"):
        run_sweep("boosted", points, logs, out=out, client=client, metric="nope")


def test_peer_sweep(tmp_path, client, logs) -> None:
    points = grid_points([parse_grid("tau_acc_s=1,3")])
    result = run_sweep("vqf", points, logs, out=tmp_path / "v.csv", client=client, progress=False)
    assert result.ran == 2 and result.best_spec.kind == "vqf"
    assert (result.table["error"].fillna("") == "").all()
