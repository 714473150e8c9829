"""Every estimator variant behind one entry point: DCM presets, peers, saved custom variants.

Callers (CLI, server, sweeps) never branch on the kind themselves:

    spec = resolve_variant("full", {"kp_rp": 0.3})      # or "vqf", "fusion", "my_tuned"
    result = run_spec(log, spec)                          # .t, .series as run.RunResult
    variant_catalog()                                     # GET /api/variants

Names: the DCM presets of ``presets.PRESETS`` (kind ``dcm``), ``vqf`` (VQF's causal batch
update), ``vqf_offline`` (VQF's acausal offline version), ``fusion`` (x-io Fusion AHRS), and
the custom variants saved in ``custom_variants`` (the kind of the variant they were derived
from). Overrides are validated against the kind's parameter dataclass; an error names the
field, exactly as ``params.resolve_params`` does for the DCM.
"""

from __future__ import annotations

import hashlib
import json
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

import numpy as np

from estimator.custom_variants import PEER_NAMES, load_custom_variants
from estimator.errors import ParamError
from estimator.log import ImuLog
from estimator.params import DcmParams, dataclass_schema, param_schema, resolve_dataclass
from estimator.peers import FusionParams, PeerResult, VqfParams, run_fusion, run_vqf
from estimator.presets import DESCRIPTIONS, PRESETS
from estimator.run import KernelInputs, RunResult, run_variant

VARIANT_KINDS: tuple[str, ...] = ("dcm", "vqf", "vqf_offline", "fusion")
"""Every kind of estimator a variant can be."""

PARAM_CLASSES: dict[str, type] = {
    "dcm": DcmParams,
    "vqf": VqfParams,
    "vqf_offline": VqfParams,
    "fusion": FusionParams,
}
PEER_DESCRIPTIONS: dict[str, str] = {
    "vqf": "VQF (Laidig & Seel 2023), causal C++ batch update; 9D with a magnetometer, else 6D.",
    "vqf_offline": "VQF's offline (acausal, forward-backward) version: a reference, not real-time.",
    "fusion": "x-io Fusion AHRS (revised Madgwick) with acceleration/magnetic rejection.",
}
assert set(PEER_DESCRIPTIONS) == set(PEER_NAMES)


@dataclass(frozen=True)
class VariantSpec:
    """A fully resolved variant: what to run and with which complete parameter set.

    Attributes:
        kind: one of ``VARIANT_KINDS``.
        preset: the name it was resolved from (preset, peer or custom variant).
        params: the complete, validated parameter set, name -> JSON value.
    """

    kind: str
    preset: str
    params: dict[str, Any]

    def key(self) -> str:
        """A stable 16-hex-digit hash of (kind, params): equal runs share it, whatever the name."""
        blob = json.dumps({"kind": self.kind, "params": self.params}, sort_keys=True)
        return hashlib.sha256(blob.encode()).hexdigest()[:16]

    def typed_params(self) -> DcmParams | VqfParams | FusionParams:
        """The parameters as their dataclass (``DcmParams``, ``VqfParams`` or ``FusionParams``)."""
        return PARAM_CLASSES[self.kind](**self.params)

    def to_dict(self) -> dict[str, Any]:
        return {"kind": self.kind, "preset": self.preset, "params": dict(self.params)}


def known_variant_names(variants_file: str | Path | None = None) -> list[str]:
    """Presets, then peers, then saved custom variants."""
    return [*PRESETS, *PEER_NAMES, *load_custom_variants(variants_file)]


