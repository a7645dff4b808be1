"""The live view in German, in a real browser (Debian's Chromium), through a fusion service that
answers HTML, then 304s and empty answers between its frames: the script's status texts
(connection, frame, recording, the task data's provenance and notes, the problem events)
come from the page's translated words, none in English; the stream survives the empty answers and
the recording stores the frames it received."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

from tests.web.browser import fusion_app, need_chromium, served, signed_in, wait_for
from tests.web.conftest import add_user, login
from tests.web.test_german_pages import ENGLISH, STATION, WORKER, choose
from tests.web.test_live import fusion_url, scene  # noqa: F401 (fixtures)
from tests.web.test_live_empty_answers import (  # noqa: F401 (flaky: a fixture)
    Flaky,
    flaky,
    goes_on_through_empty_answers,
)
from web.auth.models import Role


@pytest.fixture(autouse=True)
def _browser() -> None:
    need_chromium()


def english_in(text: str) -> list[str]:
    return ENGLISH.findall(text)


def test_a_german_user_reads_the_live_views_status_in_german(
    tmp_path: Path,
    flaky: tuple[Flaky, str],  # noqa: F811
) -> None:
    proxy, url = flaky
    with fusion_app(tmp_path / "data", url) as app:
        add_user(app, "eva", Role.ADMIN)
        api = login(app, "eva")
        choose(api, "de")
        station = api.post("/api/stations", json=STATION)
        assert station.status_code == 201, station.text
        assert api.post("/api/workers", json=WORKER).status_code == 201
        with served(app) as base, signed_in(base, "/live", "eva") as page:
            # The service answers HTML: a problem event, in German.
            alert = page.locator("#live-alert")
            wait_for(page, lambda: alert.is_visible(), "a problem event is shown")
            assert "kein JSON" in alert.inner_text(), alert.inner_text()
            assert page.inner_text("#live-status") == "Fusionsdienst nicht erreichbar."
            proxy.release.set()
            wait_for(page, lambda: int(page.inner_text("#live-count")) >= 3, "frames")
            # 304s and empty answers: the stream goes on, no lost connection said.
            goes_on_through_empty_answers(page, proxy)
            assert not page.locator("#live-alert").is_visible()
            assert "Verbindung verloren" not in page.inner_text("#live-status")
            status = page.inner_text("#live-status")
            assert re.fullmatch(r"Live, Bild \d+\.", status), status
            assert page.inner_text("#rec-state") == "Keine Aufnahme."
            where = page.inner_text("#live-inputs-station")
            assert where.startswith("Arbeitsplatz Dachantenne (ausgewählt)"), where
            assert "daher Vorgaben:" in where, where
            inputs = page.inner_text("#live-inputs")
            assert "Bewertete Last (kg)" in inputs and "Kraft (N)" in inputs, inputs
            assert "eingegeben" in inputs and "Tätigkeit" in inputs, inputs
            assert english_in(where + inputs) == [], where + inputs
            # A recording: its running state and the stored session, in German.
            page.click("#rec-start-button")
            wait_for(
                page,
                lambda: page.inner_text("#rec-state").startswith("Aufnahme: "),
                "the recording's state",
            )
            wait_for(
                page,
                lambda: (
                    " Bilder (" in page.inner_text("#rec-state")
                    and int(
                        re.search(r"\((\d+) mit einer Person\)", page.inner_text("#rec-state"))[1]  # type: ignore[index]
                    )
                    >= 10
                ),
                "frames with the worker recorded",
            )
            assert english_in(page.inner_text("#rec-state")) == []
            page.click("#rec-stop-button")
            result = page.locator("#rec-result a")
            wait_for(page, lambda: result.count() == 1, "the stored session's link")
            text = page.inner_text("#rec-result")
            stored = re.fullmatch(r"Gespeichert als Aufnahme (\d+)\.", text)
            assert stored, text
            # What it received through the empty answers is stored.
            assert api.get(f"/api/sessions/{stored[1]}").json()["n_frames"] >= 10
            assert english_in(page.inner_text("#live-status")) == []
