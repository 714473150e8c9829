"""Every variant the server can run (DCM presets, peers, saved custom variants), their
parameter schemas and the series vocabulary, as the estimator defines them."""

from fastapi import APIRouter

import estimator
from estimator.params import param_schema
from estimator.peers import PEER_SERIES_DOCS
from estimator.setup import SERIES_DOCS
from estimator.variants import variant_catalog
from server.api.deps import SettingsDep
from server.schemas import PresetPublic, SeriesDoc, VariantsPublic

router = APIRouter(prefix="/api/variants", tags=["variants"])


@router.get("", response_model=VariantsPublic)
def read_variants(settings: SettingsDep) -> VariantsPublic:
    """Presets first, then the peers (``vqf``, ``vqf_offline``, ``fusion``), then custom variants
    (``dizzy sweep --save-as``); ``param_schema`` at the top is the DCM's."""
    docs = {**SERIES_DOCS, **PEER_SERIES_DOCS}
    return VariantsPublic(
        version=estimator.__version__,
        presets=[
            PresetPublic(**{k: v for k, v in entry.items() if k in PresetPublic.model_fields})
            for entry in variant_catalog(settings.variants_file)
        ],
        param_schema=param_schema(),
        series={name: SeriesDoc(unit=u, description=d) for name, (u, d) in docs.items()},
    )
