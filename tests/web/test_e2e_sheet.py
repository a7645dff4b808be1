"""The sheet of record end to end in a real browser (Debian's Chromium, Playwright), with the
demo's login (``tracking.cli.demo_web.seed_and_login``: an admin, who holds the expert role):
nonsense is refused beside its field, a saved draft keeps the untouched fields' provenance,
the worksheet layout is on the page and in the PDF (pdftotext), the sheet is signed off with
the visible button, the PDF carries the signature block, and the final sheet does not change
after its station is edited. Once in English and once in German (the user's choice in the
header), the same steps checked in the chosen language. Besides: the score plots show their
method's action levels on one time axis, the station form takes a lift's origin and
destination, and compare warns when the two sessions are of different stations.
"""

from __future__ import annotations

import re
import subprocess
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import httpx
import pytest

from tests.conftest import system_tool
from tests.web.conftest import simulate_workshop
from tests.web.test_e2e_browser import CHROMIUM, CHROMIUM_ARGS, need_chromium, sign_in, sync_api
from tracking.cli.demo_web import DEMO_USER, seed_and_login
from tracking.registration.extrinsics import Extrinsics, SensorExtrinsics
from tracking.services.server import BackgroundServer
from web.app import create_app
from web.i18n.catalog import translations


@pytest.fixture(autouse=True)
def _browser_and_poppler() -> None:
    need_chromium()
    system_tool("pdftotext", "poppler-utils")


#: What the worksheets show, on the page and in the PDF (the methods' own items).
LAYOUT = (
    "A1 Upper arm position",
    "A5 Posture score A (Table A)",
    "B12 Posture score B (Table B)",
    "Grand score from Table C (score C × score D)",
    "RULA action level",
    "B10 Posture score (Table B)",
    "REBA risk level",
    "Posture code (back, arms, legs, load)",
    "OWAS action category",
    "V vertical location at the origin (cm)",
    "LC · HM · VM · DM · AM · FM · CM",
    "EAWS section 1: postures (points)",
    "EAWS traffic light",
    "Verdicts compared",
)


@pytest.fixture
def demo(tmp_path: Path) -> Iterator[tuple[str, str, dict[str, Any]]]:
    """The demo's database (analysed sessions at the roof-antenna and screwing stations) and
    its login,
    served by uvicorn on a loopback port; ``(url, password, ids)``."""
    rec = simulate_workshop(8.0)
    assert rec.truth is not None
    ids = list(rec.streams)
    extrinsics = Extrinsics(
        master=ids[0],
        sensors={s: SensorExtrinsics(rec.truth.sensors[s].cam_to_world) for s in ids},
    )
    # The same walk also filed at another station: compare must say they are no pair.
    settings, seeded, password = seed_and_login(
        tmp_path, {"Roof antenna": rec, "Screwing": rec}, None, "", extrinsics.to_dict()
    )
    with BackgroundServer(create_app(settings)) as srv:
        url = srv.url.rstrip("/")
        assert httpx.get(f"{url}/api/health").json() == {"ok": True}
        yield url, password, seeded


def pdf_text(page: Any, tmp_path: Path, name: str) -> str:
    with page.expect_download() as download:
        page.click("#download-pdf")
    path = tmp_path / name
    download.value.save_as(path)
    return subprocess.run(
        ["pdftotext", "-layout", str(path), "-"], capture_output=True, text=True, check=True
    ).stdout


def row(page: Any, key: str) -> Any:
    return page.locator(f'tr[data-key="{key}"]')


def flat(text: str) -> str:
    return re.sub(r"\s+", " ", text)


def check_plots(page: Any, _: Any) -> None:
    """RULA, REBA and OWAS each on its own scale with its levels shaded and named, and every
    timeline plot of the session on one time axis."""
    for method, top in (
        ("RULA", "AL 4 change immediately"),
        ("REBA", "very high"),
        ("OWAS", "AC 4 action immediately"),
    ):
        plot = page.locator(f"svg.plot[data-time-axis][aria-label^='{method}']")
        assert plot.count() == 1, method
        band = plot.locator(f"g.level[data-level='{_(top)}']")
        assert band.is_visible(), (method, _(top))
        assert band.locator("text").text_content() == _(top)
    spans = {
        (svg.get_attribute("data-x0"), svg.get_attribute("data-x1"))
        for svg in page.locator("svg[data-time-axis]").all()
    }
    assert len(spans) == 1 and page.locator("svg[data-time-axis]").count() == 5, spans


