"""A lift the skeleton does not show can be rated from the geometry entered with its task on
the station form (NIOSH H, V at the origin and the destination, A), validated all or none;
form errors speak in words, a decimal comma is a decimal point, reference postures name known
angles."""

from __future__ import annotations

import copy
import re
from pathlib import Path

from fastapi.testclient import TestClient

from tests.web.conftest import STATION, WORKER
from tests.web.test_analysis import ROOF
from tests.web.test_sessions_assessments import upload

GEOMETRY = {
    "lift_v_origin_cm": 20,
    "lift_h_origin_cm": 40,
    "lift_v_destination_cm": 100,
    "lift_h_destination_cm": 35,
    "lift_a_deg": 30,
}


def csrf(page: str) -> str:
    return re.search(r'name="csrf_token" value="([^"]+)"', page)[1]  # type: ignore[index]


def test_the_lift_geometry_is_all_or_none_and_within_range(expert: TestClient) -> None:
    half = {**STATION, "tasks": [{"name": "lift", "load_kg": 12, "lift_a_deg": 30}]}
    r = expert.post("/api/stations", json=half)
    assert r.status_code == 422
    (error,) = r.json()["errors"]
    assert error["loc"] == "tasks.0" and "V at the origin (cm)" in error["msg"]
    high = {**STATION, "tasks": [{"name": "lift", "load_kg": 12, **GEOMETRY, "lift_a_deg": 200}]}
    r = expert.post("/api/stations", json=high)
    assert r.status_code == 422 and r.json()["errors"][0]["loc"] == "tasks.0.lift_a_deg"
    assert "must be at most 180" in r.json()["errors"][0]["msg"]
    ok = expert.post(
        "/api/stations", json={**STATION, "tasks": [{"name": "lift", "load_kg": 12, **GEOMETRY}]}
    )
    assert ok.status_code == 201, ok.text
    assert ok.json()["tasks"][0]["lift_v_destination_cm"] == 100


def test_a_lift_is_rated_from_the_geometry_entered_with_its_task(
    expert: TestClient, sim_recording_file: Path
) -> None:
    sid = expert.post("/api/stations", json=copy.deepcopy(ROOF)).json()["id"]
    wid = expert.post("/api/workers", json=WORKER).json()["id"]
    row = upload(expert, sim_recording_file, sid, wid).json()  # type: ignore[attr-defined]
    lifts = expert.get(f"/api/sessions/{row['id']}/analysis").json()["result"]["lifts"]
    (battery,) = [x for x in lifts if x["name"] == "battery module"]
    # The hands reaching overhead and back read as a lift from 206 cm: outside the equation.
    assert battery["geometry"]["v_origin_cm"]["provenance"] == "measured"

    got = expert.get(f"/api/stations/{sid}").json()
    got["tasks"][1].update(GEOMETRY)
    r = expert.put(f"/api/stations/{sid}", json=got)
    assert r.status_code == 200, r.text
    assert expert.post(f"/api/sessions/{row['id']}/analysis").status_code in (200, 201)
    again = expert.get(f"/api/sessions/{row['id']}/analysis").json()["result"]["lifts"]
    (battery,) = [x for x in again if x["name"] == "battery module"]
    assert battery["note"] == "entered geometry" and battery["events"] == []
    assert battery["geometry"]["v_origin_cm"] == {
        "value": 20.0,
        "provenance": "entered",
        "note": "",
    }
    assert battery["rnle"]["rwl"] > 0 and battery["rnle"]["li"] > 0
    sheet = expert.post("/api/assessments", json={"session_id": row["id"]}).json()
    fields = sheet["fields"]
    assert fields["niosh.v_cm"]["value"] == 20 and fields["niosh.v_cm"]["provenance"] == "entered"
    assert "station form" in fields["niosh.v_cm"]["note"]
    assert fields["niosh.a_deg"]["value"] == 30
    assert fields["niosh.lifting_index"]["value"] == round(battery["rnle"]["li"], 2)


def test_the_form_speaks_in_words_and_reads_a_decimal_comma(expert: TestClient) -> None:
    page = expert.get("/stations/new").text
    assert "Lifts (NIOSH): origin and destination" in page
    form = {
        "csrf_token": csrf(page),
        "plant": "Leipzig",
        "line": "FA2",
        "name": "Door seal",
        "cycle_time_s": "60,5",
        "tasks-0-name": "lift",
        "tasks-0-load_kg": "12,5",
        "tasks-0-lift_a_deg": "30",
        "reference_postures": "screwing: trunk_flexion=20, elbow=20",
    }
    r = expert.post("/stations", data=form)
    assert r.status_code == 422
    assert "unknown angle name elbow" in r.text  # an unknown angle is named
    assert "Value error" not in r.text and "unable to parse" not in r.text
    form["reference_postures"] = "screwing: trunk_flexion=20, elbow_flexion_deg=20"
    r = expert.post("/stations", data=form)
    assert r.status_code == 422 and "missing: V at the origin (cm)" in r.text
    form.update({f"tasks-0-{k}": str(v).replace(".", ",") for k, v in GEOMETRY.items()})
    r = expert.post("/stations", data=form, follow_redirects=False)
    assert r.status_code == 303, r.text
    sid = int(r.headers["location"].rsplit("/", 1)[1])
    got = expert.get(f"/api/stations/{sid}").json()
    assert got["cycle_time_s"] == 60.5 and got["tasks"][0]["load_kg"] == 12.5
    assert got["reference_postures"][0]["angles_deg"] == {
        "trunk_flexion_deg": 20.0,
        "elbow_flexion_deg": 20.0,
    }
    detail = expert.get(f"/stations/{sid}").text
    assert "V at the destination (cm)" in detail and "elbow flexion 20.0°" in detail

    worker = {"csrf_token": csrf(page), "code": "W-Ü-200", "stature_mm": "abc"}
    r = expert.post("/workers", data=worker)
    assert "String should match" not in r.text and "unable to parse" not in r.text
    assert "only letters A–Z, digits, - and _ (no umlauts or spaces)" in r.text
    assert "&#34;abc&#34; is not a number; enter 1000 to 2300 mm" in r.text
