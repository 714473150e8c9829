"""Peers and sweeps: throughput of every DCM preset, VQF (batch, offline) and Fusion on the
same real data, and the wall time of a 100-point sweep over the 3 BROAD trials.

    uv run python benchmarks/bench_peers.py [--data ../shared/data/broad] [--points 100]
        [--repeat 3] [--workers N]

The data: BROAD trials 02, 07 and 30 (285.7 Hz, real IMU), concatenated into one log for
the throughput figures. "kernel" is the DCM's numba loop alone; "run" is the whole
``variants.run_spec`` (input preparation, frame conversion, output series, truth errors); the
peers' "library" figure is the library call alone on prepared arrays. Not a test: nothing
here asserts a time.
"""

from __future__ import annotations

import argparse
import os
import platform
import tempfile
import time
from collections.abc import Callable
from pathlib import Path

import numpy as np

from estimator.importers import read_log
from estimator.log import ImuLog
from estimator.presets import PRESETS
from estimator.run import KernelInputs, run_kernel
from estimator.setup import initial_state
from estimator.variants import resolve_variant, run_spec

TRIALS = (
    "02_undisturbed_slow_rotation_B",
    "07_undisturbed_fast_rotation_B",
    "30_disturbed_stationary_magnet_C",
)
SWEEP_RANGES = (
    "kp_rp=0.05:1:log", "ki_rp=0.0001:0.02:log", "kp_yaw=0.005:0.5:log",
    "ki_yaw=0.00001:0.002:log", "spin_cutoff_dps=5:60:log", "boost_lo_dps=20:200:log",
    "boost_hi_dps=100:2000:log", "autocal_tau_s=10:1000:log", "gain_clamp=0.002:0.1:log",
    "mag_latency_s=0:0.1",
)  # fmt: skip


def concatenated(logs: list[ImuLog]) -> ImuLog:
    """One log made of several (same rate), time renumbered, truth kept."""
    rate = logs[0].rate_hz
    n = sum(log.n_samples for log in logs)

    def cat(name: str) -> np.ndarray:
        return np.concatenate([getattr(log, name) for log in logs])

    return ImuLog(t=np.arange(n) / rate, gyro=cat("gyro"), accel=cat("accel"), mag=cat("mag"),
                  truth=cat("truth"), score_mask=cat("score_mask"))  # fmt: skip


def best_of(fn: Callable[[], object], repeat: int) -> float:
    times = []
    for _ in range(repeat):
        start = time.perf_counter()
        fn()
        times.append(time.perf_counter() - start)
    return min(times)


def throughput(log: ImuLog, repeat: int) -> list[tuple[str, float, float | None]]:
    """(name, run samples/s, library/kernel-only samples/s) for every variant."""
    import imufusion
    import vqf

    n = log.n_samples
    rows: list[tuple[str, float, float | None]] = []
    inputs = KernelInputs.from_log(log)
    for name, params in PRESETS.items():
        spec = resolve_variant(name)
        run_spec(log, spec)  # load the cached kernel
        state0 = initial_state(np.eye(3), params, inputs.t)
        kernel = best_of(lambda p=params, s=state0: run_kernel(inputs, p, s.copy()), repeat)
        run = best_of(lambda s=spec: run_spec(log, s), repeat)
        rows.append((f"dcm {name}", n / run, n / kernel))
    ts = float(np.median(np.diff(log.t)))
    gyr = np.ascontiguousarray(log.gyro)
    acc = np.ascontiguousarray(log.accel * 9.80665)
    mag = np.ascontiguousarray(np.nan_to_num(log.mag))
    lib = {
        "vqf": lambda: vqf.VQF(ts).updateBatch(gyr, acc, mag),
        "vqf_offline": lambda: vqf.offlineVQF(gyr, acc, mag, ts),
    }
    for name in ("vqf", "vqf_offline"):
        spec = resolve_variant(name)
        rows.append((name, n / best_of(lambda s=spec: run_spec(log, s), repeat),
                     n / best_of(lib[name], repeat)))  # fmt: skip

    def fusion_loop() -> None:
        ahrs = imufusion.Ahrs()
        ahrs.set_sample_period(ts)
        gyr_dps, acc_g = np.degrees(gyr), log.accel
        for k in range(n):
            ahrs.update(gyr_dps[k], acc_g[k], mag[k])
            ahrs.get_quaternion()

    spec = resolve_variant("fusion")
    rows.append(
        ("fusion", n / best_of(lambda: run_spec(log, spec), 1), n / best_of(fusion_loop, 1))
    )
    return rows


def sweep_time(
    paths: list[Path], points: int, workers: int | None
) -> tuple[float, float, int, int]:
    """(wall s including cluster start, wall s of the sweep alone, sets scored, sets refused
    by a constraint)."""
    from estimator.sweep import make_client, parse_range, random_points, run_sweep

    logs = {p.stem: read_log(p) for p in paths}
    pts = random_points([parse_range(r) for r in SWEEP_RANGES], points, seed=7)
    with tempfile.TemporaryDirectory() as tmp:
        start = time.perf_counter()
        client = make_client(workers=workers)
        ready = time.perf_counter()
        try:
            result = run_sweep("exact", pts, logs, out=Path(tmp) / "bench.csv", client=client,
                               progress=False)  # fmt: skip
        finally:
            cluster = client.cluster
            client.close()
            cluster.close()
        end = time.perf_counter()
    refused = int((result.table["error"].fillna("").astype(str) != "").sum())
    return end - start, end - ready, result.ran - refused, refused


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    here = Path(__file__).resolve().parents[1]
    ap.add_argument("--data", type=Path, default=here.parent / "shared" / "data" / "broad")
    ap.add_argument("--points", type=int, default=100)
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--workers", type=int, default=None)
    args = ap.parse_args()
    paths = [args.data / f"{t}.hdf5" for t in TRIALS]
    log = concatenated([read_log(p) for p in paths])
    print(
        f"machine: {platform.processor() or platform.machine()}, {os.cpu_count()} cores, "
        f"python {platform.python_version()}; BROAD 02+07+30: {log.n_samples} samples at "
        f"{log.rate_hz:.1f} Hz"
    )
    rows = throughput(log, args.repeat)
    ref = dict((r[0], r[2]) for r in rows)["vqf"]
    width = max(len(r[0]) for r in rows)
    print(f"{'variant':<{width}}  {'run_spec':>12}  {'kernel/lib':>12}  {'kernel/lib x VQF':>16}")
    for name, run, core in rows:
        ratio = f"{core / ref:16.2f}" if core and ref else f"{'-':>16}"
        print(f"{name:<{width}}  {run / 1e6:10.2f} M  {(core or 0) / 1e6:10.2f} M  {ratio}")
    total, sweep, ran, refused = sweep_time(paths, args.points, args.workers)
    print(
        f"sweep: {ran} parameter sets (+{refused} refused: boost_hi < boost_lo) x 3 BROAD "
        "trials on a LocalCluster "
        f"({args.workers or os.cpu_count()} workers): {sweep:.1f} s "
        f"({total:.1f} s with cluster start-up), {sweep / max(ran, 1) * 1e3:.0f} ms per set"
    )


if __name__ == "__main__":
    main()
