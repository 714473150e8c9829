"""GET /api/variants: presets, parameter schema and series vocabulary, from the estimator."""

from __future__ import annotations

from pathlib import Path

from fastapi.testclient import TestClient
from server_helpers import make_settings

from estimator.custom_variants import CustomVariant, save_custom_variant
from estimator.params import PARAM_NAMES
from estimator.peers import PEER_SERIES_DOCS, VqfParams
from estimator.presets import PRESETS
from estimator.setup import SERIES_DOCS
from server.app import create_app

PEERS = ["vqf", "vqf_offline", "fusion"]


def test_lists_every_preset_then_the_peers_with_full_parameter_sets(client: TestClient) -> None:
    body = client.get("/api/variants").json()
    assert [p["name"] for p in body["presets"]] == [*PRESETS, *PEERS]
    for preset in body["presets"]:
        assert preset["description"]
        assert set(preset["params"]) == set(preset["param_schema"]["properties"])
        if preset["kind"] == "dcm":
            assert preset["params"] == PRESETS[preset["name"]].to_dict()
    vqf = next(p for p in body["presets"] if p["name"] == "vqf")
    assert vqf["kind"] == "vqf" and vqf["params"] == VqfParams().__dict__
    assert "tau_acc_s" in vqf["param_schema"]["properties"]


def test_saved_custom_variants_are_listed(tmp_path: Path) -> None:
    variants_file = tmp_path / "variants.json"
    save_custom_variant(
        CustomVariant(name="my_spin", kind="dcm", base="full", params={"kp_rp": 0.4}),
        path=variants_file,
    )
    settings = make_settings(tmp_path / "data", variants_file=variants_file)
    with TestClient(create_app(settings)) as client:
        entry = client.get("/api/variants").json()["presets"][-1]
        assert (entry["name"], entry["kind"], entry["base"]) == ("my_spin", "dcm", "full")
        assert entry["params"]["kp_rp"] == 0.4


def test_param_schema_carries_the_docstrings(client: TestClient) -> None:
    schema = client.get("/api/variants").json()["param_schema"]
    assert set(schema["properties"]) == set(PARAM_NAMES)
    assert "1/s" in schema["properties"]["kp_rp"]["description"]


def test_series_vocabulary_has_units(client: TestClient) -> None:
    series = client.get("/api/variants").json()["series"]
    assert set(series) == set(SERIES_DOCS) | set(PEER_SERIES_DOCS)
    assert series["spin_dps"]["unit"] == "deg/s"
