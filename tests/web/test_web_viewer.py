"""The comparison view's 3D panel, playback and strobe panel in the browser, against the real
server (its in-process viser included): the iframe renders, the boards follow the dashboard's
cursor (read back from the server's scene handles), PUT time is coalesced, play advances the
cursor at the chosen speed, the strobe shows the note's ω·latency lag, and a permalink
reproduces the 3D camera and the strobe settings."""

from __future__ import annotations

import io
import math
import time
from collections.abc import Callable
from typing import Any

import numpy as np
import pytest

from tests.web.conftest import fresh_page, share

pytestmark = pytest.mark.browser

OMEGA_LATENCY_DEG = 468.0 * 0.085  # 39.8°: 78 RPM, 85 ms uncompensated magnetometer latency
FAST = (33.0, 39.5)  # the strobe log's 78 RPM stretch


def open_sample(page, live_server, name: str = "strobe") -> None:  # noqa: ANN001
    page.goto(live_server.url + "/")
    row = page.locator("[data-testid=log-row][data-kind=sample]", has_text=name)
    row.get_by_test_id("open-log").click()
    page.get_by_test_id("compare").wait_for()


def scene_token(page) -> str:  # noqa: ANN001
    """The 3D view's scene, once created (headless chromium draws WebGL in software, so the
    view waits for the user's click first: click it)."""
    page.wait_for_function(
        "(() => { const v = window.__dizzy.view3d(); return v && (v.token ||"
        " document.querySelector('[data-testid=viewer3d-load]:not([hidden])')); })()"
    )
    if not page.evaluate("window.__dizzy.view3d().armed"):
        assert "software" in page.get_by_test_id("viewer3d-message").inner_text()
        page.get_by_test_id("viewer3d-load").click()
    page.wait_for_function("(() => { const v = window.__dizzy.view3d(); return v && v.token; })()")
    return page.evaluate("window.__dizzy.view3d().token")


def until(fn: Callable[[], Any], what: str, timeout_s: float = 20.0) -> Any:
    """Poll a server-side condition (``page.wait_for_function`` does not await promises)."""
    deadline = time.monotonic() + timeout_s
    while not (value := fn()):
        assert time.monotonic() < deadline, f"timed out waiting for {what}"
        time.sleep(0.05)
    return value


def clients(page, live_server, token: str) -> list[dict]:  # noqa: ANN001
    """What each viser client of the view shows, read back from the server's scene handles."""
    return page.request.get(f"{live_server.url}/api/scenes/{token}/clients").json()


def wait_client(page, live_server, token: str) -> list[dict]:  # noqa: ANN001
    """Until the iframe's viser client has the view's boards and a camera; its read-back."""
    return until(
        lambda: [c for c in clients(page, live_server, token) if c["camera"] is not None],
        "the 3D view's client",
    )


def angle_between_deg(q1: list[float], q2: list[float]) -> float:
    dot = abs(float(np.dot(np.asarray(q1), np.asarray(q2))))
    return math.degrees(2 * math.acos(min(1.0, dot)))


def distinct_colours(png: bytes) -> int:
    from PIL import Image

    img = Image.open(io.BytesIO(png)).convert("RGB")
    return len(img.getcolors(maxcolors=1 << 24) or [])


