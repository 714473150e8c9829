"""GET /api/variants: presets, parameter schema and series vocabulary, from the estimator."""

from __future__ import annotations

from fastapi.testclient import TestClient

from estimator.params import PARAM_NAMES
from estimator.presets import PRESETS
from estimator.setup import SERIES_DOCS


def test_lists_every_preset_with_its_full_parameter_set(client: TestClient) -> None:
    body = client.get("/api/variants").json()
    assert [p["name"] for p in body["presets"]] == list(PRESETS)
    for preset in body["presets"]:
        assert preset["params"] == PRESETS[preset["name"]].to_dict()
        assert preset["description"]


def test_param_schema_carries_the_docstrings(client: TestClient) -> None:
    schema = client.get("/api/variants").json()["param_schema"]
    assert set(schema["properties"]) == set(PARAM_NAMES)
    assert "1/s" in schema["properties"]["kp_rp"]["description"]


def test_series_vocabulary_has_units(client: TestClient) -> None:
    series = client.get("/api/variants").json()["series"]
    assert set(series) == set(SERIES_DOCS)
    assert series["spin_dps"]["unit"] == "deg/s"
