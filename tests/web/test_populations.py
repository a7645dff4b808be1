"""An admin imports a population table the company licenses (CSV: dimension, sex, P5, P50,
P95, source): checked with every problem in words and nothing stored then; once imported it
is listed with its source, a worker's anthropometry is read against it, and the reach check
and the sheet name it. The table here is synthetic (round numbers, no standard's values)."""

from __future__ import annotations

import html
import re
from pathlib import Path

from fastapi import FastAPI
from fastapi.testclient import TestClient

from tests.web.conftest import WORKER, add_user, login
from tests.web.test_analysis import imported
from web.auth.models import Role

SOURCE = "Synthetic test table 1 (not a standard's values)"
NAME = "Synthetic workforce 2026"
#: Millimetres, each dimension of each sex at P5, P50, P95.
ROWS = [
    ("stature", "female", "1550", "1650", "1750"),
    ("shoulder height", "female", "1250", "1340", "1430"),
    ("forward grip reach", "female", "660", "710", "760"),
    ("vertical grip reach", "female", "1850", "1960", "2070"),
    ("stature", "male", "1680", "1790", "1900"),
    ("shoulder height", "male", "1360", "1460", "1560"),
    ("forward grip reach", "male", "730", "790", "850"),
    ("vertical grip reach", "male", "1990", "2120", "2250"),
]


def table(rows: list[tuple[str, ...]] = ROWS, source: str = SOURCE, sep: str = ",") -> str:
    lines = [sep.join(("dimension", "sex", "P5", "P50", "P95", "source"))]
    lines += [sep.join((*r, source)) for r in rows]
    return "\n".join(lines) + "\n"


def form_token(page: str) -> str:
    return re.search(r'name="csrf_token" value="([^"]+)"', page)[1]  # type: ignore[index]


def upload(client: TestClient, name: str, csv_text: str) -> object:
    token = form_token(client.get("/populations").text)
    return client.post(
        "/populations",
        data={"csrf_token": token, "name": name},
        files={"file": ("table.csv", csv_text.encode(), "text/csv")},
    )


def test_bad_tables_are_refused_with_every_problem_in_words(admin: TestClient) -> None:
    before = admin.get("/api/populations").json()
    cases = [
        (table().replace("P50", "median"), ["missing columns: P50", "unknown columns: median"]),
        (table([("height", "female", "1", "2", "3"), *ROWS[1:]]), ["unknown dimension 'height'"]),
        (table([("stature", "x", "1550", "1650", "1750"), *ROWS[1:]]), ["unknown sex 'x'"]),
        (
            table([("stature", "female", "abc", "1650", "1750"), *ROWS[1:]]),
            ["row 2: P5: 'abc' is not a number of millimetres"],
        ),
        (
            table([("stature", "female", "1750", "1650", "1550"), *ROWS[1:]]),
            ["row 2: the percentiles must not decrease"],
        ),
        (
            table([("stature", "female", "155", "1650", "1750"), *ROWS[1:]]),
            ["P5: 155 mm is outside 1300–2100 mm for the stature"],
        ),
        (table(ROWS[:-1]), ["no row for the vertical grip reach, male"]),
        (table([*ROWS, ROWS[0]]), ["row 10: stature of this sex is given twice"]),
        (table(source=""), ["the source is empty"]),
    ]
    for csv_text, words in cases:
        r = upload(admin, NAME, csv_text)
        assert r.status_code == 422, (words, r.text)  # type: ignore[attr-defined]
        shown = html.unescape(r.text)  # type: ignore[attr-defined]
        for w in words:
            assert w in shown, (w, shown[shown.find('id="e-file"') :][:2000])
        api = admin.post("/api/populations", json={"name": NAME, "csv": csv_text})
        assert api.status_code == 422 and words[0] in api.text, api.text
    assert admin.get("/api/populations").json() == before  # nothing stored


def test_only_admins_import(expert: TestClient) -> None:
    r = expert.post("/api/populations", json={"name": NAME, "csv": table()})
    assert r.status_code == 403, r.text
    assert "Import a licensed table" not in expert.get("/populations").text


def test_an_imported_table_is_listed_used_for_the_worker_and_named_on_the_sheet(
    app: FastAPI, sim_recording_file: Path
) -> None:
    add_user(app, "root", Role.ADMIN)
    admin = login(app, "root")
    # a semicolon-separated table with decimal commas, as a German spreadsheet saves it
    german = table(
        [(d, s, f"{p5},0" if d == "stature" else p5, p50, p95) for d, s, p5, p50, p95 in ROWS],
        sep=";",
    )
    r = upload(admin, NAME, german)
    assert r.status_code == 303, r.text  # type: ignore[attr-defined]
    listed = {p["name"]: p for p in admin.get("/api/populations").json()}
    pop = listed[NAME]
    assert pop["source"] == SOURCE and pop["imported"]
    key = pop["key"]
    assert key == "imported-synthetic-workforce-2026"
    p95_male = next(b for b in pop["sizes"] if b["label"] == "P95 male")
    assert p95_male["stature_m"] == 1900 and p95_male["forward_grip_reach_m"] == 850
    page = html.unescape(admin.get("/populations").text)
    assert NAME in page and SOURCE in page
    again = admin.post("/api/populations", json={"name": NAME, "csv": table()})
    assert again.status_code == 409 and "held already" in again.text, again.text
    entry = admin.get("/api/audit").json()["data"][0]
    assert entry["action"] == "create" and NAME in entry["summary"]

    # A worker read against it: the worker page, the reach check and the sheet name it.
    row = imported(admin, sim_recording_file)
    worker = admin.get(f"/api/workers/{row['worker_id']}").json()
    body = {"population": key, "basis": "percentile", "percentile": 95}
    edit = WORKER | {"version": worker["version"], "anthropometry": body}
    saved = admin.put(f"/api/workers/{row['worker_id']}", json=edit)
    assert saved.status_code == 200, saved.text
    worker_page = html.unescape(admin.get(f"/workers/{row['worker_id']}").text)
    assert NAME in worker_page and SOURCE in worker_page
    assert admin.post(f"/api/sessions/{row['id']}/analysis").status_code == 200
    (check,) = admin.get(f"/api/sessions/{row['id']}/analysis").json()["result"]["reach"]
    assert check["population_name"] == NAME and check["source"] == SOURCE
    labels = [p["label"] for p in check["population"]]
    assert labels[0] == "worker W-017 (P95 male)" and "P5 female" in labels
    assert check["population"][0]["reach_m"] == 0.85
    sheet = admin.post("/api/assessments", json={"session_id": row["id"]}).json()
    assert sheet["fields"]["worker.anthropometry"]["value"].startswith(f"P95 male of {NAME}")
    assert SOURCE in sheet["fields"]["worker.anthropometry"]["note"]
    assert f"bodies: {NAME} ({SOURCE})" in sheet["fields"]["reach.result"]["note"]