def test_3d_view_renders_and_follows_the_cursor(page, live_server, ready, shot) -> None:  # noqa: ANN001
    open_sample(page, live_server)
    ready(page)
    token = scene_token(page)
    scene = page.request.get(f"{live_server.url}/api/scenes/{token}").json()
    assert [b["label"] for b in scene["bodies"]] == ["truth", "baseline", "full"]
    colours = {b["label"]: b["color"] for b in scene["bodies"]}
    variants = {v["name"]: v["color"] for v in page.evaluate("window.__dizzy.state()")["variants"]}
    assert colours["baseline"] == variants["baseline"] and colours["full"] == variants["full"]
    wait_client(page, live_server, token)

    # The iframe's WebGL canvas shows the scene (many colours, not a blank page).
    page.wait_for_function(
        "(() => { const f = document.querySelector('[data-testid=viewer3d-frame]');"
        " const d = f.contentDocument;"
        " return d && [...d.querySelectorAll('canvas')].some(c => c.width > 300 && c.height > 200); })()"
    )
    canvas = page.frame_locator("[data-testid=viewer3d-frame]").locator("canvas")
    big = next(
        i
        for i in range(canvas.count())
        if (canvas.nth(i).bounding_box() or {"width": 0})["width"] > 300
    )
    # three.js paints on its own frames: wait until the picture has the scene in it
    for _ in range(50):
        colours = distinct_colours(canvas.nth(big).screenshot())
        if colours > 200:
            break
        page.wait_for_timeout(100)
    assert colours > 200, colours

    # Hover sweeps the cursor across the plot: the boards follow, one PUT at a time.
    puts: list[str] = []
    in_flight = [0, 0]  # now, max

    def on_request(req) -> None:  # noqa: ANN001
        if req.method == "PUT" and req.url.endswith("/time"):
            puts.append(req.url)
            in_flight[0] += 1
            in_flight[1] = max(in_flight[1], in_flight[0])

    def on_done(req) -> None:  # noqa: ANN001
        if req.method == "PUT" and req.url.endswith("/time"):
            in_flight[0] -= 1

    page.on("request", on_request)
    page.on("requestfinished", on_done)
    page.on("requestfailed", on_done)
    before = wait_client(page, live_server, token)[0]
    over = page.locator("[data-testid=panel-rmat_z] .u-over")
    box = over.bounding_box()
    y = box["y"] + box["height"] / 2
    n_moves = 60
    page.mouse.move(box["x"] + 0.05 * box["width"], y)
    page.mouse.move(box["x"] + 0.70 * box["width"], y, steps=n_moves)
    page.wait_for_function("window.__dizzy.view3d().time.inFlight === false")
    info = page.evaluate("window.__dizzy.view3d()")
    assert info["wantedT"] > 30.0  # 70 % of the 50 s log
    after = until(
        lambda: next(
            (c for c in clients(page, live_server, token) if abs(c["t"] - info["wantedT"]) < 1e-6),
            None,
        ),
        "the boards at the cursor's time",
    )
    assert after["t"] == pytest.approx(info["wantedT"])
    for key in ("truth", *(b["key"] for b in scene["bodies"] if b["kind"] == "variant")):
        assert angle_between_deg(before["wxyz"][key], after["wxyz"][key]) > 5.0, key
    # coalesced: never two in flight, far fewer requests than cursor moves
    assert in_flight[1] == 1, in_flight
    assert 1 <= len(puts) < n_moves, len(puts)
    assert info["time"]["pushed"] >= n_moves // 2
    shot(page, "viewer3d-compare")

    # A scene the server forgot (restart, idle view dropped): the next time step makes a new one.
    assert page.request.delete(f"{live_server.url}/api/scenes/{token}").status == 204
    page.mouse.move(0, 0)
    page.locator("body").press(".")
    page.wait_for_function(
        f"(() => {{ const v = window.__dizzy.view3d(); return v.token && v.token !== '{token}'; }})()"
    )
    wait_client(page, live_server, page.evaluate("window.__dizzy.view3d().token"))


