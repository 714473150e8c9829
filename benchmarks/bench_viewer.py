"""Benchmark (not a test): the comparison view's 3D panel and strobe in headless chromium.

    uv run python benchmarks/bench_viewer.py [--seconds 5]

On the ``strobe`` sample log with the 7 DCM presets (8 boards with the truth), prints:

* permalink -> all plots drawn, with the 3D view on and off (the iframe loads after the plots);
* playing at ×1 for ``--seconds``: the dashboard's frame time (rAF intervals), PUT time round
  trips seen by the page (median, p90), the server's time to pose every board, and how many
  PUTs per second the coalescing let through (one in flight, one per frame at most);
* a hover sweep: cursor moves vs PUTs sent;
* one strobe request (7 variants, N/E/S/W, the 78 RPM stretch).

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

PRESETS = ["baseline", "dizzy_proof", "boosted", "autocal", "tan_boost", "full", "exact"]
PALETTE = ["#1f77b4", "#d62728", "#2ca02c", "#9467bd", "#ff7f0e", "#17becf", "#8c564b"]


def open_view(browser, url: str):  # noqa: ANN001, ANN201
    ctx = browser.new_context(viewport={"width": 1280, "height": 720})
    # headless chromium draws WebGL in software: the dashboard waits for a click unless told
    ctx.add_init_script("localStorage.setItem('dizzy.3d.software-ok', '1')")
    page = ctx.new_page()
    page.goto(url)
    page.wait_for_function("document.documentElement.dataset.plotsReady === '1'", timeout=120_000)
    ms = page.evaluate(
        "performance.getEntriesByName('dizzy:all-plots-drawn').slice(-1)[0].startTime"
    )
    return ctx, page, ms


def wait_scene_client(page, base: str) -> str:  # noqa: ANN001
    page.wait_for_function("(() => { const v = window.__dizzy.view3d(); return v && v.token; })()")
    token = page.evaluate("window.__dizzy.view3d().token")
    page.wait_for_function(
        f"fetch('{base}/api/scenes/{token}/clients').then(r => r.json()).then(c => c.length > 0)",
        timeout=60_000,
    )
    return token


def play(page, seconds: float) -> dict:  # noqa: ANN001
    return page.evaluate(
        """async (seconds) => {
          const frame = () => new Promise(r => requestAnimationFrame(r));
          window.__dizzy.setWindow(20, 45);
          await frame(); await frame();
          const before = window.__dizzy.view3d().time;
          document.querySelector('[data-testid=play]').click();
          const gaps = [];
          let last = await frame();
          const end = last + seconds * 1000;
          while (last < end) { const now = await frame(); gaps.push(now - last); last = now; }
          document.querySelector('[data-testid=play]').click();
          const after = window.__dizzy.view3d().time;
          return { gaps, sent: after.sent - before.sent, rtt: after.recentMs, frameMs: window.__dizzy.view3d().frameMs };
        }""",
        seconds,
    )


def sweep(page) -> dict:  # noqa: ANN001
    before = page.evaluate("window.__dizzy.view3d().time")
    over = page.locator("[data-testid=panel-rmat_z] .u-over")
    box = over.bounding_box()
    y = box["y"] + box["height"] / 2
    page.mouse.move(box["x"] + 5, y)
    t0 = time.perf_counter()
    page.mouse.move(box["x"] + box["width"] - 5, y, steps=200)
    wall = time.perf_counter() - t0
    page.wait_for_function("window.__dizzy.view3d().time.inFlight === false")
    after = page.evaluate("window.__dizzy.view3d().time")
    return {
        "moves": after["pushed"] - before["pushed"],
        "sent": after["sent"] - before["sent"],
        "wall": wall,
    }


def pct(xs: list[float], q: float) -> float:
    return float(np.percentile(np.asarray(xs), q)) if xs else float("nan")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seconds", type=float, default=5.0, help="how long to play")
    args = ap.parse_args()
    if not (REPO / "web" / "dist" / "index.html").is_file():
        raise SystemExit("web/dist is missing: cd web && npm ci && npm run build")
    with (
        tempfile.TemporaryDirectory() as tmp,
        Server(Path(tmp) / "data") as srv,
        httpx.Client(base_url=srv.url, timeout=300) as http,
    ):
        with open(REPO / "sample_logs" / "strobe.csv", "rb") as fh:
            r = http.post("/api/logs", files={"file": ("strobe.csv", fh, "text/csv")})
        r.raise_for_status()
        log = r.json()
        variants = [
            {"name": p, "preset": p, "overrides": {}, "color": PALETTE[i]}
            for i, p in enumerate(PRESETS)
        ]
        runs = [http.post("/api/runs", json={"log_id": log["id"], "variant": p}).json()
                for p in PRESETS]  # fmt: skip
        t0 = time.perf_counter()
        q = {"run_ids": ",".join(r["run_id"] for r in runs), "t0": 33, "t1": 39.5,
             "refs": "0,90,180,270"}  # fmt: skip
        http.get("/api/strobe", params=q).raise_for_status()
        print(f"strobe, 7 variants, N/E/S/W, 33-39.5 s: {1000 * (time.perf_counter() - t0):.0f} ms")

        def link(view3d: bool) -> str:
            ui = {"rmax": False, "xy": True, "view3d": view3d}
            state = {"log_id": log["id"], "variants": variants, "panels": [], "ui": ui}
            return srv.url + http.post("/api/views", json={"state": state}).json()["url"]

        with sync_playwright() as p:
            browser = p.chromium.launch(executable_path=CHROMIUM, args=CHROMIUM_ARGS, headless=True)
            off = [open_view(browser, link(False)) for _ in range(3)]
            for ctx, _, _ in off[:-1]:
                ctx.close()
            ctx, page, _ = off[-1]
            gaps = play(page, args.seconds)["gaps"]
            print(
                f"play ×1, 3D off: frame {pct(gaps, 50):.1f} ms median, {pct(gaps, 90):.1f} ms p90"
            )
            ctx.close()
            on = []
            for _ in range(3):  # one at a time: an open 3D view keeps drawing
                on.append(open_view(browser, link(True)))
                if len(on) < 3:
                    on[-1][0].close()
            print(
                "permalink -> all plots drawn, 3D off: "
                + ", ".join(f"{ms / 1000:.2f}" for _, _, ms in off)
                + " s; 3D on: "
                + ", ".join(f"{ms / 1000:.2f}" for _, _, ms in on)
                + " s"
            )
            ctx, page, _ = on[-1]
            wait_scene_client(page, srv.url)
            idle = page.evaluate(
                """async () => { const f = () => new Promise(r => requestAnimationFrame(r));
                  const gaps = []; let last = await f(); const end = last + 2000;
                  while (last < end) { const now = await f(); gaps.push(now - last); last = now; }
                  return gaps; }"""
            )
            print(f"idle, 3D on: frame {pct(idle, 50):.1f} ms median, {pct(idle, 90):.1f} ms p90")
            res = play(page, args.seconds)
            gaps, rtt = res["gaps"], res["rtt"]
            print(
                f"play ×1 for {args.seconds:g} s, 3D on (8 boards): frame {pct(gaps, 50):.1f} ms median, "
                f"{pct(gaps, 90):.1f} ms p90; PUT time {res['sent'] / args.seconds:.1f}/s, "
                f"round trip {pct(rtt, 50):.1f} ms median, {pct(rtt, 90):.1f} ms p90; "
                f"server pose {res['frameMs']:.2f} ms"
            )
            s = sweep(page)
            print(
                f"hover sweep: {s['moves']} cursor moves in {s['wall']:.2f} s -> {s['sent']} PUTs"
            )
            token = page.evaluate("window.__dizzy.view3d().token")
            rtt_py = []
            for k in range(50):  # the server alone (one viser client attached), from Python
                t0 = time.perf_counter()
                http.put(f"/api/scenes/{token}/time", json={"t": 20.0 + 0.1 * k}).raise_for_status()
                rtt_py.append(1000 * (time.perf_counter() - t0))
            print(
                f"PUT time from Python (no browser work): {pct(rtt_py, 50):.1f} ms median, "
                f"{pct(rtt_py, 90):.1f} ms p90"
            )
            ctx.close()
            shot_ui = {"view3d": True, "strobe": True, "strobe_refs": "nesw"}
            state = {"log_id": log["id"], "variants": variants[:1] + variants[-2:], "t0": 33.0,
                     "t1": 39.5, "cursor": 35.2, "panels": [], "ui": shot_ui}  # fmt: skip
            url = srv.url + http.post("/api/views", json={"state": state}).json()["url"]
            ctx, page, _ = open_view(browser, url)
            token = wait_scene_client(page, srv.url)
            page.wait_for_function("window.__dizzy.strobe().state === 'ok'")
            while abs(http.get(f"/api/scenes/{token}").json()["t"] - 35.2) > 1e-6:
                time.sleep(0.05)
            page.wait_for_timeout(500)  # viser paints the posed boards
            page.screenshot(path=str(REPO / "docs" / "screenshot-3d-strobe.png"))
            print("screenshot: docs/screenshot-3d-strobe.png")
            ctx.close()
            browser.close()


if __name__ == "__main__":
    main()
