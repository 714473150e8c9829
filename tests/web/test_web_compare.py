"""Comparison view in the browser: variants, real data in the plots, zoom refetch, permalinks,
export."""

from __future__ import annotations

import math
from urllib.parse import urlencode

import pytest

from tests.web.conftest import fresh_page, share

pytestmark = pytest.mark.browser


def sample_id(page, live_server, name: str) -> str:  # noqa: ANN001
    logs = page.request.get(live_server.url + "/api/logs").json()["logs"]
    return next(lg["id"] for lg in logs if lg["name"].startswith(name))


def open_sample(page, live_server, name: str = "dizzy_spin") -> None:  # noqa: ANN001
    page.goto(live_server.url + "/")
    row = page.locator("[data-testid=log-row][data-kind=sample]", has_text=name)
    row.get_by_test_id("open-log").click()
    page.get_by_test_id("compare").wait_for()


def add_variant(page, preset: str) -> None:  # noqa: ANN001
    page.get_by_test_id("add-preset").select_option(preset)
    page.get_by_test_id("add-variant").click()


def panel(page, panel_id: str) -> dict:  # noqa: ANN001
    return next(p for p in page.evaluate("window.__dizzy.plots()") if p["id"] == panel_id)


def test_two_variants_draw_real_data(page, live_server, ready, shot) -> None:  # noqa: ANN001
    open_sample(page, live_server)
    add_variant(page, "boosted")
    add_variant(page, "autocal")
    page.locator("[data-testid=variant-row]").nth(3).wait_for()
    ready(page)
    names = [v["name"] for v in page.evaluate("window.__dizzy.state()")["variants"]]
    assert names == ["baseline", "full", "boosted", "autocal"]

    rmat = panel(page, "rmat_z")
    assert rmat["absent"] is None
    assert "boosted r6" in rmat["labels"] and "autocal r8" in rmat["labels"]
    assert all(n > 100 for n in rmat["seriesLengths"]), rmat["seriesLengths"]
    assert all(v is not None and math.isfinite(v) for v in rmat["firstValues"])

    # The values drawn are the API's numbers for the same window.
    fetch = page.evaluate("window.__dizzy.lastFetch()")
    run_id = next(
        r["run_id"] for r in page.evaluate("window.__dizzy.runs()") if r["name"] == "boosted"
    )
    q = urlencode(
        {
            "names": "r6,r7,r8",
            "t0": fetch["t0"],
            "t1": fetch["t1"],
            "max_points": fetch["maxPoints"],
        }
    )
    api = page.request.get(f"{live_server.url}/api/runs/{run_id}/series?{q}").json()
    i = rmat["labels"].index("boosted r6")
    first_api = next(v for v in api["series"]["r6"] if v is not None)
    assert rmat["firstValues"][i] == pytest.approx(first_api, rel=1e-6, abs=1e-9)
    assert rmat["seriesLengths"][i] == sum(v is not None for v in api["series"]["r6"])

    gyro = panel(page, "gyro")
    assert gyro["labels"] == ["gx", "gy", "gz"] and min(gyro["seriesLengths"]) > 100
    tilt = panel(page, "tilt_err")
    assert tilt["absent"] is None and len(tilt["labels"]) == 4
    assert page.evaluate("window.__dizzy.xy().points").count(0) == 0

    metrics = page.locator("[data-testid=metrics-row]")
    assert metrics.count() == 4
    page.wait_for_function(
        "[...document.querySelectorAll('[data-testid=metrics-row] [data-metric=tilt_rmse_deg]')]"
        ".every(td => td.innerText !== '…')"
    )
    csv = page.locator("[data-testid=csv-link]").first.get_attribute("href")
    assert page.request.get(live_server.url + csv).text().startswith("t,")
    shot(page, "compare-four-variants")

    with page.expect_download() as dl:
        page.get_by_test_id("export-png").click()
    with open(dl.value.path(), "rb") as fh:
        assert fh.read(8) == b"\x89PNG\r\n\x1a\n"


