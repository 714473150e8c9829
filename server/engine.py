"""The server's working memory around the estimator: bounded caches and the run pipeline.

* parsed logs (float64, what the kernel reads): LRU with a byte budget (``log_cache_mb``);
* run results as float32 copies for plotting, one entry per (run, series name): LRU with a
  byte budget (``run_cache_mb``), so the series the dashboard shows stay while unread ones
  are evicted first; a miss recomputes the run (deterministic, ~0.1-0.2 s for 720 k samples);
* encoded series responses: LRU with a byte budget (``response_cache_mb``); their keys hold
  content-hash ids, so an entry never goes stale.

All estimator math is the estimator's (``variants.run_spec`` for DCM presets and peers alike,
``compute_metrics``); this module only decides what to keep.
"""

from __future__ import annotations

import hashlib
import json
import logging
import math
import threading
from collections import OrderedDict
from collections.abc import Callable
from dataclasses import dataclass
from datetime import UTC, datetime
from typing import Any, Generic, TypeVar

import numpy as np
import numpy.typing as npt

import estimator
from estimator.log import ImuLog
from estimator.metrics import compute_metrics
from estimator.params import DcmParams
from estimator.peers import PeerResult
from estimator.run import KernelInputs, RunResult, run_variant
from estimator.setup import OUT_NAMES
from estimator.variants import VariantSpec, run_spec
from server.config import Settings
from server.storage import LogRecord, RunRecord, Store

logger = logging.getLogger(__name__)

V = TypeVar("V")
INIT_MODES = ("sensors", "identity")


class ByteLRU(Generic[V]):
    """A thread-safe LRU bounded by the summed size of its values (too-big items are not kept)."""

    def __init__(self, budget_bytes: int, size_of: Callable[[V], int]) -> None:
        self.budget = budget_bytes
        self.size_of = size_of
        self.used = 0
        self._items: OrderedDict[Any, tuple[V, int]] = OrderedDict()
        self._lock = threading.Lock()

    def get(self, key: Any) -> V | None:
        with self._lock:
            item = self._items.get(key)
            if item is None:
                return None
            self._items.move_to_end(key)
            return item[0]

    def put(self, key: Any, value: V) -> None:
        size = self.size_of(value)
        with self._lock:
            old = self._items.pop(key, None)
            if old is not None:
                self.used -= old[1]
            if size > self.budget:
                return
            self._items[key] = (value, size)
            self.used += size
            while self.used > self.budget:
                _, (_, s) = self._items.popitem(last=False)
                self.used -= s

    def drop(self, predicate: Callable[[Any], bool]) -> None:
        with self._lock:
            for key in [k for k in self._items if predicate(k)]:
                self.used -= self._items.pop(key)[1]


@dataclass
class LoadedLog:
    """A parsed log and, once a run needed them, its kernel inputs (shared by every variant)."""

    log: ImuLog
    inputs: KernelInputs | None = None

    @property
    def nbytes(self) -> int:
        log = self.log
        arrays = [log.t, log.gyro, log.accel, log.mag, log.onboard, log.truth, *log.extra.values()]
        if self.inputs is not None:
            arrays += [self.inputs.mag, self.inputs.mag_new]
        return sum(a.nbytes for a in arrays if a is not None)


def finite_or_none(values: dict[str, Any]) -> dict[str, Any]:
    """JSON cannot hold NaN/inf: such metric values become None."""
    return {
        k: None if isinstance(v, float) and not math.isfinite(v) else v for k, v in values.items()
    }


TRUTH_SERIES = ["tilt_err_deg", "heading_err_deg"]


def run_id_for(log_id: str, spec: VariantSpec, init: str, version: str) -> str:
    """Content identity of a run: (log, estimator kind, full parameter set, initialisation,
    estimator version). Peers start themselves: their ``init`` is not part of it."""
    key: dict[str, Any] = {"log": log_id, "params": spec.params, "version": version}
    if spec.kind == "dcm":
        key["init"] = init
    else:
        key["kind"] = spec.kind
    return hashlib.sha256(json.dumps(key, sort_keys=True).encode()).hexdigest()[:32]


@dataclass(frozen=True)
class RunRequest:
    log: LogRecord
    preset: str
    overrides: dict[str, Any]
    spec: VariantSpec
    init: str


def spec_of(run: RunRecord) -> VariantSpec:
    """The stored run's variant (its full parameters, whatever presets have become since)."""
    return VariantSpec(kind=run.kind, preset=run.preset, params=dict(run.params))


