"""Figures in the reader's locale: the German pages, the German sheet and its PDF write the
decimal comma ("0,4 kg"), the English ones keep the point; a figure is rounded the same in
both; the German sheet's number fields show the comma and read it back as the same number,
so saving them changes no provenance."""

from __future__ import annotations

import re
import subprocess
from pathlib import Path

import pytest
from fastapi.testclient import TestClient

from tests.conftest import system_tool
from tests.web.test_german_pages import choose, pages, visible  # noqa: F401 (fixture)
from web.i18n.catalog import speaking
from web.i18n.numbers import decimals_in, number, written
from web.method_names import value_words

#: A decimal written with the point, between digits ("0.4"), not a dotted run ("10.1.2").
POINT = re.compile(r"(?<![\w.])\d+\.\d+(?![\w.])")
#: Text in the German pages that rightly keeps its point: a cited source's table number.
CITED = re.compile(r"Table \d+\.\d+")


@pytest.mark.parametrize(
    ("value", "digits", "english", "german"),
    [
        (0.4, 1, "0.4", "0,4"),
        (62.5, 1, "62.5", "62,5"),
        (0.35, 1, "0.3", "0,3"),  # rounded once, as Python does, the same in both
        (2.675, 2, "2.67", "2,67"),
        (-12.25, 2, "-12.25", "-12,25"),
        (1750, 0, "1750", "1750"),  # no digit grouping, in either
        (1750.0, 1, "1750", "1750"),
        (12345.5, 1, "12345.5", "12345,5"),
        (None, 1, "", ""),
        ("+1.5", 1, "+1.5", "+1,5"),  # a text already formatted: only written in the locale
        ("1e-05", 1, "1e-05", "1e-05"),
        ("inf", 1, "inf", "inf"),
    ],
)
def test_a_figure_in_english_and_in_german(
    value: float | str | None, digits: int, english: str, german: str
) -> None:
    with speaking("en"):
        assert number(value, digits) == english
    with speaking("de"):
        assert number(value, digits) == german


def test_numbers_inside_text_and_stored_values() -> None:
    line = "Schrauben: 0.4 kg, 30 N, 120/h; Tabelle 10.1.2 und v1.5"
    with speaking("de"):
        assert decimals_in(line) == "Schrauben: 0,4 kg, 30 N, 120/h; Tabelle 10.1.2 und v1.5"
        assert value_words(0.4) == "0,4" and value_words(7) == "7"
        assert value_words("23 kg · 1.00 · 0.86") == "23 kg · 1,00 · 0,86"
        assert written("0.40") == "0,40" and written("abc") == "abc"
    with speaking("en"):
        assert decimals_in(line) == line
        assert value_words(0.4) == "0.4"
        assert value_words("23 kg · 1.00 · 0.86") == "23 kg · 1.00 · 0.86"


def test_german_pages_write_the_decimal_comma_english_ones_the_point(
    pages: tuple[TestClient, list[str]],  # noqa: F811
) -> None:
    client, urls = pages
    station = next(u for u in urls if re.fullmatch(r"/stations/\d+", u))
    sheet = next(u for u in urls if u.startswith("/assessments/"))
    english_station = " ".join(visible(client.get(station).text))
    english_sheet = " ".join(visible(client.get(sheet).text))
    assert "Antenne montieren" in english_station and "0.4" in english_station
    assert "81.5" in english_sheet and "0,4" not in english_sheet
    choose(client, "de")
    german_station = " ".join(visible(client.get(station).text))
    assert "0,4" in german_station and "150,0°" in german_station
    german_sheet_html = client.get(sheet).text
    german_sheet = " ".join(visible(german_sheet_html))
    assert "Antenne montieren: 0,4 kg, 30 N, 60/h" in german_sheet_html
    assert "81,5" in german_sheet and "81.5" not in german_sheet
    # Every page, its plots and its notes: no figure is left with a point.
    for url in urls:
        shown = CITED.sub("", " ".join(visible(client.get(url).text)))
        assert not POINT.search(shown), (url, POINT.findall(shown)[:5])
    # The sheet's number fields show the comma.
    fields = dict(re.findall(r'name="field:([a-z_.]+)"[^>]*value="([^"]*)"', german_sheet_html))
    assert any("," in v for v in fields.values()), fields
    assert not any(POINT.fullmatch(v) for v in fields.values()), fields


