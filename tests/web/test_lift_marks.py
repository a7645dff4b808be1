"""Lifts marked in a recording: where the hand trajectory shows no lift, the sheet says so and
how to mark one; the expert marks the lift's origin and destination on the session's playback
timeline (Chromium), the marks are validated with worded errors (nothing saved), audited, and
NIOSH then reads the hands at those instants, shown on the sheet as entered by whom and when."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import pytest
from fastapi import FastAPI
from fastapi.testclient import TestClient

from tests.web.browser import need_chromium, signed_in, wait_for
from tests.web.conftest import STATION, WORKER, add_user, login
from tests.web.test_sessions_assessments import upload
from web.assessments.sheet import analysis_fields
from web.auth.models import Role
from web.i18n.catalog import speaking
from web.i18n.notes import field_note

#: The roof antenna station with a battery module lift (12 kg: a lift, no geometry entered).
LIFTING = {
    **STATION,
    "tasks": [
        *STATION["tasks"],  # type: ignore[list-item]
        {"name": "battery module", "load_kg": 12, "frequency_per_h": 30, "coupling": "fair"},
    ],
}


def imported(client: TestClient, path: Path) -> dict[str, Any]:
    sid = client.post("/api/stations", json=LIFTING).json()["id"]
    wid = client.post("/api/workers", json=WORKER).json()["id"]
    response = upload(client, path, sid, wid)
    assert response.status_code == 201, response.text  # type: ignore[attr-defined]
    return response.json()  # type: ignore[attr-defined,no-any-return]


def niosh_lift(client: TestClient, session_id: int) -> dict[str, Any]:
    lifts = client.get(f"/api/sessions/{session_id}/analysis").json()["result"]["lifts"]
    return next(x for x in lifts if x["name"] == "battery module")  # type: ignore[no-any-return]


def sheet_fields(client: TestClient, session_id: int) -> dict[str, Any]:
    made = client.post("/api/assessments", json={"session_id": session_id})
    assert made.status_code == 201, made.text
    return made.json()["fields"]  # type: ignore[no-any-return]


def test_without_a_lift_in_the_trajectory_the_sheet_says_how_to_get_one_rated() -> None:
    note = (
        "no lift found in the hand trajectory: enter the lift's origin and destination "
        "(heights, distances, asymmetry) with its task on the station form"
    )
    result = {"lifts": [{"name": "battery module", "events": [], "rnle": None, "note": note}]}
    fields = analysis_fields(result)
    for key in ("niosh.rwl_kg", "niosh.lifting_index"):
        assert fields[key]["provenance"] == "missing"
        assert fields[key]["note"] == (
            f"battery module: {note}; or mark the lift's origin and destination on the "
            "session's playback timeline"
        )
    with speaking("de"):
        german = field_note(fields["niosh.rwl_kg"])
    assert german.startswith("battery module: kein Hebevorgang in der Handbahn gefunden"), german
    assert "Zeitleiste der Wiedergabe" in german, german


def test_bad_lift_marks_are_refused_in_words_and_nothing_is_saved(
    app: FastAPI, sim_recording_file: Path
) -> None:
    add_user(app, "eva", Role.EXPERT)
    eva = login(app, "eva")
    row = imported(eva, sim_recording_file)
    url = f"/api/sessions/{row['id']}/lift-marks"
    cases = [
        ({"task": "mount antenna", "origin_s": 1, "destination_s": 2}, "is not a lift of this"),
        ({"task": "sweeping", "origin_s": 1, "destination_s": 2}, "battery module"),
        ({"task": "battery module", "origin_s": 3, "destination_s": 2}, "must come after"),
        ({"task": "battery module", "origin_s": 1, "destination_s": 9000}, "recording's end"),
        ({"task": "battery module", "origin_s": -1, "destination_s": 2}, "origin_s"),
    ]
    for mark, words in cases:
        r = eva.put(url, json={"version": row["version"], "lifts": [mark]})
        assert r.status_code == 422, (mark, r.text)
        assert words in r.text, (mark, r.text)
    twice = {"task": "battery module", "origin_s": 1, "destination_s": 2}
    r = eva.put(url, json={"version": row["version"], "lifts": [twice, twice]})
    assert r.status_code == 422 and "marked twice" in r.text, r.text
    after = eva.get(f"/api/sessions/{row['id']}").json()
    assert after["lift_marks"] == [] and after["version"] == row["version"]


def test_a_lift_marked_on_the_playback_timeline_is_rated_and_shown_as_entered(
    app: FastAPI,
    server: str,
    sim_recording_file: Path,
) -> None:
    need_chromium()
    add_user(app, "eva", Role.EXPERT)
    eva = login(app, "eva")
    row = imported(eva, sim_recording_file)
    sid = row["id"]
    # the simulated worker lowers the hands from overhead: a lift the trajectory shows, which
    # the expert's marks replace
    assert niosh_lift(eva, sid)["note"] == "detected from the hand trajectory"
    with signed_in(server, f"/sessions/{sid}", "eva") as page:
        player = page.locator("#playback")
        wait_for(page, lambda: player.get_attribute("data-state") == "paused", "skeleton")
        page.click("#lift-marks summary")
        lift = page.locator("tr[data-lift-row='battery module']")
        page.fill("#pb-scrub", "1.5")  # the cursor at the origin
        lift.locator("button[data-mark-from='origin']").click()
        page.fill("#pb-scrub", "3.2")  # and at the destination
        lift.locator("button[data-mark-from='destination']").click()
        origin = float(lift.locator("input[name$='-origin_s']").input_value())
        destination = float(lift.locator("input[name$='-destination_s']").input_value())
        # the cursor's frame times (the last frame at or before the scrubber's time)
        assert origin == pytest.approx(1.5, abs=0.1) and destination == pytest.approx(3.2, abs=0.1)
        with page.expect_navigation():
            page.click("#save-lift-marks")
        assert page.url == f"{server}/sessions/{sid}", page.url  # saved, no error
        page.click("#lift-marks summary")
        marked = page.locator("tr[data-lift-row='battery module']")
        assert "by eva" in marked.inner_text(), marked.inner_text()
    stored = eva.get(f"/api/sessions/{sid}").json()["lift_marks"]
    assert [(m["task"], m["by"]) for m in stored] == [("battery module", "eva")]
    assert stored[0]["origin_s"] == origin and stored[0]["destination_s"] == destination
    lift_result = niosh_lift(eva, sid)
    assert lift_result["note"] == "entered instants"
    assert len(lift_result["events"]) == 1
    ev = lift_result["events"][0]
    assert ev["origin"]["time_s"] == pytest.approx(origin, abs=0.1)
    assert ev["destination"]["time_s"] == pytest.approx(destination, abs=0.1)
    assert lift_result["geometry"]["v_origin_cm"]["provenance"] == "measured"
    assert lift_result["rnle"] is not None
    # The sheet: the lift entered (by whom, when), its geometry measured at the marks.
    fields = sheet_fields(eva, sid)
    item = fields["niosh.lift"]
    assert item["provenance"] == "entered", item
    assert "marked in the recording by eva" in item["note"], item
    assert f"origin {origin:g} s" in item["note"], item
    assert fields["niosh.v_cm"]["provenance"] == "measured"
    assert "marked in the recording" in fields["niosh.v_cm"]["note"]
    assert fields["niosh.rwl_kg"]["value"] is not None, fields["niosh.rwl_kg"]
    # Audited in a sentence, with the instants.
    add_user(app, "root", Role.ADMIN)
    audit = login(app, "root").get("/audit")
    assert audit.status_code == 200
    assert f"lifts marked in session {sid}" in audit.text, audit.text[-3000:]
    assert "lifts marked in the recording" in audit.text
    # Marking again unchanged keeps who marked it and when.
    version = eva.get(f"/api/sessions/{sid}").json()["version"]
    again = eva.put(
        f"/api/sessions/{sid}/lift-marks",
        json={
            "version": version,
            "lifts": [{"task": "battery module", "origin_s": origin, "destination_s": destination}],
        },
    )
    assert again.status_code == 200, again.text
    assert eva.get(f"/api/sessions/{sid}").json()["lift_marks"] == stored
