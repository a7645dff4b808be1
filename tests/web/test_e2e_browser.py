"""End to end in a real browser: Debian's Chromium driven by Playwright against uvicorn.

Logs in, creates a station and a worker through the forms, imports a simulated session (two
Kinects, a worker reaching overhead and screwing), which the app fuses and analyses, checks the
session page's plots and key frames, plays the session back (the frame and the plots' cursor
move; a critical posture jumps to its key frame), opens the filled sheet, downloads its PDF and
checks the PDF's text (pdftotext: station, worker, the RULA value) and renders page 1 (pdftoppm).
"""

from __future__ import annotations

import re
import subprocess
from pathlib import Path
from typing import Any

import pytest
from fastapi import FastAPI

from tests.conftest import system_tool
from tests.web.browser import fusion_app, need_chromium, served, signed_in, wait_for
from tests.web.conftest import add_user, login
from tests.web.test_analysis import imported
from tests.web.test_live import fusion_url, scene  # noqa: F401 (fixtures)
from web.sessions import playback


@pytest.fixture(autouse=True)
def _browser_and_poppler() -> None:
    need_chromium()
    system_tool("pdftotext", "poppler-utils")
    system_tool("pdftoppm", "poppler-utils")


def check_playback(page: Any) -> None:
    """The player loads the skeleton, plays (the frame and the plots' cursor move), and a
    click on a critical posture jumps to its key frame."""
    player = page.locator("#playback")
    wait_for(page, lambda: player.get_attribute("data-state") == "paused", "skeleton loads")
    assert player.get_attribute("data-frame") == "0"
    cursor = page.locator("svg[data-time-axis='analysis'] line.cursor").first
    x_start = float(cursor.get_attribute("x1"))
    page.click("#pb-play")
    wait_for(page, lambda: int(player.get_attribute("data-frame")) > 5, "the frame advances")
    page.click("#pb-play")  # pause
    assert player.get_attribute("data-state") == "paused"
    assert float(cursor.get_attribute("x1")) > x_start  # the cursor followed
    frame = player.get_attribute("data-frame")
    page.wait_for_timeout(300)
    assert player.get_attribute("data-frame") == frame  # paused stays
    rows = page.locator("table.critical tr[data-t]")
    if rows.count():
        row = rows.last
        row.click()
        assert (
            abs(float(player.get_attribute("data-time")) - float(row.get_attribute("data-t")))
            < 0.05
        )
    page.fill("#pb-scrub", "0")  # the scrubber seeks
    assert player.get_attribute("data-frame") == "0"


def test_workshop_flow(app: FastAPI, server: str, sim_recording_file: Path, tmp_path: Path) -> None:
    add_user(app, "eva")
    with signed_in(server, "/stations", "eva", downloads=True) as page:
        page.goto(f"{server}/stations/new")
        page.fill("#f-plant", "Leipzig")
        page.fill("#f-line", "FA2")
        page.fill("#f-name", "Battery assembly")
        page.fill("#f-cycle_time_s", "-5")
        page.fill("[name=tasks-0-name]", "lift battery")
        page.fill("[name=tasks-0-load_kg]", "14")
        page.fill("#f-target_points", "antenna-mount 0.4 2.1 0.3")
        page.click("text=Save")
        assert 'must be more than 0; got "-5"' in page.inner_text("main")  # beside its field
        page.fill("#f-cycle_time_s", "72")
        page.click("text=Save")
        page.wait_for_url(re.compile(r"/stations/\d+$"))
        assert "lift battery" in page.inner_text("main")

        page.goto(f"{server}/workers/new")
        page.fill("#f-code", "W-042")
        page.fill("#f-stature_mm", "1650")
        page.fill("#f-mass_kg", "64")
        page.select_option("#f-sex", "female")
        page.click("text=Save")
        page.wait_for_url(re.compile(r"/workers/\d+$"))
        assert "W-042" in page.inner_text("h1")

        page.goto(f"{server}/sessions/new")
        page.select_option("#f-station_id", label="Leipzig / FA2 / Battery assembly")
        page.select_option("#f-worker_id", label="W-042")
        page.set_input_files("#f-file", str(sim_recording_file))
        page.click("main button[type=submit]")
        page.wait_for_url(re.compile(r"/sessions/\d+$"))
        main = page.inner_text("main")
        assert "fused from kinect-1, kinect-2" in main and "Critical postures" in main
        assert page.locator("svg[aria-label^='Joint angles']").count() == 1
        # Each method's score on its own scale, its action levels shaded and labelled.
        for method, top in (("RULA", "AL 4"), ("REBA", "very high"), ("OWAS", "AC 4")):
            plot = page.locator(f"svg[aria-label^='{method} '][data-time-axis]")
            assert plot.count() == 1, method
            assert plot.locator(f"g.level[data-level^='{top}']").is_visible(), method
        # One time axis: every timeline plot of the session spans the same seconds.
        spans = {
            (svg.get_attribute("data-x0"), svg.get_attribute("data-x1"))
            for svg in page.locator("svg[data-time-axis]").all()
        }
        assert len(spans) == 1, spans
        assert page.locator("svg.skeleton").count() >= 2  # key frames: critical + reach
        check_playback(page)

        page.click("text=New assessment sheet")
        page.wait_for_url(re.compile(r"/assessments/\d+$"))
        assert "W-042" in page.inner_text("h1")
        rula = page.locator("tr", has_text="RULA grand score")
        rula_value = rula.locator("input").input_value()
        assert rula_value.isdigit() and 1 <= int(rula_value) <= 7
        assert "derived" in rula.inner_text()
        reach = page.locator("tr", has_text="Target points reached")
        assert reach.locator("input").input_value() == "1 of 1"
        assert "antenna-mount: reached" in reach.inner_text()
        with page.expect_download() as download:
            page.click("text=Download PDF")
        pdf = tmp_path / "sheet.pdf"
        download.value.save_as(pdf)

    text = subprocess.run(
        ["pdftotext", "-layout", str(pdf), "-"], capture_output=True, text=True, check=True
    ).stdout
    for expected in ("Battery assembly", "W-042", "lift battery", "NIOSH", "not signed off"):
        assert expected in text, expected
    assert re.search(rf"RULA grand score \(1–7\)\s+{rula_value}\s+derived", text), text[:3000]
    assert "Critical postures" in text and "Key frames" in text
    subprocess.run(
        ["pdftoppm", "-png", "-r", "50", "-f", "1", "-l", "1", str(pdf), str(tmp_path / "page")],
        check=True,
    )
    png = next(tmp_path.glob("page*.png"))
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and png.stat().st_size > 5_000


