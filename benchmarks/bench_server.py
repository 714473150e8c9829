"""Server benchmark (not a test): a 1-hour 200 Hz log through a real ``dizzy serve``.

Generates a 720 k-row canonical dizzy CSV (rests and 78 RPM spins, 4 Hz magnetometer, truth),
starts the server in a subprocess on a free loopback port with a fresh data dir, then times:
upload (stream + parse + store), the seven presets (POST /api/runs, two at a time like a
browser), the first series served, and reports the server's peak RSS (VmHWM from /proc) and
the rate of cached series requests from a bounded loopback load generator.

    .venv/bin/python benchmarks/bench_server.py [--rows 720000] [--requests 4000]

Targets (DESIGN.md): < 3 s end to end, < 1 GB RSS, > 500 cached series requests/s.
"""

from __future__ import annotations

import argparse
import os
import re
import socket
import subprocess
import sys
import tempfile
import threading
import time
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import httpx
import numpy as np
import pandas as pd

REPO = Path(__file__).resolve().parents[1]
PRESETS = ["baseline", "dizzy_proof", "boosted", "autocal", "tan_boost", "full", "exact"]


def write_log(path: Path, rows: int, rate_hz: float = 200.0) -> None:
    """Rest 40 s / spin 80 s at 78 RPM, repeating; mag at 4 Hz; exact truth Rz(psi)."""
    rng = np.random.default_rng(1)
    t = np.arange(rows) / rate_hz
    w = np.where(np.mod(t, 120.0) < 40.0, 0.0, 78 * 2 * np.pi / 60)
    psi = np.cumsum(w) / rate_hz
    c, s = np.cos(psi), np.sin(psi)
    n = rows
    df = pd.DataFrame({
        "t": t, "gx": rng.normal(0, 1e-3, n), "gy": rng.normal(0, 1e-3, n),
        "gz": w + rng.normal(0, 1e-3, n), "ax": rng.normal(0, 1e-3, n),
        "ay": rng.normal(0, 1e-3, n), "az": -1 + rng.normal(0, 1e-3, n),
    })  # fmt: skip
    mag_rows = np.arange(n) % int(rate_hz / 4) == 0
    for name, values in (("mx", 0.45 * s), ("my", 0.45 * c), ("mz", np.full(n, 0.35))):
        df[name] = np.where(mag_rows, values, np.nan)
    z, o = np.zeros(n), np.ones(n)
    for i, v in enumerate([c, -s, z, s, c, z, z, z, o]):
        df[f"true_r{i}"] = v
    with open(path, "w") as fh:
        fh.write("# source: benchmarks/bench_server.py\n# gyro_units: rad/s\n# accel_units: g\n")
        df.to_csv(fh, index=False, float_format="%.7g", na_rep="")


def free_port() -> int:
    with socket.socket() as sock:
        sock.bind(("127.0.0.1", 0))
        return int(sock.getsockname()[1])


def vm_hwm_mb(pid: int) -> float:
    for line in Path(f"/proc/{pid}/status").read_text().splitlines():
        if line.startswith("VmHWM:"):
            return int(line.split()[1]) / 1024
    return float("nan")


def start_server(data_dir: Path, log_path: Path) -> tuple[subprocess.Popen[bytes], str]:
    port = free_port()
    samples = data_dir.parent / "no-samples"
    samples.mkdir(exist_ok=True)
    env = {**os.environ, "DIZZY_SAMPLE_LOGS_DIR": str(samples), "DIZZY_WEB_DIST": str(samples)}
    cmd = [sys.executable, "-m", "server.cli", "serve", "--port", str(port),
           "--data-dir", str(data_dir)]  # fmt: skip
    err = open(log_path, "wb")  # noqa: SIM115 (lives as long as the server)
    proc = subprocess.Popen(cmd, cwd=REPO, env=env, stderr=err)
    base = f"http://127.0.0.1:{port}"
    deadline = time.monotonic() + 120
    while time.monotonic() < deadline:
        try:
            if httpx.get(f"{base}/healthz", timeout=1).status_code == 200:
                return proc, base
        except httpx.TransportError:
            time.sleep(0.1)
    proc.kill()
    raise SystemExit(f"server did not start; see {log_path}")


