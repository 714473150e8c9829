"""The named estimator variants: complete ``DcmParams`` built by difference from ``baseline``.

Each preset adds one of the note's fixes to the previous one (DESIGN.md, "Presets").
"""

from __future__ import annotations

from dataclasses import replace
from typing import Any

from estimator.errors import ParamError
from estimator.params import DcmParams, resolve_params

_baseline = DcmParams()
_dizzy_proof = replace(_baseline, dizzy_proof=True)
_boosted = replace(_dizzy_proof, gain_boost=True)
_autocal = replace(_boosted, autocal=True)
_tan_boost = replace(_autocal, update="tan_boost")
_full = replace(_tan_boost, mag_latency_comp=True)
_exact = replace(_full, update="exact")
# Found by the sweep in docs/evaluation.md (BROAD trials 02, 07, 30 + the dizzy_spin and
# autocal simulations, mean inclination RMSE); every mechanism of the note stays on.
_tuned = replace(
    _exact,
    kp_rp=0.063, ki_rp=0.016, kp_yaw=0.06, ki_yaw=0.0006, spin_cutoff_dps=19.0,
    boost_lo_dps=82.0, boost_hi_dps=111.0, autocal_tau_s=24.0, gain_clamp=0.028,
    mag_latency_s=0.057,
)  # fmt: skip

PRESETS: dict[str, DcmParams] = {
    "baseline": _baseline,
    "dizzy_proof": _dizzy_proof,
    "boosted": _boosted,
    "autocal": _autocal,
    "tan_boost": _tan_boost,
    "full": _full,
    "exact": _exact,
    "tuned": _tuned,
}

DESCRIPTIONS: dict[str, str] = {
    "baseline": "MatrixPilot DCM before the note: linear update, no spin handling (gets dizzy).",
    "dizzy_proof": "baseline + drift integrators frozen while spinning (fix 1).",
    "boosted": "dizzy_proof + proportional feedback boosted with spin rate (fix 2).",
    "autocal": "boosted + automatic gyro gain calibration (fix 3).",
    "tan_boost": "autocal + tan boost correction of the linearized rotation update (fix 4).",
    "full": "The note's final 2011 estimator: tan_boost + magnetometer latency compensation (fix 5).",
    "exact": "full with the exact (Rodrigues) rotation update instead of the tan boost.",
    "tuned": "exact with gains swept on BROAD + simulated spins (docs/evaluation.md): low Kp, mild boost, slow autocal.",
}


def get_preset(name: str) -> DcmParams:
    """The preset called ``name``.

    Raises:
        ParamError: listing the known presets.
    """
    try:
        return PRESETS[name]
    except KeyError:
        raise ParamError(
            f"unknown variant {name!r}; known presets: {', '.join(PRESETS)}", field="variant"
        ) from None


def variant_params(preset: str, overrides: dict[str, Any] | None = None) -> DcmParams:
    """The preset ``preset`` with ``overrides`` applied and validated."""
    return resolve_params(get_preset(preset), overrides)