def test_custom_variant_overrides_and_bad_value(page, live_server, ready) -> None:  # noqa: ANN001
    open_sample(page, live_server, "spinning_dive")
    ready(page)
    row = page.locator("[data-testid=variant-row]").nth(1)
    row.get_by_test_id("edit-params").click()
    form = page.get_by_test_id("param-form")
    assert form.locator("label", has_text="kp_rp").get_attribute("title").startswith("Roll-pitch")
    page.get_by_test_id("param-kp_rp").fill("0.3")
    page.get_by_test_id("param-autocal").uncheck()
    page.get_by_test_id("apply-params").click()
    ready(page)
    variant = page.evaluate("window.__dizzy.state()")["variants"][1]
    assert variant["overrides"] == {"kp_rp": 0.3, "autocal": False}
    assert "a1.kp_rp=0.3" in page.url
    row.get_by_test_id("variant-name").fill("full, fast Kp")
    row.get_by_test_id("variant-name").press("Enter")
    page.wait_for_function("window.__dizzy.plots()[0].labels.includes('full, fast Kp r6')")

    # A value the estimator refuses: the server's message shows on the variant.
    row.get_by_test_id("edit-params").click()
    page.get_by_test_id("param-kp_rp").fill("-1")
    page.get_by_test_id("apply-params").click()
    status = page.locator("[data-testid=variant-row]").nth(1).get_by_test_id("variant-status")
    status.filter(has_text="kp_rp must be").wait_for()
    # Back undoes the bad edit (the URL is the state).
    page.go_back()
    page.wait_for_function("window.__dizzy.state().variants[1].overrides.kp_rp === 0.3")


def test_zoom_fetches_finer_detail(page, live_server, ready, shot) -> None:  # noqa: ANN001
    open_sample(page, live_server)
    ready(page)
    before = page.evaluate("window.__dizzy.lastFetch()")
    full = page.evaluate("window.__dizzy.fullRange()")
    assert before["decimated"] and before["t1"] - before["t0"] == pytest.approx(full[1] - full[0])
    # Drag-select 40 %..50 % of the top plot.
    over = page.locator("[data-testid=panel-rmat_z] .u-over")
    box = over.bounding_box()
    y = box["y"] + box["height"] / 2
    page.mouse.move(box["x"] + 0.40 * box["width"], y)
    page.mouse.down()
    page.mouse.move(box["x"] + 0.45 * box["width"], y, steps=4)
    page.mouse.move(box["x"] + 0.50 * box["width"], y, steps=4)
    page.mouse.up()
    page.wait_for_function(
        f"(() => {{ const f = window.__dizzy.lastFetch(); return f && f.t1 - f.t0 < {(full[1] - full[0]) / 3}; }})()"
    )
    ready(page)
    after = page.evaluate("window.__dizzy.lastFetch()")
    state = page.evaluate("window.__dizzy.state()")
    span = state["t1"] - state["t0"]
    assert span == pytest.approx(0.1 * (full[1] - full[0]), rel=0.15)
    assert after["t0"] <= state["t0"] and after["t1"] >= state["t1"]  # with a panning margin
    density_before = before["nPoints"] / (before["t1"] - before["t0"])
    density_after = after["nPoints"] / (after["t1"] - after["t0"])
    assert density_after > 4 * density_before
    assert 0.3 * before["nPoints"] < after["nPoints"] < 5 * before["nPoints"]
    x_range = panel(page, "gyro")["xRange"]
    assert x_range == pytest.approx([state["t0"], state["t1"]], rel=1e-6)
    assert "t0=" in page.url and "t1=" in page.url

    # Keyboard: pan right inside the margin draws at once, without a new fetch.
    n_fetches = len(page.evaluate("window.__dizzy.fetches()"))
    page.locator("body").press("ArrowRight")
    page.wait_for_function(f"window.__dizzy.state().t0 > {state['t0'] + 0.2 * span}")
    page.wait_for_timeout(300)
    assert len(page.evaluate("window.__dizzy.fetches()")) == n_fetches
    page.locator("body").press("+")
    page.wait_for_function(f"window.__dizzy.state().t1 - window.__dizzy.state().t0 < {0.6 * span}")
    # Step the cursor: it lands inside the window and goes into the URL.
    page.mouse.move(0, 0)
    page.locator("body").press(".")
    page.locator("body").press(".")
    page.wait_for_function("window.__dizzy.state().cursor !== null")
    s2 = page.evaluate("window.__dizzy.state()")
    assert s2["t0"] <= s2["cursor"] <= s2["t1"]
    page.wait_for_function("location.hash.includes('c=')")
    shot(page, "compare-zoomed")