def check_lift_fields(page: Any, url: str, station_id: int, _: Any) -> None:
    """The station form takes the lift's origin and destination: all five or none, a
    decimal comma read, the detail page shows them."""
    page.goto(f"{url}/stations/{station_id}/edit")
    assert _("Lifts (NIOSH): origin and destination") in page.inner_text("#lift-geometry")
    page.fill("#f-tasks-0-lift_v_origin_cm", "15,5")
    page.fill("#f-tasks-0-lift_a_deg", "30")
    page.click("main form button[type=submit]")
    error = page.locator("#e-tasks-0-lift").inner_text()
    assert _("V at the destination (cm)") in error, error
    for key, value in (
        ("h_origin_cm", "45"),
        ("v_destination_cm", "110"),
        ("h_destination_cm", "30"),
    ):
        page.fill(f"#f-tasks-0-lift_{key}", value)
    page.click("main form button[type=submit]")
    page.wait_for_url(re.compile(r"/stations/\d+$"))
    row = page.locator("tr[data-lift-row='0']").inner_text()
    comma = page.get_attribute("html", "lang") == "de"  # German writes the decimal comma
    assert row.split("\t")[1:] == ["15,5" if comma else "15.5", "45", "110", "30", "30"], row


def check_compare(page: Any, url: str, sessions: dict[str, int], _: Any) -> None:
    """Two sessions of different stations: compare says they are no before/after pair; the
    value bars each end at their method's scale."""
    a, b = sessions["Roof antenna"], sessions["Screwing"]
    page.goto(f"{url}/sessions/compare?a={a}&b={b}")
    warning = page.locator("[data-warning]").first.inner_text()
    expected = _(
        "A and B are recordings of different stations (%(a)s and %(b)s): a before/after "
        "comparison needs the same station"
    ) % {"a": "Roof antenna (rebuilt)", "b": "Screwing"}  # renamed above
    assert warning == expected, warning
    ends = page.locator("svg.compare-values text.scale-end").all_text_contents()
    assert "/ 7" in ends and "/ 15" in ends and "/ 4" in ends, ends


