"""Stored values the German pages show in German: the sheet's task line (NIOSH/DGUV coupling
words), the reach count, OWAS action categories, the audit log's summaries and the form
controls' accessible names; the English pages keep the English text."""

from __future__ import annotations

import re

import pytest
from fastapi.testclient import TestClient

from tests.web.test_german_pages import choose, pages  # noqa: F401 (fixture)
from web.i18n.catalog import speaking
from web.method_names import value_words
from web.stations.models import Task
from web.stations.task_words import task_line, tasks_line, tasks_line_words


def test_the_task_line_reads_back_in_german_with_the_coupling_words() -> None:
    tasks = [
        Task(
            name="Batterie; Modul: links",
            load_kg=12,
            force_n=0,
            frequency_per_h=60,
            coupling="fair",
            load_pattern="static",
            wrist_bend_deg=15,
            muscle_use=True,
            seated=True,
        ),
        Task(name="Schrauben", load_kg=0.4, force_n=30, frequency_per_h=120, coupling="poor"),
        Task(name="Greifen", load_kg=1, force_n=0, frequency_per_h=10, coupling="good"),
    ]
    line = tasks_line(tasks)
    assert task_line(tasks[1]) == "Schrauben: 0.4 kg, 30 N, 120/h, coupling poor"
    assert "coupling fair, static load, wrist bend 15°, muscle use yes, seated" in line
    with speaking("de"):
        german = tasks_line_words(line)
        assert value_words(line) == german
    assert german == (
        "Batterie; Modul: links: 12 kg, 0 N, 60/h, Greifbedingung mittel, Belastungsart "
        "statisch, Handgelenksbeugung 15°, Muskelbeanspruchung ja, sitzend; "
        "Schrauben: 0,4 kg, 30 N, 120/h, Greifbedingung schlecht; "
        "Greifen: 1 kg, 0 N, 10/h, Greifbedingung gut"
    )
    with speaking("en"):
        assert value_words(line) == line
    assert tasks_line_words("Notizen: coupling fair") is None


@pytest.mark.parametrize(
    ("stored", "german"),
    [
        ("1 of 2", "1 von 2"),
        ("AC 2: slightly harmful; corrective action in the near future", "HK 2: "),
        ("fair", "mittel"),
    ],
)
def test_stored_values_in_german(stored: str, german: str) -> None:
    with speaking("de"):
        assert value_words(stored).startswith(german), value_words(stored)
    with speaking("en"):
        assert value_words(stored) == stored


def test_the_german_sheet_compare_and_audit_show_german_values(
    pages: tuple[TestClient, list[str]],  # noqa: F811
) -> None:
    client, urls = pages
    sheet_url = next(u for u in urls if u.startswith("/assessments/"))
    compare_url = next(u for u in urls if u.startswith("/sessions/compare"))
    english = client.get(sheet_url).text
    assert "coupling fair" in english and 'value="1 of 1"' in english
    assert '"k of n" target points' in english.replace("&#34;", '"')
    choose(client, "de")
    sheet = client.get(sheet_url).text
    assert "Batteriemodul: 12 kg, 0 N, 60/h, Greifbedingung mittel" in sheet
    assert "coupling" not in sheet.replace('data-key="reba.coupling"', "").replace(
        'data-key="niosh.coupling"', ""
    ).replace("field:reba.coupling", "").replace("field-reba.coupling", "")
    assert 'value="1 von 1"' in sheet and "z. B. 2 von 3" in sheet and "1 of 1" not in sheet
    assert "HK 2: " in sheet and "AC 2" not in sheet
    assert "<small>Tätigkeit am Arbeitsplatz</small>" in sheet and "station task" not in sheet
    compare = client.get(compare_url).text
    assert "Erreichte Zielpunkte: A 1 von 1, B 1 von 1." in compare
    assert "whole recording" not in compare
    audit = client.get("/audit").text
    assert "<small>(Bogen zur Aufnahme 1)</small>" in audit
    assert re.search(r"<small>\(Analyse der Aufnahme \d: fertig\)</small>", audit)
    assert "von Werker W-042 an Dachantenne)</small>" in audit
    assert "Greifbedingung mittel (eingegeben)" in audit
    assert "Arbeitsplatz: 1" in audit and "Werker: 1" in audit and "station: 1" not in audit
    for english_summary in ("sheet for session", "analysis of session", "of worker"):
        assert english_summary not in audit, english_summary
    # A German sheet accepts the count it shows.
    token = re.search(r'name="csrf_token" value="([^"]+)"', sheet)[1]  # type: ignore[index]
    version = re.search(r'name="version" value="(\d+)"', sheet)[1]  # type: ignore[index]
    saved = client.post(
        sheet_url,
        data={"csrf_token": token, "version": version, "field:reach.result": "1 von 1"},
    )
    assert saved.status_code in (200, 303), saved.text
    assert "von 1" in client.get(sheet_url).text


def test_the_form_controls_are_named_in_german(pages: tuple[TestClient, list[str]]) -> None:  # noqa: F811
    client, urls = pages
    choose(client, "de")
    station_edit = next(u for u in urls if u.endswith("/edit") and u.startswith("/stations/"))
    session = next(u for u in urls if re.fullmatch(r"/sessions/\d+", u))
    labels = re.findall(r'aria-label="([^"]*)"', client.get(station_edit).text)
    labels += re.findall(r'aria-label="([^"]*)"', client.get(session).text)
    labels += re.findall(r'aria-label="([^"]*)"', client.get("/live").text)
    assert "Tätigkeit 1 Greifbedingung" in labels and "Tätigkeit 2 Last (kg)" in labels
    assert "Tätigkeit 1 sitzend" in labels and "Tätigkeit 1 von (s)" in labels
    assert "Wiedergabe, Draufsicht (x/z, Meter)" in labels
    leaks = [
        a
        for a in labels
        if re.search(r"(?<![\w-])(task|from|to|view|playback|metres|_)(?![\w-])|_", a)
    ]
    assert not leaks, leaks