def load(base: str, path: str, params: dict[str, object], total: int, threads: int) -> float:
    """Requests/s for ``total`` identical GETs over ``threads`` keep-alive clients (max 30 s)."""
    done = [0]
    lock = threading.Lock()
    stop_at = time.monotonic() + 30

    def worker(n: int) -> None:
        with httpx.Client(base_url=base) as client:
            for _ in range(n):
                if time.monotonic() > stop_at:
                    return
                assert client.get(path, params=params).status_code == 200
                with lock:
                    done[0] += 1

    start = time.perf_counter()
    with ThreadPoolExecutor(threads) as pool:
        list(pool.map(worker, [total // threads] * threads))
    return done[0] / (time.perf_counter() - start)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--rows", type=int, default=720_000)
    ap.add_argument("--requests", type=int, default=4000)
    ap.add_argument("--threads", type=int, default=4)
    args = ap.parse_args()

    work = Path(tempfile.mkdtemp(prefix="dizzy-bench-"))
    csv_path = work / "one_hour_200hz.csv"
    t = time.perf_counter()
    write_log(csv_path, args.rows)
    size_mb = csv_path.stat().st_size / 2**20
    print(f"generated {args.rows} rows, {size_mb:.1f} MB in {time.perf_counter() - t:.1f} s")

    proc, base = start_server(work / "data", work / "server.log")
    try:
        print(f"server up at {base}, RSS at rest {vm_hwm_mb(proc.pid):.0f} MB")
        with httpx.Client(base_url=base, timeout=120) as client:
            t0 = time.perf_counter()
            with open(csv_path, "rb") as fh:
                r = client.post("/api/logs", files={"file": ("one_hour.csv", fh)})
            r.raise_for_status()
            log_id = r.json()["id"]
            t_upload = time.perf_counter()

            def run(preset: str) -> str:
                with httpx.Client(base_url=base, timeout=120) as c:
                    res = c.post("/api/runs", json={"log_id": log_id, "variant": preset})
                    res.raise_for_status()
                    return str(res.json()["run_id"])

            with ThreadPoolExecutor(2) as pool:
                run_ids = list(pool.map(run, PRESETS))
            t_runs = time.perf_counter()
            params = {"names": "r6,r7,r8,spin_dps", "max_points": 4000}
            first = client.get(f"/api/runs/{run_ids[-1]}/series", params=params)
            first.raise_for_status()
            t_series = time.perf_counter()
        print(f"upload + parse + store  {t_upload - t0:6.2f} s")
        print(f"7 presets run           {t_runs - t_upload:6.2f} s")
        print(f"first series served     {t_series - t_runs:6.3f} s ({len(first.content)} bytes)")
        print(f"end to end              {t_series - t0:6.2f} s   (target < 3 s)")
        print(f"server peak RSS         {vm_hwm_mb(proc.pid):6.0f} MB (target < 1024 MB)")
        rps = load(base, f"/api/runs/{run_ids[-1]}/series", params, args.requests, args.threads)
        print(f"cached series requests  {rps:6.0f} /s  ({args.threads} loopback clients, "
              f"target > 500)")  # fmt: skip
        print(f"server peak RSS (all)   {vm_hwm_mb(proc.pid):6.0f} MB")
    finally:
        proc.terminate()
        proc.wait(timeout=20)
    text = (work / "server.log").read_text(errors="replace")
    child = re.findall(r"parsed .* peak RSS (\d+) MB", text)
    if child:
        print(f"parser child peak RSS   {int(child[-1]):6d} MB (a separate, short-lived process)")


if __name__ == "__main__":
    main()
