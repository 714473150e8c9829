"""The dashboard behind a reverse proxy that serves it under a path prefix (``/dizzy``): the
page, its assets, the API, permalinks and the 3D view all resolve below the prefix."""

from __future__ import annotations

from collections.abc import Iterator

import pytest

from tests.web.conftest import LiveServer, ensure_web_dist, fresh_page, share
from tests.web.test_web_viewer import scene_token, until

pytestmark = pytest.mark.browser
PREFIX = "/dizzy"


@pytest.fixture(scope="module")
def prefixed(tmp_path_factory: pytest.TempPathFactory) -> Iterator[LiveServer]:
    server = LiveServer(tmp_path_factory.mktemp("dizzy-data"), ensure_web_dist(), prefix=PREFIX)
    server.start()
    yield server
    server.stop()


def test_everything_works_under_a_path_prefix(page, browser, prefixed, ready, shot) -> None:  # noqa: ANN001
    base = prefixed.url + PREFIX
    requests: list[str] = []
    page.on("request", lambda r: requests.append(r.url))
    page.goto(base + "/")
    row = page.locator("[data-testid=log-row][data-kind=sample]", has_text="strobe")
    row.get_by_test_id("open-log").click()
    page.get_by_test_id("compare").wait_for()
    ready(page)
    assert page.evaluate("location.pathname") == PREFIX + "/"
    outside = [u for u in requests if not u.startswith(base + "/")]
    assert not outside, outside  # every asset and API call went through the prefix

    url = share(page)
    assert url.startswith(base + "/s/"), url

    with fresh_page(browser, url) as other:
        assert (
            other.evaluate("window.__dizzy.state()")["log_id"]
            == page.evaluate("window.__dizzy.state()")["log_id"]
        )
        token = scene_token(other)
        src = other.get_by_test_id("viewer3d-frame").get_attribute("src") or ""
        assert src.startswith(f"{PREFIX}/viser/{token}"), src
        until(
            lambda: other.request.get(f"{base}/api/scenes/{token}/clients").json(),
            "the 3D view's client through the prefix",
        )
        shot(other, "prefix-permalink-3d")

    page.get_by_test_id("back-library").click()
    page.wait_for_function(f"location.pathname === '{PREFIX}/'")
