"""The notes on a sheet's lines (how each value was measured, derived, entered or assumed)
in the reader's language, on the page and in the PDF; a sheet stored with English notes only
(before notes were structured) still shows them, translated where the catalogue knows them."""

from __future__ import annotations

import re
from html.parser import HTMLParser
from pathlib import Path
from typing import Any

from fastapi import FastAPI
from fastapi.testclient import TestClient
from sqlmodel import Session

from tests.conftest import system_tool
from tests.web.conftest import add_user, login
from tests.web.test_german_pages import ENGLISH, STATION, WORKER, choose
from tests.web.test_sessions_assessments import upload
from tests.web.test_sheet_final import pdf_text
from web.assessments.models import Assessment
from web.auth.models import Role


class SheetNotes(HTMLParser):
    """The ``<small>`` notes in the sheet's tables (``table.sheet``), in order."""

    def __init__(self) -> None:
        super().__init__()
        self.in_sheet = self.in_small = False
        self.notes: list[str] = []

    def handle_starttag(self, tag: str, attrs: list[tuple[str, str | None]]) -> None:
        if tag == "table" and ("class", "sheet") in attrs:
            self.in_sheet = True
        elif tag == "small" and self.in_sheet:
            self.in_small = True
            self.notes.append("")

    def handle_endtag(self, tag: str) -> None:
        if tag == "table":
            self.in_sheet = False
        elif tag == "small":
            self.in_small = False

    def handle_data(self, data: str) -> None:
        if self.in_small:
            self.notes[-1] += data


def sheet_notes(html: str) -> list[str]:
    parser = SheetNotes()
    parser.feed(html)
    return [" ".join(n.split()) for n in parser.notes if n.strip()]


def a_sheet(app: FastAPI, recording: Path) -> tuple[TestClient, int]:
    """An admin's sheet of an analysed session, with one value entered by the expert."""
    add_user(app, "root", Role.ADMIN)
    client = login(app, "root")
    sid = client.post("/api/stations", json=STATION).json()["id"]
    wid = client.post("/api/workers", json=WORKER).json()["id"]
    session_id = upload(client, recording, sid, wid).json()["id"]  # type: ignore[attr-defined]
    sheet = client.post("/api/assessments", json={"session_id": session_id}).json()
    saved = client.patch(
        f"/api/assessments/{sheet['id']}",
        json={"version": sheet["version"], "entered": {"expert.measures": "Halter tiefer"}},
    )
    assert saved.status_code == 200, saved.text
    return client, sheet["id"]


#: Notes the analysis of the simulated session gives, in German (one per kind of note).
GERMAN = (
    r"Spitze bei \d+,\d s innerhalb der Maßnahmenstufe ≥ \d+, gehalten",  # RULA score
    r"(Oberarmbeugung|Ellbogenbeugung|Nackenbeugung|Rumpfbeugung) -?\d+°.*Bild \d+ bei",
    r"neutrales Handgelenk angenommen",  # a default
    r"eingegeben von root",  # the expert's entry
    r"aus dem Wert \d+ \(abgeleitet\)",  # an action level
    r"Stammdaten des Arbeitsplatzes",
)


def test_a_german_sheet_and_its_pdf_show_german_notes(
    app: FastAPI, sim_recording_file: Path, tmp_path: Path
) -> None:
    system_tool("pdftotext", "poppler-utils")
    client, aid = a_sheet(app, sim_recording_file)
    english_notes = sheet_notes(client.get(f"/assessments/{aid}").text)
    assert any(n.startswith("peak at ") for n in english_notes), english_notes
    choose(client, "de")
    page = client.get(f"/assessments/{aid}").text
    notes = sheet_notes(page)
    assert len(notes) == len(english_notes)
    english = {n: ENGLISH.findall(n) for n in notes if ENGLISH.search(n)}
    assert not english, english
    shown = "\n".join(notes)
    for pattern in GERMAN:
        assert re.search(pattern, shown), (pattern, shown)
    pdf = client.get(f"/api/assessments/{aid}/pdf")
    assert pdf.status_code == 200, pdf.text
    text = " ".join(pdf_text(pdf.content, tmp_path, "de.pdf").split())
    for pattern in GERMAN:
        assert re.search(pattern, text), (pattern, text[:3000])
    for english_note in ("peak at", "entered by", "neutral wrist assumed", "station record"):
        assert english_note not in text, english_note
    # The API keeps the English text of each note.
    fields = client.get(f"/api/assessments/{aid}").json()["fields"]
    assert fields["rula.score"]["note"].startswith("peak at ")
    assert fields["expert.measures"]["note"] == "entered by root"


def test_a_sheet_stored_with_english_notes_only_still_shows_them(
    app: FastAPI, sim_recording_file: Path
) -> None:
    client, aid = a_sheet(app, sim_recording_file)
    with Session(app.state.engine) as session:
        a = session.get(Assessment, aid)
        assert a is not None
        old: dict[str, Any] = {
            k: {kk: vv for kk, vv in v.items() if kk != "note_msg"} for k, v in a.fields.items()
        }
        assert old != a.fields  # the sheet had structured notes
        a.fields = old
        session.add(a)
        session.commit()
    choose(client, "de")
    notes = sheet_notes(client.get(f"/assessments/{aid}").text)
    shown = "\n".join(notes)
    # a note the catalogue knows whole, and one of the engine's notes: in German
    assert "neutrales Handgelenk angenommen" in shown
    assert "Stammdaten des Arbeitsplatzes" in shown
    # a note with values in it, stored in English only: shown as it was stored
    assert re.search(r"peak at \d+\.\d s within action level", shown), shown
