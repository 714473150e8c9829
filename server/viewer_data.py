"""The 3D viewer's and strobe view's access to logs and runs, through the engine's caches.

Implements :class:`server.viewer_routes.ViewerData`; unknown ids raise ``KeyError``.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy.typing as npt

from estimator.log import ImuLog
from server.engine import Engine
from server.storage import RunRecord

RMAT_SERIES = [f"r{i}" for i in range(9)]


class EngineViewerData:
    """Logs and runs as the viewer needs them: attitudes (``r0..r8``) on the log's time base."""

    def __init__(self, engine: Engine) -> None:
        self.engine = engine

    def _run(self, run_id: str) -> RunRecord:
        run = self.engine.store.get_run(run_id)
        if run is None:
            raise KeyError(run_id)
        return run

    def get_log(self, log_id: str) -> ImuLog:
        if self.engine.store.get_log(log_id) is None:
            raise KeyError(log_id)
        return self.engine.load_log(log_id)

    def get_run_series(self, run_id: str) -> Mapping[str, npt.NDArray[Any]]:
        return self.engine.run_series(self._run(run_id), RMAT_SERIES)

    def get_run_log_id(self, run_id: str) -> str:
        return self._run(run_id).log_id

    def get_run_label(self, run_id: str) -> str:
        return self._run(run_id).preset