def test_play_advances_the_cursor_at_the_chosen_speed(page, live_server, ready) -> None:  # noqa: ANN001
    open_sample(page, live_server)
    ready(page)
    page.evaluate("window.__dizzy.setWindow(10, 30)")
    page.get_by_test_id("play-speed").select_option("2")
    page.wait_for_function("window.__dizzy.state().ui.speed === 2")
    page.get_by_test_id("play").click()
    page.wait_for_function("window.__dizzy.playing() && window.__dizzy.state().cursor !== null")
    # (frame time, cursor) at every frame for 1.5 s of wall time: the slope is the speed
    samples = page.evaluate(
        """async () => {
          const frame = () => new Promise(r => requestAnimationFrame(r));
          const out = []; const end = performance.now() + 1500;
          while (performance.now() < end) { const now = await frame(); out.push([now, window.__dizzy.state().cursor]); }
          return out;
        }"""
    )
    wall_s, cursor_s = np.asarray(samples).T
    rate = np.polyfit(wall_s / 1000.0, cursor_s, 1)[0]
    assert rate == pytest.approx(2.0, rel=0.1), rate  # ×2 real time, from the wall clock
    assert cursor_s[-1] > cursor_s[0] + 2.0
    page.locator("body").press(" ")  # the same play, from the keyboard: pause
    page.wait_for_function("window.__dizzy.playing() === false")
    # with the 3D view open, play drives its boards too
    token = scene_token(page)
    wait_client(page, live_server, token)
    page.get_by_test_id("play").click()
    page.wait_for_function("window.__dizzy.view3d().time.sent > 1")
    page.locator("body").press(" ")  # the same play, from the keyboard: pause
    page.wait_for_function("window.__dizzy.playing() === false")
    cursor = page.evaluate("window.__dizzy.state().cursor")
    # the plots' cursor and the 3D view end at the same time
    until(
        lambda: (
            abs(page.request.get(f"{live_server.url}/api/scenes/{token}").json()["t"] - cursor)
            < 1e-6
        ),
        "the 3D view at the paused cursor",
    )
    # a keyboard step moves the boards too
    page.locator("body").press(".")
    page.wait_for_function(f"window.__dizzy.state().cursor > {cursor}")
    stepped = page.evaluate("window.__dizzy.state().cursor")
    until(
        lambda: (
            abs(page.request.get(f"{live_server.url}/api/scenes/{token}").json()["t"] - stepped)
            < 1e-6
        ),
        "the 3D view at the stepped cursor",
    )
    cursor = stepped
    # and the plots' readout stands at the same time (the sample nearest the cursor)
    page.wait_for_function(
        "/^t \\d/.test(document.querySelector('[data-testid=readout-rmat_z]').innerText)"
    )
    readout = page.get_by_test_id("readout-rmat_z").inner_text()
    assert float(readout.split()[1]) == pytest.approx(cursor, abs=0.1), (readout, cursor)
    assert "c=" in page.url or page.wait_for_function("location.hash.includes('c=')")


def test_strobe_shows_the_uncompensated_lag_and_full_lines_up(
    page, live_server, ready, shot
) -> None:  # noqa: ANN001
    open_sample(page, live_server)
    ready(page)
    page.get_by_test_id("strobe-toggle").check()
    page.evaluate(f"window.__dizzy.setWindow({FAST[0]}, {FAST[1]})")
    page.get_by_test_id("strobe-refs").select_option("nesw")
    page.wait_for_function(
        "(() => { const s = window.__dizzy.strobe(); return s.state === 'ok' && s.rows.length === 2"
        " && s.query.refsDeg.length === 4; })()"
    )
    info = page.evaluate("window.__dizzy.strobe()")
    assert info["reference_label"] == "truth"
    assert info["query"]["t0"] == pytest.approx(FAST[0]) and info["query"]["t1"] == pytest.approx(
        FAST[1]
    )
    rows = {r["name"]: r for r in info["rows"]}
    assert rows["baseline"]["mean_lag_deg"] == pytest.approx(OMEGA_LATENCY_DEG, rel=0.10)
    assert rows["baseline"]["mean_lag_ms"] == pytest.approx(85.0, rel=0.10)
    assert abs(rows["full"]["mean_lag_deg"]) < 2.0
    assert rows["full"]["n_flashes"] >= 30
    table = page.locator(
        "[data-testid=strobe-row][data-variant=baseline] [data-metric=mean_lag_deg]"
    )
    assert float(table.inner_text()) == pytest.approx(OMEGA_LATENCY_DEG, rel=0.10)
    assert page.locator("[data-testid=strobe-disk]").count() == 3  # reference + 2 variants
    disk = page.locator("[data-testid=strobe-disk][data-variant=baseline]")
    assert distinct_colours(disk.screenshot()) > 20
    shot(page, "strobe-panel")


