"""Erasing a worker in a real browser (Debian's Chromium, Playwright) with the demo's login, in
English and in German: the review page counts what will go, refuses to act without a mode and
the typed code (the errors beside their fields, in the chosen language), then deletes; the
signed-off sheet stays under the pseudonym, the recording's file is gone, the station's delete
page says why it cannot be deleted, and the audit log says what happened."""

from __future__ import annotations

import re
from pathlib import Path
from typing import Any

import pytest

from tests.web.browser import need_chromium, signed_in
from tests.web.test_e2e_sheet import demo  # noqa: F401  (the fixture)
from tracking.cli.demo_web import DEMO_USER
from web.i18n.catalog import translations
from web.settings import Settings


@pytest.fixture(autouse=True)
def _browser() -> None:
    need_chromium()  # skips on a developer's machine without it, fails under CI


@pytest.mark.parametrize("language", ["en", "de"])
def test_erase_a_worker_after_reviewing_what_will_happen(
    demo: tuple[str, str, dict[str, Any]],  # noqa: F811
    tmp_path: Path,
    language: str,
) -> None:
    url, password, seeded = demo
    _ = translations(language).gettext
    wid = seeded["workers"]["W-101"]
    sheet = seeded["assessments"]["Roof antenna"]
    recordings = Settings(data_dir=tmp_path / "web").recordings_dir
    assert list(recordings.glob("*.etrec"))
    with signed_in(url, f"/assessments/{sheet}", DEMO_USER, password) as page:
        page.select_option("#language-choice", language)
        page.click("#language-set")
        page.wait_for_url(re.compile(r"/assessments/\d+$"))
        page.click("#sign-off")  # a document of record the erasure must keep
        page.wait_for_url(re.compile(r"/assessments/\d+$"))
        assert page.inner_text(".status-final") == _("final")

        page.goto(f"{url}/workers/{wid}")
        page.click("#erase-worker")
        page.wait_for_url(f"{url}/workers/{wid}/erase")
        assert page.inner_text("h1") == _("Erase worker %(code)s") % {"code": "W-101"}
        # The demo files the same walk at two stations: two sessions, the roof antenna's
        # sheet signed off, the screwing station's a draft.
        assert page.inner_text("#count-sessions") == "2"
        assert page.inner_text("#count-finals") == "1"
        assert page.inner_text("#count-drafts") == "1"
        assert _("Signed-off sheets are documents of record.") in page.inner_text("#finals-kept")
        # Nothing happens without a mode and the typed code; the form says so in words.
        page.click("#erase-confirm")
        page.wait_for_selector("#e-confirm_code")
        assert page.inner_text("#e-mode") == _("choose to pseudonymise or to delete")
        assert page.inner_text("#e-confirm_code") == _(
            "type the code %(code)s exactly as shown"
        ) % {"code": "W-101"}
        page.check("#mode-delete")
        page.fill("#f-confirm_code", "W-101")
        page.click("#erase-confirm")
        page.wait_for_url(f"{url}/workers/{wid}")
        notice = page.inner_text("#erased")
        pseudonym = re.search(r"erased-[0-9a-f]{8}", page.inner_text("h1")).group(0)  # type: ignore[union-attr]
        said = page.inner_text("#erasure-sentence")
        if language == "en":  # the stored summary names the pseudonym
            assert pseudonym in said
        else:  # German: the pseudonym too, and what was deleted
            assert said.startswith(
                f"{DEMO_USER} hat die personenbezogenen Daten von Werker {pseudonym} "
                "(neues Pseudonym) gelöscht: Aufnahmen "
            ), said
            assert f"{_('worker')} {wid}" not in said
        assert "W-101" not in page.inner_text("main") and notice
        assert not list(recordings.glob("*.etrec"))  # the recording's file is gone

        page.goto(f"{url}/assessments/{sheet}")
        main = page.inner_text("main")
        assert pseudonym in main and "W-101" not in main
        assert page.inner_text(".status-final") == _("final")

        page.goto(f"{url}/stations/{seeded['stations']['Roof antenna']}")
        page.click("#delete-station")
        page.wait_for_selector("#station-in-use")
        assert page.locator("#delete-confirm").count() == 0

        page.goto(f"{url}/audit")
        log = page.inner_text("main")
        if language == "en":  # the stored summary names the pseudonym
            assert f"erased the personal data of worker {pseudonym}" in log
        else:  # another language: the pseudonym too
            assert said in log, log
        assert "W-101" not in log
