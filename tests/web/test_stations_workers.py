"""Stations and workers through the API and the pages: validation, locking, audit."""

from __future__ import annotations

import re

from fastapi.testclient import TestClient

from tests.web.conftest import STATION, WORKER


def csrf(page: str) -> str:
    match = re.search(r'name="csrf_token" value="([^"]+)"', page)
    assert match is not None
    return match[1]


def test_station_crud_with_tasks(expert: TestClient) -> None:
    made = expert.post("/api/stations", json=STATION)
    assert made.status_code == 201, made.text
    body = made.json()
    assert body["version"] == 1 and body["tasks"][0]["name"] == "mount antenna"
    sid = body["id"]
    edit = {**STATION, "version": 1, "cycle_time_s": 58.0, "tasks": []}
    updated = expert.put(f"/api/stations/{sid}", json=edit)
    assert updated.status_code == 200 and updated.json()["version"] == 2
    assert updated.json()["tasks"] == []
    listing = expert.get("/api/stations").json()
    assert listing["count"] == 1 and listing["data"][0]["cycle_time_s"] == 58.0
    assert expert.delete(f"/api/stations/{sid}?version=2").status_code == 204
    assert expert.get(f"/api/stations/{sid}").status_code == 404


def test_task_expert_inputs_round_trip_and_are_checked(expert: TestClient) -> None:
    task = {
        "name": "screw",
        "coupling": "fair",
        "load_pattern": "static",
        "wrist_bend_deg": 20.0,
        "arm_supported": True,
        "seated": False,
        "back_support": False,
        "trunk_supported": True,
        "wrist_deviated": True,
        "wrist_twist_end_of_range": False,
        "shock": True,
        "rapid_changes": False,
        "muscle_use": False,
    }
    made = expert.post("/api/stations", json={**STATION, "tasks": [task]})
    assert made.status_code == 201, made.text
    saved = made.json()["tasks"][0]
    assert {k: saved[k] for k in task} == task
    plain = expert.post("/api/stations", json={**STATION, "name": "Other"}).json()["tasks"][0]
    assert (plain["coupling"], plain["load_pattern"], plain["wrist_bend_deg"]) == (None,) * 3
    assert plain["muscle_use"] is None and plain["shock"] is False  # derived; not ticked
    bad = {**STATION, "name": "Bad", "tasks": [{"name": "x", "coupling": "sticky"}]}
    response = expert.post("/api/stations", json=bad)
    assert response.status_code == 422
    assert [e["loc"] for e in response.json()["errors"]] == ["tasks.0.coupling"]
    assert "'good', 'fair', 'poor' or 'unacceptable'" in response.json()["errors"][0]["msg"]
    wrist = {**STATION, "name": "Bad", "tasks": [{"name": "x", "wrist_bend_deg": 120}]}
    assert expert.post("/api/stations", json=wrist).json()["errors"][0]["loc"] == (
        "tasks.0.wrist_bend_deg"
    )
    assert expert.get("/api/stations").json()["count"] == 2  # the bad ones stored nothing


def test_station_validation_says_what_was_wrong(expert: TestClient) -> None:
    bad = {
        **STATION,
        "cycle_time_s": -1,
        "room_transform": [2, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1],
        "tasks": [{"name": "a", "load_kg": -3}, {"name": "a"}],
    }
    response = expert.post("/api/stations", json=bad)
    assert response.status_code == 422
    locs = {e["loc"] for e in response.json()["errors"]}
    assert {"cycle_time_s", "room_transform", "tasks.0.load_kg"} <= locs
    doubled = expert.post(
        "/api/stations", json={**STATION, "tasks": [{"name": "a"}, {"name": "a"}]}
    )
    assert doubled.json()["errors"] == [
        {"loc": "tasks", "msg": "names must be distinct; repeated: a"}
    ]
    assert expert.get("/api/stations").json()["count"] == 0


def test_concurrent_edit_is_a_409_and_keeps_the_first(expert: TestClient) -> None:
    sid = expert.post("/api/stations", json=STATION).json()["id"]
    first = expert.put(f"/api/stations/{sid}", json={**STATION, "version": 1, "name": "A"})
    second = expert.put(f"/api/stations/{sid}", json={**STATION, "version": 1, "name": "B"})
    assert first.status_code == 200 and second.status_code == 409
    assert "changed by someone else" in second.json()["error"]
    assert expert.get(f"/api/stations/{sid}").json()["name"] == "A"


def test_duplicate_names_are_conflicts(expert: TestClient) -> None:
    assert expert.post("/api/stations", json=STATION).status_code == 201
    again = expert.post("/api/stations", json=STATION)
    assert again.status_code == 409 and again.json()["errors"][0]["loc"] == "name"
    assert expert.post("/api/workers", json=WORKER).status_code == 201
    assert expert.post("/api/workers", json=WORKER).status_code == 409


