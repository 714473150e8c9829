"""The CLI contracts: simulate, replay, metrics, variants; bad input -> exit 2, one line."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pandas as pd
import pytest

from estimator.cli import main
from estimator.params import PARAM_NAMES
from estimator.presets import PRESETS

REPLAY_COLS = ["variant", "t", *[f"r{i}" for i in range(9)], "wI_x", "wI_y", "wI_z", "wP_x", "wP_y", "wP_z",
               "gain_x", "gain_y", "gain_z", "spin_dps", "boost"]  # fmt: skip


@pytest.fixture(scope="module")
def strobe_csv(tmp_path_factory) -> Path:
    path = tmp_path_factory.mktemp("cli") / "strobe.csv"
    assert (
        main(["simulate", "strobe", "--out", str(path), "--seed", "3", "--set", "fast_revs=4"]) == 0
    )
    return path


def test_simulate_is_deterministic(tmp_path: Path, strobe_csv: Path) -> None:
    again = tmp_path / "again.csv"
    assert (
        main(["simulate", "strobe", "--out", str(again), "--seed", "3", "--set", "fast_revs=4"])
        == 0
    )
    assert again.read_bytes() == strobe_csv.read_bytes()
    other = tmp_path / "other.csv"
    assert (
        main(["simulate", "strobe", "--out", str(other), "--seed", "4", "--set", "fast_revs=4"])
        == 0
    )
    assert other.read_bytes() != strobe_csv.read_bytes()


def test_replay_writes_the_contract_columns(tmp_path: Path, strobe_csv: Path) -> None:
    out = tmp_path / "replay.csv"
    assert (
        main(
            [
                "replay",
                str(strobe_csv),
                "--variant",
                "baseline,full",
                "--set",
                "kp_rp=0.2",
                "--out",
                str(out),
            ]
        )
        == 0
    )
    df = pd.read_csv(out)
    assert list(df.columns) == [*REPLAY_COLS, "tilt_err_deg", "heading_err_deg"]
    assert df["variant"].unique().tolist() == ["baseline", "full"]
    n = len(pd.read_csv(strobe_csv, comment="#"))
    assert (df["variant"] == "full").sum() == n
    # full compensates the strobe log's 0.085 s mag latency; baseline lags by ~40° while spinning
    fast = df["spin_dps"] > 400
    heading = (
        df[fast].groupby("variant")["heading_err_deg"].apply(lambda s: s.abs().tail(100).mean())
    )
    assert heading["full"] < 2 < 20 < heading["baseline"]


def test_replay_without_truth_has_no_error_columns(tmp_path: Path, strobe_csv: Path) -> None:
    text = strobe_csv.read_text().splitlines()
    header = text[[i for i, line in enumerate(text) if not line.startswith("#")][0]].split(",")
    keep = [i for i, c in enumerate(header) if not c.startswith("true_")]
    plain = tmp_path / "plain.csv"
    plain.write_text(
        "\n".join(
            ",".join(line.split(",")[i] for i in keep) for line in text if not line.startswith("#")
        )
    )
    out = tmp_path / "replay.csv"
    assert (
        main(["replay", str(plain), "--variant", "exact", "--init", "identity", "--out", str(out)])
        == 0
    )
    assert list(pd.read_csv(out).columns) == REPLAY_COLS


def test_metrics_json(capsys, strobe_csv: Path) -> None:
    assert main(["metrics", str(strobe_csv), "--variant", "tan_boost,full", "--json"]) == 0
    table = json.loads(capsys.readouterr().out)
    assert set(table) == {"tan_boost", "full"}
    for row in table.values():
        assert {
            "tilt_rmse_deg",
            "tilt_max_deg",
            "heading_rmse_deg",
            "heading_max_deg",
            "recover_s",
        } <= set(row)
    assert table["full"]["heading_rmse_deg"] < table["tan_boost"]["heading_rmse_deg"]


def test_metrics_recover_time_on_the_dizzy_log(capsys) -> None:
    sample = Path(__file__).resolve().parents[2] / "sample_logs" / "dizzy_spin.csv"
    assert main(["metrics", str(sample), "--variant", "baseline,dizzy_proof", "--json"]) == 0
    table = json.loads(capsys.readouterr().out)
    assert table["dizzy_proof"]["recover_s"] == 0.0
    assert table["baseline"]["recover_s"] is None or table["baseline"]["recover_s"] > 30


def test_variants_json_lists_every_parameter(capsys) -> None:
    assert main(["variants", "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert list(data["presets"]) == list(PRESETS)
    assert set(data["params"]) == set(PARAM_NAMES)
    assert all(d["description"] for d in data["params"].values())
    assert main(["variants"]) == 0
    assert "spin_cutoff_dps" in capsys.readouterr().out


@pytest.mark.parametrize(
    ("args", "fragment"),
    [
        (["--variant", "baseline", "--set", "kp_rpp=1"], "kp_rpp"),
        (["--variant", "baseline", "--set", "kp_rp=-1"], "kp_rp must be >= 0"),
        (["--variant", "nosuch"], "unknown variant 'nosuch'"),
        (["--variant", "baseline", "--set", "novalue"], "name=value"),
    ],
)
def test_bad_parameters_exit_2_with_one_line(
    tmp_path: Path, capsys, strobe_csv: Path, args, fragment
) -> None:
    code = main(["replay", str(strobe_csv), *args, "--out", str(tmp_path / "o.csv")])
    err = capsys.readouterr().err
    assert code == 2 and fragment in err and err.count("\n") == 1
    assert not (tmp_path / "o.csv").exists()


@pytest.mark.parametrize(
    ("content", "fragment"),
    [
        ("t,gx,gy,gz,ax,ay,az\n0,0,0,0,0,0,-1\n0.1,0,zz,0,0,0,-1\n", "line 3, column gy"),
        ("t,gx,gy,gz,ax,ay,az\n0,0,0,0,0,0,-1\n0,0,0,0,0,0,-1\n", "line 3, column t"),
        ("t,gx,gy\n0,0,0\n", "columns ['t', 'gx', 'gy']"),
    ],
)
def test_bad_log_exits_2_naming_line_and_column(
    tmp_path: Path, capsys, content: str, fragment: str
) -> None:
    bad = tmp_path / "bad.csv"
    bad.write_text(content)
    code = main(["metrics", str(bad), "--variant", "baseline"])
    err = capsys.readouterr().err
    assert code == 2 and fragment in err and err.count("\n") == 1 and "Traceback" not in err


def test_missing_file_exits_2(capsys, tmp_path: Path) -> None:
    assert (
        main(["replay", str(tmp_path / "nope.csv"), "--variant", "baseline", "--out", "x.csv"]) == 2
    )
    assert "nope.csv" in capsys.readouterr().err


def test_console_entry_point_runs_as_a_process(strobe_csv: Path) -> None:
    proc = subprocess.run(
        [sys.executable, "-m", "estimator.cli", "metrics", str(strobe_csv), "--variant", "bad!"],
        capture_output=True, text=True, check=False,
    )  # fmt: skip
    assert (
        proc.returncode == 2 and "unknown variant" in proc.stderr and "Traceback" not in proc.stderr
    )


@pytest.mark.parametrize(
    ("args", "fragment"),
    [
        (["nosuch"], "nosuch"),
        (["strobe", "--set", "rpmm=3"], "rpmm"),
        (["strobe", "--set", "rpm=fast"], "rpm"),
    ],
)
def test_simulate_bad_input_exits_2(tmp_path: Path, capsys, args: list[str], fragment: str) -> None:
    out = tmp_path / "x.csv"
    assert main(["simulate", *args, "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert fragment in err and err.count("\n") == 1 and not out.exists()


def test_replay_and_metrics_take_peers(tmp_path: Path, capsys, strobe_csv: Path) -> None:
    out = tmp_path / "peers.csv"
    assert main(["replay", str(strobe_csv), "--variant", "full,vqf", "--out", str(out)]) == 0
    df = pd.read_csv(out)
    vqf = df[df["variant"] == "vqf"]
    assert vqf["r8"].notna().all() and vqf["wI_x"].isna().all()  # no DCM integrators in a peer
    assert main(["metrics", str(strobe_csv), "--variant", "vqf,fusion", "--json"]) == 0
    table = json.loads(capsys.readouterr().out)
    assert table["vqf"]["tilt_rmse_deg"] < 5
