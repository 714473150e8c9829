"""``DcmParams``: everything a user tunes in the DCM estimator, in real units.

This class is the single definition of every parameter: its name, type, default, unit and
meaning (the attribute docstring under each field). The CLI's ``--set``, the API's overrides
and the permalinks all go through :func:`resolve_params`, so they accept and refuse the same
inputs with the same messages. pydantic reads the attribute docstrings
(``use_attribute_docstrings``) so the JSON schema served to the dashboard carries them.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, fields, replace
from typing import Any, Literal

from pydantic import ConfigDict, TypeAdapter, ValidationError, with_config

from estimator.errors import ParamError

UpdateRule = Literal["linear", "tan_boost", "exact"]


@with_config(
    ConfigDict(use_attribute_docstrings=True, extra="forbid", allow_inf_nan=False, strict=False)
)
@dataclass(frozen=True)
class DcmParams:
    """Parameters of the MatrixPilot DCM (W. Premerlani, "Fast Rotations", 2011)."""

    kp_rp: float = 0.142
    """Roll-pitch proportional gain, 1/s. Default: MatrixPilot rmat.c on the 2011 UDB4."""
    ki_rp: float = 0.0089
    """Roll-pitch integral gain, 1/s². Default: MatrixPilot rmat.c (2011 UDB4)."""
    kp_yaw: float = 0.116
    """Yaw (magnetometer) proportional gain, 1/s. Default: MatrixPilot rmat.c (2011 UDB4)."""
    ki_yaw: float = 0.0012
    """Yaw (magnetometer) integral gain, 1/s². Default: MatrixPilot rmat.c (2011 UDB4)."""
    dizzy_proof: bool = False
    """Freeze (hold, still apply) the drift integrators while spin >= spin_cutoff_dps. The note's fix 1."""
    spin_cutoff_dps: float = 20.0
    """Spin rate above which dizzy_proof freezes the integrators, °/s. MatrixPilot's and ArduPilot's value; the note says "about 10"."""
    gain_boost: bool = False
    """Multiply the proportional feedback by spin/boost_lo_dps between boost_lo_dps and boost_hi_dps. The note's fix 2."""
    boost_lo_dps: float = 50.0
    """Spin rate where the feedback boost starts (factor 1), °/s. The note: 50 °/s."""
    boost_hi_dps: float = 500.0
    """Spin rate where the boost stops growing (factor boost_hi/boost_lo, 10 by default), °/s. The note: 500 °/s."""
    autocal: bool = False
    """Calibrate the gyro gains from the proportional feedback while spinning. The note's fix 3."""
    autocal_tau_s: float = 10.0
    """Time constant of the gyro gain calibration, s. The note: 10 s."""
    autocal_min_dps: float = 50.0
    """Spin rate above which the gyro gains are calibrated, °/s. The note: 50 °/s."""
    gain_clamp: float = 0.1
    """Largest calibrated gain deviation from 1 (0.1 = ±10 %), dimensionless, in [0, 1). The note: ±10 %."""
    update: UpdateRule = "linear"
    """Rotation update: 'linear' R(I+[θ]×) (MatrixPilot 2010), 'tan_boost' θ(1+|θ|²/3) first (the note's fix 4), 'exact' Rodrigues exp([θ]×) (beyond the note)."""
    mag_latency_comp: bool = False
    """Compare each magnetometer reading with the attitude of mag_latency_s earlier (interpolated). The note's fix 5."""
    mag_latency_s: float = 0.085
    """Magnetometer latency assumed by mag_latency_comp, s. The note measured 0.085 s on the UDB4."""

    def __post_init__(self) -> None:
        for name in ("kp_rp", "ki_rp", "kp_yaw", "ki_yaw", "mag_latency_s"):
            check_number(name, getattr(self, name), lo=0.0)
        for name in ("spin_cutoff_dps", "boost_lo_dps", "autocal_tau_s", "autocal_min_dps"):
            check_number(name, getattr(self, name), lo=0.0, lo_open=True)
        check_number("boost_hi_dps", self.boost_hi_dps, lo=self.boost_lo_dps, what="boost_lo_dps")
        check_number("gain_clamp", self.gain_clamp, lo=0.0)
        if self.gain_clamp >= 1.0:
            raise ParamError(f"gain_clamp must be < 1, got {self.gain_clamp}", field="gain_clamp")
        if self.update not in ("linear", "tan_boost", "exact"):
            raise ParamError(
                f"update must be one of linear, tan_boost, exact; got {self.update!r}",
                field="update",
            )
        for name in ("dizzy_proof", "gain_boost", "autocal", "mag_latency_comp"):
            if not isinstance(getattr(self, name), bool):
                raise ParamError(
                    f"{name} must be true or false, got {getattr(self, name)!r}", field=name
                )

    def to_dict(self) -> dict[str, Any]:
        return asdict(self)


