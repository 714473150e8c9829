"""Liveness."""

from fastapi import APIRouter

import estimator
from server.schemas import HealthPublic

router = APIRouter(tags=["health"])


@router.get("/healthz", response_model=HealthPublic)
def read_health() -> HealthPublic:
    return HealthPublic(status="ok", version=estimator.__version__)