def test_live_view_draws_the_fused_person(
    tmp_path: Path,
    fusion_url: str,  # noqa: F811 (the fixture from test_live)
) -> None:
    """/live in the browser: events arrive over SSE and the person's scores are listed."""
    with fusion_app(tmp_path / "data", fusion_url) as app:
        add_user(app, "eva")
        with served(app) as url, signed_in(url, "/live", "eva") as page:
            wait_for(page, lambda: int(page.inner_text("#live-count")) >= 5, "5 live frames")
            page.wait_for_selector("#live-scores tr[data-person]")
            row = page.locator("#live-scores tr[data-person]").first.inner_text()
            assert re.search(r"\d", row), row

            def drawn() -> int:
                """Dark blue pixels on the top view: the first person's bones."""
                return int(
                    page.evaluate(
                        "(() => { const c = document.getElementById('top-view');"
                        " const d = c.getContext('2d').getImageData(0, 0, c.width, c.height)"
                        ".data; let n = 0; for (let i = 0; i < d.length; i += 4)"
                        " if (d[i + 3] && d[i] < 80 && d[i + 2] > 60) n++; return n; })()"
                    )
                )

            # A frame without a person may arrive between two checks (the person can
            # leave every view for a moment): wait for a frame that draws one.
            wait_for(page, lambda: drawn() > 20, "the fused person drawn on the top view")


def test_a_long_session_plays_at_full_rate_from_windows(
    app: FastAPI, server: str, sim_recording_file: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """With requests of at most 120 frames (a stand-in for a 2-hour session against 5000),
    the player fetches an overview, then windows at the full rate around the cursor: playing
    crosses into the next window without dropping to the overview's rate, and a jump to a
    critical posture lands on its frame once its window is there."""
    monkeypatch.setattr(playback, "MAX_FRAMES", 120)
    add_user(app, "eva")
    row = imported(login(app, "eva"), sim_recording_file)
    with signed_in(server, f"/sessions/{row['id']}", "eva") as page:
        player = page.locator("#playback")
        wait_for(page, lambda: player.get_attribute("data-state") == "paused", "overview")
        status = page.inner_text("#pb-status")
        assert re.search(r"at their full rate in windows of \d+ s", status), status
        wait_for(page, lambda: player.get_attribute("data-rate") == "full", "window 0")
        page.click("#pb-play")
        seen: set[str | None] = set()

        def past_first_window() -> bool:
            seen.add(player.get_attribute("data-rate"))
            return float(player.get_attribute("data-time") or 0) > 4.0

        wait_for(page, past_first_window, "playback passes the first window")
        page.click("#pb-play")  # pause
        assert seen == {"full"}  # the next window was there before the cursor got to it
        rows = page.locator("table.critical tr[data-t]")
        if rows.count():
            row_el = rows.last
            row_el.click()
            t = float(row_el.get_attribute("data-t") or 0)
            wait_for(
                page,
                lambda: abs(float(player.get_attribute("data-time") or -1) - t) < 0.05,
                "the jump lands on the key frame",
            )
