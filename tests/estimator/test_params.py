"""Parameter validation: one function, the same messages for CLI, API and permalinks."""

from __future__ import annotations

import pytest

from estimator.errors import ParamError
from estimator.params import PARAM_NAMES, DcmParams, param_docs, param_schema, resolve_params
from estimator.presets import DESCRIPTIONS, PRESETS, get_preset, variant_params

BASE = DcmParams()


@pytest.mark.parametrize(
    ("overrides", "field", "fragment"),
    [
        ({"kp_rpp": 1}, "kp_rpp", "unknown parameter"),
        ({"kp_rp": -1}, "kp_rp", ">= 0"),
        ({"kp_rp": "nan"}, "kp_rp", "finite"),
        ({"ki_yaw": float("inf")}, "ki_yaw", "finite"),
        ({"kp_rp": "abc"}, "kp_rp", "number"),
        ({"spin_cutoff_dps": 0}, "spin_cutoff_dps", "> 0"),
        ({"gain_clamp": 1.0}, "gain_clamp", "< 1"),
        ({"gain_clamp": -0.1}, "gain_clamp", ">= 0"),
        ({"update": "quadratic"}, "update", "linear"),
        ({"dizzy_proof": "maybe"}, "dizzy_proof", "boolean"),
        ({"boost_hi_dps": 10}, "boost_hi_dps", "boost_lo_dps"),
        ({"autocal_tau_s": 0}, "autocal_tau_s", "> 0"),
        ({"mag_latency_s": -0.01}, "mag_latency_s", ">= 0"),
    ],
)
def test_bad_override_names_the_parameter(overrides: dict, field: str, fragment: str) -> None:
    with pytest.raises(ParamError) as info:
        resolve_params(BASE, overrides)
    assert info.value.field == field
    assert field in str(info.value) and fragment in str(info.value)


def test_command_line_strings_are_converted() -> None:
    p = resolve_params(BASE, {"kp_rp": "0.2", "dizzy_proof": "true", "update": "exact"})
    assert (p.kp_rp, p.dizzy_proof, p.update) == (0.2, True, "exact")


def test_direct_construction_is_validated_too() -> None:
    with pytest.raises(ParamError, match="kp_yaw"):
        DcmParams(kp_yaw=-0.5)


def test_schema_carries_every_parameter_with_its_docstring() -> None:
    props = param_schema()["properties"]
    assert set(props) == set(PARAM_NAMES)
    docs = param_docs()
    for name in PARAM_NAMES:
        assert len(docs[name]["description"]) > 20, name
    assert "°/s" in docs["spin_cutoff_dps"]["description"]
    assert docs["kp_rp"]["default"] == 0.142


def test_presets_match_the_design_table() -> None:
    table = {  # dizzy_proof, gain_boost, autocal, update, mag_latency_comp
        "baseline": (False, False, False, "linear", False),
        "dizzy_proof": (True, False, False, "linear", False),
        "boosted": (True, True, False, "linear", False),
        "autocal": (True, True, True, "linear", False),
        "tan_boost": (True, True, True, "tan_boost", False),
        "full": (True, True, True, "tan_boost", True),
        "exact": (True, True, True, "exact", True),
    }
    assert list(PRESETS) == [*table, "tuned"] and set(DESCRIPTIONS) == {*table, "tuned"}
    for name, row in table.items():
        p = PRESETS[name]
        assert (p.dizzy_proof, p.gain_boost, p.autocal, p.update, p.mag_latency_comp) == row, name
        assert (p.kp_rp, p.ki_rp, p.kp_yaw, p.ki_yaw) == (0.142, 0.0089, 0.116, 0.0012)
    # `tuned` (docs/evaluation.md): swept gains, every mechanism of the note kept on.
    t = PRESETS["tuned"]
    assert (t.dizzy_proof, t.gain_boost, t.autocal, t.update, t.mag_latency_comp) == (
        True, True, True, "exact", True,
    )  # fmt: skip
    assert t.boost_hi_dps > t.boost_lo_dps and t.gain_clamp > 0


def test_unknown_preset_lists_the_known_ones() -> None:
    with pytest.raises(ParamError, match="baseline"):
        get_preset("dizzyproof")


def test_variant_params_applies_overrides() -> None:
    assert variant_params("boosted", {"kp_rp": 0.3}).kp_rp == 0.3
    assert PRESETS["boosted"].kp_rp == 0.142
