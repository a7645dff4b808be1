"""Erasing a worker: reviewed first, then pseudonymised or deleted; signed-off sheets stay as
documents of record under the pseudonym; nobody else's data is lost; the recordings' files go
when deletion is chosen; the audit log keeps no trace of the worker's code and says what
happened. On SQLite and on a real PostgreSQL."""

from __future__ import annotations

import json
import re
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import pytest
from fastapi import FastAPI
from fastapi.testclient import TestClient

from tests.web.conftest import WORKER, accept_rig_registration, add_user, login, make_recording
from tests.web.test_analysis import ROOF
from tests.web.test_german_pages import choose
from tracking.recording import read_recording, write_recording
from web.app import create_app
from web.auth.models import Role
from web.settings import Settings

OTHER = {"code": "W-018", "stature_mm": 1650, "mass_kg": 60, "sex": "female"}


@pytest.fixture(params=["sqlite", "postgresql"])
def db_app(
    request: pytest.FixtureRequest, tmp_path: Path, sim_recording_path: Path
) -> Iterator[FastAPI]:
    url = request.getfixturevalue("postgres_url") if request.param == "postgresql" else ""
    app = create_app(Settings(data_dir=tmp_path / "data", database_url=url, cookie_secure=False))
    accept_rig_registration(app, read_recording(sim_recording_path))
    yield app
    app.state.engine.dispose()


def form_token(html: str) -> str:
    return re.search(r'name="csrf_token" value="([^"]+)"', html).group(1)  # type: ignore[union-attr]


def written(tmp_path: Path, name: str, seed: int) -> Path:
    path = tmp_path / name
    write_recording(path, make_recording(n_frames=40, seed=seed))
    return path


def imported(client: TestClient, path: Path, sid: int, wid: int, notes: str = "") -> dict[str, Any]:
    with path.open("rb") as f:
        r = client.post(
            "/api/sessions",
            data={"station_id": str(sid), "worker_id": str(wid), "notes": notes},
            files={"file": (path.name, f, "application/octet-stream")},
        )
    assert r.status_code == 201, r.text
    return r.json()  # type: ignore[no-any-return]


@dataclass
class Workshop:
    admin: TestClient
    app: FastAPI
    worker: int
    other: int
    sessions: list[dict[str, Any]]  # the worker's: s1 (sim, signed off), s2 (shared file), s3
    others: list[dict[str, Any]]  # the other worker's: s4, s5 (s2's file again)
    final: int  # the worker's signed-off sheet (on s1)
    draft: int  # the worker's draft sheet (on s2)
    other_final: int  # the other worker's signed-off sheet (on s4)

    @property
    def recordings(self) -> Path:
        return Path(self.app.state.settings.recordings_dir)

    def file(self, row: dict[str, Any]) -> Path:
        return self.recordings / f"{row['file_sha256']}.etrec"

    def skeleton(self, row: dict[str, Any]) -> Path:
        return self.recordings / "analysed" / f"session-{row['id']}.etrec"


def workshop(app: FastAPI, tmp_path: Path, sim: Path) -> Workshop:
    add_user(app, "root", Role.ADMIN)
    admin = login(app, "root")
    sid = admin.post("/api/stations", json=ROOF).json()["id"]
    wid = admin.post("/api/workers", json=WORKER | {"notes": "Max Mustermann, line 2"}).json()["id"]
    oid = admin.post("/api/workers", json=OTHER).json()["id"]
    shared = written(tmp_path, "shared.etrec", seed=1)
    s1 = imported(admin, sim, sid, wid, notes="asked W-017 to reach twice")
    s2 = imported(admin, shared, sid, wid)
    s3 = imported(admin, written(tmp_path, "mustermann-3.etrec", seed=2), sid, wid)
    s4 = imported(admin, written(tmp_path, "other.etrec", seed=3), sid, oid)
    s5 = imported(admin, shared, sid, oid)
    sheets = []
    for row in (s1, s2, s4):
        r = admin.post("/api/assessments", json={"session_id": row["id"]})
        assert r.status_code == 201, r.text
        sheets.append(r.json()["id"])
    for aid in (sheets[0], sheets[2]):
        r = admin.post(f"/api/assessments/{aid}/finalize", json={"version": 1})
        assert r.status_code == 200, r.text
    return Workshop(admin, app, wid, oid, [s1, s2, s3], [s4, s5], sheets[0], sheets[1], sheets[2])