def test_a_log_without_magnetometer_says_nothing_to_strobe(page, live_server, ready) -> None:  # noqa: ANN001
    t = np.arange(0, 20, 0.01)
    rows = "\n".join(f"{x:.2f},0,0,{2.0 if x > 5 else 0.0},0,0,-1" for x in t)
    csv = ("t,gx,gy,gz,ax,ay,az\n" + rows + "\n").encode()
    r = page.request.post(
        live_server.url + "/api/logs",
        multipart={"file": {"name": "nomag.csv", "mimeType": "text/csv", "buffer": csv}},
    )
    assert r.status == 201, r.text()
    log_id = r.json()["id"]
    page.goto(f"{live_server.url}/#v=2&log={log_id}&a0=full&st=1&3d=0")
    ready(page)
    msg = page.get_by_test_id("strobe-message")
    msg.filter(has_text="nothing to strobe").wait_for()
    assert "no magnetometer" in msg.inner_text()
    assert page.locator("[data-testid=strobe-row]").count() == 0
    assert page.get_by_test_id("viewer3d").is_hidden()


def test_a_permalink_reproduces_the_camera_and_the_strobe_settings(  # noqa: ANN001
    page, browser, live_server, ready, shot
) -> None:
    open_sample(page, live_server)
    ready(page)
    token = scene_token(page)
    wait_client(page, live_server, token)
    page.get_by_test_id("strobe-toggle").check()
    page.get_by_test_id("strobe-refs").select_option("nesw")
    page.get_by_test_id("strobe-reference").select_option("v:full")
    page.get_by_test_id("strobe-t0").fill("34")
    page.get_by_test_id("strobe-t1").fill("39")
    page.get_by_test_id("strobe-t1").press("Enter")
    page.wait_for_function("JSON.stringify(window.__dizzy.state().ui.strobe_win) === '[34,39]'")
    start = page.request.get(f"{live_server.url}/api/scenes/{token}/camera").json()

    # Orbit the camera with the mouse in the iframe, then leave it: the dashboard reads it back.
    frame = page.get_by_test_id("viewer3d-frame")
    box = frame.bounding_box()
    # (low in the frame: headless chromium's "software WebGL" notice sits at the top left)
    cx, cy = box["x"] + box["width"] * 0.6, box["y"] + box["height"] * 0.8
    page.mouse.move(cx, cy)
    page.mouse.down()
    page.mouse.move(cx + 80, cy - 30, steps=12)
    page.mouse.up()
    page.mouse.move(box["x"] + box["width"] / 2, box["y"] - 40)  # out of the iframe
    page.wait_for_function("window.__dizzy.state().ui.camera !== null")
    camera = page.evaluate("window.__dizzy.state().ui.camera")
    assert max(abs(a - b) for a, b in zip(camera["position"], start["position"], strict=True)) > 0.1
    page.wait_for_function("window.__dizzy.strobe().state === 'ok'")
    original = page.evaluate("window.__dizzy.state()")
    assert original["ui"]["strobe_ref"] == "v:full" and original["ui"]["strobe_refs"] == "nesw"

    url = share(page)
    # Share read the camera again (orbit controls glide a little after the mouse is released):
    # the link holds the camera the view shows now.
    original = page.evaluate("window.__dizzy.state()")
    camera = original["ui"]["camera"]
    now = page.request.get(f"{live_server.url}/api/scenes/{token}/camera").json()
    assert camera["position"] == pytest.approx(now["position"], abs=1e-3)
    with fresh_page(browser, url) as other:
        shared = other.evaluate("window.__dizzy.state()")
        for key in ("strobe", "strobe_refs", "strobe_ref", "strobe_win", "view3d", "speed"):
            assert shared["ui"][key] == original["ui"][key], key
        for key in ("position", "look_at"):
            assert shared["ui"]["camera"][key] == pytest.approx(
                original["ui"]["camera"][key], abs=1e-3
            )
        # the new scene's client shows that camera
        token2 = scene_token(other)
        assert token2 != token

        def shows_camera() -> dict | None:
            near = lambda a, b: max(abs(x - y) for x, y in zip(a, b, strict=True)) < 1e-2  # noqa: E731
            return next((c for c in clients(other, live_server, token2)
                         if c["camera"] and near(c["camera"]["position"], camera["position"])), None)  # fmt: skip

        # (its first message may still carry viser's own default camera: wait for the echo)
        shown = until(shows_camera, "the new client at the shared camera")
        assert shown["camera"]["position"] == pytest.approx(camera["position"], abs=1e-2)
        assert shown["camera"]["look_at"] == pytest.approx(camera["look_at"], abs=1e-2)
        # and the strobe the same numbers, measured with variant full over 34–39 s
        other.wait_for_function("window.__dizzy.strobe().state === 'ok'")
        s = other.evaluate("window.__dizzy.strobe()")
        assert s["reference_label"].startswith("variant")
        assert s["query"]["t0"] == 34 and s["query"]["t1"] == 39
        assert s["query"]["refsDeg"] == [0, 90, 180, 270]
        assert other.get_by_test_id("strobe-reference").input_value() == "v:full"
        shot(other, "viewer3d-strobe-from-permalink")