def test_dark_theme_and_small_screen(page, live_server, ready, shot) -> None:  # noqa: ANN001
    open_sample(page, live_server, "tilted_turntable")
    ready(page)
    page.get_by_test_id("theme-toggle").click()
    assert page.evaluate("document.documentElement.dataset.theme") == "dark"
    ready(page)
    bg = page.evaluate("getComputedStyle(document.body).backgroundColor")
    assert bg != "rgb(255, 255, 255)"
    # Everything important is reachable at 1280x720 without horizontal scrolling.
    assert page.evaluate("document.documentElement.scrollWidth") <= 1280
    for testid in ("share", "export-png", "add-variant", "panel-rmat_z"):
        assert page.get_by_test_id(testid).is_visible()
    shot(page, "compare-dark")


def test_share_link_reproduces_view(page, browser, live_server, ready, shot) -> None:  # noqa: ANN001
    open_sample(page, live_server, "autocal")
    ready(page)
    add_variant(page, "tan_boost")
    ready(page)
    page.evaluate("window.__dizzy.setWindow(100, 180)")
    page.get_by_test_id("rmax-toggle").check()
    ready(page)
    original = page.evaluate("window.__dizzy.state()")
    url = share(page)
    assert "/s/" in url

    with fresh_page(browser, url) as other:
        shared = other.evaluate("window.__dizzy.state()")
        assert shared["log_id"] == original["log_id"]
        assert shared["variants"] == original["variants"]
        assert shared["t0"] == pytest.approx(original["t0"]) and shared["t1"] == pytest.approx(
            original["t1"]
        )
        assert shared["ui"] == original["ui"]
        rmat = panel(other, "rmat_z")
        assert rmat["xRange"] == pytest.approx([100, 180], rel=1e-6)
        assert max(abs(v) for v in rmat["firstValues"] if v is not None) > 1000  # ×16384 shown
        shot(other, "compare-from-permalink")
        # Reload keeps the view (the state is in the URL).
        other.reload()
        ready(other)
        assert other.evaluate("window.__dizzy.state()")["variants"] == original["variants"]


def test_bad_permalink_values_are_dropped_with_a_notice(page, live_server, ready) -> None:  # noqa: ANN001
    page.goto(live_server.url + "/")
    log_id = sample_id(page, live_server, "strobe")
    page.goto(f"{live_server.url}/#v=1&log={log_id}&a0=full&a0.kp_rpp=3&a1=warp&zz=1&t0=x")
    ready(page)
    notices = page.get_by_test_id("notices").inner_text()
    for word in ("kp_rpp", "warp", "zz", "t0"):
        assert word in notices
    assert [v["preset"] for v in page.evaluate("window.__dizzy.state()")["variants"]] == ["full"]


def test_shared_view_says_when_the_estimator_changed(page, live_server, ready) -> None:  # noqa: ANN001
    page.goto(live_server.url + "/")
    log_id = sample_id(page, live_server, "spinning_dive")
    state = {
        "log_id": log_id,
        "variants": [{"name": "exact", "preset": "exact", "color": "#2ca02c"}],
    }
    created = page.request.post(live_server.url + "/api/views", data={"state": state})
    assert created.status == 201
    record = page.request.get(live_server.url + "/api/views/" + created.json()["slug"]).json()
    assert record["version_changed"] is False

    # Pretend the link was made with an older estimator (the server's answer, edited in flight).
    def older(route) -> None:  # noqa: ANN001
        body = route.fetch().json()
        route.fulfill(json={**body, "version": "0.0.1", "version_changed": True})

    page.route("**/api/views/*", older)
    page.goto(live_server.url + created.json()["url"])
    ready(page)
    banner = page.get_by_test_id("version-banner")
    assert banner.is_visible() and "0.0.1" in banner.inner_text()
    assert [v["preset"] for v in page.evaluate("window.__dizzy.state()")["variants"]] == ["exact"]