def everything_of(client: TestClient, w: Workshop) -> dict[str, Any]:
    """The other worker's records as the API gives them (to show nothing of theirs changed)."""
    return {
        "worker": client.get(f"/api/workers/{w.other}").json(),
        "sessions": [client.get(f"/api/sessions/{s['id']}").json() for s in w.others],
        "analyses": [client.get(f"/api/sessions/{s['id']}/analysis").json() for s in w.others],
        "sheet": client.get(f"/api/assessments/{w.other_final}").json(),
        "page": client.get(f"/assessments/{w.other_final}").text.split("<main>")[1],
        "station": client.get(f"/api/stations/{w.sessions[0]['station_id']}").json(),
    }


def audit_text(client: TestClient) -> str:
    return json.dumps(client.get("/api/audit").json()["data"], ensure_ascii=False)


def test_delete_erases_the_worker_keeps_signed_sheets_and_loses_nothing_else(
    db_app: FastAPI, tmp_path: Path, sim_recording_path: Path
) -> None:
    w = workshop(db_app, tmp_path, sim_recording_path)
    admin = w.admin
    s1, s2, s3 = w.sessions
    assert admin.get(f"/api/sessions/{s1['id']}/analysis").json()["status"] == "done"
    assert w.skeleton(s1).is_file() and w.file(s1).is_file() and w.file(s3).is_file()
    assert "W-017" in audit_text(admin) and "Mustermann" in audit_text(admin)
    others_before = everything_of(admin, w)

    # The review: what will happen, counted; nothing is changed by reading it.
    plan = admin.get(f"/api/workers/{w.worker}/erasure").json()
    assert plan["sessions"] == [s1["id"], s2["id"], s3["id"]]
    assert plan["recordings"] == 2 and plan["shared_recordings"] == 1  # s2's file is W-018's too
    assert plan["drafts"] == [w.draft] and plan["finals"] == [w.final]
    assert plan["anchored"] == [s1["id"]] and plan["analyses"] == 3
    page = admin.get(f"/workers/{w.worker}/erase")
    assert page.status_code == 200
    assert re.search(r'id="count-sessions">3<', page.text)
    assert re.search(r'id="count-finals">1<', page.text)
    assert "documents of record" in page.text and "cannot be undone" in page.text
    # Without the typed code (or a mode) nothing happens, and the form says why.
    token = form_token(page.text)
    form = {"csrf_token": token, "version": plan["version"], "token": plan["token"]}
    refused = admin.post(f"/workers/{w.worker}/erase", data=form | {"confirm_code": "W-01"})
    assert refused.status_code == 422
    assert 'id="e-confirm_code"' in refused.text and 'id="e-mode"' in refused.text
    assert admin.get(f"/api/workers/{w.worker}").json()["code"] == "W-017"

    done = admin.post(
        f"/workers/{w.worker}/erase", data=form | {"mode": "delete", "confirm_code": "W-017"}
    )
    assert done.status_code == 303, done.text
    assert done.headers["location"] == f"/workers/{w.worker}"  # kept: a signed sheet needs it

    worker = admin.get(f"/api/workers/{w.worker}").json()
    assert worker["erasure"] == "deleted" and worker["code"].startswith("erased-")
    assert worker["stature_mm"] is None and worker["mass_kg"] is None and worker["sex"] is None
    assert worker["notes"] == "" and worker["segment_lengths_m"] is None
    pseudonym = worker["code"]
    # Sessions and their files: deleted, except s1 (its signed sheet stands on it) as a row
    # without recording; s2's file stays because W-018's s5 holds it too.
    assert admin.get(f"/api/sessions/{s2['id']}").status_code == 404
    assert admin.get(f"/api/sessions/{s3['id']}").status_code == 404
    kept = admin.get(f"/api/sessions/{s1['id']}").json()
    assert kept["original_filename"] == "" and kept["notes"] == ""
    assert admin.get(f"/api/sessions/{s1['id']}/analysis").status_code == 404
    assert not w.file(s1).exists() and not w.file(s3).exists() and not w.skeleton(s1).exists()
    assert w.file(s2).is_file()
    assert admin.get(f"/api/assessments/{w.draft}").status_code == 404
    session_page = admin.get(f"/sessions/{s1['id']}").text
    assert 'id="session-erased"' in session_page and pseudonym in session_page
    assert admin.post(f"/api/sessions/{s1['id']}/analysis").status_code == 409
    assert admin.get(f"/api/sessions/{s1['id']}/frames").status_code == 409
    # The signed-off sheet: kept as signed, under the pseudonym, never the code.
    final = admin.get(f"/api/assessments/{w.final}").json()
    assert final["status"] == "final" and final["fields"]["worker.code"]["value"] == pseudonym
    sheet_page = admin.get(f"/assessments/{w.final}").text
    assert pseudonym in sheet_page and "W-017" not in sheet_page
    assert "Roof antenna" in sheet_page and "Critical postures" in sheet_page
    assert admin.post(f"/api/assessments/{w.final}/revisions").status_code == 409
    # Nothing of anyone else changed; the other worker's files are all there.
    assert everything_of(admin, w) == others_before
    for row in w.others:
        assert w.file(row).is_file()
    # The audit log: no code, no notes, no file names of the worker; one sentence of what
    # happened.
    log = audit_text(admin)
    assert "W-017" not in log and "Mustermann" not in log and "mustermann-3" not in log
    entry = admin.get("/api/audit").json()["data"][0]
    assert entry["action"] == "erase" and entry["entity_id"] == w.worker
    assert entry["summary"] == (
        f"the personal data of worker {pseudonym} (a new pseudonym): deleted 3 sessions, "
        "2 recordings, 3 analyses and 1 draft sheet, and the body facts; 1 signed-off sheet "
        "kept as a document of record under the pseudonym (their 1 session without recordings)"
    )
    audit_page = admin.get("/audit").text
    assert f"root erased the personal data of worker {pseudonym} (a new pseudonym)" in audit_page
    # In German: the pseudonym and what happened, never the record's number for a name.
    choose(admin, "de")
    german = admin.get("/audit").text
    assert (
        f"root hat die personenbezogenen Daten von Werker {pseudonym} (neues Pseudonym) "
        "gelöscht: Aufnahmen 3, Aufzeichnungen 2, Auswertungen 3, Entwürfe 1 und die "
        "Körperdaten; als Dokumente mit Beweiskraft unter dem Pseudonym behalten: "
        "unterschriebene Bögen 1 (ihre Aufnahmen 1 ohne Aufzeichnungen)."
    ) in german
    assert f"Werker {w.worker}." not in german
    choose(admin, "en")
    worker_page = admin.get(f"/workers/{w.worker}").text
    assert 'id="erased"' in worker_page and 'id="erase-worker"' not in worker_page
    # Once erased: no second erasure, no edits, no new sessions.
    again = admin.get(f"/api/workers/{w.worker}/erasure").json()
    r = admin.post(
        f"/api/workers/{w.worker}/erasure",
        json={"mode": "delete", "version": again["version"], "token": again["token"]},
    )
    assert r.status_code == 409
    put = admin.put(f"/api/workers/{w.worker}", json=WORKER | {"version": worker["version"]})
    assert put.status_code == 409
    with w.file(s2).open("rb") as f:
        new = admin.post(
            "/api/sessions",
            data={"station_id": str(s1["station_id"]), "worker_id": str(w.worker)},
            files={"file": ("x.etrec", f, "application/octet-stream")},
        )
    assert new.status_code == 422