def test_peer_estimators_in_the_dashboard(page, live_server, ready, shot) -> None:  # noqa: ANN001
    presets = page.request.get(live_server.url + "/api/variants").json()["presets"]
    kinds = {p["name"]: p.get("kind", "dcm") for p in presets}
    if kinds.get("vqf") != "vqf":
        pytest.skip("this server does not list peer estimators yet")
    open_sample(page, live_server)
    option = page.locator("[data-testid=add-preset] option[value=vqf]")
    assert "peer" in option.inner_text()
    page.get_by_test_id("add-preset").select_option("vqf")
    page.get_by_test_id("add-variant").click()
    page.get_by_test_id("strobe-toggle").check()
    ready(page)
    plots = {p["id"]: p for p in page.evaluate("window.__dizzy.plots()")}
    # the attitude is drawn for every variant, the DCM's own series only for the DCM ones
    assert "vqf r6" in plots["rmat_z"]["labels"]
    assert plots["omega_i"]["labels"] and not any(
        lb.startswith("vqf") for lb in plots["omega_i"]["labels"]
    )
    assert "vqf tilt err" in plots["tilt_err"]["labels"]
    # the peer's own series get their panels; a DCM-only view leaves them out
    assert plots["peer_bias"]["absent"] is None
    assert plots["peer_bias"]["labels"] == ["vqf bias x", "vqf bias y", "vqf bias z"]
    assert page.get_by_test_id("panel-peer_bias").is_visible()
    assert page.get_by_test_id("panel-peer_flags").is_visible()
    # metrics: a number or a dash for every cell, never stuck on "…"
    page.wait_for_function(
        "[...document.querySelectorAll('[data-testid=metrics-row][data-variant=vqf] td.num')]"
        ".every(td => td.innerText !== '…')"
    )
    tilt = page.locator("[data-testid=metrics-row][data-variant=vqf] [data-metric=tilt_rmse_deg]")
    assert float(tilt.inner_text()) >= 0
    # the parameter form is the peer's own
    page.locator("[data-testid=variant-row][data-variant=vqf]").get_by_test_id(
        "edit-params"
    ).click()
    assert page.get_by_test_id("param-tau_acc_s").is_visible()
    assert page.get_by_test_id("param-kp_rp").count() == 0
    old_token = scene_token(page)
    page.get_by_test_id("param-tau_acc_s").fill("1.5")
    page.get_by_test_id("apply-params").click()
    ready(page)
    assert page.evaluate("window.__dizzy.state()")["variants"][2]["overrides"] == {"tau_acc_s": 1.5}
    # 3D and strobe take the peer like any variant; the changed run got a new scene, the old
    # one was deleted
    page.wait_for_function(f"window.__dizzy.view3d().token !== '{old_token}'")
    scene_token(page)
    until(
        lambda: page.request.get(f"{live_server.url}/api/scenes/{old_token}").status == 404,
        "the old scene deleted",
    )
    page.wait_for_function("window.__dizzy.view3d().bodies.length === 4")
    page.wait_for_function(
        "(() => { const s = window.__dizzy.strobe(); return s.state === 'ok' && s.rows.length === 3; })()"
    )
    assert [r["name"] for r in page.evaluate("window.__dizzy.strobe()")["rows"]] == [
        "baseline",
        "full",
        "vqf",
    ]
    wait_client(page, live_server, page.evaluate("window.__dizzy.view3d().token"))
    shot(page, "compare-with-peer")

    # back to DCM only: the peer panels are left out
    page.locator("[data-testid=variant-row][data-variant=vqf]").get_by_test_id(
        "remove-variant"
    ).click()
    ready(page)
    assert page.get_by_test_id("panel-peer_bias").is_hidden()
