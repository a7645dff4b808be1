"""The app's refusals in the user's language: the JSON error shape the pages' scripts show
(``error`` and each ``errors[].msg``) and the form pages, German for a German user, English
for an English one."""

from __future__ import annotations

import re

from fastapi import FastAPI
from fastapi.testclient import TestClient

from tests.web.conftest import STATION, WORKER, add_user, login
from tests.web.test_german_pages import ENGLISH, choose
from web.auth.models import Role


def both(app: FastAPI) -> tuple[TestClient, TestClient]:
    """An admin reading German and an expert reading English."""
    add_user(app, "root", Role.ADMIN)
    add_user(app, "eva", Role.EXPERT)
    german, english = login(app, "root"), login(app, "eva")
    choose(german, "de")
    return german, english


def test_the_json_errors_speak_the_users_language(app: FastAPI) -> None:
    german, english = both(app)
    assert german.post("/api/stations", json=STATION).status_code == 201
    twice = german.post("/api/stations", json=STATION)
    assert twice.status_code == 409
    body = twice.json()
    assert body["error"] == (
        "Werk „Leipzig“, Linie „Final assembly 2“ hat bereits einen Arbeitsplatz namens "
        "„Roof antenna“"
    )
    assert body["errors"] == [{"loc": "name", "msg": "auf dieser Linie schon vergeben"}]
    again = english.post("/api/stations", json=STATION).json()
    assert again["error"] == (
        "plant 'Leipzig', line 'Final assembly 2' already has a station named 'Roof antenna'"
    )
    assert german.get("/api/stations/9999").json()["error"] == (
        "Arbeitsplatz mit der Nummer 9999 gibt es nicht"
    )
    assert english.get("/api/stations/9999").json()["error"] == "no station with id 9999"
    # A role refused: the roles by their names.
    assert english.get("/api/users").json()["error"] == "this needs the admin role; you are expert"
    choose(english, "de")
    assert english.get("/api/users").json()["error"] == (
        "dafür ist die Rolle Administrator nötig; Ihre Rolle ist Experte"
    )
    choose(english, "en")
    # The live view's buttons (their script shows ``error``).
    for path, words in (
        ("/api/live/recording/marks/end", "keine Aufnahme läuft: starten Sie zuerst eine"),
        ("/api/live/recording/stop", "keine Aufnahme läuft: starten Sie zuerst eine"),
    ):
        r = german.post(path, headers=csrf(german))
        assert r.status_code == 409 and r.json()["error"] == words, (path, r.text)
        r = english.post(path, headers=csrf(english))
        assert r.json()["error"] == "no recording is running: start one first"
    # A worker code used twice; an unknown language.
    assert german.post("/api/workers", json=WORKER).status_code == 201
    taken = german.post("/api/workers", json=WORKER).json()
    assert taken["error"] == "die Werker-Kennung „W-017“ ist bereits vergeben"
    assert taken["errors"][0]["msg"] == "schon für einen anderen Werker vergeben"
    # A value out of range: pydantic's words translated, and the sentence around them.
    bad = german.post("/api/stations", json={**STATION, "name": "Neu", "cycle_time_s": -1})
    assert bad.status_code == 422
    assert bad.json()["error"].startswith("ungültige Eingabe: cycle_time_s: "), bad.json()
    assert (
        english.post("/api/stations", json={**STATION, "name": "New", "cycle_time_s": -1})
        .json()["error"]
        .startswith("invalid input: cycle_time_s: ")
    )
    for body in (twice.json(), taken, bad.json()):
        assert not ENGLISH.search(body["error"]), body


def csrf(client: TestClient) -> dict[str, str]:
    token = client.get("/api/auth/me").json()["csrf_token"]
    return {"x-csrf-token": token}


def test_a_form_page_shows_the_refusal_in_german(app: FastAPI) -> None:
    german, _english = both(app)
    assert german.post("/api/stations", json=STATION).status_code == 201
    page = german.get("/stations/new").text
    token = re.search(r'name="csrf_token" value="([^"]+)"', page)[1]  # type: ignore[index]
    form = {
        "csrf_token": token,
        "plant": STATION["plant"],
        "line": STATION["line"],
        "name": STATION["name"],
        "cycle_time_s": "62,5",
    }
    r = german.post("/stations", data=form)
    assert r.status_code in (409, 422), r.status_code
    assert "auf dieser Linie schon vergeben" in r.text, r.text[-3000:]
    assert "already used on this line" not in r.text
    missing = german.get("/stations/9999")
    assert missing.status_code == 404
    assert "Arbeitsplatz mit der Nummer 9999 gibt es nicht" in missing.text