def test_station_form_shows_errors_and_saves(expert: TestClient) -> None:
    page = expert.get("/stations/new")
    form = {
        "csrf_token": csrf(page.text),
        "plant": "Leipzig",
        "line": "FA2",
        "name": "Battery",
        "cycle_time_s": "abc",
        "tasks-0-name": "lift battery",
        "tasks-0-load_kg": "12,5x",
        "target_points": "mount 0.1 0.2",
        "reference_postures": "",
        "room_transform": "",
    }
    shown = expert.post("/stations", data=form)
    assert shown.status_code == 422
    assert "line 1: expected &#39;name x y z&#39;" in shown.text
    assert 'value="lift battery"' in shown.text  # what was typed is kept
    form |= {"target_points": "mount 0.1 0.2 1.5", "cycle_time_s": "70"}
    shown = expert.post("/stations", data=form)
    assert shown.status_code == 422 and "&#34;12,5x&#34; is not a number" in shown.text
    form["tasks-0-load_kg"] = "12.5"
    form |= {"tasks-0-coupling": "fair", "tasks-0-seated": "true", "tasks-0-wrist_bend_deg": ""}
    form |= {"tasks-0-muscle_use": "true", "tasks-0-shock": "true"}
    # A blank row with its selects on their default and boxes unticked is no task.
    form |= {"tasks-1-name": "", "tasks-1-coupling": "", "tasks-1-load_pattern": ""}
    form |= {"tasks-1-muscle_use": "", "tasks-1-wrist_bend_deg": ""}
    saved = expert.post("/stations", data=form)
    assert saved.status_code == 303
    detail = expert.get(saved.headers["location"])
    assert "lift battery" in detail.text and "mount" in detail.text
    assert "<td>fair</td>" in detail.text and "default (intermittent)" in detail.text
    api = saved.headers["location"].replace("/stations/", "/api/stations/")
    (task,) = expert.get(api).json()["tasks"]
    assert (task["coupling"], task["seated"], task["arm_supported"]) == ("fair", True, False)
    assert (task["muscle_use"], task["shock"], task["rapid_changes"]) == (True, True, False)
    edit = expert.get(saved.headers["location"] + "/edit").text
    assert '<option value="fair" selected>' in edit
    assert 'name="tasks-0-seated" value="true" aria-label="task 1 seated" checked' in edit
    assert '<option value="true" selected>yes</option>' in edit  # muscle use kept


def test_worker_form_edit_conflict(expert: TestClient) -> None:
    wid = expert.post("/api/workers", json=WORKER).json()["id"]
    page = expert.get(f"/workers/{wid}/edit")
    token = csrf(page.text)
    assert expert.put(
        f"/api/workers/{wid}", json={**WORKER, "version": 1, "mass_kg": 80}
    ).is_success
    stale = {"csrf_token": token, "version": "1", **{k: str(v) for k, v in WORKER.items()}}
    response = expert.post(f"/workers/{wid}/edit", data=stale)
    assert response.status_code == 409 and "changed by someone else" in response.text
    assert expert.get(f"/api/workers/{wid}").json()["mass_kg"] == 80


def test_worker_validation(expert: TestClient) -> None:
    response = expert.post("/api/workers", json={**WORKER, "stature_mm": 400, "sex": "x"})
    assert {e["loc"] for e in response.json()["errors"]} == {"stature_mm", "sex"}


def test_only_admins_delete_workers(expert: TestClient, admin: TestClient) -> None:
    wid = expert.post("/api/workers", json=WORKER).json()["id"]
    assert expert.delete(f"/api/workers/{wid}?version=1").status_code == 403
    assert admin.delete(f"/api/workers/{wid}?version=1").status_code == 204


def test_edits_are_audited(expert: TestClient, admin: TestClient) -> None:
    wid = expert.post("/api/workers", json=WORKER).json()["id"]
    expert.put(f"/api/workers/{wid}", json={**WORKER, "version": 1, "mass_kg": 79.0})
    log = admin.get(f"/api/audit?entity=worker&entity_id={wid}").json()["data"]
    assert [e["action"] for e in log] == ["update", "create"]
    assert log[0]["username"] == "eva" and log[0]["changes"] == {"mass_kg": [81.5, 79.0]}


def test_a_reference_posture_names_only_known_angles(expert: TestClient) -> None:
    from tests.web.conftest import STATION

    bad = {**STATION, "reference_postures": [{"name": "p", "angles_deg": {"elbow": 20}}]}
    response = expert.post("/api/stations", json=bad)
    assert response.status_code == 422
    msg = response.json()["errors"][0]["msg"]
    assert "unknown angle name elbow; known: trunk_flexion_deg" in msg
    assert "elbow_flexion_deg" in msg
    good = {
        **STATION,
        "reference_postures": [{"name": "p", "angles_deg": {"elbow_flexion_deg": 20}}],
    }
    assert expert.post("/api/stations", json=good).status_code == 201
