"""Benchmark (not a test): open a permalink of a 1-hour 200 Hz log with 4 variants in headless
chromium and time navigation -> every plot drawn (the page's `dizzy:all-plots-drawn` mark).

    uv run python benchmarks/bench_web.py [--repeat 3] [--keep DIR]

Prints the upload/parse time, the cold figure (the 4 runs are computed on first open) and the
warm figures (runs cached by the server, as for a colleague opening a shared link), and saves a
screenshot of the comparison view to docs/screenshot-compare.png. Target (issue 4): < 1.5 s.
Needs web/dist (npm run build) and /usr/bin/chromium.
"""

from __future__ import annotations

import argparse
import tempfile
import time
from pathlib import Path

import httpx
import numpy as np
from live_server import CHROMIUM, CHROMIUM_ARGS, REPO, Server
from playwright.sync_api import sync_playwright

VARIANTS = [
    {"name": "baseline", "preset": "baseline", "overrides": {}, "color": "#1f77b4"},
    {"name": "boosted", "preset": "boosted", "overrides": {}, "color": "#d62728"},
    {"name": "full", "preset": "full", "overrides": {}, "color": "#2ca02c"},
    {"name": "full kp 0.3", "preset": "full", "overrides": {"kp_rp": 0.3}, "color": "#9467bd"},
]


def write_hour_log(path: Path, rate_hz: float = 200.0, duration_s: float = 3600.0) -> int:
    """A canonical dizzy CSV: a level turntable spun up and down every 10 min, noisy sensors."""
    rng = np.random.default_rng(7)
    n = int(duration_s * rate_hz)
    t = np.arange(n) / rate_hz
    phase = (t % 600.0) / 600.0
    rpm = np.where(phase < 0.7, 78.0 * np.clip(phase / 0.05, 0, 1), 0.0)
    wz = rpm * 2 * np.pi / 60.0
    yaw = np.cumsum(wz) / rate_hz
    gyro = np.stack([0.01 * wz, -0.005 * wz, wz], axis=1) + rng.normal(0, 0.003, (n, 3))
    accel = np.tile([0.0, 0.0, -1.0], (n, 1)) + rng.normal(0, 0.01, (n, 3))
    mag = np.stack([np.sin(yaw), np.cos(yaw), np.full(n, 0.5)], axis=1)
    cols = np.column_stack([t, gyro, accel, mag])
    with open(path, "w") as fh:
        fh.write("# source: benchmarks/bench_web.py synthetic 1-hour spin log\n")
        fh.write(f"# rate_hz: {rate_hz:g}\n# gyro_units: rad/s\n# accel_units: g\n")
        fh.write("t,gx,gy,gz,ax,ay,az,mx,my,mz\n")
        np.savetxt(fh, cols, fmt=["%.5f"] + ["%.6g"] * 9, delimiter=",")
    return n


def time_open(browser, url: str, shot: Path | None = None, pan: bool = False) -> float:  # noqa: ANN001
    ctx = browser.new_context(viewport={"width": 1280, "height": 720})
    page = ctx.new_page()
    page.goto(url)
    page.wait_for_function("document.documentElement.dataset.plotsReady === '1'", timeout=120_000)
    ms = page.evaluate(
        "performance.getEntriesByName('dizzy:all-plots-drawn').slice(-1)[0].startTime"
    )
    if pan:
        page.evaluate("window.__dizzy.setWindow(1200, 1800)")
        page.wait_for_function("document.documentElement.dataset.plotsReady === '1'")
        ms_per_frame = page.evaluate(
            """async () => {
              const frame = () => new Promise(r => requestAnimationFrame(() => r()));
              await frame();
              const t0 = performance.now();
              for (let i = 1; i <= 60; i++) {
                window.__dizzy.setWindow(1200 + 2 * i, 1800 + 2 * i);
                await frame();
              }
              return (performance.now() - t0) / 60;
            }"""
        )
        print(
            f"panning a 10-min window of the 1-hour log: {ms_per_frame:.1f} ms per frame "
            "(60 steps, 11 panels + XY redrawn each)"
        )
    if shot is not None:
        shot.parent.mkdir(exist_ok=True)
        page.wait_for_timeout(200)
        page.screenshot(path=str(shot))
    ctx.close()
    return ms / 1000.0


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=3, help="warm opens to time")
    ap.add_argument("--keep", type=Path, default=None, help="keep the data dir here")
    args = ap.parse_args()
    if not (REPO / "web" / "dist" / "index.html").is_file():
        raise SystemExit("web/dist is missing: cd web && npm ci && npm run build")
    with tempfile.TemporaryDirectory() as tmp:
        data_dir = args.keep or Path(tmp) / "data"
        csv = Path(tmp) / "hour_200hz.csv"
        t0 = time.perf_counter()
        n = write_hour_log(csv)
        print(
            f"generated {n} samples ({csv.stat().st_size / 1e6:.0f} MB) in {time.perf_counter() - t0:.1f} s"
        )
        with Server(data_dir) as srv, httpx.Client(base_url=srv.url, timeout=300) as http:
            t0 = time.perf_counter()
            with open(csv, "rb") as fh:
                r = http.post("/api/logs", files={"file": ("hour_200hz.csv", fh, "text/csv")})
            r.raise_for_status()
            log = r.json()
            print(f"upload + parse: {time.perf_counter() - t0:.2f} s ({log['n_samples']} samples)")
            state = {
                "log_id": log["id"],
                "variants": VARIANTS,
                "cursor": 1500.0,
                "panels": [],
                "ui": {"rmax": False, "xy": True},
            }
            view = http.post("/api/views", json={"state": state})
            view.raise_for_status()
            url = srv.url + view.json()["url"]
            with sync_playwright() as p:
                browser = p.chromium.launch(
                    executable_path=CHROMIUM, args=CHROMIUM_ARGS, headless=True
                )
                cold = time_open(browser, url)
                print(f"permalink -> all plots drawn, cold (4 runs computed): {cold:.2f} s")
                warm = [time_open(browser, url) for _ in range(args.repeat)]
                print(
                    "permalink -> all plots drawn, warm (runs cached): "
                    + ", ".join(f"{w:.2f}" for w in warm)
                    + f" s (median {np.median(warm):.2f} s; target < 1.5 s)"
                )
                time_open(browser, url, pan=True)
                time_open(browser, url, shot=REPO / "docs" / "screenshot-compare.png")
                print("screenshot: docs/screenshot-compare.png")
                browser.close()


if __name__ == "__main__":
    main()
