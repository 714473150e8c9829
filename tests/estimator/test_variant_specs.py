"""One entry point for every variant: presets, peers and saved custom variants."""

from __future__ import annotations

import json

import numpy as np
import pytest

from estimator.custom_variants import CustomVariant, load_custom_variants, save_custom_variant
from estimator.errors import ParamError
from estimator.presets import PRESETS
from estimator.scenarios import simulate
from estimator.variants import (
    VARIANT_KINDS,
    known_variant_names,
    resolve_variant,
    run_spec,
    variant_catalog,
)


@pytest.fixture(scope="module")
def log():
    return simulate("strobe")


@pytest.fixture
def variants_file(tmp_path, monkeypatch):
    path = tmp_path / "variants.json"
    monkeypatch.setenv("DIZZY_VARIANTS_FILE", str(path))
    return path


def test_presets_and_peers_resolve() -> None:
    assert resolve_variant("full").kind == "dcm"
    assert resolve_variant("full").params == PRESETS["full"].to_dict()
    assert resolve_variant("vqf").params["tau_acc_s"] == 3.0
    assert resolve_variant("vqf_offline").kind == "vqf_offline"
    assert resolve_variant("fusion", {"gain": "0.3"}).params["gain"] == 0.3
    assert set(VARIANT_KINDS) == {"dcm", "vqf", "vqf_offline", "fusion"}


@pytest.mark.parametrize(
    ("name", "overrides", "field"),
    [
        ("nope", None, "variant"),
        ("full", {"kp_rpp": 1}, "kp_rpp"),
        ("full", {"kp_rp": -1}, "kp_rp"),
        ("vqf", {"kp_rp": 1}, "kp_rp"),
        ("vqf", {"tau_acc_s": "abc"}, "tau_acc_s"),
        ("fusion", {"use_mag": "maybe"}, "use_mag"),
    ],
)
def test_errors_name_the_field(name, overrides, field, variants_file) -> None:
    with pytest.raises(ParamError) as info:
        resolve_variant(name, overrides)
    assert info.value.field == field


def test_key_is_stable_and_follows_the_params() -> None:
    a, b = resolve_variant("full"), resolve_variant("full", {})
    assert a.key() == b.key() and len(a.key()) == 16
    assert resolve_variant("full", {"kp_rp": 0.2}).key() != a.key()
    assert resolve_variant("vqf").key() != resolve_variant("vqf_offline").key()
    assert resolve_variant("exact").key() != a.key()


@pytest.mark.parametrize("name", ["baseline", "full", "vqf", "vqf_offline", "fusion"])
def test_run_spec_has_the_run_result_shape(name, log) -> None:
    result = run_spec(log, resolve_variant(name))
    assert result.t.shape == log.t.shape
    for key in [*(f"r{i}" for i in range(9)), "tilt_err_deg", "heading_err_deg"]:
        assert result.series[key].shape == log.t.shape, key
    assert np.nanmedian(result.series["tilt_err_deg"]) < 2.0
    R = result.rmat
    assert R.shape == (log.n_samples, 3, 3)


def test_custom_variant_round_trip(variants_file, log) -> None:
    spec = resolve_variant("full", {"kp_rp": 0.3})
    save_custom_variant(CustomVariant("my_dcm", spec.kind, "full", spec.params, "mine"))
    save_custom_variant(
        CustomVariant("slow_vqf", "vqf", "vqf", resolve_variant("vqf", {"tau_acc_s": 6}).params)
    )
    mine = resolve_variant("my_dcm")
    assert mine.kind == "dcm" and mine.params == spec.params and mine.key() == spec.key()
    assert resolve_variant("my_dcm", {"ki_rp": 0}).params["ki_rp"] == 0.0
    assert resolve_variant("slow_vqf").params["tau_acc_s"] == 6.0
    assert {"my_dcm", "slow_vqf"} <= set(known_variant_names())
    assert run_spec(log, mine).series["r0"].shape == log.t.shape
    data = json.loads(variants_file.read_text())
    assert data["version"] == 1 and set(data["variants"]) == {"my_dcm", "slow_vqf"}


def test_custom_names_cannot_shadow_builtins(variants_file) -> None:
    for name in ("full", "vqf", "1abc", "bad name"):
        with pytest.raises(ParamError) as info:
            save_custom_variant(CustomVariant(name, "dcm", "full", PRESETS["full"].to_dict()))
        assert info.value.field == "name"
    assert load_custom_variants() == {}


def test_broken_variants_file_is_reported(variants_file) -> None:
    variants_file.write_text("{not json")
    with pytest.raises(ParamError) as info:
        resolve_variant("anything")
    assert info.value.field == "variants_file"


def test_catalog_lists_everything_with_schemas(variants_file) -> None:
    spec = resolve_variant("fusion", {"gain": 1.0})
    save_custom_variant(CustomVariant("fast_fusion", "fusion", "fusion", spec.params))
    catalog = variant_catalog()
    names = [v["name"] for v in catalog]
    assert names == [*PRESETS, "vqf", "vqf_offline", "fusion", "fast_fusion"]
    for entry in catalog:
        assert {"name", "kind", "description", "params", "param_schema"} <= set(entry)
        props = entry["param_schema"]["properties"]
        assert set(props) == set(entry["params"]), entry["name"]
        assert all(len(p.get("description", "")) > 10 for p in props.values()), entry["name"]
    assert catalog[-1]["params"]["gain"] == 1.0 and catalog[-1]["base"] == "fusion"
    json.dumps(catalog)  # serialisable as is


def test_tuned_is_still_dizzy_proof() -> None:
    """The note's headline test on `tuned`: after 10 min at 78 RPM the tilt error stays < 2°."""
    from estimator.metrics import spin_end

    log = simulate("dizzy_spin")
    spin_dps = np.degrees(np.linalg.norm(log.gyro, axis=1))
    stop, _ = spin_end(log.t, spin_dps)
    tilt = run_spec(log, resolve_variant("tuned")).series["tilt_err_deg"]
    assert np.nanmax(tilt[log.t >= log.t[stop]]) < 2.0
