"""``dizzy evaluate`` and ``dizzy sweep``: output formats, chart, errors, a sweep on a cluster."""

from __future__ import annotations

import json

import pandas as pd
import pytest

from estimator.cli_eval import main, parse_variant_sets
from estimator.custom_variants import load_custom_variants
from estimator.errors import ParamError
from estimator.importers import dizzy_csv
from estimator.scenarios import simulate


@pytest.fixture(scope="module")
def log_files(tmp_path_factory):
    folder = tmp_path_factory.mktemp("logs")
    paths = []
    for name, overrides in (("strobe", {}), ("dive", {"gain_err_z": 0.02})):
        log = simulate("strobe" if name == "strobe" else "spinning_dive", overrides=overrides)
        path = folder / f"{name}.csv"
        dizzy_csv.write(log, path)
        paths.append(str(path))
    return paths


def test_evaluate_table(log_files, capsys) -> None:
    assert main(["evaluate", *log_files, "--variant", "baseline,full", "--variant", "vqf"]) == 0
    out = capsys.readouterr().out
    assert "== strobe" in out and "== dive" in out and "== overall" in out
    assert out.count("vqf") == 3 and "incl_rmse_deg" in out


def test_evaluate_json_csv_and_chart(log_files, tmp_path, capsys) -> None:
    chart = tmp_path / "scores.png"
    assert main(["evaluate", log_files[0], "--variant", "full,fusion", "--set", "full:kp_rp=0.3",
                 "--json", "--chart", str(chart)]) == 0  # fmt: skip
    data = json.loads(capsys.readouterr().out)
    assert data["variants"]["full"]["params"]["kp_rp"] == 0.3
    assert set(data["scores"]["strobe"]) == {"full", "fusion"}
    assert data["scores"]["strobe"]["full"]["incl_rmse_deg"] < 2.0
    assert chart.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert main(["evaluate", *log_files, "--variant", "exact", "--csv"]) == 0
    lines = capsys.readouterr().out.strip().splitlines()
    assert lines[0].startswith("log,variant,incl_rmse_deg") and len(lines) == 4


@pytest.mark.parametrize(
    ("args", "fragment"),
    [
        (["--variant", "nope"], "unknown variant"),
        (["--variant", "vqf", "--set", "kp_rp=1"], "kp_rp"),
        (["--variant", "full", "--set", "vqf:tau_acc_s=1"], "not one of the --variant"),
    ],
)
def test_evaluate_errors_exit_2(log_files, capsys, args, fragment) -> None:
    assert main(["evaluate", log_files[0], *args]) == 2
    err = capsys.readouterr().err
    assert fragment in err and err.count("\n") == 1


def test_parse_variant_sets() -> None:
    sets = parse_variant_sets(["kp_rp=1", "vqf:tau_acc_s=2"], ["full", "vqf"])
    assert sets == {"full": {"kp_rp": "1"}, "vqf": {"kp_rp": "1", "tau_acc_s": "2"}}
    with pytest.raises(ParamError):
        parse_variant_sets(["kp_rp"], ["full"])


@pytest.fixture(scope="module")
def scheduler():
    from dask.distributed import LocalCluster

    cluster = LocalCluster(n_workers=2, threads_per_worker=1, processes=False,
                           dashboard_address=":0")  # fmt: skip
    yield cluster.scheduler_address
    cluster.close()


def test_sweep_on_a_cluster_saves_the_best(log_files, tmp_path, scheduler, capsys) -> None:
    out, vfile = tmp_path / "sweep.csv", tmp_path / "variants.json"
    args = ["sweep", "--preset", "boosted", "--grid", "kp_rp=0.1:0.5:3", "--grid", "ki_rp=0,0.01",
            "--logs", *log_files, "--scheduler", scheduler, "--out", str(out), "--no-progress",
            "--save-as", "my_best", "--variants-file", str(vfile)]  # fmt: skip
    assert main(args) == 0
    text = capsys.readouterr().out
    assert "6 parameter sets run, 0 already" in text and "saved as variant 'my_best'" in text
    table = pd.read_csv(out)
    best = table.loc[table["objective"].idxmin()]
    saved = load_custom_variants(vfile)["my_best"]
    assert saved.kind == "dcm" and saved.base == "boosted"
    assert saved.params["kp_rp"] == pytest.approx(best["kp_rp"])
    assert saved.source["objective"] == pytest.approx(best["objective"])
    assert main(args) == 0  # resumed: nothing to do
    assert "0 parameter sets run, 6 already" in capsys.readouterr().out
    assert (
        main(["evaluate", log_files[0], "--variant", "my_best", "--variants-file", str(vfile)]) == 0
    )


def test_sweep_argument_errors(log_files, tmp_path, capsys) -> None:
    base = ["sweep", "--preset", "full", "--logs", log_files[0], "--out", str(tmp_path / "o.csv")]
    assert main([*base, "--random", "3"]) == 2
    assert "--range" in capsys.readouterr().err
    assert main(base) == 2
    assert main([*base, "--grid", "kp_rp=1,2", "--save-as", "full"]) == 2
    assert "built-in" in capsys.readouterr().err