def test_pseudonymise_keeps_the_data_under_a_new_code(
    expert: TestClient, admin: TestClient, app: FastAPI, tmp_path: Path
) -> None:
    sid = admin.post("/api/stations", json=ROOF).json()["id"]
    wid = admin.post("/api/workers", json=WORKER | {"notes": "Erika"}).json()["id"]
    row = imported(admin, written(tmp_path, "erika-line2.etrec", 4), sid, wid, notes="Erika")
    sheet = admin.post("/api/assessments", json={"session_id": row["id"]}).json()
    stored = Path(app.state.settings.recordings_dir) / f"{row['file_sha256']}.etrec"
    # Experts do not erase (the review is for admins too).
    assert expert.get(f"/api/workers/{wid}/erasure").status_code == 403
    assert expert.get(f"/workers/{wid}/erase").status_code == 403
    plan = admin.get(f"/api/workers/{wid}/erasure").json()
    r = admin.post(
        f"/api/workers/{wid}/erasure",
        json={"mode": "pseudonymise", "version": plan["version"], "token": plan["token"]},
    )
    assert r.status_code == 200, r.text
    result = r.json()
    pseudonym = result["pseudonym"]
    assert result["sessions_kept"] == 1 and result["sessions_deleted"] == 0
    assert not result["worker_deleted"]
    worker = admin.get(f"/api/workers/{wid}").json()
    assert worker["code"] == pseudonym and worker["erasure"] == "pseudonymised"
    assert worker["stature_mm"] == WORKER["stature_mm"] and worker["notes"] == ""
    session = admin.get(f"/api/sessions/{row['id']}").json()
    assert session["notes"] == "" and session["original_filename"] == ""
    assert stored.is_file()  # the recording stays, under the pseudonym
    draft = admin.get(f"/api/assessments/{sheet['id']}").json()
    assert draft["fields"]["worker.code"]["value"] == pseudonym
    assert draft["fields"]["session.file"]["value"] == ""
    log = audit_text(admin)
    assert "W-017" not in log and "Erika" not in log and "erika-line2" not in log
    assert result["summary"] in log and "pseudonymised" in result["summary"]
    audit_page = admin.get("/audit").text
    assert f"root erased the personal data of worker {pseudonym} (a new pseudonym)" in audit_page
    choose(admin, "de")
    german = admin.get("/audit").text
    assert (
        f"root hat die personenbezogenen Daten von Werker {pseudonym} (neues Pseudonym) "
        "pseudonymisiert: unter dem Pseudonym behalten: Aufnahmen mit ihren Aufzeichnungen 1, "
        "Bögen 1; Notizen und Dateinamen geleert."
    ) in german
    assert f"Werker {wid}." not in german