def check_flag(name: str, value: object) -> None:
    """Raise ``ParamError`` unless ``value`` is a bool."""
    if not isinstance(value, bool):
        raise ParamError(f"{name} must be true or false, got {value!r}", field=name)


def check_number(
    name: str, value: object, *, lo: float, lo_open: bool = False, what: str = ""
) -> None:
    """Raise ``ParamError`` naming ``name`` unless ``value`` is a finite number >= (or >) ``lo``."""
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise ParamError(f"{name} must be a number, got {value!r}", field=name)
    if not math.isfinite(value):
        raise ParamError(f"{name} must be a finite number, got {value!r}", field=name)
    bound = what or repr(lo)
    if value < lo or (lo_open and value == lo):
        op = ">" if lo_open else ">="
        raise ParamError(f"{name} must be {op} {bound}, got {value!r}", field=name)


PARAM_NAMES: tuple[str, ...] = tuple(f.name for f in fields(DcmParams))
_ADAPTERS: dict[type, TypeAdapter[Any]] = {}


def dataclass_schema(cls: type) -> dict[str, Any]:
    """JSON schema of a params dataclass: type, default and the docstring as ``description``."""
    return _adapter(cls).json_schema()


def param_schema() -> dict[str, Any]:
    """JSON schema of ``DcmParams``."""
    return dataclass_schema(DcmParams)


def param_docs() -> dict[str, dict[str, Any]]:
    """name -> {default, type, description} for every parameter, from the schema."""
    props = param_schema()["properties"]
    return {
        name: {
            "default": props[name].get("default"),
            "type": props[name].get("type", "string"),
            "enum": props[name].get("enum"),
            "description": props[name].get("description", ""),
        }
        for name in PARAM_NAMES
    }


def _adapter(cls: type) -> TypeAdapter[Any]:
    if cls not in _ADAPTERS:
        _ADAPTERS[cls] = TypeAdapter(cls)
    return _ADAPTERS[cls]


def resolve_dataclass(base: Any, overrides: dict[str, Any] | None = None) -> Any:
    """``base`` (a frozen params dataclass decorated with ``with_config``, such as
    ``DcmParams`` or a peer's) with ``overrides`` validated and applied.

    Every entry point (CLI, API, permalinks, sweeps) comes through here, so all reject the
    same input the same way; values may be strings, as from a command line.

    Raises:
        ParamError: naming the unknown, mistyped or out-of-range parameter.
    """
    if not overrides:
        return base
    names = [f.name for f in fields(base)]
    for name in overrides:
        if name not in names:
            close = [p for p in names if p.startswith(str(name)[:4])]
            hint = f" (did you mean {', '.join(close)}?)" if close else ""
            raise ParamError(f"unknown parameter {name!r}{hint}", field=str(name))
    try:
        validated = _adapter(type(base)).validate_python({**asdict(base), **overrides})
    except ValidationError as exc:
        err = exc.errors()[0]
        field = str(err["loc"][0]) if err["loc"] else None
        ctx_err = (err.get("ctx") or {}).get("error")
        if isinstance(ctx_err, ParamError):
            raise ctx_err from None
        value = overrides.get(field, err.get("input")) if field else err.get("input")
        raise ParamError(f"{field}: {err['msg'].lower()}, got {value!r}", field=field) from None
    return replace(validated)


def resolve_params(base: DcmParams, overrides: dict[str, Any] | None = None) -> DcmParams:
    """:func:`resolve_dataclass` for the DCM's parameters."""
    return resolve_dataclass(base, overrides)