def test_a_german_save_of_the_shown_numbers_keeps_every_provenance(
    pages: tuple[TestClient, list[str]],  # noqa: F811
) -> None:
    client, urls = pages
    sheet = next(u for u in urls if u.startswith("/assessments/"))
    api = "/api" + sheet
    before = client.get(api).json()["fields"]
    choose(client, "de")
    page = client.get(sheet).text
    shown = dict(re.findall(r'name="field:([a-z_.]+)"[^>]*value="([^"]*)"', page))
    commas = {k: v for k, v in shown.items() if re.fullmatch(r"-?\d+,\d+", v)}
    assert commas, shown
    token = re.search(r'name="csrf_token" value="([^"]+)"', page)[1]  # type: ignore[index]
    version = re.search(r'name="version" value="(\d+)"', page)[1]  # type: ignore[index]
    form = {f"field:{k}": v for k, v in shown.items()}
    saved = client.post(sheet, data=form | {"csrf_token": token, "version": version})
    assert saved.status_code == 303, saved.text
    after = client.get(api).json()["fields"]
    for key in commas:
        assert after[key] == before[key], key  # same number, same provenance
    assert [k for k in after if after[k].get("provenance") == "entered"] == [
        k for k in before if before[k].get("provenance") == "entered"
    ]


def _pdf_text(client: TestClient, sheet: str, tmp_path: Path, name: str) -> str:
    pdf = client.get("/api" + sheet + "/pdf")
    assert pdf.status_code == 200 and pdf.content[:5] == b"%PDF-"
    path = tmp_path / name
    path.write_bytes(pdf.content)
    return subprocess.run(
        [system_tool("pdftotext", "poppler-utils"), "-layout", str(path), "-"],
        capture_output=True,
        text=True,
        check=True,
    ).stdout


def test_the_german_pdf_sheet_writes_the_decimal_comma(
    pages: tuple[TestClient, list[str]],  # noqa: F811
    tmp_path: Path,
) -> None:
    client, urls = pages
    sheet = next(u for u in urls if u.startswith("/assessments/"))
    english = _pdf_text(client, sheet, tmp_path, "en.pdf")
    assert "mount" not in english  # the task's name is the user's German one
    assert "Antenne montieren: 0.4 kg" in english and "81.5" in english
    choose(client, "de")
    german = _pdf_text(client, sheet, tmp_path, "de.pdf")
    assert "Antenne montieren: 0,4 kg" in german and "81,5" in german
    points = POINT.findall(CITED.sub("", german))
    assert not points, points


def test_the_german_station_and_worker_forms_show_and_read_the_comma(
    pages: tuple[TestClient, list[str]],  # noqa: F811
) -> None:
    client, urls = pages
    station_edit = next(u for u in urls if re.fullmatch(r"/stations/\d+/edit", u))
    worker_edit = next(u for u in urls if re.fullmatch(r"/workers/\d+/edit", u))
    assert 'value="0.4"' in client.get(station_edit).text
    assert 'value="81.5"' in client.get(worker_edit).text
    choose(client, "de")
    assert 'name="tasks-0-load_kg" value="0,4"' in client.get(station_edit).text
    page = client.get(worker_edit).text
    assert 'value="81,5"' in page and 'value="81.5"' not in page
    # The form posted back as shown: the same worker.
    api = "/api" + worker_edit.removesuffix("/edit")
    before = client.get(api).json()
    form = {
        k: v
        for k, v in re.findall(r'<input[^>]*name="([a-z_]+)"[^>]*value="([^"]*)"', page)
        if k not in ("language", "next")
    }
    form["sex"] = before["sex"]
    saved = client.post(worker_edit, data=form)
    assert saved.status_code == 303, saved.text
    after = client.get(api).json()
    assert after["mass_kg"] == 81.5 and after["stature_mm"] == before["stature_mm"]
