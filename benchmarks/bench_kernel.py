"""Kernel throughput: every DCM preset against VQF (batch, offline) and x-io Fusion, same data.

    uv run python benchmarks/bench_kernel.py [--samples 720000] [--repeat 5]

Prints samples/s for each, and each DCM preset's ratio to VQF's batch update. The log is
a 1-hour 200 Hz synthetic bench log (spins and rests, magnetometer at 200 Hz for the
peers, 4 Hz of it for the DCM), the same arrays for every estimator. Two DCM figures per
preset: "kernel" is the compiled loop proper, writing into an output array allocated once
and reused (what DESIGN.md's kernel target is about); "run_kernel" allocates a fresh (26, N)
output per call, as every replay does: the first touch of its 150 MB of pages costs about
as much as the loop itself. VQF's batch call allocates its own (smaller) outputs each call.
"run_variant" adds preparing the inputs, the initial attitude and the truth errors.
Not a test: nothing here asserts a time.
"""

from __future__ import annotations

import argparse
import os
import platform
import time

import numpy as np

from estimator.dcm import dcm_kernel
from estimator.log import ImuLog
from estimator.presets import PRESETS
from estimator.run import KernelInputs, run_kernel, run_variant
from estimator.setup import OUT_NAMES, initial_state, setup


def bench_log(n: int, rate_hz: float = 200.0, seed: int = 0) -> ImuLog:
    """Spins (0-500 °/s about a wandering axis) and rests, consistent accel, mag at 4 Hz."""
    rng = np.random.default_rng(seed)
    t = np.arange(n) / rate_hz
    spin = np.radians(500.0) * np.clip(np.sin(2 * np.pi * t / 600.0), 0.0, None)
    axis = np.stack([0.2 * np.sin(t / 7.0), 0.2 * np.cos(t / 11.0), np.ones(n)], -1)
    axis /= np.linalg.norm(axis, axis=1, keepdims=True)
    gyro = axis * spin[:, None] + rng.normal(0.0, 0.01, (n, 3))
    accel = np.tile([0.0, 0.0, -1.0], (n, 1)) + rng.normal(0.0, 0.01, (n, 3))
    mag = np.tile([0.0, 0.5, 0.86], (n, 1)) + rng.normal(0.0, 0.01, (n, 3))
    sparse = mag.copy()
    sparse[np.arange(n) % int(rate_hz / 4) != 0] = np.nan
    return ImuLog(t=t, gyro=gyro, accel=accel, mag=sparse, extra={"mag_full": mag[:, 0]}), mag


def best_of(fn, repeat: int) -> float:
    times = []
    for _ in range(repeat):
        start = time.perf_counter()
        fn()
        times.append(time.perf_counter() - start)
    return min(times)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--samples", type=int, default=720_000)
    ap.add_argument("--repeat", type=int, default=5)
    args = ap.parse_args()
    n = args.samples
    log, mag_full = bench_log(n)
    inputs = KernelInputs.from_log(log)
    print(
        f"machine: {platform.processor() or platform.machine()}, {os.cpu_count()} cores, "
        f"python {platform.python_version()}; {n} samples at 200 Hz"
    )
    rows: list[tuple[str, float]] = []
    out = np.zeros((len(OUT_NAMES), n))  # allocated and touched once, reused by every call
    for name, params in PRESETS.items():
        run_variant(log, params)  # compile / load the cached kernel
        state0 = initial_state(np.eye(3), params, inputs.t)
        coeffs = setup(params)

        def kernel(s0=state0, c=coeffs) -> None:
            s = s0.copy()
            dcm_kernel(
                inputs.t, inputs.gyro, inputs.accel, inputs.mag, inputs.mag_new, c.consts,
                c.flags, s.R, s.omega_I, s.omega_P, s.gain, s.e_yaw, s.misc, s.hist_t,
                s.hist_R, out,
            )  # fmt: skip

        rows.append((f"dcm {name} kernel", n / best_of(kernel, args.repeat)))
        seconds = best_of(lambda p=params, s=state0: run_kernel(inputs, p, s.copy()), args.repeat)
        rows.append((f"dcm {name} run_kernel (fresh outputs)", n / seconds))
    seconds = best_of(lambda: run_variant(log, PRESETS["full"]), args.repeat)
    rows.append(("dcm full, run_variant (incl. input prep + output alloc)", n / seconds))

    try:
        import vqf
    except ImportError:
        vqf = None
    if vqf is not None:
        gyr, acc = np.ascontiguousarray(log.gyro), np.ascontiguousarray(log.accel * 9.81)
        magc = np.ascontiguousarray(mag_full)
        ts = 1.0 / 200.0
        rows.append(
            (
                "vqf VQF.updateBatch (6D)",
                n / best_of(lambda: vqf.VQF(ts).updateBatch(gyr, acc), args.repeat),
            )
        )
        rows.append(
            (
                "vqf VQF.updateBatch (9D)",
                n / best_of(lambda: vqf.VQF(ts).updateBatch(gyr, acc, magc), args.repeat),
            )
        )
        rows.append(
            (
                "vqf BasicVQF.updateBatch",
                n / best_of(lambda: vqf.BasicVQF(ts).updateBatch(gyr, acc, magc), args.repeat),
            )
        )
        rows.append(
            (
                "vqf offlineVQF",
                n / best_of(lambda: vqf.offlineVQF(gyr, acc, magc, ts), max(1, args.repeat // 2)),
            )
        )
    try:
        import imufusion
    except ImportError:
        imufusion = None
    if imufusion is not None:
        m = 50_000  # a Python loop: time a slice
        gyr_deg, acc_g, mag_u = np.degrees(log.gyro[:m]), log.accel[:m], mag_full[:m]

        def fusion() -> None:
            ahrs = imufusion.Ahrs().set_sample_period(0.005)
            for k in range(m):
                ahrs.update(gyr_deg[k], acc_g[k], mag_u[k])
                ahrs.get_quaternion()

        rows.append(("imufusion Ahrs.update (per-sample, Python loop)", m / best_of(fusion, 1)))

    ref = dict(rows).get("vqf VQF.updateBatch (9D)")
    width = max(len(r[0]) for r in rows)
    print(f"{'estimator':<{width}}  {'samples/s':>12}  {'x VQF 9D batch':>14}")
    for name, rate in rows:
        ratio = f"{rate / ref:14.1f}" if ref else f"{'-':>14}"
        print(f"{name:<{width}}  {rate / 1e6:10.2f} M  {ratio}")


if __name__ == "__main__":
    main()
