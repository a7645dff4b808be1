"""A worker's anthropometry: a percentile of a named population or measured dimensions,
checked with errors in words (decimal comma read); the reach check's bodies and the worker's
own body come from the same population, shown on the worker page and the sheet."""

from __future__ import annotations

import html
import re
from pathlib import Path

from fastapi.testclient import TestClient

from ergonomics.anthropometry import POPULATIONS
from tests.web.conftest import WORKER
from tests.web.test_analysis import imported

BODYSPACE = POPULATIONS["bodyspace-gb"]
P95_MALE = {"population": "bodyspace-gb", "basis": "percentile", "percentile": 95}
MEASURED = {
    "population": "bodyspace-gb",
    "basis": "measured",
    "shoulder_height_mm": 1450,
    "forward_grip_reach_mm": 760,
    "vertical_grip_reach_mm": 2120,
}


def csrf(html: str) -> str:
    return re.search(r'name="csrf_token" value="([^"]+)"', html).group(1)  # type: ignore[union-attr]


def test_percentile_and_measured_bodies_are_stored_and_shown(expert: TestClient) -> None:
    r = expert.post("/api/workers", json=WORKER | {"anthropometry": P95_MALE})
    assert r.status_code == 201, r.text
    assert r.json()["anthropometry"]["percentile"] == 95
    page = expert.get(f"/workers/{r.json()['id']}").text
    assert BODYSPACE.name in page and html.escape(BODYSPACE.source, quote=False) in page
    table = page[page.index('id="anthropometry-table"') :]
    assert re.search(r"Forward grip reach</td><td>840</td><td>P95</td>", table)

    m = expert.post("/api/workers", json=WORKER | {"code": "W-020", "anthropometry": MEASURED})
    assert m.status_code == 201, m.text
    page = expert.get(f"/workers/{m.json()['id']}").text
    # 760 mm lies between the table's P5 (720) and P50 (780) men; the stature is entered.
    assert re.search(r"Forward grip reach</td><td>760</td><td>P5–P50</td><td>measured", page)
    assert re.search(r"Stature</td><td>1780</td><td>P50–P95</td><td>entered", page)


def test_anthropometry_that_cannot_be_is_refused_in_words(expert: TestClient) -> None:
    def refused(a: dict[str, object], **worker: object) -> str:
        r = expert.post("/api/workers", json=WORKER | worker | {"anthropometry": a})
        assert r.status_code == 422, r.text
        return str(r.json())

    assert "P5, P50, P95" in refused(P95_MALE | {"percentile": 40})
    assert "unknown population" in refused(P95_MALE | {"population": "din-33402"})
    assert "enter forward grip reach mm" in refused(MEASURED | {"forward_grip_reach_mm": None})
    assert "below the stature" in refused(MEASURED | {"shoulder_height_mm": 1790})
    assert "above the stature" in refused(MEASURED | {"vertical_grip_reach_mm": 1700})
    assert expert.get("/api/workers").json()["count"] == 0  # nothing saved


def test_the_form_reads_a_decimal_comma_and_says_what_was_wrong(expert: TestClient) -> None:
    token = csrf(expert.get("/workers/new").text)
    form = {
        "csrf_token": token,
        "code": "W-Ü-200",
        "stature_mm": "1780",
        "mass_kg": "abc",
        "sex": "male",
        "body_population": "bodyspace-gb",
        "body_basis": "measured",
        "body_shoulder_height_mm": "1.9 m",
        "body_forward_grip_reach_mm": "",
        "body_vertical_grip_reach_mm": "2120",
    }
    bad = expert.post("/workers", data=form)
    assert bad.status_code == 422
    errors = dict(re.findall(r'id="e-([a-z_]+)">([^<]+)<', bad.text))
    assert "no umlauts" in errors["code"]
    assert errors["mass_kg"] == "&#34;abc&#34; is not a number; enter 30 to 250 kg"
    assert "is not a number" in errors["body_shoulder_height_mm"]
    assert errors["body_forward_grip_reach_mm"] == "enter the measured value in mm"
    assert expert.get("/api/workers").json()["count"] == 0

    good = form | {
        "code": "W-200",
        "mass_kg": "81,5",
        "body_shoulder_height_mm": "1432,4",
        "body_forward_grip_reach_mm": "761",
    }
    saved = expert.post("/workers", data=good)
    assert saved.status_code == 303, saved.text
    worker = expert.get("/api/workers").json()["data"][0]
    assert worker["mass_kg"] == 81.5
    assert worker["anthropometry"]["shoulder_height_mm"] == 1432
    # The edit form shows the stored values again.
    edit = expert.get(f"/workers/{worker['id']}/edit").text
    assert 'name="body_shoulder_height_mm" type="text" value="1432"' in edit
    assert '<option value="measured" selected>' in edit


def test_the_reach_check_and_the_sheet_use_the_workers_population(
    expert: TestClient, sim_recording_file: Path
) -> None:
    row = imported(expert, sim_recording_file)
    worker = expert.get(f"/api/workers/{row['worker_id']}").json()
    edit = WORKER | {"version": worker["version"], "anthropometry": P95_MALE}
    assert expert.put(f"/api/workers/{row['worker_id']}", json=edit).status_code == 200
    assert expert.post(f"/api/sessions/{row['id']}/analysis").status_code == 200
    result = expert.get(f"/api/sessions/{row['id']}/analysis").json()["result"]
    (check,) = result["reach"]
    assert check["population_name"] == BODYSPACE.name and check["source"] == BODYSPACE.source
    labels = [p["label"] for p in check["population"]]
    assert labels == ["worker W-017 (P95 male)", *(b.label for b in BODYSPACE.sizes)]
    assert check["population"][0]["reach_m"] == BODYSPACE.body("m", 95).forward_grip_reach_m
    sheet = expert.post("/api/assessments", json={"session_id": row["id"]}).json()
    body = sheet["fields"]["worker.anthropometry"]
    assert body["value"].startswith(f"P95 male of {BODYSPACE.name}: stature 1855")
    assert body["provenance"] == "entered"
    assert f"bodies: {BODYSPACE.name}" in sheet["fields"]["reach.result"]["note"]
    page = expert.get(f"/assessments/{sheet['id']}").text
    assert "P95 male of British adults" in page


def test_the_form_speaks_the_users_language(expert: TestClient) -> None:
    token = csrf(expert.get("/workers/new").text)
    chosen = expert.post("/language", data={"csrf_token": token, "language": "de", "next": "/"})
    assert chosen.status_code == 303
    form = {"csrf_token": token, "code": "W-1", "stature_mm": "1780", "sex": "male"}
    bad = expert.post("/workers", data=form | {"mass_kg": "81 kg", "body_basis": "percentile"})
    assert bad.status_code == 422
    errors = dict(re.findall(r'id="e-([a-z_]+)">([^<]+)<', bad.text))
    assert errors["mass_kg"] == "„81 kg“ ist keine Zahl; geben Sie 30 bis 250 kg ein"
    assert errors["body_percentile"] == "Perzentil wählen"
    assert "Anthropometrie" in bad.text
