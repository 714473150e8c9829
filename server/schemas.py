"""Request and response bodies of the HTTP API (the OpenAPI document is generated from these).

Parameter sets are never re-declared here: they are ``DcmParams`` dicts, validated by the
estimator's ``resolve_params`` (through ``variant_params``), and the parameter schema served
by ``GET /api/variants`` is the estimator's own ``param_schema()``.
"""

from typing import Annotated, Any, Literal

from pydantic import BaseModel, ConfigDict, Field

Number = float | None


class ErrorBody(BaseModel):
    """Every 4xx answer: what is wrong and, where known, where."""

    detail: str
    line: int | None = None
    column: str | int | None = None
    field: str | None = None


class HealthPublic(BaseModel):
    status: Literal["ok"]
    version: str


class PresetPublic(BaseModel):
    """One variant the server can run: a DCM preset, a peer estimator or a saved custom one."""

    name: str
    kind: Literal["dcm", "vqf", "vqf_offline", "fusion"]
    description: str
    params: dict[str, Any]
    """The full parameter set (every name of ``param_schema``)."""
    param_schema: dict[str, Any]
    """JSON schema of this kind's parameters (overrides are validated against it)."""
    base: str | None = None
    """For a custom variant: the preset or peer it was derived from."""


class SeriesDoc(BaseModel):
    unit: str
    description: str


class VariantsPublic(BaseModel):
    version: str
    presets: list[PresetPublic]
    param_schema: dict[str, Any]
    series: dict[str, SeriesDoc]


class LogPublic(BaseModel):
    """A stored log's metadata; ``columns`` are the names its series endpoint serves."""

    id: str
    name: str
    format: str
    n_samples: int
    duration_s: float
    rate_hz: float
    sensors: list[str]
    has_truth: bool
    replayable: bool
    warnings: list[str]
    columns: list[str]
    public: bool
    sample: bool
    created_at: str


class LogCreated(LogPublic):
    """The upload response; ``delete_token`` only for the upload that stored the log."""

    delete_token: str | None = None


class LogList(BaseModel):
    logs: list[LogPublic]


class VariantSpec(BaseModel):
    model_config = ConfigDict(extra="forbid")

    preset: str = Field("baseline", max_length=64)
    overrides: dict[str, Any] = Field(default_factory=dict)


class RunCreate(BaseModel):
    model_config = ConfigDict(extra="forbid")

    log_id: str = Field(max_length=64)
    variant: str | VariantSpec = "baseline"
    """A preset name, or a preset plus parameter overrides."""
    init: Literal["sensors", "identity"] = "sensors"


class RunPublic(BaseModel):
    run_id: str
    log_id: str
    preset: str
    kind: str
    """``dcm`` or the peer estimator (``vqf``, ``vqf_offline``, ``fusion``)."""
    series: list[str]
    """The series this run serves at ``/series`` (DCM and peers have different ones)."""
    overrides: dict[str, Any]
    params: dict[str, Any]
    version: str
    init: str
    cached: bool


class SeriesResponse(BaseModel):
    """Columnar, min/max-decimated series on one shared time axis (null = no value)."""

    t: list[Number]
    series: dict[str, list[Number]]
    t0: Number
    t1: Number
    n_total: int
    decimated: bool


class ViewVariant(BaseModel):
    model_config = ConfigDict(extra="forbid")

    name: str | None = Field(None, max_length=64)
    preset: str = Field("baseline", max_length=64)
    overrides: dict[str, Any] = Field(default_factory=dict)
    color: str | None = Field(None, max_length=32)


class ViewState(BaseModel):
    """What a permalink reproduces. ``ui`` is free-form (size-capped) for the dashboard."""

    model_config = ConfigDict(extra="forbid", allow_inf_nan=False)

    v: int = Field(1, ge=1, le=1000)
    log_id: str = Field(max_length=64)
    variants: list[ViewVariant] = Field(default_factory=list, max_length=16)
    t0: float | None = None
    t1: float | None = None
    cursor: float | None = None
    panels: list[Annotated[str, Field(max_length=64)]] = Field(default_factory=list, max_length=64)
    ui: dict[str, Any] = Field(default_factory=dict)


class PermalinkCreate(BaseModel):
    model_config = ConfigDict(extra="forbid")

    state: ViewState


class PermalinkCreated(BaseModel):
    slug: str
    url: str


class PermalinkPublic(BaseModel):
    slug: str
    state: dict[str, Any]
    version: str
    current_version: str
    version_changed: bool
    params: list[dict[str, Any]]
    """Per variant of ``state.variants``, pinned when shared: ``{kind, preset, params}`` with
    the full parameter set."""