def test_the_erasure_runs_only_for_the_plan_that_was_reviewed(
    admin: TestClient, app: FastAPI, tmp_path: Path
) -> None:
    sid = admin.post("/api/stations", json=ROOF).json()["id"]
    wid = admin.post("/api/workers", json=WORKER).json()["id"]
    first = imported(admin, written(tmp_path, "a.etrec", 5), sid, wid)
    plan = admin.get(f"/api/workers/{wid}/erasure").json()
    second = imported(admin, written(tmp_path, "b.etrec", 6), sid, wid)  # after the review
    r = admin.post(
        f"/api/workers/{wid}/erasure",
        json={"mode": "delete", "version": plan["version"], "token": plan["token"]},
    )
    assert r.status_code == 409 and "review" in r.json()["error"]
    for row in (first, second):
        assert admin.get(f"/api/sessions/{row['id']}").status_code == 200
        assert (Path(app.state.settings.recordings_dir) / f"{row['file_sha256']}.etrec").is_file()
    assert admin.get(f"/api/workers/{wid}").json()["code"] == "W-017"
    # A worker with sessions is not deleted without a reviewed erasure.
    assert admin.delete(f"/api/workers/{wid}?version=1").status_code == 409


def test_deleting_a_worker_without_sessions_leaves_no_trace_in_the_log(
    admin: TestClient,
) -> None:
    wid = admin.post("/api/workers", json=WORKER | {"notes": "Jan K."}).json()["id"]
    page = admin.get(f"/workers/{wid}/erase").text
    assert re.search(r'id="count-sessions">0<', page) and "worker record is deleted" in page
    form = {"csrf_token": form_token(page), "version": "1", "confirm_code": "W-017"}
    token = re.search(r'name="token" value="([^"]+)"', page).group(1)  # type: ignore[union-attr]
    done = admin.post(f"/workers/{wid}/erase", data=form | {"mode": "delete", "token": token})
    assert done.status_code == 303 and done.headers["location"].startswith("/workers?erased=")
    assert admin.get(f"/api/workers/{wid}").status_code == 404
    notice = admin.get(done.headers["location"]).text
    assert 'id="erased-notice"' in notice and "the worker record deleted" in notice
    log = audit_text(admin)
    assert "W-017" not in log and "Jan K." not in log and "1780" not in log