@pytest.mark.parametrize("language", ["en", "de"])
def test_sign_off_a_sheet_end_to_end_with_the_demo_login(
    demo: tuple[str, str, dict[str, Any]], tmp_path: Path, language: str
) -> None:
    url, password, seeded = demo
    _ = translations(language).gettext
    with sync_api.sync_playwright() as p:
        browser = p.chromium.launch(executable_path=str(CHROMIUM), args=CHROMIUM_ARGS)
        try:
            page = browser.new_context(accept_downloads=True).new_page()
            page.goto(f"{url}/sessions/{seeded['sessions']['Roof antenna']}")
            sign_in(page, DEMO_USER, password, re.compile(r"/sessions/\d+$"))
            page.select_option("#language-choice", language)
            page.click("#language-set")
            page.wait_for_url(re.compile(r"/sessions/\d+$"))
            assert page.get_attribute("html", "lang") == language
            assert page.inner_text("header a[href='/stations']") == _("Stations")
            # The series keep their colours on the page (no grey override of the legend).
            colour = page.evaluate(
                "getComputedStyle(document.querySelector('svg.plot g.legend-item text')).fill"
            )
            assert colour == "rgb(0, 114, 178)", colour
            check_plots(page, _)
            page.click(f"text={_('New assessment sheet')}")
            page.wait_for_url(re.compile(r"/assessments/\d+$"))
            sheet_url = page.url
            main = page.inner_text("main")
            for item in LAYOUT:
                assert _(item) in main, _(item)
            if language == "de":
                assert "A1 Oberarmhaltung" in main and "EAWS-Ampel" in main
                assert "Upper arm position" not in main
            assert row(page, "rula.upper_arm").locator(".provenance.measured").count() == 1
            assert row(page, "rula.wrist").locator(".provenance.default").count() == 1
            assert row(page, "rula.action_level").locator("td.level").count() == 1
            rula = row(page, "rula.score")
            rula_value = rula.locator("input").input_value()
            rula_note = rula.locator("td").last.inner_text()
            assert _("derived") in rula_note
            assert ("Spitze bei" if language == "de" else "peak at") in rula_note, rula_note

            # Nonsense is refused beside its field, and nothing is saved.
            page.fill("#field-reba\\.score", "-3")
            page.fill("#field-eaws\\.total_points", "abc")
            page.click("#save-draft")
            rule = _("a whole number from %(lo)s to %(hi)s") % {"lo": "1", "hi": "15"}
            out = _("%(value)s is out of range; expected %(rule)s") % {
                "value": '"-3"',
                "rule": rule,
            }
            assert out in row(page, "reba.score").inner_text()
            nan = _("%(value)s is not a number") % {"value": '"abc"'}
            assert nan in row(page, "eaws.total_points").inner_text()
            page.goto(sheet_url)
            assert _("derived") in row(page, "reba.score").inner_text()

            # A saved draft: the changed field is entered (decimal comma), the others keep theirs.
            page.fill("#field-niosh\\.rwl_kg", "11,5")
            page.select_option("#field-expert\\.rating", "yellow")
            page.click("#save-draft")
            page.wait_for_url(sheet_url)
            rwl = row(page, "niosh.rwl_kg")
            assert rwl.locator("input").input_value() == ("11,5" if language == "de" else "11.5")
            by = _("entered by %(name)s") % {"name": "Demo ergonomics expert"}
            assert by in rwl.inner_text(), rwl.inner_text()
            assert rula.locator("input").input_value() == rula_value
            assert rula.locator("td").last.inner_text() == rula_note  # untouched: as it was

            text = pdf_text(page, tmp_path, "draft.pdf")
            for item in LAYOUT:
                assert flat(_(item)) in flat(text), _(item)
            # The score plots in the PDF: each method's own levels, in the chosen language.
            for band in ("AL 4 change immediately", "very high", "AC 4 action immediately"):
                assert _(band) in text, _(band)
            assert _("RULA grand score per frame, with its action levels") in flat(text)
            assert _("DRAFT: not signed off.") in text

            # Sign off with the visible button.
            page.click("#sign-off")
            page.wait_for_url(sheet_url)
            assert page.inner_text(".status-final") == _("final")
            signed_by = _("Signed off by %(name)s on %(date)s").split(" %")[0]
            assert signed_by in page.inner_text("main")
            final_main = page.inner_text("main")
            signed = pdf_text(page, tmp_path, "final.pdf")
            head = r"\s+".join(_(w) for w in ("Name", "Role", "Date", "Signature"))
            assert re.search(head, signed), signed[-1500:]
            signer = rf"Demo ergonomics expert\s+{_('admin')}\s+\d{{4}}-\d\d-\d\d"
            assert re.search(signer, signed), signed[-1500:]
            assert flat(_("Ergonomic assessment")) in flat(signed)

            # A station edit afterwards changes nothing on the final sheet.
            page.goto(f"{url}/stations/{seeded['stations']['Roof antenna']}/edit")
            page.fill("#f-name", "Roof antenna (rebuilt)")
            page.click("main form button[type=submit]")
            page.wait_for_url(re.compile(r"/stations/\d+$"))
            assert "Roof antenna (rebuilt)" in page.inner_text("h1")
            page.goto(sheet_url)
            assert page.inner_text("main") == final_main
            after = pdf_text(page, tmp_path, "after.pdf")
            assert "rebuilt" not in after and "Roof antenna" in after

            check_lift_fields(page, url, seeded["stations"]["Battery assembly"], _)
            check_compare(page, url, seeded["sessions"], _)
        finally:
            browser.close()
