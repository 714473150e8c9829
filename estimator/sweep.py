"""Parameter sweeps: grid or random search over a variant's parameters, on logs with truth.

A sweep is a list of parameter sets (override dicts) for one base variant, each scored on
every log with :mod:`estimator.scoring`; the objective is the mean over the logs of one
``SCORE_METRICS`` name (each log counts once). Work goes to ``dask.distributed``: a
``LocalCluster`` (all cores, one process per core) by default, or an existing cluster through
``Client(address)``. The logs are loaded once here and broadcast to the workers (a remote
worker needs no access to the files). One task = one parameter set on every log.

Results go to a CSV table, one row per parameter set, appended and flushed as each task
finishes; re-running with the same table skips the parameter sets already in it (matched by
``point_key``: the full resolved parameters plus the log names), so an interrupted sweep
resumes where it stopped. Errors inside a task, and parameter sets that break a constraint (a random
``boost_hi_dps`` below ``boost_lo_dps``), are recorded in the row's ``error`` column; an
unknown parameter name aborts the sweep before anything runs.
"""

from __future__ import annotations

import csv
import hashlib
import json
import logging
import math
import os
import time
from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from estimator.errors import ParamError
from estimator.log import ImuLog
from estimator.scoring import SCORE_METRICS, score_series
from estimator.variants import VariantSpec, resolve_variant, run_spec

logger = logging.getLogger(__name__)

META_COLUMNS = ("key", "objective", "error", "elapsed_s")


@dataclass(frozen=True)
class Axis:
    """One swept parameter: explicit ``values`` (grid) or a ``lo..hi`` range (random)."""

    name: str
    values: tuple[Any, ...] = ()
    lo: float | None = None
    hi: float | None = None
    log_scale: bool = False


