"""Importing recordings (a damaged one stores nothing); the sheet: draft, final, revision, PDF."""

from __future__ import annotations

import subprocess
from pathlib import Path

import pytest
from fastapi import FastAPI
from fastapi.testclient import TestClient

from tests.conftest import system_tool
from tests.web.conftest import STATION, WORKER, add_user, login
from web.auth.models import Role


def setup_ids(client: TestClient) -> tuple[int, int]:
    sid = client.post("/api/stations", json=STATION).json()["id"]
    wid = client.post("/api/workers", json=WORKER).json()["id"]
    return sid, wid


def upload(client: TestClient, path: Path, sid: int, wid: int) -> object:
    with path.open("rb") as f:
        return client.post(
            "/api/sessions",
            data={"station_id": str(sid), "worker_id": str(wid)},
            files={"file": (path.name, f, "application/octet-stream")},
        )


def stored_files(app: FastAPI) -> list[Path]:
    """The recording files (the analysed skeletons for playback lie in ``analysed/``)."""
    return sorted(p for p in app.state.settings.recordings_dir.iterdir() if p.is_file())


def test_import_a_recording(app: FastAPI, expert: TestClient, recording_file: Path) -> None:
    sid, wid = setup_ids(expert)
    response = upload(expert, recording_file, sid, wid)
    assert response.status_code == 201, response.text  # type: ignore[attr-defined]
    body = response.json()  # type: ignore[attr-defined]
    assert body["n_sensors"] == 2 and body["n_frames"] == 180
    assert body["duration_s"] == pytest.approx(89 / 30, rel=1e-3)
    assert [p.name for p in stored_files(app)] == [f"{body['file_sha256']}.etrec"]
    analysed = app.state.settings.recordings_dir / "analysed"
    assert [p.name for p in analysed.iterdir()] == [f"session-{body['id']}.etrec"]
    page = expert.get(f"/sessions/{body['id']}")
    assert page.status_code == 200 and "<svg" in page.text and "k1" in page.text
    svg = expert.get(f"/api/sessions/{body['id']}/plots/tracking.svg")
    assert svg.headers["content-type"].startswith("image/svg+xml")


