"""The estimator's presets, parameter schema and series vocabulary, as it defines them."""

from fastapi import APIRouter

import estimator
from estimator.params import param_schema
from estimator.presets import DESCRIPTIONS, PRESETS
from estimator.setup import SERIES_DOCS
from server.schemas import PresetPublic, SeriesDoc, VariantsPublic

router = APIRouter(prefix="/api/variants", tags=["variants"])


@router.get("", response_model=VariantsPublic)
def read_variants() -> VariantsPublic:
    return VariantsPublic(
        version=estimator.__version__,
        presets=[
            PresetPublic(name=name, description=DESCRIPTIONS.get(name, ""), params=p.to_dict())
            for name, p in PRESETS.items()
        ],
        param_schema=param_schema(),
        series={name: SeriesDoc(unit=u, description=d) for name, (u, d) in SERIES_DOCS.items()},
    )