def _number(text: str, what: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise ParamError(f"{what}: {text!r} is not a number", field=what) from None
    if not math.isfinite(value):
        raise ParamError(f"{what}: {text!r} is not a finite number", field=what)
    return value


def parse_grid(text: str) -> Axis:
    """``kp_rp=0.1:1.0:10`` (10 evenly spaced values, ends included; ``:log`` appended for
    geometric spacing) or ``ki_rp=0,0.001,0.01`` / ``update=exact,tan_boost`` (a list)."""
    name, sep, spec = text.partition("=")
    name = name.strip()
    if not sep or not name or not spec.strip():
        raise ParamError(f"--grid expects name=lo:hi:n or name=v1,v2,...; got {text!r}", field=text)
    parts = spec.split(":")
    if len(parts) in (3, 4) and "," not in spec:
        lo, hi = _number(parts[0], name), _number(parts[1], name)
        n = int(_number(parts[2], name))
        if n < 1:
            raise ParamError(f"{name}: the number of grid values must be >= 1", field=name)
        log_scale = len(parts) == 4 and parts[3].strip() == "log"
        if len(parts) == 4 and not log_scale:
            raise ParamError(f"{name}: the 4th grid field can only be 'log'", field=name)
        if log_scale and (lo <= 0 or hi <= 0):
            raise ParamError(f"{name}: a log grid needs lo, hi > 0", field=name)
        vals = np.geomspace(lo, hi, n) if log_scale else np.linspace(lo, hi, n)
        return Axis(name, tuple(float(f"{v:.6g}") for v in vals))
    return Axis(name, tuple(v.strip() for v in spec.split(",") if v.strip()))


def parse_range(text: str) -> Axis:
    """``kp_rp=0.05:2`` (uniform) or ``kp_rp=0.05:2:log`` (log-uniform) for ``--random``."""
    name, sep, spec = text.partition("=")
    name = name.strip()
    parts = spec.split(":")
    if not sep or not name or len(parts) not in (2, 3):
        raise ParamError(f"--range expects name=lo:hi[:log]; got {text!r}", field=text)
    lo, hi = _number(parts[0], name), _number(parts[1], name)
    if hi < lo:
        raise ParamError(f"{name}: range hi must be >= lo", field=name)
    log_scale = len(parts) == 3 and parts[2].strip() == "log"
    if log_scale and lo <= 0:
        raise ParamError(f"{name}: a log range needs lo > 0", field=name)
    return Axis(name, lo=lo, hi=hi, log_scale=log_scale)


def grid_points(axes: Sequence[Axis]) -> list[dict[str, Any]]:
    """Every combination of the axes' values (the first axis varies slowest)."""
    points: list[dict[str, Any]] = [{}]
    for axis in axes:
        points = [{**p, axis.name: v} for p in points for v in axis.values]
    return points


def random_points(axes: Sequence[Axis], n: int, seed: int = 0) -> list[dict[str, Any]]:
    """``n`` parameter sets drawn uniformly (or log-uniformly) from each axis' range; an axis
    with explicit values draws one of them."""
    rng = np.random.default_rng(seed)
    points = []
    for _ in range(n):
        point: dict[str, Any] = {}
        for a in axes:
            if a.values:
                point[a.name] = a.values[int(rng.integers(len(a.values)))]
            elif a.log_scale:
                assert a.lo is not None and a.hi is not None
                point[a.name] = float(
                    f"{math.exp(rng.uniform(math.log(a.lo), math.log(a.hi))):.6g}"
                )
            else:
                point[a.name] = float(f"{rng.uniform(a.lo, a.hi):.6g}")
        points.append(point)
    return points


def point_key(spec: VariantSpec, log_names: Sequence[str]) -> str:
    """Identity of one sweep row: the resolved variant and the set of logs it was scored on."""
    blob = spec.key() + "|" + "|".join(sorted(log_names))
    return hashlib.sha256(blob.encode()).hexdigest()[:16]


def evaluate_point(spec: VariantSpec, logs: dict[str, ImuLog], metric: str) -> dict[str, Any]:
    """Score ``spec`` on every log: the row of the results table (without ``key``).

    Returns ``objective`` (mean over logs of ``metric``), ``<m>`` (mean over logs) and
    ``<m>@<log>`` for every ``SCORE_METRICS`` name ``m``, ``elapsed_s`` and ``error``.
    """
    start = time.perf_counter()
    row: dict[str, Any] = {"error": ""}
    try:
        per_log = {
            name: score_series(log, run_spec(log, spec).series) for name, log in logs.items()
        }
        for m in SCORE_METRICS:
            values = [getattr(s, m) for s in per_log.values()]
            row[m] = float(np.mean(values)) if None not in values else math.nan
            row.update({f"{m}@{name}": getattr(s, m) for name, s in per_log.items()})
        row["objective"] = row[metric]
    except Exception as exc:  # recorded in the table, the sweep goes on
        row.update(objective=math.nan, error=f"{type(exc).__name__}: {exc}")
    row["elapsed_s"] = time.perf_counter() - start
    return row


def _task(overrides: dict[str, Any], spec: VariantSpec, logs: dict[str, ImuLog], metric: str,
          key: str) -> dict[str, Any]:  # fmt: skip
    return {"key": key, **overrides, **evaluate_point(spec, logs, metric)}


def read_table(path: Path) -> pd.DataFrame:
    """The results table so far (empty when the file does not exist)."""
    if not path.exists() or path.stat().st_size == 0:
        return pd.DataFrame(columns=list(META_COLUMNS))
    return pd.read_csv(
        path, keep_default_na=False, na_values=[""], dtype={"key": str, "error": str}
    )


class _TableWriter:
    """Appends rows to the CSV as they arrive, header first, flushing each one."""

    def __init__(self, path: Path, columns: list[str]) -> None:
        existing = read_table(path)
        self.columns = (
            list(existing.columns) if len(existing.columns) > len(META_COLUMNS) else columns
        )
        new_file = not path.exists() or path.stat().st_size == 0
        path.parent.mkdir(parents=True, exist_ok=True)
        self.file = path.open("a", newline="", encoding="utf-8")
        self.writer = csv.DictWriter(self.file, fieldnames=self.columns, extrasaction="ignore")
        if new_file:
            self.writer.writeheader()
            self.file.flush()

    def write(self, row: dict[str, Any]) -> None:
        self.writer.writerow({c: _cell(row.get(c)) for c in self.columns})
        self.file.flush()

    def close(self) -> None:
        self.file.close()


def _cell(value: Any) -> Any:
    if value is None or (isinstance(value, float) and math.isnan(value)):
        return ""
    if isinstance(value, float):
        return f"{value:.10g}"
    return value


def make_client(scheduler: str | None = None, workers: int | None = None, *,
                processes: bool = True) -> Any:  # fmt: skip
    """A ``dask.distributed.Client``: to ``scheduler`` (``tcp://host:port``) when given, else
    to a fresh ``LocalCluster`` of ``workers`` single-threaded workers (default: all cores)."""
    from dask.distributed import Client, LocalCluster

    if scheduler:
        return Client(scheduler)
    cluster = LocalCluster(
        n_workers=workers or os.cpu_count() or 1, threads_per_worker=1, processes=processes,
        dashboard_address=":0",
    )  # fmt: skip
    return Client(cluster)


@dataclass
class SweepResult:
    """What a sweep did. ``table`` holds every row of the results file (old and new)."""

    table: pd.DataFrame
    done_before: int
    ran: int
    best: dict[str, Any] | None
    """The row with the lowest objective (no error), its overrides under the swept names."""
    best_spec: VariantSpec | None


def run_sweep(
    preset: str,
    points: Iterable[dict[str, Any]],
    logs: dict[str, ImuLog],
    *,
    metric: str = "incl_rmse_deg",
    out: str | Path,
    client: Any = None,
    variants_file: str | Path | None = None,
    progress: bool | Callable[[int, int], None] = True,
) -> SweepResult:
    """Score every parameter set of ``points`` (overrides of ``preset``) on ``logs``.

    Args:
        preset: the base variant (any name ``resolve_variant`` accepts).
        points: override dicts; each is validated before anything runs.
        logs: name -> log with truth.
        metric: one of ``SCORE_METRICS``; the objective is its mean over the logs.
        out: the CSV results table (created, or appended to and resumed).
        client: a ``dask.distributed.Client`` (default: ``make_client()``, closed at the end).
        progress: show a tqdm bar on stderr (True), nothing (False), or call ``f(done, total)``.

    Raises:
        ParamError: unknown metric, a bad parameter in some point (named), or no logs.
    """
    if metric not in SCORE_METRICS:
        raise ParamError(f"unknown metric {metric!r}; choose one of {', '.join(SCORE_METRICS)}",
                         field="metric")  # fmt: skip
    if not logs:
        raise ParamError("a sweep needs at least one log with truth", field="logs")
    for name, log in logs.items():
        if log.truth is None:
            raise ParamError(f"log {name!r} has no truth to score against", field="logs")
    out = Path(out)
    specs, invalid = _resolve_points(preset, list(points), list(logs), variants_file)
    done = set(read_table(out)["key"].astype(str))
    todo = [(o, s, k) for o, s, k in specs if k not in done]
    todo = list({k: (o, s, k) for o, s, k in todo}.values())  # duplicates of a point run once
    invalid = [row for row in invalid if row["key"] not in done]
    swept = list(dict.fromkeys(name for o, _, _ in specs for name in o))
    swept += [n for row in invalid for n in row if n not in swept and n not in META_COLUMNS]
    columns = ["key", *swept, "objective", *SCORE_METRICS,
               *(f"{m}@{n}" for m in SCORE_METRICS for n in logs), "elapsed_s", "error"]  # fmt: skip
    if invalid:
        writer = _TableWriter(out, columns)
        for row in invalid:
            writer.write(row)
        writer.close()
    if todo:
        _run_tasks(todo, logs, metric, out, columns, client, progress)
    table = read_table(out)
    best, best_spec = _best(table, preset, swept, variants_file)
    return SweepResult(table, len(specs) - len(todo), len(todo) + len(invalid), best, best_spec)


def _resolve_points(
    preset: str,
    points: list[dict[str, Any]],
    log_names: list[str],
    variants_file: str | Path | None,
) -> tuple[list[tuple[dict[str, Any], VariantSpec, str]], list[dict[str, Any]]]:
    """Resolve every point: (overrides, spec, key) for the valid ones, and error rows for the
    points whose values break a constraint (e.g. a random boost_hi_dps below boost_lo_dps).

    Raises:
        ParamError: an unknown parameter name (a typo aborts the sweep before it starts).
    """
    specs, invalid = [], []
    for overrides in points:
        try:
            spec = resolve_variant(preset, overrides, variants_file=variants_file)
        except ParamError as exc:
            if str(exc).startswith("unknown"):
                raise
            blob = json.dumps({"preset": preset, "o": overrides, "logs": sorted(log_names)},
                              sort_keys=True, default=str)  # fmt: skip
            key = hashlib.sha256(blob.encode()).hexdigest()[:16]
            invalid.append(
                {"key": key, **overrides, "objective": math.nan, "error": f"ParamError: {exc}"}
            )
            continue
        specs.append((overrides, spec, point_key(spec, log_names)))
    return specs, invalid


def _run_tasks(todo, logs, metric, out, columns, client, progress) -> None:  # type: ignore[no-untyped-def]
    from dask.distributed import as_completed

    own = client is None
    client = client or make_client()
    writer = _TableWriter(out, columns)
    bar = None
    if progress is True:
        from tqdm import tqdm

        bar = tqdm(total=len(todo), desc="sweep", unit="set", dynamic_ncols=True)
    try:
        # hash=False: a fresh key per sweep. With content-hash keys, a second sweep over the
        # same logs can reuse a key the scheduler is still releasing from the first sweep,
        # and its tasks are then cancelled for "lost dependencies".
        logs_future = client.scatter(logs, broadcast=True, hash=False)
        futures = [client.submit(_task, o, s, logs_future, metric, k, key=f"sweep-{k}", pure=False)
                   for o, s, k in todo]  # fmt: skip
        for i, fut in enumerate(as_completed(futures), 1):
            writer.write(fut.result())
            if bar is not None:
                bar.update(1)
            elif callable(progress):
                progress(i, len(todo))
    finally:
        writer.close()
        if bar is not None:
            bar.close()
        if own:
            cluster = getattr(client, "cluster", None)
            client.close()
            if cluster is not None:
                cluster.close()


def _best(table: pd.DataFrame, preset: str, swept: list[str],
          variants_file: str | Path | None) -> tuple[dict[str, Any] | None, VariantSpec | None]:  # fmt: skip
    ok = table[table["error"].fillna("").astype(str) == ""] if "error" in table else table
    ok = ok[pd.to_numeric(ok["objective"], errors="coerce").notna()]
    if ok.empty:
        return None, None
    row = ok.loc[pd.to_numeric(ok["objective"]).idxmin()].to_dict()
    overrides = {n: _plain(row[n]) for n in swept if n in row and not _missing(row[n])}
    return row, resolve_variant(preset, overrides, variants_file=variants_file)


def _missing(value: Any) -> bool:
    return value is None or (isinstance(value, float) and math.isnan(value)) or value == ""


def _plain(value: Any) -> Any:
    """numpy scalars from pandas -> Python values (strings stay strings for the validator)."""
    return value.item() if isinstance(value, np.generic) else value