@pytest.mark.parametrize("damage", ["truncated", "garbage", "empty"])
def test_a_damaged_import_stores_nothing(
    app: FastAPI, expert: TestClient, recording_file: Path, tmp_path: Path, damage: str
) -> None:
    sid, wid = setup_ids(expert)
    data = recording_file.read_bytes()
    bad = tmp_path / "bad.etrec"
    bad.write_bytes(
        {"truncated": data[: len(data) * 2 // 3], "garbage": b"x" * 500, "empty": b""}[damage]
    )
    response = upload(expert, bad, sid, wid)
    assert response.status_code == 422  # type: ignore[attr-defined]
    message = response.json()["error"]  # type: ignore[attr-defined]
    assert "bad.etrec" in message or "empty" in message
    assert response.json()["errors"][0]["loc"] == "file"  # type: ignore[attr-defined]
    assert expert.get("/api/sessions").json()["count"] == 0
    assert stored_files(app) == []


def test_import_form_reports_a_damaged_file(
    app: FastAPI, expert: TestClient, recording_file: Path, tmp_path: Path
) -> None:
    sid, wid = setup_ids(expert)
    bad = tmp_path / "half.etrec"
    bad.write_bytes(recording_file.read_bytes()[:3000])
    with bad.open("rb") as f:
        response = expert.post(
            "/sessions",
            data={"station_id": str(sid), "worker_id": str(wid)},
            files={"file": (bad.name, f)},
        )
    assert response.status_code == 422 and "half.etrec is damaged" in response.text
    assert stored_files(app) == []


def test_import_refers_to_existing_station_and_worker(
    expert: TestClient, recording_file: Path
) -> None:
    response = upload(expert, recording_file, 98, 99)
    assert response.status_code == 422  # type: ignore[attr-defined]
    assert {e["loc"] for e in response.json()["errors"]} == {"station_id", "worker_id"}  # type: ignore[attr-defined]


def make_sheet(client: TestClient, recording_file: Path) -> dict[str, object]:
    sid, wid = setup_ids(client)
    session_id = upload(client, recording_file, sid, wid).json()["id"]  # type: ignore[attr-defined]
    response = client.post("/api/assessments", json={"session_id": session_id})
    assert response.status_code == 201, response.text
    return dict(response.json())


def test_sheet_draft_final_revision(app: FastAPI, expert: TestClient, recording_file: Path) -> None:
    sheet = make_sheet(expert, recording_file)
    fields = sheet["fields"]
    assert fields["station.name"] == {  # type: ignore[index]
        "value": "Roof antenna",
        "provenance": "entered",
        "note": "station record",
    }
    assert fields["session.frames"]["provenance"] == "measured"  # type: ignore[index]
    assert fields["rula.score"]["value"] is None  # type: ignore[index]
    aid = sheet["id"]
    fixed = expert.patch(
        f"/api/assessments/{aid}", json={"version": 1, "entered": {"worker.code": "x"}}
    )
    assert fixed.status_code == 422
    saved = expert.patch(
        f"/api/assessments/{aid}",
        json={"version": 1, "entered": {"rula.score": 5}, "notes": "overhead work"},
    )
    assert saved.status_code == 200 and saved.json()["fields"]["rula.score"]["value"] == 5
    final = expert.post(f"/api/assessments/{aid}/finalize", json={"version": 2})
    assert final.status_code == 200 and final.json()["status"] == "final"
    assert final.json()["signed_off_at"] is not None
    frozen = expert.patch(f"/api/assessments/{aid}", json={"version": 3, "notes": "later"})
    assert frozen.status_code == 409 and "never changes" in frozen.json()["error"]
    revision = expert.post(f"/api/assessments/{aid}/revisions")
    assert revision.status_code == 201
    assert revision.json()["revision"] == 2 and revision.json()["revision_of_id"] == aid
    assert revision.json()["fields"]["rula.score"]["value"] == 5
    assert expert.post(f"/api/assessments/{aid}/revisions").status_code == 409
    assert expert.get(f"/api/assessments/{aid}").json()["notes"] == "overhead work"


def test_an_admin_holds_the_expert_role_and_signs_off(
    app: FastAPI, expert: TestClient, recording_file: Path
) -> None:
    sheet = make_sheet(expert, recording_file)
    add_user(app, "root", Role.ADMIN)
    admin = login(app, "root")
    page = admin.get(f"/assessments/{sheet['id']}").text
    assert 'id="sign-off"' in page and ">Sign off</button>" in page
    response = admin.post(f"/api/assessments/{sheet['id']}/finalize", json={"version": 1})
    assert response.status_code == 200 and response.json()["status"] == "final"


def test_sheet_pdf(expert: TestClient, recording_file: Path, tmp_path: Path) -> None:
    system_tool("pdftotext", "poppler-utils")
    sheet = make_sheet(expert, recording_file)
    expert.patch(f"/api/assessments/{sheet['id']}", json={"version": 1, "notes": "<b>not bold</b>"})
    response = expert.get(f"/api/assessments/{sheet['id']}/pdf")
    assert response.status_code == 200 and response.content.startswith(b"%PDF")
    pdf = tmp_path / "sheet.pdf"
    pdf.write_bytes(response.content)
    text = subprocess.run(
        ["pdftotext", "-layout", str(pdf), "-"], capture_output=True, text=True, check=True
    ).stdout
    for expected in (
        "Roof antenna",
        "W-017",
        "RULA",
        "DRAFT: not signed off",
        "<b>not bold</b>",
        "Tracked joints per body and frame",
    ):
        assert expected in text, expected
