"""Library page in the browser: upload through the file input, rejected files, mapping form."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

SAMPLE_LOGS = Path(__file__).resolve().parents[2] / "sample_logs"


pytestmark = pytest.mark.browser


def upload(page, path: Path) -> None:  # noqa: ANN001
    page.get_by_test_id("file-input").set_input_files(str(path))


def test_upload_sample_log_shows_library_entry(page, live_server, shot) -> None:  # noqa: ANN001
    page.goto(live_server.url + "/")
    page.wait_for_selector("[data-testid=log-row][data-kind=sample]")
    upload(page, SAMPLE_LOGS / "spinning_dive.csv")
    status = page.get_by_test_id("upload-status")
    status.filter(has_text="Stored").wait_for()
    assert "3761 samples" in status.inner_text()
    row = page.locator("[data-testid=log-row][data-kind=yours]").first
    row.wait_for()
    assert "spinning_dive" in row.inner_text()
    assert row.get_by_test_id("log-truth").inner_text() == "yes"
    assert row.get_by_test_id("log-duration").inner_text() == "94.0 s"
    own = json.loads(page.evaluate("localStorage.getItem('dizzy.ownLogs.v1')"))
    assert own[0]["id"] == row.get_attribute("data-log-id")
    shot(page, "library-after-upload")
    # The upload survives a reload (the id is kept in the browser's storage).
    page.reload()
    page.locator("[data-testid=log-row][data-kind=yours]").first.wait_for()


def test_bad_file_shows_server_message(page, live_server, tmp_path, shot) -> None:  # noqa: ANN001
    bad = tmp_path / "broken.csv"
    rows = ["t,gx,gy,gz,ax,ay,az"] + [f"{t},0,0,0,0,0,-1" for t in (0.0, 0.025, 0.05, 0.04, 0.1)]
    bad.write_text("\n".join(rows) + "\n")
    page.goto(live_server.url + "/")
    page.wait_for_selector("[data-testid=log-row]")
    upload(page, bad)
    err = page.get_by_test_id("upload-error")
    err.wait_for(state="visible")
    text = err.inner_text()
    assert text.startswith("Rejected:")
    assert "line 5" in text, text  # the non-increasing time stamp, named by its line
    assert page.locator("[data-testid=log-row][data-kind=yours]").count() == 0
    shot(page, "library-rejected-file")

    junk = tmp_path / "junk.bin"
    junk.write_bytes(bytes(range(256)) * 8)
    upload(page, junk)
    page.wait_for_function(
        "document.querySelector('[data-testid=upload-error]').innerText.includes('binary')"
    )


def test_mapping_form_for_unrecognised_csv(page, live_server, tmp_path, shot) -> None:  # noqa: ANN001
    odd = tmp_path / "lab_bench.csv"
    lines = ["clock,rot_a,rot_b,rot_c,sf_a,sf_b,sf_c"]
    for i in range(400):
        lines.append(f"{i * 0.01:.3f},0.1,-0.2,{5.0 if i > 100 else 0.0},0.01,0.02,-1.0")
    odd.write_text("\n".join(lines) + "\n")
    page.goto(live_server.url + "/")
    page.wait_for_selector("[data-testid=log-row]")
    upload(page, odd)
    form = page.get_by_test_id("mapping-form")
    form.wait_for()
    assert "unrecognised" in page.get_by_test_id("upload-error").inner_text().lower()
    page.get_by_test_id("map-t").select_option("clock")
    page.get_by_test_id("map-t-unit").select_option("s")
    for axis, col in zip("xyz", "abc", strict=True):
        page.get_by_test_id(f"map-gyro-{axis}").select_option(f"rot_{col}")
        page.get_by_test_id(f"map-accel-{axis}").select_option(f"sf_{col}")
    page.get_by_test_id("map-gyro-unit").select_option("deg/s")
    page.get_by_test_id("map-accel-unit").select_option("g")
    page.get_by_test_id("map-frame").select_option("udb")
    shot(page, "library-mapping-form")
    page.get_by_test_id("map-submit").click()
    page.get_by_test_id("upload-status").filter(has_text="Stored").wait_for()
    row = page.locator("[data-testid=log-row][data-kind=yours]").first
    row.wait_for()
    assert "lab_bench" in row.inner_text()
    assert row.get_by_test_id("log-truth").inner_text() == "no"