def test_deleting_a_station_asks_first_and_says_why_it_cannot(
    expert: TestClient, tmp_path: Path
) -> None:
    sid = expert.post("/api/stations", json=ROOF).json()["id"]
    detail = expert.get(f"/stations/{sid}").text
    assert f'href="/stations/{sid}/delete"' in detail
    assert f'action="/stations/{sid}/delete"' not in detail  # the page asks first
    review = expert.get(f"/stations/{sid}/delete").text
    assert "2 tasks, 1 target points" in review and 'id="delete-confirm"' in review
    wid = expert.post("/api/workers", json=WORKER).json()["id"]
    imported(expert, written(tmp_path, "s.etrec", 7), sid, wid)
    in_use = expert.get(f"/stations/{sid}/delete").text
    assert 'id="station-in-use"' in in_use and 'id="delete-confirm"' not in in_use
    post = expert.post(
        f"/stations/{sid}/delete", data={"csrf_token": form_token(in_use), "version": "1"}
    )
    assert post.status_code == 409 and "still referred to" in post.text
    assert expert.get(f"/api/stations/{sid}").status_code == 200
    other = expert.post("/api/stations", json=ROOF | {"name": "Door seal"}).json()["id"]
    gone = expert.post(
        f"/stations/{other}/delete", data={"csrf_token": form_token(in_use), "version": "1"}
    )
    assert gone.status_code == 303 and expert.get(f"/api/stations/{other}").status_code == 404


def test_a_pseudonymised_worker_can_be_deleted_later(
    admin: TestClient, app: FastAPI, tmp_path: Path
) -> None:
    sid = admin.post("/api/stations", json=ROOF).json()["id"]
    wid = admin.post("/api/workers", json=WORKER).json()["id"]
    row = imported(admin, written(tmp_path, "a.etrec", 8), sid, wid)
    stored = Path(app.state.settings.recordings_dir) / f"{row['file_sha256']}.etrec"
    for mode in ("pseudonymise", "delete"):
        plan = admin.get(f"/api/workers/{wid}/erasure").json()
        body = {"mode": mode, "version": plan["version"], "token": plan["token"]}
        r = admin.post(f"/api/workers/{wid}/erasure", json=body)
        assert r.status_code == 200, r.text
        if mode == "pseudonymise":
            assert stored.is_file()
            again = admin.post(
                f"/api/workers/{wid}/erasure", json=body | {"version": plan["version"] + 1}
            )
            assert again.status_code == 409  # pseudonymised once is enough
            page = admin.get(f"/workers/{wid}/erase").text
            assert 'id="mode-pseudonymise"' not in page and 'id="mode-delete"' in page
    assert r.json()["worker_deleted"] and not stored.exists()
    assert admin.get(f"/api/workers/{wid}").status_code == 404


@pytest.mark.parametrize(
    ("finals", "kept"),
    [
        (1, "1 signed-off sheet kept as a document of record"),
        (2, "2 signed-off sheets kept as documents of record"),
    ],
)
def test_the_erasure_sentence_counts_the_sheets_kept_in_good_english(
    finals: int, kept: str
) -> None:
    from web.audit.models import AuditEntry
    from web.audit.sentences import erasure_sentence
    from web.i18n.catalog import speaking
    from web.workers.erasure import Result

    result = Result(
        mode="delete",
        pseudonym="P-1234",
        sessions_deleted=1,
        sessions_kept=finals,
        finals_kept=finals,
    )
    summary = result.sentence()
    assert kept in summary, summary
    entry = AuditEntry(
        action="erase", entity="worker", entity_id=1, username="eva", summary=summary
    )
    with speaking("de"):
        german = erasure_sentence(entry)
    assert german is not None and f"unterschriebene Bögen {finals}" in german, german