def resolve_variant(
    preset: str,
    overrides: dict[str, Any] | None = None,
    *,
    variants_file: str | Path | None = None,
) -> VariantSpec:
    """The variant called ``preset`` with ``overrides`` applied and validated.

    Args:
        preset: a DCM preset, ``vqf``, ``vqf_offline``, ``fusion`` or a saved custom variant.
        overrides: parameter name -> value (strings allowed, as from ``--set``).
        variants_file: the custom variants file (default: see ``custom_variants.variants_path``).

    Raises:
        ParamError: unknown variant (field ``variant``) or a bad override (its name).
    """
    if preset in PRESETS:
        kind, base = "dcm", PRESETS[preset]
    elif preset in PEER_NAMES:
        kind, base = preset, PARAM_CLASSES[preset]()
    else:
        custom = load_custom_variants(variants_file).get(preset)
        if custom is None:
            known = ", ".join(known_variant_names(variants_file))
            raise ParamError(f"unknown variant {preset!r}; known: {known}", field="variant")
        if custom.kind not in VARIANT_KINDS:
            raise ParamError(
                f"custom variant {preset!r} has unknown kind {custom.kind!r}", field="variant"
            )
        kind = custom.kind
        base = resolve_dataclass(PARAM_CLASSES[kind](), custom.params)
    params = resolve_dataclass(base, overrides)
    return VariantSpec(kind=kind, preset=preset, params=asdict(params))


def run_spec(
    log: ImuLog,
    spec: VariantSpec,
    *,
    init: str = "sensors",
    inputs: KernelInputs | None = None,
    dtype: type = np.float64,
) -> RunResult | PeerResult:
    """Replay ``log`` through ``spec``.

    Args:
        log: a replayable log.
        spec: from :func:`resolve_variant`.
        init: the DCM's initial attitude (``sensors``/``identity``); peers start themselves
            from their first samples and ignore it.
        inputs: the log's prepared DCM arrays, to share them between DCM variants.
        dtype: of the DCM's output series (``float32`` halves them, for plotting); peers
            return float64.

    Returns:
        A result with ``.t`` (N,) s and ``.series`` (name -> (N,) float64): ``r0..r8`` and, with
        truth, ``tilt_err_deg``/``heading_err_deg`` for every kind; the DCM's own series
        (``setup.SERIES_DOCS``) or the peer's (``peers.PEER_SERIES_DOCS``).
    """
    params = spec.typed_params()
    if spec.kind == "dcm":
        assert isinstance(params, DcmParams)
        return run_variant(log, params, init=init, inputs=inputs, dtype=dtype)
    if spec.kind == "fusion":
        assert isinstance(params, FusionParams)
        return run_fusion(log, params)
    assert isinstance(params, VqfParams)
    return run_vqf(log, params, offline=spec.kind == "vqf_offline")


def schema_for(kind: str) -> dict[str, Any]:
    """JSON schema of the kind's parameter dataclass (docstrings as ``description``)."""
    if kind == "dcm":
        return param_schema()
    return dataclass_schema(PARAM_CLASSES[kind])


def variant_catalog(variants_file: str | Path | None = None) -> list[dict[str, Any]]:
    """Every variant, for ``GET /api/variants`` and ``dizzy variants``.

    Returns:
        A list of ``{name, kind, description, params, param_schema}`` (plus ``base`` and
        ``source`` for custom variants): presets first, then peers, then custom variants.
    """
    out: list[dict[str, Any]] = []
    for name, p in PRESETS.items():
        out.append({"name": name, "kind": "dcm", "description": DESCRIPTIONS.get(name, ""),
                    "params": p.to_dict(), "param_schema": schema_for("dcm")})  # fmt: skip
    for name in PEER_NAMES:
        out.append({"name": name, "kind": name, "description": PEER_DESCRIPTIONS[name],
                    "params": asdict(PARAM_CLASSES[name]()), "param_schema": schema_for(name)})  # fmt: skip
    for name, custom in load_custom_variants(variants_file).items():
        spec = resolve_variant(name, variants_file=variants_file)
        out.append({"name": name, "kind": spec.kind,
                    "description": custom.description or f"custom variant derived from {custom.base}",
                    "params": spec.params, "param_schema": schema_for(spec.kind),
                    "base": custom.base, "source": custom.source})  # fmt: skip
    return out
