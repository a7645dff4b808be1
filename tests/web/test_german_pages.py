"""Every page rendered in German, looked at for English: the visible text (user data, the
engine's recorded notes in ``<small>`` and code left out) must hold no English function words,
and no catalogue entry may show in English where German was chosen. English pages stay English.
"""

from __future__ import annotations

import re
from html.parser import HTMLParser
from pathlib import Path
from typing import ClassVar

import pytest
from fastapi import FastAPI
from fastapi.testclient import TestClient

from tests.web.conftest import add_user, login
from tests.web.test_sessions_assessments import upload
from web.auth.models import Role
from web.i18n.catalog import translations

#: Station, worker and tasks named in German, so user data holds no English words.
STATION = {
    "plant": "Leipzig",
    "line": "Endmontage 2",
    "name": "Dachantenne",
    "cycle_time_s": 60,
    "tasks": [
        {"name": "Antenne montieren", "load_kg": 0.4, "force_n": 30, "frequency_per_h": 60},
        {"name": "Batteriemodul", "load_kg": 12, "frequency_per_h": 60, "coupling": "fair"},
    ],
    "target_points": [{"name": "Antennenhalter", "x_m": 0.4, "y_m": 2.1, "z_m": 0.3}],
    "reference_postures": [{"name": "Überkopf", "angles_deg": {"upper_arm_flexion_deg": 150}}],
}
WORKER = {"code": "W-042", "stature_mm": 1780, "mass_kg": 81.5, "sex": "male"}

#: English words that never belong in German text.
ENGLISH = re.compile(
    r"(?<![\w-])(the|and|with|from|not|none|yet|per|this|that|Save|Edit|Delete|Task|Tasks|Station|"
    r"Stations|Worker|Session|Sessions|Analysis|Load|Force|Frequency|Compare|Sign|"
    r"Notes|Recording|Playback|Speed|Plant|Line|Cycle|Duration|Users|Rig|Home|Log)(?![\w-])"
)


class VisibleText(HTMLParser):
    """The text a reader sees, without what is data or the engine's notes: ``<small>``,
    ``<code>``, ``<option>``, ``<title>`` of SVG shapes, scripts and styles."""

    SKIP: ClassVar[set[str]] = {
        "small",
        "code",
        "option",
        "script",
        "style",
        "title",
        "datalist",
        "textarea",
    }

    def __init__(self) -> None:
        super().__init__()
        self.depth = 0
        self.parts: list[str] = []

    def handle_starttag(self, tag: str, attrs: list[tuple[str, str | None]]) -> None:
        if tag in self.SKIP:
            self.depth += 1

    def handle_endtag(self, tag: str) -> None:
        if tag in self.SKIP and self.depth:
            self.depth -= 1

    def handle_data(self, data: str) -> None:
        if not self.depth and data.strip():
            self.parts.append(data.strip())


def visible(html: str) -> list[str]:
    parser = VisibleText()
    parser.feed(html)
    return parser.parts


@pytest.fixture
def pages(app: FastAPI, sim_recording_file: Path) -> tuple[TestClient, list[str]]:
    """An admin (who sees every page) and the pages' URLs of an analysed session."""
    add_user(app, "root", Role.ADMIN)
    client = login(app, "root")
    sid = client.post("/api/stations", json=STATION).json()["id"]
    other = client.post("/api/stations", json={**STATION, "name": "Türdichtung"}).json()["id"]
    wid = client.post("/api/workers", json=WORKER).json()["id"]
    a = upload(client, sim_recording_file, sid, wid).json()["id"]  # type: ignore[attr-defined]
    b = upload(client, sim_recording_file, other, wid).json()["id"]  # type: ignore[attr-defined]
    sheet = client.post("/api/assessments", json={"session_id": a}).json()["id"]
    urls = [
        "/",
        "/stations",
        "/stations/new",
        f"/stations/{sid}",
        f"/stations/{sid}/edit",
        "/workers",
        "/workers/new",
        f"/workers/{wid}",
        f"/workers/{wid}/edit",
        f"/workers/{wid}/erase",
        "/sessions",
        "/sessions/new",
        f"/sessions/{a}",
        f"/sessions/compare?a={a}&b={b}",
        f"/assessments/{sheet}",
        "/rig",
        "/live",
        "/users",
        "/audit",
        "/populations",
    ]
    return client, urls


def choose(client: TestClient, language: str) -> None:
    page = client.get("/").text
    token = re.search(r'name="csrf_token" value="([^"]+)"', page)[1]  # type: ignore[index]
    r = client.post("/language", data={"csrf_token": token, "language": language, "next": "/"})
    assert r.status_code == 303, r.text


#: The methods' own names, English in every language.
PROPER_NAMES = {
    "RULA (Rapid Upper Limb Assessment, McAtamney & Corlett 1993)",
    "REBA (Rapid Entire Body Assessment, Hignett & McAtamney 2000)",
    "OWAS (Ovako Working Posture Analysis System, Karhu u. a. 1977)",
    "EAWS (Ergonomic Assessment Worksheet, Schaub u. a. 2013)",
}


def test_every_page_in_german_holds_no_english(pages: tuple[TestClient, list[str]]) -> None:
    client, urls = pages
    choose(client, "de")
    catalogue = translations("de")
    english_entries = [
        m
        for m in catalogue._catalog  # type: ignore[attr-defined]
        if isinstance(m, str) and len(m.split()) >= 3 and catalogue.gettext(m) != m
    ]
    found: dict[str, list[str]] = {}
    for url in urls:
        r = client.get(url)
        assert r.status_code == 200, (url, r.status_code)
        assert '<html lang="de">' in r.text
        text = [t for t in visible(r.text) if t not in PROPER_NAMES]
        hits = [t for t in text if ENGLISH.search(t)]
        hits += [m for m in english_entries if any(m in t for t in text)]
        if hits:
            found[url] = hits
    assert not found, "\n".join(f"{u}: {h}" for u, h in found.items())


def test_the_pages_stay_english_for_an_english_user(pages: tuple[TestClient, list[str]]) -> None:
    client, urls = pages
    for url in urls:
        r = client.get(url)
        assert r.status_code == 200 and '<html lang="en">' in r.text, url
    assert "Lifts (NIOSH): origin and destination" in client.get(urls[4]).text


#: The engine's keys, which no page may show (standard names and words instead).
ENGINE_KEYS = re.compile(r"en1005_4|iso11226|wrist_twist|force_load|muscle_use|level >=|_deg\b")


@pytest.mark.parametrize("language", ["en", "de"])
def test_no_page_shows_the_engines_keys(pages: tuple[TestClient, list[str]], language: str) -> None:
    client, urls = pages
    choose(client, language)
    for url in urls:
        page = client.get(url).text
        shown = [t for t in visible(page) if ENGINE_KEYS.search(t)]
        # key-frame titles and plot labels are SVG text: visible too
        shown += re.findall(
            r"<text[^>]*>([^<]*(?:en1005_4|iso11226|level &gt;=)[^<]*)</text>", page
        )
        assert not shown, (url, shown)
    session_page = client.get(next(u for u in urls if re.fullmatch(r"/sessions/\d+", u))).text
    assert "EN 1005-4" in session_page or "ISO 11226" in session_page  # critical postures