class Engine:
    """Caches and the run pipeline of one app instance (shared by every request)."""

    def __init__(self, settings: Settings, store: Store) -> None:
        self.settings = settings
        self.store = store
        mb = 1024 * 1024
        self.logs: ByteLRU[LoadedLog] = ByteLRU(settings.log_cache_mb * mb, lambda v: v.nbytes)
        self.runs: ByteLRU[npt.NDArray[np.float32]] = ByteLRU(
            settings.run_cache_mb * mb, lambda a: a.nbytes
        )  # key: (run_id, series name)
        self.responses: ByteLRU[bytes] = ByteLRU(settings.response_cache_mb * mb, len)
        self._run_slots = threading.BoundedSemaphore(settings.max_concurrent_runs)
        self._load_lock = threading.Lock()  # a log is read (and prepared) once, not per run
        self._run_logs: dict[str, str] = {}  # run id -> log id, of runs with cached series

    def _loaded(self, log_id: str) -> LoadedLog:
        loaded = self.logs.get(log_id)
        if loaded is not None:
            return loaded
        with self._load_lock:  # two runs of a new log read it once, not twice
            loaded = self.logs.get(log_id)
            if loaded is None:
                loaded = LoadedLog(self.store.read_log(log_id))
                self.logs.put(log_id, loaded)
            return loaded

    def load_log(self, log_id: str) -> ImuLog:
        return self._loaded(log_id).log

    def _inputs(self, log_id: str) -> tuple[ImuLog, KernelInputs]:
        loaded = self._loaded(log_id)
        if loaded.inputs is None:
            with self._load_lock:
                if loaded.inputs is None:  # NotReplayableError if no gyro
                    loaded.inputs = KernelInputs.from_log(loaded.log)
                    self.logs.put(log_id, loaded)  # re-account its size
        return loaded.log, loaded.inputs

    def forget_log(self, log_id: str) -> None:
        self.logs.drop(lambda k: k == log_id)
        run_ids = self._run_ids_of(log_id)
        self.runs.drop(lambda k: k[0] in run_ids)
        self.responses.drop(lambda k: isinstance(k, tuple) and log_id in k)

    def _run_ids_of(self, log_id: str) -> set[str]:
        return {rid for rid, lid in self._run_logs.items() if lid == log_id}

    def _replay(
        self, log_id: str, spec: VariantSpec, init: str, dtype: type = np.float32
    ) -> RunResult | PeerResult:
        """The run; its series in float32 (what plots need: half the memory) by default."""
        log, inputs = self._inputs(log_id)
        return run_spec(log, spec, init=init, inputs=inputs, dtype=dtype)

    def _cache_series(
        self, run_id: str, log_id: str, result: RunResult | PeerResult
    ) -> dict[str, Any]:
        self._run_logs[run_id] = log_id
        out = {name: arr.astype(np.float32, copy=False) for name, arr in result.series.items()}
        for name, arr in out.items():
            self.runs.put((run_id, name), arr)
        return out

    def create_run(self, req: RunRequest) -> tuple[RunRecord, bool]:
        """The run of ``req``: from the store when known (cached=True), else computed and stored."""
        version = estimator.__version__
        run_id = run_id_for(req.log.id, req.spec, req.init, version)
        known = self.store.get_run(run_id)
        if known is not None:
            return known, True
        if not req.log.replayable:
            self.load_log(req.log.id).require_replayable()  # raises NotReplayableError
        with self._run_slots:  # the run's whole result lives inside the slot only
            result = self._replay(req.log.id, req.spec, req.init)
            metrics = compute_metrics(self.load_log(req.log.id), result.series).to_dict()
            metrics = finite_or_none(metrics)
            self._cache_series(run_id, req.log.id, result)
            names = list(result.series)
            del result
        record = RunRecord(
            run_id=run_id, log_id=req.log.id, preset=req.preset, overrides=req.overrides,
            params=dict(req.spec.params), version=version, init=req.init, metrics=metrics,
            created_at=datetime.now(UTC).isoformat(timespec="seconds"), kind=req.spec.kind,
            series=names,
        )  # fmt: skip
        self.store.put_run(record)
        return record, False

    def run_series(self, run: RunRecord, names: list[str]) -> dict[str, npt.NDArray[np.float32]]:
        """The named series of a run (float32, for plotting), recomputed on a cache miss."""
        found = {name: self.runs.get((run.run_id, name)) for name in names}
        if any(v is None for v in found.values()):
            with self._run_slots:
                full = self._replay(run.log_id, spec_of(run), run.init)
                computed = self._cache_series(run.run_id, run.log_id, full)
                del full
            found = {name: computed[name] for name in names}
            for name in names:  # the requested ones become the most recently used
                self.runs.get((run.run_id, name))
        return found  # type: ignore[return-value]

    def series_names(self, run: RunRecord) -> list[str]:
        """Names a run's series endpoint serves (truth errors only when the log has truth)."""
        if run.series:
            return list(run.series)
        log = self.store.get_log(run.log_id)  # a run stored before runs listed their series
        extra = TRUTH_SERIES if log is not None and log.has_truth else []
        return [*OUT_NAMES, *extra]

    def full_run(self, run: RunRecord) -> RunResult | PeerResult:
        """The run at full precision (not cached: for exports)."""
        with self._run_slots:
            return self._replay(run.log_id, spec_of(run), run.init, dtype=np.float64)

    def warm_up(self) -> None:
        """Load the compiled kernels (numba cache) with tiny replays, off the request path:
        float32 outputs (plots) and float64 (exports)."""
        n = 64
        t = np.arange(n) / 100.0
        accel = np.tile([0.0, 0.0, -1.0], (n, 1))
        truth = np.tile(np.eye(3).ravel(), (n, 1))
        log = ImuLog(t=t, gyro=np.zeros((n, 3)), accel=accel, truth=truth)
        for dtype in (np.float32, np.float64):
            run_variant(log, DcmParams(), dtype=dtype)
